//! The scenario specs' checks: `socnav_core::config::checks` (the rules every configuration
//! shares) with the dotted key located in the scenario file: `robot.radius_m: must be > 0,
//! got -1`.

use socnav_core::config::{checks, Section};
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

    /// `Err` at `key` with `why`, if there is one.
    fn at(&self, key: &str, why: Option<String>) -> Result<(), ConfigError> {
        why.map_or(Ok(()), |why| Err(self.error(key, why)))
    }

    /// Finite and > 0.
    pub(crate) fn positive(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.at(key, checks::not_positive(v))
    }

    /// Finite and ≥ 0.
    pub(crate) fn non_negative(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.at(key, checks::not_non_negative(v))
    }

    /// A distance > 0 within [`MAX_COORDINATE_M`] (the map raster's indices).
    pub(crate) fn positive_length(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.positive(key, v).and_then(|()| self.at(key, checks::beyond_m(v, MAX_COORDINATE_M)))
    }

    /// A distance ≥ 0 within [`MAX_COORDINATE_M`].
    pub(crate) fn length(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.non_negative(key, v).and_then(|()| self.at(key, checks::beyond_m(v, MAX_COORDINATE_M)))
    }

    /// A probability, in [0, 1].
    pub(crate) fn probability(&self, key: &str, v: f64) -> Result<(), ConfigError> {
        self.at(key, checks::not_probability(v))
    }

    /// A finite position within [`MAX_COORDINATE_M`] of the origin.
    pub(crate) fn point(&self, key: &str, p: &[f64; 2]) -> Result<(), ConfigError> {
        self.at(key, checks::not_a_position(p, MAX_COORDINATE_M))
    }
}
