//! `/socnav/frame`, the lossless copy of each frame inside an MCAP: the frame exactly as JSON
//! Lines writes it, except that a scan's ranges are left out, because `/scan` (Foxglove's
//! `LaserScan`, written for the same frame) already carries them, the very same `f32` numbers.
//! Reading back puts them in again ([`ScanRanges::fill`]), so an MCAP still gives back the
//! very recording that was written, at about half the bytes of writing each scan twice.
//!
//! [`FrameRecord`] is a borrowed view of a [`Frame`], field for field; the test below holds it
//! to `Frame`'s own serialisation, so a field added to `Frame` and not here fails it.

use serde::Serialize;
use socnav_sim::recording::{Frame, PedestrianFrame, RobotFrame};
use socnav_sim::stage_frame::{ForecastFrame, ScanFrame};

/// A frame as `/socnav/frame` holds it.
#[derive(Serialize)]
pub(super) struct FrameRecord<'a> {
    t_s: f64,
    robot: &'a RobotFrame,
    cmd: &'a [f64; 3],
    pedestrians: &'a [PedestrianFrame],
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<&'a String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    stages: Option<StagesRecord<'a>>,
}

#[derive(Serialize)]
struct StagesRecord<'a> {
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    forecast: &'a [ForecastFrame],
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    plan: &'a [[f64; 4]],
    #[serde(skip_serializing_if = "Option::is_none")]
    scan: Option<ScanHeader<'a>>,
}

/// A scan without its ranges (they are on `/scan`).
#[derive(Serialize)]
struct ScanHeader<'a> {
    angle_min_rad: f64,
    angle_increment_rad: f64,
    range_min_m: f64,
    range_max_m: f64,
    #[serde(skip)]
    _scan: std::marker::PhantomData<&'a ScanFrame>,
}

impl<'a> FrameRecord<'a> {
    /// The view of `f`.
    pub(super) fn of(f: &'a Frame) -> Self {
        FrameRecord {
            t_s: f.t_s,
            robot: &f.robot,
            cmd: &f.cmd,
            pedestrians: &f.pedestrians,
            fault: f.fault.as_ref(),
            stages: f.stages.as_deref().map(|s| StagesRecord {
                forecast: &s.forecast,
                plan: &s.plan,
                scan: s.scan.as_ref().map(|scan| ScanHeader {
                    angle_min_rad: scan.angle_min_rad,
                    angle_increment_rad: scan.angle_increment_rad,
                    range_min_m: scan.range_min_m,
                    range_max_m: scan.range_max_m,
                    _scan: std::marker::PhantomData,
                }),
            }),
        }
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
mod tests {
    use super::*;
    use socnav_sim::stage_frame::StageFrame;

    fn frame() -> Frame {
        Frame {
            t_s: 0.30000000000000004,
            robot: RobotFrame { x: 1.0 / 3.0, y: -2.5, theta: 0.1, vx: 0.2, vy: -0.3, omega: 0.05 },
            cmd: [0.5, 0.0, -0.25],
            pedestrians: vec![PedestrianFrame {
                id: 7,
                x: 1.5,
                y: 2.0,
                vx: -0.1,
                vy: 0.7,
                radius_m: 0.3,
                sees_robot: false,
            }],
            fault: Some("social: timed out".into()),
            stages: Some(Box::new(StageFrame {
                forecast: vec![ForecastFrame { id: 7, points: vec![[0.4, 1.46, 2.28, 0.1]] }],
                plan: vec![[0.25, 0.4, -2.4, 0.5]],
                scan: Some(ScanFrame {
                    angle_min_rad: -std::f64::consts::PI,
                    angle_increment_rad: 0.0087,
                    range_min_m: 0.05,
                    range_max_m: 10.0,
                    ranges_m: vec![Some(1.25), None, Some(9.5)],
                }),
            })),
        }
    }

    #[test]
    fn the_record_is_the_frame_less_its_scan_ranges_and_filling_them_gives_the_frame_back() {
        let f = frame();
        let mut full = serde_json::to_value(&f).unwrap();
        let ranges = full["stages"]["scan"].as_object_mut().unwrap().remove("ranges_m").unwrap();
        let record = serde_json::to_value(FrameRecord::of(&f)).unwrap();
        assert_eq!(record, full, "FrameRecord has drifted from Frame's fields");

        let mut back: Frame = serde_json::from_value(record).unwrap();
        assert!(back.stages.as_ref().unwrap().scan.as_ref().unwrap().ranges_m.is_empty());
        let scan: ScanRanges = serde_json::from_value(serde_json::json!({ "ranges": ranges })).unwrap();
        scan.fill(&mut back);
        assert_eq!(back, f);
    }

    #[test]
    fn a_frame_that_kept_its_ranges_is_left_alone() {
        let f = frame();
        let mut back = f.clone();
        ScanRanges { ranges: vec![Some(0.0)] }.fill(&mut back);
        assert_eq!(back, f);
    }
}
