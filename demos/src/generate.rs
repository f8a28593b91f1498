//! Writes a spec's demonstrations into a folder: arrays, `manifest.json`, `samples.svg`.

use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use socnav_core::{PipelineConfig, Registry};
use socnav_datasets::Recording;
use socnav_sim::suite::Suite;
use socnav_social_cnp::image::{ImageGeometry, CHANNELS};

use crate::picture::{self, Panel};
use crate::spec::{BarsSpec, DemoSpec, EthUcySpec, ExpertSpec};
use crate::store::{write_manifest, SplitWriter};
use crate::{social, synthetic};

/// Why demonstrations could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// Writing failed.
    #[error("writing {path}: {error}")]
    Io {
        /// Where.
        path: String,
        /// Why (in the message, not also a `source`, which `{:#}` would print again).
        error: std::io::Error,
    },
    /// The dataset could not be read.
    #[error(transparent)]
    Data(#[from] socnav_datasets::EthUcyError),
    /// The expert pipeline or a scenario failed.
    #[error("{0}")]
    Expert(String),
    /// The picture could not be drawn.
    #[error("drawing {path}: {message}")]
    Picture {
        /// Where.
        path: String,
        /// Why.
        message: String,
    },
}

/// Counts per split, for the caller to print.
pub type Counts = Vec<(String, usize)>;

/// Writes the demonstrations of `spec` into `out` (created if needed); `registry` builds the
/// pipeline of expert demonstrations. `progress` draws a progress bar on stderr.
pub fn generate(
    spec: &DemoSpec,
    out: &Path,
    registry: &Registry,
    progress: bool,
) -> Result<Counts, DemoError> {
    let io = |path: &Path| {
        let path = path.display().to_string();
        move |source| DemoError::Io { path: path.clone(), error: source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    match spec {
        DemoSpec::SyntheticBars(s) => bars(s, out),
        DemoSpec::EthUcy(s) => eth_ucy(s, out),
        DemoSpec::Expert(s) => expert_demos(s, out, registry, progress),
    }
}

fn bars(spec: &BarsSpec, out: &Path) -> Result<Counts, DemoError> {
    let io = |source| DemoError::Io { path: out.display().to_string(), error: source };
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let side = synthetic::GRID;
    let mut image = vec![0.0; side * side];
    let mut counts = Vec::new();
    let mut rejected = 0;
    let mut shown = Vec::new();
    for (split, n) in [("train", spec.train), ("val", spec.validation)] {
        let mut w = SplitWriter::create(out, split, side * side, spec.points, false).map_err(io)?;
        for _ in 0..n {
            let (demo, r) = synthetic::sample_demo(&mut rng, spec.points);
            rejected += r;
            demo.bars.image(&mut image);
            let goal = demo.path[demo.path.len() - 1];
            w.push(&image, &demo.path, goal, None).map_err(io)?;
            if split == "val" && shown.len() < 6 {
                shown.push((image.clone(), demo.path));
            }
        }
        counts.push((split.to_owned(), w.finish().map_err(io)?));
    }
    let manifest = json!({
        "format": "socnav-demos/1",
        "kind": "synthetic-bars",
        "coordinate_scale": side as f64,
        "units": "grid cells (x, y), cell centres at integers",
        "image": { "channels": 1, "side": side, "layout": "[channel][y][x]", "extent": [-0.5, side as f64 - 0.5, -0.5, side as f64 - 0.5] },
        "points": spec.points,
        "time": "t = k / (points - 1)",
        "conditioning": "endpoints",
        "splits": counts.iter().map(|(s, n)| (s.clone(), json!({ "count": n }))).collect::<serde_json::Map<_, _>>(),
        "rejected_samples": rejected,
        "spec": { "seed": spec.seed, "train": spec.train, "validation": spec.validation, "points": spec.points, "pad_cells": synthetic::PAD_CELLS },
    });
    write_manifest(out, &manifest).map_err(io)?;
    let extent = (-0.5, side as f64 - 0.5, -0.5, side as f64 - 0.5);
    let panels: Vec<Panel<'_>> = shown
        .iter()
        .map(|(img, path)| Panel { image: img, channels: 1, side, extent, path, other: None })
        .collect();
    for name in ["samples.svg", "samples.png"] {
        let file = out.join(name);
        picture::write(&file, "synthetic bars: demonstrations (validation)", &panels, 3)
            .map_err(|message| DemoError::Picture { path: file.display().to_string(), message })?;
    }
    Ok(counts)
}

fn eth_ucy(spec: &EthUcySpec, out: &Path) -> Result<Counts, DemoError> {
    let io = |source| DemoError::Io { path: out.display().to_string(), error: source };
    let geometry = ImageGeometry::default();
    let image_len = CHANNELS * geometry.side * geometry.side;
    let mut counts = Vec::new();
    let mut shown: Vec<social::SocialDemo> = Vec::new();
    for split in ["train", "val", "test"] {
        let recordings = Recording::read_dir(&spec.data_dir.join(&spec.fold).join(split))?;
        let mut w = SplitWriter::create(out, split, image_len, social::POINTS, true).map_err(io)?;
        let all = recordings
            .iter()
            .flat_map(|r| social::demos(r, &geometry, spec.forecasts, spec.stride, spec.min_goal_m));
        for demo in all {
            w.push(&demo.image, &demo.path, demo.goal, Some((&demo.cv_path, demo.previous, &demo.people)))
                .map_err(io)?;
            // A few test walkers that pass near others, for the picture.
            if split == "test"
                && shown.len() < 6
                && demo.image[geometry.side * geometry.side..].iter().sum::<f32>() > 20.0
            {
                shown.push(demo);
            }
        }
        counts.push((split.to_owned(), w.finish().map_err(io)?));
    }
    let units = "metres in the walker's frame (origin at the walker now, +x along its heading)";
    let spec_json = json!({ "fold": spec.fold, "stride": spec.stride, "min_goal_m": spec.min_goal_m, "forecasts": spec.forecasts, "data": spec.data_dir.display().to_string() });
    let title = "ETH/UCY walkers as robots: path (black), constant velocity (blue)";
    write_social_folder(out, "eth-ucy", units, &counts, spec_json, &shown, title)?;
    Ok(counts)
}

fn expert_demos(
    spec: &ExpertSpec,
    out: &Path,
    registry: &Registry,
    progress: bool,
) -> Result<Counts, DemoError> {
    let io = |source| DemoError::Io { path: out.display().to_string(), error: source };
    let failed = |e: &dyn std::fmt::Display| DemoError::Expert(e.to_string());
    let pipeline = PipelineConfig::load(&spec.pipeline_file).map_err(|e| failed(&e))?;
    let learner = match &spec.learner_file {
        Some(f) => {
            let mut cfg = PipelineConfig::load(f).map_err(|e| failed(&e))?;
            if let Some(model) = &spec.learner_model_file {
                let model = std::fs::canonicalize(model).map_err(io)?;
                let social = cfg
                    .stage(socnav_core::StageKind::Social)
                    .with_param("model", model.display().to_string().into());
                *cfg.stage_mut(socnav_core::StageKind::Social) = social;
            }
            Some(cfg)
        }
        None => None,
    };
    let suite = Suite::load(&spec.suite_file).map_err(|e| failed(&e))?;
    let scenarios: Vec<_> = suite.scenarios.into_iter().map(|(s, _)| s).collect();
    let held_out = match &spec.held_out {
        None => None,
        Some(name) => match scenarios.iter().position(|s| &s.scenario.name == name) {
            Some(i) => Some(i),
            None => {
                let names: Vec<&str> = scenarios.iter().map(|s| s.scenario.name.as_str()).collect();
                return Err(DemoError::Expert(format!(
                    "held_out = `{name}` is not a scenario of {} ({})",
                    spec.suite_file.display(),
                    names.join(", ")
                )));
            }
        },
    };
    let splits =
        expert_splits(scenarios.len(), held_out, [spec.train_seeds, spec.validation_seeds, spec.test_seeds]);
    let total: usize = splits.iter().map(|(_, jobs)| jobs.len()).sum();
    let bar =
        if progress { indicatif::ProgressBar::new(total as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "expert demonstrations [{bar:40}] {pos}/{len} episodes, eta {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let geometry = ImageGeometry::default();
    let image_len = CHANNELS * geometry.side * geometry.side;
    let mut counts = Vec::new();
    let mut shown: Vec<social::SocialDemo> = Vec::new();
    for (split, jobs) in &splits {
        let demos = crate::expert::demos_of(
            spec,
            &pipeline,
            learner.as_ref(),
            registry,
            &scenarios,
            jobs,
            *split != "test",
            &|| bar.inc(1),
        )
        .map_err(|e| failed(&e))?;
        let mut w = SplitWriter::create(out, split, image_len, social::POINTS, true).map_err(io)?;
        for (k, demo) in demos.into_iter().enumerate() {
            w.push(&demo.image, &demo.path, demo.goal, Some((&demo.cv_path, demo.previous, &demo.people)))
                .map_err(io)?;
            if *split == "val" && shown.len() < 6 && k % 97 == 0 {
                shown.push(demo);
            }
        }
        counts.push(((*split).to_owned(), w.finish().map_err(io)?));
    }
    bar.finish_and_clear();
    let families: Vec<&str> = scenarios.iter().map(|s| s.scenario.name.as_str()).collect();
    let spec_json = json!({
        "pipeline": spec.pipeline_file.display().to_string(),
        "learner": spec.learner_file.as_ref().map(|f| f.display().to_string()),
        "learner_model": spec.learner_model_file.as_ref().map(|f| f.display().to_string()),
        "suite": spec.suite_file.display().to_string(),
        "families": families, "held_out": spec.held_out,
        "train_seeds": spec.train_seeds, "validation_seeds": spec.validation_seeds, "test_seeds": spec.test_seeds,
        "stride": spec.stride, "min_goal_m": spec.min_goal_m, "forecasts": spec.forecasts,
        "lookahead_m": spec.lookahead_m, "obstacle_margin_m": spec.obstacle_margin_m,
        "randomise": {
            "share": spec.randomise.share, "crowd_models": spec.randomise.crowd_models,
            "speed_scale": spec.randomise.speed_scale, "extra_people": spec.randomise.extra_people,
            "group_size": spec.randomise.group_size, "lateral_scale": spec.randomise.lateral_scale,
        },
    });
    let units = "metres in the robot's frame (origin at the robot now, +x along its heading)";
    let title = "expert demonstrations: the expert's path (black), constant velocity (blue)";
    write_social_folder(out, "expert", units, &counts, spec_json, &shown, title)?;
    Ok(counts)
}

/// The (family, seed) episodes of each split: `train` and `val` every family but the held-out
/// one; `test` the held-out family alone, or every family without one — each on its seeds.
fn expert_splits(
    families: usize,
    held_out: Option<usize>,
    [train, val, test]: [[u64; 2]; 3],
) -> [(&'static str, Vec<(usize, u64)>); 3] {
    let jobs = |keep: &dyn Fn(usize) -> bool, [first, count]: [u64; 2]| -> Vec<(usize, u64)> {
        (0..families).filter(|i| keep(*i)).flat_map(|i| (first..first + count).map(move |s| (i, s))).collect()
    };
    let trained = |i: usize| held_out != Some(i);
    let tested = |i: usize| held_out.is_none_or(|h| h == i);
    [("train", jobs(&trained, train)), ("val", jobs(&trained, val)), ("test", jobs(&tested, test))]
}

/// `manifest.json` and `samples.svg`/`.png` of a folder of social demonstrations (walkers or
/// the expert: the same image geometry, path points and conditioning).
fn write_social_folder(
    out: &Path,
    kind: &str,
    units: &str,
    counts: &Counts,
    spec: serde_json::Value,
    shown: &[social::SocialDemo],
    title: &str,
) -> Result<(), DemoError> {
    let io = |source| DemoError::Io { path: out.display().to_string(), error: source };
    let geometry = ImageGeometry::default();
    let half = 0.5 * geometry.side as f64 * geometry.resolution_m;
    let extent = (-geometry.behind_m, 2.0 * half - geometry.behind_m, -half, half);
    let manifest = json!({
        "format": "socnav-demos/1",
        "kind": kind,
        "coordinate_scale": 8.0,
        "units": units,
        "image": { "channels": CHANNELS, "side": geometry.side, "resolution_m": geometry.resolution_m, "behind_m": geometry.behind_m,
                   "layout": "[channel][iy][ix]; channels: static obstacles, people now, forecasts (fading)", "extent": [extent.0, extent.1, extent.2, extent.3] },
        "points": social::POINTS,
        "horizon_s": social::HORIZON_S,
        "time": "t = k / (points - 1), k·0.4 s after now",
        "conditioning": "previous+start",
        "nearest_people": social::NEAREST_PEOPLE,
        "splits": counts.iter().map(|(s, n)| (s.clone(), json!({ "count": n }))).collect::<serde_json::Map<_, _>>(),
        "spec": spec,
    });
    write_manifest(out, &manifest).map_err(io)?;
    let panels: Vec<Panel<'_>> = shown
        .iter()
        .map(|d| Panel {
            image: &d.image,
            channels: CHANNELS,
            side: geometry.side,
            extent,
            path: &d.path,
            other: Some(&d.cv_path),
        })
        .collect();
    for name in ["samples.svg", "samples.png"] {
        let file = out.join(name);
        picture::write(&file, title, &panels, 3)
            .map_err(|message| DemoError::Picture { path: file.display().to_string(), message })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::expert_splits;

    #[test]
    fn a_held_out_family_is_the_whole_test_split_and_without_one_every_family_is_tested() {
        let seeds = [[100, 2], [200, 1], [300, 1]];
        let [(_, train), (_, val), (_, test)] = expert_splits(3, Some(1), seeds);
        assert_eq!(train, vec![(0, 100), (0, 101), (2, 100), (2, 101)]);
        assert_eq!(val, vec![(0, 200), (2, 200)]);
        assert_eq!(test, vec![(1, 300)]);
        let [(_, train), _, (_, test)] = expert_splits(3, None, seeds);
        assert_eq!(train.len(), 6);
        assert_eq!(test, vec![(0, 300), (1, 300), (2, 300)]);
    }
}
