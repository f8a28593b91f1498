//! ONNX Runtime in Rust reproduces PyTorch: every shipped model's parity fixture
//! (`models/lstm/<scene>.parity.json`: fixed inputs and PyTorch's outputs, written at export)
//! is replayed through ort and compared within 1e-5 m.

use std::path::{Path, PathBuf};

use socnav_forecast_lstm::FORECAST_CONTRACT;
use socnav_onnx::OnnxModel;

fn models_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/lstm")
}

fn tensor(doc: &serde_json::Value, key: &str) -> (Vec<usize>, Vec<f32>) {
    let shape = doc[key]["shape"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect();
    let data = doc[key]["data"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
    (shape, data)
}

#[test]
fn ort_matches_pytorch_on_every_shipped_model() {
    let mut checked = 0;
    // The five leave-one-scene-out folds and the deployment model.
    for scene in ["eth", "hotel", "univ", "zara1", "zara2", "all"] {
        let onnx = models_dir().join(format!("{scene}.onnx"));
        let fixture = models_dir().join(format!("{scene}.parity.json"));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&fixture).unwrap()).unwrap();
        let (obs_shape, obs) = tensor(&doc, "obs_xy");
        let (pred_shape, pred_torch) = tensor(&doc, "pred_xy");
        let (sigma_shape, sigma_torch) = tensor(&doc, "pred_sigma");
        let mut model = OnnxModel::load(&onnx, FORECAST_CONTRACT).unwrap_or_else(|e| panic!("{e}"));
        let (mut pred, mut sigma) = (Vec::new(), Vec::new());
        model.run(&[(&obs_shape, &obs)], &mut [&mut pred, &mut sigma]).unwrap();
        assert_eq!(pred.len(), pred_shape.iter().product::<usize>(), "{scene}: pred_xy size");
        assert_eq!(sigma.len(), sigma_shape.iter().product::<usize>(), "{scene}: pred_sigma size");
        let worst = pred
            .iter()
            .zip(&pred_torch)
            .chain(sigma.iter().zip(&sigma_torch))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-5, "{scene}: ort and PyTorch differ by {worst}");
        assert_eq!(model.metadata("socnav.contract").as_deref(), Some("socnav-forecast/1"));
        checked += 1;
    }
    assert_eq!(checked, 6);
}
