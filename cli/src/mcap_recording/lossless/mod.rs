//! `/socnav/frame`, the lossless copy of each frame inside an MCAP (CBOR): the frame exactly as
//! JSON Lines writes it, except in three ways that read back to the very same numbers.
//! - A scan's ranges are left out, because `/scan` (Foxglove's `LaserScan`, written for the
//!   same frame) already carries them, the very same `f32` numbers; reading back puts them in
//!   again ([`ScanRanges::fill`]).
//! - The forecasts' and the plan's points, which the recording keeps to the nanosecond and the
//!   millimetre ([`socnav_sim::stage_frame`]), are written as those whole numbers
//!   ([`KeptPath`]); a path with a value that is not such a whole number (a recording from
//!   elsewhere, a `-0.0`) is written as floats, as before.
//! - Each person is an array rather than a map of field names.
//!
//! At 5 people (the circle crossing, seed 3, 5 s in) that makes the forecasts 345 bytes instead
//! of 2 286 and the people 241 instead of 406: the frame 809 bytes instead of 3 066.
//!
//! So an MCAP still gives back the very recording that was written. [`FrameRecord`] is a
//! borrowed view of a [`Frame`] for writing, [`FrameWire`] what reads it (and the frames of
//! older files) back; the tests hold both to `Frame`, field for field.

use serde::{Deserialize, Serialize};
use socnav_sim::recording::{Frame, PedestrianFrame, RobotFrame};
use socnav_sim::stage_frame::{ForecastFrame, ScanFrame, StageFrame};

use super::kept::{KeptBytes, KeptPath};

/// A frame as `/socnav/frame` holds it.
#[derive(Serialize)]
pub(super) struct FrameRecord<'a> {
    t_s: f64,
    robot: &'a RobotFrame,
    cmd: &'a [f64; 3],
    /// Each person as an array, `[id, x, y, vx, vy, radius_m, sees_robot]`: a fifth fewer
    /// bytes than a map of those names.
    pedestrians_packed: Packed<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<&'a String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stages: Option<StagesRecord<'a>>,
}

#[derive(Serialize)]
struct StagesRecord<'a> {
    #[serde(skip_serializing_if = "Forecasts::is_empty")]
    forecast: Forecasts<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan: Option<&'a [[f64; 4]]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    plan_kept: Option<KeptPath>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scan: Option<ScanHeader>,
}

/// A scan without its ranges (they are on `/scan`).
#[derive(Serialize)]
struct ScanHeader {
    angle_min_rad: f64,
    angle_increment_rad: f64,
    range_min_m: f64,
    range_max_m: f64,
}

/// The people of a frame, each as a [`PackedPerson`].
struct Packed<'a>(&'a [PedestrianFrame]);

/// A person as `/socnav/frame` holds them: `[id, x, y, vx, vy, radius_m, sees_robot]`.
type PackedPerson = (u32, f64, f64, f64, f64, f64, bool);

impl Serialize for Packed<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|p| (p.id, p.x, p.y, p.vx, p.vy, p.radius_m, p.sees_robot)))
    }
}

/// A path as `/socnav/frame` writes it: `(floats, kept)`, exactly one of them for a path with
/// points — its kept units ([`KeptPath`]) when every value is a whole number of them, else its
/// floats — and neither for an empty one.
fn path_record(points: &[[f64; 4]]) -> (Option<&[[f64; 4]]>, Option<KeptPath>) {
    if points.is_empty() {
        return (None, None);
    }
    match KeptPath::of(points) {
        Some(kept) => (None, Some(kept)),
        None => (Some(points), None),
    }
}

/// Every person's forecast, each as `{id, kept}` or, when not kept, `{id, points}`.
struct Forecasts<'a>(&'a [ForecastFrame]);

impl Forecasts<'_> {
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// One person's forecast as written.
#[derive(Serialize)]
struct ForecastRecord<'a> {
    id: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    points: Option<&'a [[f64; 4]]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    kept: Option<KeptPath>,
}

impl Serialize for Forecasts<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.0.iter().map(|f| {
            let (points, kept) = path_record(&f.points);
            ForecastRecord { id: f.id, points, kept }
        }))
    }
}

impl<'a> FrameRecord<'a> {
    /// The view of `f`.
    pub(super) fn of(f: &'a Frame) -> Self {
        FrameRecord {
            t_s: f.t_s,
            robot: &f.robot,
            cmd: &f.cmd,
            pedestrians_packed: Packed(&f.pedestrians),
            fault: f.fault.as_ref(),
            stages: f.stages.as_deref().map(|s| {
                let (plan, plan_kept) = path_record(&s.plan);
                StagesRecord {
                    forecast: Forecasts(&s.forecast),
                    plan,
                    plan_kept,
                    scan: s.scan.as_ref().map(|scan| ScanHeader {
                        angle_min_rad: scan.angle_min_rad,
                        angle_increment_rad: scan.angle_increment_rad,
                        range_min_m: scan.range_min_m,
                        range_max_m: scan.range_max_m,
                    }),
                }
            }),
        }
    }
}

/// A `/socnav/frame` message as read: this file's frames and those of files written before
/// (points as floats, a scan with its ranges).
#[derive(Deserialize)]
pub(super) struct FrameWire {
    t_s: f64,
    robot: RobotFrame,
    cmd: [f64; 3],
    /// Files written before: each person as a map.
    #[serde(default)]
    pedestrians: Vec<PedestrianFrame>,
    #[serde(default)]
    pedestrians_packed: Option<Vec<PackedPerson>>,
    #[serde(default)]
    fault: Option<String>,
    #[serde(default)]
    stages: Option<StagesWire>,
}

#[derive(Deserialize)]
struct StagesWire {
    #[serde(default)]
    forecast: Vec<ForecastWire>,
    #[serde(default)]
    plan: Vec<[f64; 4]>,
    #[serde(default)]
    plan_kept: Option<KeptBytes>,
    #[serde(default)]
    scan: Option<ScanFrame>,
}

#[derive(Deserialize)]
struct ForecastWire {
    id: u32,
    #[serde(default)]
    points: Vec<[f64; 4]>,
    #[serde(default)]
    kept: Option<KeptBytes>,
}

/// `points` as read: the kept integers when written so, else the floats.
fn points_read(points: Vec<[f64; 4]>, kept: Option<KeptBytes>) -> Result<Vec<[f64; 4]>, String> {
    match kept {
        Some(bytes) => KeptPath::points(&bytes.0),
        None => Ok(points),
    }
}

impl FrameWire {
    /// The frame (a scan's ranges still to be filled from `/scan`).
    pub(super) fn into_frame(self) -> Result<Frame, String> {
        let stages = match self.stages {
            None => None,
            Some(s) => Some(Box::new(StageFrame {
                forecast: s
                    .forecast
                    .into_iter()
                    .map(|f| Ok(ForecastFrame { id: f.id, points: points_read(f.points, f.kept)? }))
                    .collect::<Result<_, String>>()?,
                plan: points_read(s.plan, s.plan_kept)?,
                scan: s.scan,
            })),
        };
        Ok(Frame {
            t_s: self.t_s,
            robot: self.robot,
            cmd: self.cmd,
            pedestrians: match self.pedestrians_packed {
                Some(packed) => packed
                    .into_iter()
                    .map(|(id, x, y, vx, vy, radius_m, sees_robot)| PedestrianFrame {
                        id,
                        x,
                        y,
                        vx,
                        vy,
                        radius_m,
                        sees_robot,
                    })
                    .collect(),
                None => self.pedestrians,
            },
            fault: self.fault,
            stages,
        })
    }
}

/// The ranges of a `/scan` message, as read back.
#[derive(serde::Deserialize)]
pub(super) struct ScanRanges {
    ranges: Vec<Option<f32>>,
}

impl ScanRanges {
    /// Puts the ranges into `frame`'s scan when `/socnav/frame` left them out (files written
    /// before this change keep theirs in the frame, and are left as they are).
    pub(super) fn fill(self, frame: &mut Frame) {
        if let Some(scan) = frame.stages.as_mut().and_then(|s| s.scan.as_mut()) {
            if scan.ranges_m.is_empty() {
                scan.ranges_m = self.ranges;
            }
        }
    }
}

#[cfg(test)]
mod tests;
