//! `socnav demos` of kind `expert`: the expert pipeline run over a suite's families, written
//! in the CNP's own view, with one family held out as the test split.

mod common;

use common::{config, temp_dir};
use socnav_demos::{generate, DemoSpec};

fn read_f32(path: &std::path::Path) -> Vec<f32> {
    std::fs::read(path)
        .unwrap()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect()
}

#[test]
fn expert_demonstrations_hold_the_expert_path_in_the_robot_frame_and_hold_one_family_out() {
    let dir = temp_dir("expert-demos");
    let spec_path = dir.join("expert.toml");
    let spec_text = format!(
        "[demos]\nkind = \"expert\"\npipeline = \"{}\"\nsuite = \"{}\"\nheld_out = \"crossing\"\n\
         train_seeds = [100001, 1]\nvalidation_seeds = [200001, 1]\ntest_seeds = [300001, 1]\nstride = 10\n",
        config("pipelines/expert.toml").display(),
        config("suites/default.toml").display()
    );
    std::fs::write(&spec_path, &spec_text).unwrap();
    let spec = DemoSpec::load(&spec_path).unwrap();
    let out = dir.join("out");
    let counts = generate(&spec, &out, &socnav_cli::builtin_registry(), false).unwrap();
    let count = |split: &str| counts.iter().find(|(s, _)| s == split).unwrap().1;
    assert!(count("train") > 10 && count("val") > 10 && count("test") > 3, "{counts:?}");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["kind"], "expert");
    assert_eq!(manifest["spec"]["held_out"], "crossing");
    let paths = read_f32(&out.join("train/paths.f32"));
    assert_eq!(paths.len(), count("train") * 13 * 2);
    for path in paths.chunks_exact(26) {
        // Each path starts at the robot (the origin of its frame) and is one the base can
        // drive: at most 1 m/s, so at most 0.4 m between points 0.4 s apart.
        assert_eq!((path[0], path[1]), (0.0, 0.0));
        for w in path.chunks_exact(2).collect::<Vec<_>>().windows(2) {
            let step = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
            assert!(step <= 0.41, "{step} m in 0.4 s: {path:?}");
        }
    }
    let images = std::fs::read(out.join("test/images.u8")).unwrap();
    assert_eq!(images.len(), count("test") * 3 * 32 * 32);
    assert!(out.join("samples.svg").is_file());

    // Overlapping seed ranges are refused with the file and key.
    std::fs::write(&spec_path, spec_text.replace("[200001, 1]", "[100001, 1]")).unwrap();
    let err = DemoSpec::load(&spec_path).unwrap_err().to_string();
    assert!(err.contains("validation_seeds") && err.contains("overlap"), "{err}");
}
