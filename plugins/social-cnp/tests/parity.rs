//! ONNX Runtime in Rust reproduces PyTorch on every shipped CNP: each model's parity fixture
//! (`models/cnp/<name>.parity.json`, fixed inputs and PyTorch's outputs) is replayed through ort.

use std::path::{Path, PathBuf};

use socnav_onnx::OnnxModel;
use socnav_social_cnp::CNP_CONTRACT;

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/cnp")
}

fn tensor(doc: &serde_json::Value, key: &str) -> (Vec<usize>, Vec<f32>) {
    let shape = doc[key]["shape"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    let data = doc[key]["data"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
    (shape, data)
}

/// Every model in models/cnp/ with its parity file (a new one is covered without a list), with
/// the parity document.
fn shipped_models() -> Vec<(String, serde_json::Value)> {
    let mut names: Vec<String> = std::fs::read_dir(models_dir())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix(".parity.json").map(str::to_owned))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let text = std::fs::read_to_string(models_dir().join(format!("{name}.parity.json"))).unwrap();
            (name, serde_json::from_str(&text).unwrap())
        })
        .collect()
}

/// The contract's inputs, then its optional ones (`image` or `people`; an absent one is
/// passed empty and ignored), as (shape, data).
fn parity_inputs(doc: &serde_json::Value) -> Vec<(Vec<usize>, Vec<f32>)> {
    ["context", "context_mask", "goal", "query_t", "image", "people"]
        .iter()
        .map(|k| if doc.get(*k).is_some() { tensor(doc, k) } else { (vec![0], Vec::new()) })
        .collect()
}

#[test]
fn ort_matches_pytorch_on_every_shipped_cnp() {
    let models = shipped_models();
    assert!(models.len() >= 7, "parity files found: {}", models.len());
    for (name, doc) in models {
        let inputs = parity_inputs(&doc);
        let mut model = OnnxModel::load(&models_dir().join(format!("{name}.onnx")), CNP_CONTRACT).unwrap();
        let (mut mean, mut sigma) = (Vec::new(), Vec::new());
        let feed: Vec<(&[usize], &[f32])> =
            inputs.iter().map(|(s, d)| (s.as_slice(), d.as_slice())).collect();
        model.run(&feed, &mut [&mut mean, &mut sigma]).unwrap();
        let (_, mean_torch) = tensor(&doc, "mean");
        let (_, sigma_torch) = tensor(&doc, "sigma");
        let worst = mean
            .iter()
            .zip(&mean_torch)
            .chain(sigma.iter().zip(&sigma_torch))
            .map(|(a, b)| (a - b).abs() / b.abs().max(1.0))
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-5, "{name}: ort and PyTorch differ by {worst}");
    }
}

/// The bound run (`OnnxModel::bind`, what the planner runs each tick without allocating) gives
/// the plain run's outputs bit for bit, on each shipped model's parity inputs and again on
/// changed ones written into the same bound tensors (ONNX Runtime reads them, not a copy made
/// at binding).
#[test]
fn the_bound_run_is_the_plain_run_bit_for_bit() {
    for (name, doc) in shipped_models() {
        let mut inputs = parity_inputs(&doc);
        let path = models_dir().join(format!("{name}.onnx"));
        let mut plain = OnnxModel::load(&path, CNP_CONTRACT).unwrap();
        let mut bound = OnnxModel::load(&path, CNP_CONTRACT).unwrap();
        let out_shape: Vec<usize> =
            doc["mean"]["shape"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
        let shapes: Vec<&[usize]> = inputs.iter().map(|(s, _)| s.as_slice()).collect();
        bound.bind(&shapes, &[&out_shape, &out_shape]).unwrap();
        let mut first_mean = Vec::new();
        for round in 0..2 {
            if round == 1 {
                // Another goal and another image: the bound tensors are rewritten in place.
                for v in &mut inputs[2].1 {
                    *v = -0.7 * *v + 0.4;
                }
                for (_, data) in &mut inputs[4..] {
                    for (k, v) in data.iter_mut().enumerate() {
                        *v = if k % 7 == 0 { 1.0 - *v } else { *v };
                    }
                }
            }
            let (mut mean, mut sigma) = (Vec::new(), Vec::new());
            let feed: Vec<(&[usize], &[f32])> =
                inputs.iter().map(|(s, d)| (s.as_slice(), d.as_slice())).collect();
            plain.run(&feed, &mut [&mut mean, &mut sigma]).unwrap();
            for (k, (_, data)) in inputs.iter().enumerate() {
                if let Some(input) = bound.bound_input(k) {
                    input.copy_from_slice(data);
                }
            }
            bound.run_bound().unwrap();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(bound.bound_output(0)), bits(&mean), "{name}, round {round}: mean");
            assert_eq!(bits(bound.bound_output(1)), bits(&sigma), "{name}, round {round}: sigma");
            // The changed inputs change the plan, so a copy kept from the binding would show.
            if round == 0 {
                first_mean = mean.clone();
            } else {
                assert_ne!(bits(&first_mean), bits(&mean), "{name}: the changed inputs changed nothing");
            }
        }
    }
}
