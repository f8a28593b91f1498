//! [`Observation`], what perception receives each tick, and [`Perceived`], what it produces.

use super::{CheckMessage, LaserScan, MessageFault, OccupancyImage, RobotState, Tracks};

/// Everything the robot's sensors (or a simulator) hand to perception in one tick.
///
/// `ground_truth_agents` and `static_map` are filled by a simulator or by a robot that has a
/// map and an external tracker; a lidar-only robot leaves them empty.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct Observation {
    /// Robot state from odometry/localisation.
    pub robot: RobotState,
    /// The latest 360° lidar scan.
    pub scan: LaserScan,
    /// Agents as known to an oracle (simulator truth), when available.
    pub ground_truth_agents: Tracks,
    /// Ego-centred raster of the known static map, when available.
    pub static_map: OccupancyImage,
}

/// Perception's output: tracked agents and an ego-centred image of the surroundings.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct Perceived {
    /// Tracked agents.
    pub tracks: Tracks,
    /// Ego-centred image of the static surroundings.
    pub image: OccupancyImage,
}

impl CheckMessage for Observation {
    fn check(&self) -> Result<(), MessageFault> {
        self.robot.check()?;
        self.scan.check()?;
        self.ground_truth_agents.check()?;
        self.static_map.check()
    }
}

impl CheckMessage for Perceived {
    fn check(&self) -> Result<(), MessageFault> {
        self.tracks.check()?;
        self.image.check()
    }
}
