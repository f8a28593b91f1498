//! The value checks every scenario spec validates with. Each names the dotted key and says
//! what was expected and what was found: `robot.radius_m: must be > 0, got -1`.

use socnav_core::config::{show_value, Section};
use socnav_core::ConfigError;

use super::MAX_COORDINATE_M;

/// Checks against one document's root table (for the error locations).
pub(crate) struct Checks<'a> {
    root: &'a Section,
}

impl<'a> Checks<'a> {
    pub(crate) fn new(root: &'a Section) -> Self {
        Self { root }
    }

    /// An error at `key`.
    pub(crate) fn error(&self, key: &str, message: impl Into<String>) -> ConfigError {
        self.root.error(key, message)
    }

    /// Finite and > 0.
    pub(crate) fn positive(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("must be > 0, got {}", show_value(v))))
        }
    }

    /// Finite and ≥ 0.
    pub(crate) fn non_negative(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("must be ≥ 0, got {}", show_value(v))))
        }
    }

    /// A distance > 0 within [`MAX_COORDINATE_M`] (the map raster's indices).
    pub(crate) fn positive_length(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.positive(key, v).and_then(|()| self.bounded(key, v))
    }

    /// A distance ≥ 0 within [`MAX_COORDINATE_M`].
    pub(crate) fn length(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.non_negative(key, v).and_then(|()| self.bounded(key, v))
    }

    /// A probability, in [0, 1].
    pub(crate) fn probability(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        if (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            Err(self.error(key, "must be in [0, 1]"))
        }
    }

    /// A finite position within [`MAX_COORDINATE_M`] of the origin.
    pub(crate) fn point(&self, key: &str, p: &[f64; 2]) -> Result<(), ConfigError> {
        if p.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORDINATE_M) {
            Ok(())
        } else {
            Err(self.error(
                key,
                format!(
                    "must be a finite position within {MAX_COORDINATE_M} m of the origin, got [{:e}, {:e}]",
                    p[0], p[1]
                ),
            ))
        }
    }

    fn bounded(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        if v <= MAX_COORDINATE_M {
            Ok(())
        } else {
            Err(self.error(key, format!("must be ≤ {MAX_COORDINATE_M} m, got {v:e}")))
        }
    }
}
