//! ETH/UCY files (`frame ped x y`, metres, frames 0.4 s apart) and Social-GAN windows.
//!
//! A window is `OBS_LEN + PRED_LEN` consecutive entries of a file's sorted list of frame ids
//! (gaps in ids are not bridged, exactly as Social-GAN walks them). A pedestrian belongs to a
//! window when it has a row in every one of its frames; a window is kept when more than one
//! pedestrian does (Social-GAN's `num_peds_considered > min_ped`, `min_ped = 1`). Positions are
//! rounded to 4 decimals as Social-GAN does. Folds: `<root>/<scene>/{train,val,test}/*.txt`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Observed frames per window.
pub const OBS_LEN: usize = 8;
/// Predicted frames per window.
pub const PRED_LEN: usize = 12;
/// Frames per window.
pub const SEQ_LEN: usize = OBS_LEN + PRED_LEN;
/// Time between frames, s.
pub const STEP_S: f64 = 0.4;
/// The five leave-one-out scenes.
pub const SCENES: [&str; 5] = ["eth", "hotel", "univ", "zara1", "zara2"];

/// Why a dataset could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EthUcyError {
    /// A file or folder could not be read.
    #[error("{path}: {error}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause (in the message, not also a `source`, which `{:#}` would print again).
        error: std::io::Error,
    },
    /// A row is not four numbers.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// A folder holds no trajectory file.
    #[error("{0}: no .txt trajectory files (expected the ETH/UCY layout <scene>/{{train,val,test}}/*.txt)")]
    Empty(PathBuf),
    /// An unknown scene name.
    #[error("unknown scene `{0}`; expected one of eth, hotel, univ, zara1, zara2")]
    UnknownScene(String),
}

/// One recording: per frame id (sorted), the `(ped, x, y)` rows.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    frames: Vec<Vec<(u64, [f64; 2])>>,
}

/// One pedestrian's positions over a window, oldest first, m.
pub type Window = [[f64; 2]; SEQ_LEN];

/// Windows of one or more recordings; `scenes()` groups the pedestrians of the same window.
#[derive(Clone, Debug, Default)]
pub struct WindowSet {
    /// Every pedestrian-window.
    pub tracks: Vec<Window>,
    /// `starts[j]..starts[j + 1]` are the pedestrians of window `j`.
    pub starts: Vec<usize>,
}

impl Recording {
    /// Parses a file's text; `path` only names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, EthUcyError> {
        let mut by_frame: BTreeMap<u64, Vec<(u64, [f64; 2])>> = BTreeMap::new();
        for (index, line) in text.lines().enumerate() {
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.is_empty() {
                continue;
            }
            let error =
                |message: String| EthUcyError::Parse { path: path.to_owned(), line: index + 1, message };
            if fields.len() != 4 {
                return Err(error(format!("expected 4 columns (frame ped x y), got {}", fields.len())));
            }
            let mut values = [0.0; 4];
            for (v, f) in values.iter_mut().zip(&fields) {
                *v = f.parse::<f64>().map_err(|e| error(format!("`{f}`: {e}")))?;
                if !v.is_finite() {
                    return Err(error(format!("`{f}` is not finite")));
                }
            }
            // Frame and pedestrian ids are integers written as floats ("780.0").
            let (frame, ped) = (values[0].round() as u64, values[1].round() as u64);
            by_frame.entry(frame).or_default().push((ped, [round4(values[2]), round4(values[3])]));
        }
        Ok(Self { frames: by_frame.into_values().collect() })
    }

    /// Reads one file.
    pub fn read(path: &Path) -> Result<Self, EthUcyError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| EthUcyError::Io { path: path.to_owned(), error: source })?;
        Self::parse(&text, path)
    }

    /// Number of distinct frames.
    pub fn frame_count(&self) -> usize {
        self.frames.len()
    }

    /// The `(ped, [x, y])` rows of each frame, frames in id order.
    pub fn frames(&self) -> &[Vec<(u64, [f64; 2])>] {
        &self.frames
    }

    /// Every `*.txt` recording of `dir`, in file-name order.
    pub fn read_dir(dir: &Path) -> Result<Vec<Self>, EthUcyError> {
        txt_files(dir)?.iter().map(|f| Self::read(f)).collect()
    }

    /// Appends this recording's Social-GAN windows to `out`.
    pub fn windows_into(&self, out: &mut WindowSet) {
        if out.starts.is_empty() {
            out.starts.push(0);
        }
        let count = (self.frames.len() + 1).saturating_sub(SEQ_LEN);
        let mut found: BTreeMap<u64, Vec<[f64; 2]>> = BTreeMap::new();
        for start in 0..count {
            found.clear();
            for frame in &self.frames[start..start + SEQ_LEN] {
                for &(ped, xy) in frame {
                    found.entry(ped).or_default().push(xy);
                }
            }
            let before = out.tracks.len();
            for positions in found.values().filter(|p| p.len() == SEQ_LEN) {
                let mut w = [[0.0; 2]; SEQ_LEN];
                w.copy_from_slice(positions);
                out.tracks.push(w);
            }
            if out.tracks.len() - before > 1 {
                out.starts.push(out.tracks.len());
            } else {
                out.tracks.truncate(before);
            }
        }
    }
}

impl WindowSet {
    /// Windows of every `*.txt` file of `dir`, in file-name order.
    pub fn read_dir(dir: &Path) -> Result<Self, EthUcyError> {
        let mut set = WindowSet::default();
        for f in &txt_files(dir)? {
            Recording::read(f)?.windows_into(&mut set);
        }
        Ok(set)
    }

    /// The `split` (`train`, `val` or `test`) of the fold that holds out `scene`.
    pub fn read_split(root: &Path, scene: &str, split: &str) -> Result<Self, EthUcyError> {
        if !SCENES.contains(&scene) {
            return Err(EthUcyError::UnknownScene(scene.to_owned()));
        }
        Self::read_dir(&root.join(scene).join(split))
    }

    /// Number of pedestrian-windows.
    pub fn len(&self) -> usize {
        self.tracks.len()
    }

    /// Whether there is none.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// Number of windows (scenes of at least two pedestrians).
    pub fn window_count(&self) -> usize {
        self.starts.len().saturating_sub(1)
    }

    /// The pedestrians of each window.
    pub fn scenes(&self) -> impl Iterator<Item = &[Window]> {
        self.starts.windows(2).map(|r| &self.tracks[r[0]..r[1]])
    }
}

/// The `*.txt` files of `dir`, sorted; an error when there is none.
fn txt_files(dir: &Path) -> Result<Vec<PathBuf>, EthUcyError> {
    let io = |source| EthUcyError::Io { path: dir.to_owned(), error: source };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()
        .map_err(io)?;
    files.retain(|p| p.extension().is_some_and(|e| e == "txt"));
    files.sort();
    if files.is_empty() {
        return Err(EthUcyError::Empty(dir.to_owned()));
    }
    Ok(files)
}

fn round4(v: f64) -> f64 {
    // numpy.around rounds half to even; at 4 decimals of metre readings the difference never
    // matters, but match it anyway.
    let scaled = v * 1e4;
    let r = scaled.round();
    let r = if (scaled - scaled.trunc()).abs() == 0.5 { 2.0 * (scaled / 2.0).round() } else { r };
    r / 1e4
}

#[cfg(test)]
#[path = "eth_ucy_tests.rs"]
mod tests;
