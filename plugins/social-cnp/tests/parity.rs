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

#[test]
fn ort_matches_pytorch_on_every_shipped_cnp() {
    // Every model in models/cnp/ with its parity file: a new one is covered without a list.
    let mut names: Vec<String> = std::fs::read_dir(models_dir())
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().to_str()?.strip_suffix(".parity.json").map(str::to_owned))
        .collect();
    names.sort();
    assert!(names.len() >= 7, "parity files found: {names:?}");
    for name in names {
        let doc: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(models_dir().join(format!("{name}.parity.json"))).unwrap(),
        )
        .unwrap();
        // The contract's inputs, then its optional ones (`image` or `people`; an absent one is
        // passed empty and ignored).
        let inputs: Vec<(Vec<usize>, Vec<f32>)> =
            ["context", "context_mask", "goal", "query_t", "image", "people"]
                .iter()
                .map(|k| if doc.get(*k).is_some() { tensor(&doc, k) } else { (vec![0], Vec::new()) })
                .collect();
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
