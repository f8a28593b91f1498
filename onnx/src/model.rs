//! [`OnnxModel`]: a loaded, contract-checked model run on `f32` buffers.

use std::path::{Path, PathBuf};

use ort::session::builder::GraphOptimizationLevel;
use ort::session::Session;
use ort::value::{TensorElementType, TensorRef, ValueType};

use crate::contract::{describe, describe_model, Contract};
use crate::{runtime, OnnxError};

/// A model whose inputs and outputs follow a [`Contract`].
#[derive(Debug)]
pub struct OnnxModel {
    pub(crate) session: Session,
    pub(crate) path: PathBuf,
    pub(crate) contract: Contract,
    input_shapes: Vec<Vec<i64>>,
    optional_shapes: Vec<Option<Vec<i64>>>,
    output_shapes: Vec<Vec<i64>>,
    /// For each of the session's inputs, in its order, the index of the [`Self::run`] input
    /// that feeds it: the inputs go by position, without a name map built per call.
    pub(crate) feed_order: Vec<usize>,
    /// The tensors bound by [`Self::bind`] (`bound.rs`), one set per shapes bound, and the
    /// set bound last.
    pub(crate) bound: Vec<crate::bound::Bound>,
    pub(crate) current: Option<usize>,
}

/// Most inputs a contract may have (they are gathered on the stack per call).
const MAX_INPUTS: usize = 8;

impl OnnxModel {
    /// Loads `path` (single-threaded inference: socnav's models are small and a tick must not
    /// wait on a thread pool) and checks it against `contract`.
    pub fn load(path: &Path, contract: Contract) -> Result<Self, OnnxError> {
        if !path.is_file() {
            return Err(OnnxError::ModelMissing(path.to_owned()));
        }
        let environment = runtime()?;
        let failed = |e: &dyn std::fmt::Display| OnnxError::ModelLoad {
            path: path.to_owned(),
            message: e.to_string(),
        };
        let session = Session::builder(environment)
            .map_err(|e| failed(&e))?
            .with_optimization_level(GraphOptimizationLevel::Level3)
            .map_err(|e| failed(&e))?
            .with_intra_threads(1)
            .map_err(|e| failed(&e))?
            .with_inter_threads(1)
            .map_err(|e| failed(&e))?
            .commit_from_file(path)
            .map_err(|e| failed(&e))?;
        let mut model = Self {
            session,
            path: path.to_owned(),
            contract,
            input_shapes: Vec::new(),
            optional_shapes: Vec::new(),
            output_shapes: Vec::new(),
            feed_order: Vec::new(),
            bound: Vec::new(),
            current: None,
        };
        model.check()?;
        Ok(model)
    }

    fn check(&mut self) -> Result<(), OnnxError> {
        let error = |message: String| OnnxError::Contract {
            path: self.path.clone(),
            contract: self.contract.name.to_owned(),
            message,
        };
        let inputs: Vec<(String, ValueType)> =
            self.session.inputs().iter().map(|o| (o.name().to_owned(), o.dtype().clone())).collect();
        let outputs: Vec<(String, ValueType)> =
            self.session.outputs().iter().map(|o| (o.name().to_owned(), o.dtype().clone())).collect();
        let names = |v: &[(String, ValueType)]| {
            v.iter().map(|(n, _)| format!("`{n}`")).collect::<Vec<_>>().join(", ")
        };
        let known = |n: &String| {
            self.contract.inputs.iter().chain(self.contract.optional_inputs).any(|p| p.name == n)
        };
        if let Some((extra, _)) = inputs.iter().find(|(n, _)| !known(n)) {
            return Err(error(format!("unexpected input `{extra}` (the model takes {})", names(&inputs))));
        }
        let shapes = |ports: &[crate::Port], found: &[(String, ValueType)], kind: &str| {
            ports
                .iter()
                .map(|port| {
                    let Some((_, dtype)) = found.iter().find(|(n, _)| n == port.name) else {
                        return Err(error(format!(
                            "no {kind} named `{}` (the model has {})",
                            port.name,
                            names(found)
                        )));
                    };
                    let (Some(ty), Some(shape)) = (dtype.tensor_type(), dtype.tensor_shape()) else {
                        return Err(error(format!("{kind} `{}` is not a tensor", port.name)));
                    };
                    let dims: Vec<i64> = shape.iter().copied().collect();
                    if ty != TensorElementType::Float32 {
                        return Err(error(format!("{kind} `{}` is {ty:?}, expected float32", port.name)));
                    }
                    let fits = dims.len() == port.dims.len()
                        && port.dims.iter().zip(&dims).all(|(d, &m)| d.accepts(m));
                    if !fits {
                        return Err(error(format!(
                            "{kind} `{}` has shape {}, expected {}",
                            port.name,
                            describe_model(&dims),
                            describe(port.dims)
                        )));
                    }
                    Ok(dims)
                })
                .collect::<Result<Vec<_>, _>>()
        };
        let input_shapes = shapes(self.contract.inputs, &inputs, "input")?;
        let mut optional_shapes = Vec::new();
        for port in self.contract.optional_inputs {
            optional_shapes.push(if inputs.iter().any(|(n, _)| n == port.name) {
                Some(shapes(std::slice::from_ref(port), &inputs, "input")?.remove(0))
            } else {
                None
            });
        }
        let output_shapes = shapes(self.contract.outputs, &outputs, "output")?;
        let ports = self.contract.inputs.iter().chain(self.contract.optional_inputs);
        let ports: Vec<&str> = ports.map(|p| p.name).collect();
        if ports.len() > MAX_INPUTS {
            return Err(error(format!("the contract has {} inputs; at most {MAX_INPUTS}", ports.len())));
        }
        self.feed_order = inputs
            .iter()
            .map(|(n, _)| {
                ports.iter().position(|p| p == n).expect("every input is a contract port (checked above)")
            })
            .collect();
        self.input_shapes = input_shapes;
        self.optional_shapes = optional_shapes;
        self.output_shapes = output_shapes;
        Ok(())
    }

    /// The model file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The model's shape of contract input `index` (`-1` where dynamic).
    pub fn input_shape(&self, index: usize) -> &[i64] {
        &self.input_shapes[index]
    }

    /// The model's shape of optional input `index`, when the model takes it.
    pub fn optional_input_shape(&self, index: usize) -> Option<&[i64]> {
        self.optional_shapes[index].as_deref()
    }

    /// The model's shape of contract output `index` (`-1` where dynamic).
    pub fn output_shape(&self, index: usize) -> &[i64] {
        &self.output_shapes[index]
    }

    /// A metadata entry the exporter wrote (`socnav.dt_s`, …).
    pub fn metadata(&self, key: &str) -> Option<String> {
        self.session.metadata().ok()?.custom(key)
    }

    /// Runs the model: `inputs[i]` is contract input `i` as (shape, row-major data), followed
    /// by one entry per optional input (ignored where the model does not take it); output `j`
    /// of the contract is written into `outputs[j]` (resized, its capacity kept). Nothing of
    /// socnav's own is allocated per call once the output buffers have grown to their size
    /// (ONNX Runtime's crate allocates its tensor handles and output map; [`Self::bind`] and
    /// [`Self::run_bound`] run a model of fixed shapes without).
    pub fn run(
        &mut self,
        inputs: &[(&[usize], &[f32])],
        outputs: &mut [&mut Vec<f32>],
    ) -> Result<(), OnnxError> {
        let Self { session, path, contract, feed_order, .. } = self;
        let failed = |message: String| OnnxError::Run { path: path.clone(), message };
        let wanted = contract.inputs.len() + contract.optional_inputs.len();
        if inputs.len() != wanted || outputs.len() != contract.outputs.len() {
            return Err(failed(format!(
                "{} inputs and {} outputs given, the contract has {} and {}",
                inputs.len(),
                outputs.len(),
                wanted,
                contract.outputs.len()
            )));
        }
        let mut values: smallvec::SmallVec<[ort::session::SessionInputValue<'_>; MAX_INPUTS]> =
            smallvec::SmallVec::new();
        for &i in feed_order.iter() {
            let (shape, data) = inputs[i];
            let tensor = TensorRef::from_array_view((shape, data)).map_err(|e| failed(e.to_string()))?;
            values.push(tensor.into());
        }
        let result = session.run(&values[..]).map_err(|e| failed(e.to_string()))?;
        for (port, out) in contract.outputs.iter().zip(outputs.iter_mut()) {
            let value = result.get(port.name).ok_or_else(|| failed(format!("no output `{}`", port.name)))?;
            let (_, data) = value.try_extract_tensor::<f32>().map_err(|e| failed(e.to_string()))?;
            out.clear();
            out.extend_from_slice(data);
        }
        Ok(())
    }
}
