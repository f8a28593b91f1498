//! [`LAYOUT_HASH`]: FNV-1a over the size, alignment and field offsets of every type that
//! crosses the plugin ABI, and the message capacities. A host and a plugin built from
//! socnav-core versions whose messages differ in any byte position disagree on it.

use std::mem::{align_of, offset_of, size_of};

use super::{
    CreateArgs, ErrorBuffer, ForecasterInputs, KinematicInputs, PerceptionInputs, PluginDeclaration,
    SocialInputs, StrRef,
};
use crate::geometry::{Pose2, Vec2};
use crate::messages::*;

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

const fn mix(mut h: u64, v: usize) -> u64 {
    let bytes = (v as u64).to_le_bytes();
    let mut i = 0;
    while i < 8 {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(FNV_PRIME);
        i += 1;
    }
    h
}

macro_rules! layout {
    ($h:ident, $t:ty $(, $field:ident)*) => {{
        let mut h = mix($h, size_of::<$t>());
        h = mix(h, align_of::<$t>());
        $( h = mix(h, offset_of!($t, $field)); )*
        h
    }};
}

/// Layout hash of the messages and ABI structs of this socnav-core.
pub const LAYOUT_HASH: u64 = {
    let mut h = FNV_OFFSET;
    h = mix(h, MAX_BEAMS);
    h = mix(h, MAX_AGENTS);
    h = mix(h, MAX_FORECAST_POINTS);
    h = mix(h, MAX_IMAGE_SIDE);
    h = mix(h, MAX_PLAN_POINTS);
    h = layout!(h, Vec2, x, y);
    h = layout!(h, Pose2, position, theta_rad);
    h = layout!(h, Kinematics);
    h = layout!(h, RobotState, time_s, pose, velocity, omega_rad_s, goal, radius_m, kinematics);
    h = layout!(h, VelocityCmd, vx_mps, vy_mps, omega_rad_s);
    h = layout!(
        h,
        LaserScan,
        time_s,
        angle_min_rad,
        angle_increment_rad,
        range_min_m,
        range_max_m,
        count,
        ranges_m
    );
    h = layout!(h, TrackedAgent, id, _reserved, position, velocity, radius_m, position_cov_m2);
    h = layout!(h, Tracks, time_s, count, _reserved, agents);
    h = layout!(h, ForecastPoint, position, sigma_m);
    h = layout!(h, AgentForecast, id, count, radius_m, start, points);
    h = layout!(h, Forecast, time_s, dt_s, count, _reserved, agents);
    h = layout!(h, OccupancyImage, time_s, width, height, resolution_m, origin, cells);
    h = layout!(h, PlanPoint, t_s, position, heading_rad, sigma_m);
    h = layout!(h, LocalPlan, time_s, count, _reserved, points);
    h = layout!(h, Observation, robot, scan, ground_truth_agents, static_map);
    h = layout!(h, Perceived, tracks, image);
    h = layout!(h, StrRef, ptr, len);
    h = layout!(h, ErrorBuffer, len, bytes);
    h = layout!(h, CreateArgs, config_path, config_source, params_toml, pipeline_name, rate_hz);
    h = layout!(h, PerceptionInputs, observation);
    h = layout!(h, ForecasterInputs, robot, tracks);
    h = layout!(h, SocialInputs, robot, tracks, forecast, image);
    h = layout!(h, KinematicInputs, robot, plan, tracks, forecast, image, scan);
    h = layout!(
        h,
        PluginDeclaration,
        abi_version,
        stage_kind,
        layout_hash,
        name,
        create,
        reset,
        step,
        destroy
    );
    h
};

#[cfg(test)]
mod tests {
    #[test]
    fn hash_is_stable_within_a_build_and_not_trivial() {
        assert_ne!(super::LAYOUT_HASH, 0);
        assert_ne!(super::LAYOUT_HASH, super::FNV_OFFSET);
    }
}
