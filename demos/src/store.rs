//! The demonstration folder format (`socnav-demos/1`), read by `training/socnav_training/demos.py`:
//!
//! ```text
//! DIR/manifest.json            kind, shapes, units, counts, the spec
//! DIR/<split>/images.u8        [N, channels, side, side]  pixel · 255, rounded
//! DIR/<split>/paths.f32        [N, points, 2]             the demonstrated path
//! DIR/<split>/goals.f32        [N, 2]                     the goal it walked to
//! DIR/<split>/previous.f32     [N, 2]                     where it was 0.4 s before (eth-ucy only)
//! DIR/<split>/people.f32       [N, 8, 5]                  the nearest others, (x, y, vx, vy, 1) (eth-ucy only)
//! DIR/<split>/cv_paths.f32     [N, points, 2]             constant velocity's path (eth-ucy only)
//! ```
//! Arrays are raw little-endian, row-major (`numpy.fromfile(...).reshape(...)`).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// What a walker demonstration adds: constant velocity's path, the previous position, and the
/// nearest-people vector.
pub type WalkerExtras<'a> = (&'a [[f64; 2]], [f64; 2], &'a [f32]);

/// Writes one split's arrays.
#[derive(Debug)]
pub struct SplitWriter {
    images: BufWriter<File>,
    paths: BufWriter<File>,
    goals: BufWriter<File>,
    cv_paths: Option<BufWriter<File>>,
    previous: Option<BufWriter<File>>,
    people: Option<BufWriter<File>>,
    image_len: usize,
    points: usize,
    count: usize,
}

impl SplitWriter {
    /// Creates `dir/<split>/`.
    pub fn create(
        dir: &Path,
        split: &str,
        image_len: usize,
        points: usize,
        with_cv: bool,
    ) -> std::io::Result<Self> {
        let dir = dir.join(split);
        std::fs::create_dir_all(&dir)?;
        let open = |name: &str| File::create(dir.join(name)).map(BufWriter::new);
        Ok(Self {
            images: open("images.u8")?,
            paths: open("paths.f32")?,
            goals: open("goals.f32")?,
            cv_paths: if with_cv { Some(open("cv_paths.f32")?) } else { None },
            previous: if with_cv { Some(open("previous.f32")?) } else { None },
            people: if with_cv { Some(open("people.f32")?) } else { None },
            image_len,
            points,
            count: 0,
        })
    }

    /// Appends one demonstration: its image, path, goal and, for walkers, constant velocity's
    /// path and the previous position.
    pub fn push(
        &mut self,
        image: &[f32],
        path: &[[f64; 2]],
        goal: [f64; 2],
        walker: Option<WalkerExtras<'_>>,
    ) -> std::io::Result<()> {
        assert_eq!(image.len(), self.image_len);
        assert_eq!(path.len(), self.points);
        let bytes: Vec<u8> = image.iter().map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
        self.images.write_all(&bytes)?;
        write_points(&mut self.paths, path)?;
        write_points(&mut self.goals, &[goal])?;
        if let (Some(cv_w), Some(prev_w), Some(people_w), Some((cv, previous, people))) =
            (self.cv_paths.as_mut(), self.previous.as_mut(), self.people.as_mut(), walker)
        {
            write_points(cv_w, cv)?;
            write_points(prev_w, &[previous])?;
            for v in people {
                people_w.write_all(&v.to_le_bytes())?;
            }
        }
        self.count += 1;
        Ok(())
    }

    /// Flushes; returns the number written.
    pub fn finish(mut self) -> std::io::Result<usize> {
        self.images.flush()?;
        self.paths.flush()?;
        self.goals.flush()?;
        for w in [self.cv_paths.as_mut(), self.previous.as_mut(), self.people.as_mut()].into_iter().flatten()
        {
            w.flush()?;
        }
        Ok(self.count)
    }
}

fn write_points(w: &mut impl Write, points: &[[f64; 2]]) -> std::io::Result<()> {
    for p in points {
        w.write_all(&(p[0] as f32).to_le_bytes())?;
        w.write_all(&(p[1] as f32).to_le_bytes())?;
    }
    Ok(())
}

/// Writes `manifest.json`.
pub fn write_manifest(dir: &Path, manifest: &serde_json::Value) -> std::io::Result<()> {
    std::fs::write(dir.join("manifest.json"), serde_json::to_string_pretty(manifest)? + "\n")
}
