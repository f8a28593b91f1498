//! [`StageFrame`]: what a pipeline's stages produced at one tick — each person's forecast, the
//! local plan, the lidar scan — kept in a recording when asked
//! ([`crate::episode::RecordDetail::Stages`]), so that a viewer can draw what the robot
//! expected and intended, not only what it did. `socnav run --record` and `socnav eval
//! --record-dir` ask for it.
//!
//! Times are kept to the nanosecond, positions, σ and ranges to the millimetre ([`kept`]):
//! finer than anything drawn or measured from them (a lidar's own noise is centimetres), and a
//! fifth of the digits of a full `f64`, which is what a recorded evaluation spends its time
//! writing.

use serde::{Deserialize, Serialize};
use socnav_core::{Forecast, LaserScan, LocalPlan};

/// One tick's stage outputs, in the world frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageFrame {
    /// Each forecast person, in the forecaster's order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub forecast: Vec<ForecastFrame>,
    /// The local plan's waypoints: `[t_s after the tick, x, y, sigma_m]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub plan: Vec<[f64; 4]>,
    /// The lidar scan the perception stage read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan: Option<ScanFrame>,
}

/// One person's forecast.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForecastFrame {
    /// The track id.
    pub id: u32,
    /// Future points: `[t_s after the forecast's time, x, y, sigma_m]`.
    pub points: Vec<[f64; 4]>,
}

/// A lidar scan.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScanFrame {
    /// Angle of the first beam in the robot frame, rad.
    pub angle_min_rad: f64,
    /// Angle between beams, rad.
    pub angle_increment_rad: f64,
    /// Shortest valid range, m.
    pub range_min_m: f64,
    /// Longest valid range, m.
    pub range_max_m: f64,
    /// Range per beam, m; `None` where the beam returned nothing (NaN in the message).
    /// (Absent in an MCAP's `/socnav/frame`, whose `/scan` holds them.)
    #[serde(default)]
    pub ranges_m: Vec<Option<f32>>,
}

/// `x` to `1 / scale` (a whole number of nanoseconds or millimetres).
fn kept(x: f64, scale: f64) -> f64 {
    (x * scale).round() / scale
}

/// `[t_s, x, y, sigma_m]` as kept.
fn point(t_s: f64, x: f64, y: f64, sigma_m: f64) -> [f64; 4] {
    [kept(t_s, 1e9), kept(x, 1e3), kept(y, 1e3), kept(sigma_m, 1e3)]
}

impl StageFrame {
    /// Captures what is given: the forecast and the plan when the controller holds them, the
    /// scan when the pipeline reads one.
    pub fn capture(outputs: Option<(&Forecast, &LocalPlan)>, scan: Option<&LaserScan>) -> Self {
        let (forecast, plan) = match outputs {
            Some((forecast, plan)) => (
                forecast
                    .as_slice()
                    .iter()
                    .map(|a| ForecastFrame {
                        id: a.id,
                        points: a
                            .points()
                            .iter()
                            .enumerate()
                            .map(|(k, p)| {
                                point((k + 1) as f64 * forecast.dt_s, p.position.x, p.position.y, p.sigma_m)
                            })
                            .collect(),
                    })
                    .collect(),
                plan.as_slice().iter().map(|p| point(p.t_s, p.position.x, p.position.y, p.sigma_m)).collect(),
            ),
            None => (Vec::new(), Vec::new()),
        };
        let scan = scan.filter(|s| s.count > 0).map(|s| ScanFrame {
            angle_min_rad: s.angle_min_rad,
            angle_increment_rad: s.angle_increment_rad,
            range_min_m: s.range_min_m,
            range_max_m: s.range_max_m,
            ranges_m: s.ranges_m[..s.count as usize]
                .iter()
                .map(|r| r.is_finite().then(|| kept(f64::from(*r), 1e3) as f32))
                .collect(),
        });
        Self { forecast, plan, scan }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use socnav_core::{PlanPoint, Vec2};

    #[test]
    fn capture_keeps_every_point_and_marks_empty_beams() {
        let mut plan = LocalPlan::EMPTY;
        plan.push(PlanPoint { t_s: 0.25, position: Vec2::new(1.0, 2.0), heading_rad: 0.0, sigma_m: 0.5 })
            .unwrap();
        let forecast = Forecast::EMPTY;
        let scan = LaserScan { count: 3, range_max_m: 8.0, ..LaserScan::default() };
        let mut scan = scan;
        scan.ranges_m[..3].copy_from_slice(&[1.0, f32::NAN, 3.45678]);
        let f = StageFrame::capture(Some((&forecast, &plan)), Some(&scan));
        assert_eq!(f.plan, [[0.25, 1.0, 2.0, 0.5]]);
        // Ranges to the millimetre: the shortest digits that read back as the same f32.
        assert_eq!(f.scan.as_ref().unwrap().ranges_m, [Some(1.0), None, Some(3.457)]);
        assert!(serde_json::to_string(&f).unwrap().contains("[1.0,null,3.457]"));
        // It survives JSON (a NaN would not).
        let back: StageFrame = serde_json::from_str(&serde_json::to_string(&f).unwrap()).unwrap();
        assert_eq!(back, f);
        assert_eq!(StageFrame::capture(None, None), StageFrame::default());
    }

    #[test]
    fn times_are_kept_to_the_nanosecond_and_positions_to_the_millimetre() {
        assert_eq!(point(3.0 * 0.4, 1.0 / 3.0, -2.104621870761, 0.104873468454), [1.2, 0.333, -2.105, 0.105]);
        assert_eq!(serde_json::to_string(&point(3.0 * 0.4, 0.1, 0.2, 0.3)).unwrap(), "[1.2,0.1,0.2,0.3]");
    }
}
