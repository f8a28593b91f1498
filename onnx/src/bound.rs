//! Running an [`OnnxModel`] with its inputs and outputs bound once (ONNX Runtime's I/O
//! binding), for models whose shapes do not change from tick to tick: the tensors are
//! allocated when they are bound, the caller writes each tick's inputs into them, ONNX Runtime
//! reads those and writes its outputs into the bound output tensors, and nothing is allocated
//! on the Rust side per run (the `ort` crate's `Session::run` and `run_binding` build their
//! handles and output maps each call; `RunWithBinding` is called here directly). A model
//! whose batch varies (the forecaster's tracks) keeps one binding per set of shapes, so once
//! every batch size has been seen nothing is allocated either.

use std::ffi::CStr;

use ort::memory::Allocator;
use ort::session::IoBinding;
use ort::value::Tensor;
use ort::AsPointer;

use crate::{OnnxError, OnnxModel};

/// Most bindings a model keeps, one per set of shapes (more than a forecaster's batch sizes;
/// past it, each new set replaces the binding after the one bound last, in turn).
const MAX_BINDINGS: usize = 128;

/// The bound tensors of an [`OnnxModel`] for one set of shapes.
#[derive(Debug)]
pub(crate) struct Bound {
    /// The shapes bound, inputs then outputs.
    shapes: Vec<Vec<usize>>,
    binding: IoBinding,
    /// One per input given to [`OnnxModel::bind`], `None` for an optional input the model
    /// does not take.
    inputs: Vec<Option<Tensor<f32>>>,
    outputs: Vec<Tensor<f32>>,
}

impl OnnxModel {
    /// Binds the model's inputs and outputs to tensors of these shapes: `inputs[i]` is
    /// contract input `i`'s shape, followed by one per optional input (ignored where the
    /// model does not take it), as for [`Self::run`]; `outputs[j]` contract output `j`'s.
    /// Then [`Self::bound_input`], [`Self::run_bound`] and [`Self::bound_output`] run it
    /// without allocating. Shapes bound before are bound again without allocating (their
    /// tensors are kept, with whatever the last run left in them).
    pub fn bind(&mut self, inputs: &[&[usize]], outputs: &[&[usize]]) -> Result<(), OnnxError> {
        let same = |b: &Bound| {
            b.shapes.len() == inputs.len() + outputs.len()
                && b.shapes.iter().zip(inputs.iter().chain(outputs)).all(|(a, b)| a == b)
        };
        if let Some(k) = self.bound.iter().position(same) {
            self.current = Some(k);
            return Ok(());
        }
        let failed = |message: String| OnnxError::Run { path: self.path.clone(), message };
        let wanted = self.contract.inputs.len() + self.contract.optional_inputs.len();
        if inputs.len() != wanted || outputs.len() != self.contract.outputs.len() {
            return Err(failed(format!(
                "{} input and {} output shapes given, the contract has {} and {}",
                inputs.len(),
                outputs.len(),
                wanted,
                self.contract.outputs.len()
            )));
        }
        let allocator = Allocator::default();
        let tensor = |shape: &[usize]| {
            Tensor::<f32>::new(&allocator, shape.to_vec()).map_err(|e| failed(e.to_string()))
        };
        let mut binding = self.session.create_binding().map_err(|e| failed(e.to_string()))?;
        let ports: Vec<&str> =
            self.contract.inputs.iter().chain(self.contract.optional_inputs).map(|p| p.name).collect();
        let mut bound_inputs: Vec<Option<Tensor<f32>>> = (0..wanted).map(|_| None).collect();
        for &i in &self.feed_order {
            let mut t = tensor(inputs[i])?;
            t.extract_tensor_mut().1.fill(0.0);
            binding.bind_input(ports[i], &t).map_err(|e| failed(e.to_string()))?;
            bound_inputs[i] = Some(t);
        }
        let mut bound_outputs = Vec::with_capacity(outputs.len());
        for (port, shape) in self.contract.outputs.iter().zip(outputs) {
            let mut t = tensor(shape)?;
            binding.bind_output(port.name, &mut t).map_err(|e| failed(e.to_string()))?;
            bound_outputs.push(t);
        }
        let shapes = inputs.iter().chain(outputs).map(|s| s.to_vec()).collect();
        let bound = Bound { shapes, binding, inputs: bound_inputs, outputs: bound_outputs };
        if self.bound.len() < MAX_BINDINGS {
            self.bound.push(bound);
            self.current = Some(self.bound.len() - 1);
        } else {
            let k = self.current.map_or(0, |c| (c + 1) % MAX_BINDINGS);
            self.bound[k] = bound;
            self.current = Some(k);
        }
        Ok(())
    }

    /// The bound tensor of input `index` (as in [`Self::bind`]) to write this run's values
    /// into; `None` before [`Self::bind`] or for an optional input the model does not take.
    pub fn bound_input(&mut self, index: usize) -> Option<&mut [f32]> {
        let tensor = self.bound.get_mut(self.current?)?.inputs.get_mut(index)?.as_mut()?;
        Some(tensor.extract_tensor_mut().1)
    }

    /// Runs the model on the bound inputs, into the bound outputs.
    pub fn run_bound(&mut self) -> Result<(), OnnxError> {
        let failed = |message: String| OnnxError::Run { path: self.path.clone(), message };
        let Some(bound) = self.current.and_then(|k| self.bound.get(k)) else {
            return Err(failed("run_bound before bind".into()));
        };
        let api = ort::api();
        // SAFETY: the session and the binding are alive (owned by `self`), the binding was
        // made for this session, and null run options are the defaults.
        let status = unsafe {
            (api.RunWithBinding)(self.session.ptr().cast_mut(), std::ptr::null(), bound.binding.ptr())
        };
        if status.0.is_null() {
            return Ok(());
        }
        // SAFETY: a non-null status holds a message until it is released, once, here.
        let message = unsafe {
            let message = CStr::from_ptr((api.GetErrorMessage)(status.0)).to_string_lossy().into_owned();
            (api.ReleaseStatus)(status.0);
            message
        };
        Err(failed(message))
    }

    /// The bound tensor of output `index` as the last [`Self::run_bound`] left it (empty
    /// before [`Self::bind`]).
    pub fn bound_output(&self, index: usize) -> &[f32] {
        self.current
            .and_then(|k| self.bound.get(k))
            .and_then(|b| b.outputs.get(index))
            .map_or(&[], |t| t.extract_tensor().1)
    }
}
