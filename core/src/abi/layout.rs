//! [`LAYOUT_HASH`]: FNV-1a over the size, alignment, field offsets, field types and field sizes
//! of every type that crosses the plugin ABI, and the message capacities. A host and a plugin
//! built from socnav-core versions whose messages differ in any byte position, or in what a
//! field holds (`f64` → `f32` and padding keeps every offset), disagree on it.
//!
//! Each field is listed with its type; the listing is checked against the struct at compile
//! time, so the hash cannot drift from the real definitions.

use std::mem::{align_of, offset_of, size_of};

use super::{
    BoardRefs, CreateArgs, CreateFn, DestroyFn, ErrorBuffer, PluginDeclaration, ResetFn, StepFn, StrRef,
    ERROR_CAPACITY,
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

const fn mix_str(mut h: u64, s: &str) -> u64 {
    let bytes = s.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        h ^= bytes[i] as u64;
        h = h.wrapping_mul(FNV_PRIME);
        i += 1;
    }
    h
}

macro_rules! layout {
    ($h:expr, $t:ty $(, $field:ident: $ft:ty)*) => {{
        let mut h = mix($h, size_of::<$t>());
        h = mix(h, align_of::<$t>());
        $(
            {
                // Compiles only while the field has exactly the listed type.
                #[allow(dead_code)]
                fn listed_type(s: &$t) -> &$ft {
                    &s.$field
                }
            }
            h = mix(h, offset_of!($t, $field));
            h = mix(h, size_of::<$ft>());
            h = mix_str(h, stringify!($ft));
        )*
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
    h = layout!(
        h,
        Vec2,
        x: f64,
        y: f64
    );
    h = layout!(
        h,
        Pose2,
        position: Vec2,
        theta_rad: f64
    );
    h = layout!(h, Kinematics);
    h = layout!(
        h,
        BaseLimits,
        max_speed_mps: f64,
        max_reverse_mps: f64,
        max_omega_rad_s: f64,
        max_accel_mps2: f64,
        max_alpha_rad_s2: f64
    );
    h = layout!(
        h,
        RobotState,
        time_s: f64,
        pose: Pose2,
        velocity: Vec2,
        omega_rad_s: f64,
        goal: Vec2,
        radius_m: f64,
        kinematics: Kinematics,
        limits: BaseLimits
    );
    h = layout!(
        h,
        VelocityCmd,
        vx_mps: f64,
        vy_mps: f64,
        omega_rad_s: f64
    );
    h = layout!(
        h,
        LaserScan,
        time_s: f64,
        angle_min_rad: f64,
        angle_increment_rad: f64,
        range_min_m: f64,
        range_max_m: f64,
        count: u32,
        ranges_m: [f32; MAX_BEAMS]
    );
    h = layout!(
        h,
        TrackedAgent,
        id: u32,
        _reserved: u32,
        position: Vec2,
        velocity: Vec2,
        radius_m: f64,
        position_cov_m2: [f64; 4]
    );
    h = layout!(
        h,
        Tracks,
        time_s: f64,
        count: u32,
        _reserved: u32,
        agents: [TrackedAgent; MAX_AGENTS]
    );
    h = layout!(
        h,
        ForecastPoint,
        position: Vec2,
        sigma_m: f64
    );
    h = layout!(
        h,
        AgentForecast,
        id: u32,
        count: u32,
        radius_m: f64,
        start: Vec2,
        points: [ForecastPoint; MAX_FORECAST_POINTS]
    );
    h = layout!(
        h,
        Forecast,
        time_s: f64,
        dt_s: f64,
        count: u32,
        _reserved: u32,
        agents: [AgentForecast; MAX_AGENTS]
    );
    h = layout!(
        h,
        OccupancyImage,
        time_s: f64,
        width: u32,
        height: u32,
        resolution_m: f64,
        origin: Vec2,
        cells: [u8; MAX_IMAGE_SIDE * MAX_IMAGE_SIDE]
    );
    h = layout!(
        h,
        PlanPoint,
        t_s: f64,
        position: Vec2,
        heading_rad: f64,
        sigma_m: f64
    );
    h = layout!(
        h,
        LocalPlan,
        time_s: f64,
        count: u32,
        _reserved: u32,
        points: [PlanPoint; MAX_PLAN_POINTS]
    );
    h = layout!(
        h,
        Observation,
        robot: RobotState,
        scan: LaserScan,
        ground_truth_agents: Tracks,
        static_map: OccupancyImage
    );
    h = layout!(
        h,
        Perceived,
        tracks: Tracks,
        image: OccupancyImage
    );
    h = layout!(
        h,
        StrRef,
        ptr: *const u8,
        len: usize
    );
    h = layout!(
        h,
        ErrorBuffer,
        len: u32,
        bytes: [u8; ERROR_CAPACITY]
    );
    h = layout!(
        h,
        CreateArgs,
        config_path: StrRef,
        config_source: StrRef,
        params_toml: StrRef,
        pipeline_name: StrRef,
        rate_hz: f64
    );
    h = layout!(
        h,
        BoardRefs,
        observation: *const Observation,
        perceived: *const Perceived,
        forecast: *const Forecast,
        plan: *const LocalPlan
    );
    h = layout!(
        h,
        PluginDeclaration,
        abi_version: u32,
        stage_kind: u32,
        layout_hash: u64,
        name: StrRef,
        create: CreateFn,
        reset: ResetFn,
        step: StepFn,
        destroy: DestroyFn,
        panic_strategy: u32
    );
    h
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_field_type_change_that_keeps_every_offset_changes_the_hash() {
        #[allow(dead_code)]
        #[repr(C)]
        struct Before {
            speed: f64,
            count: u64,
        }
        #[allow(dead_code)]
        #[repr(C)]
        struct After {
            speed: f32,
            _pad: u32,
            count: u64,
        }
        assert_eq!(offset_of!(Before, count), offset_of!(After, count));
        assert_eq!(size_of::<Before>(), size_of::<After>());
        assert_eq!(align_of::<Before>(), align_of::<After>());
        let before = layout!(FNV_OFFSET, Before, speed: f64, count: u64);
        let after = layout!(FNV_OFFSET, After, speed: f32, count: u64);
        assert_ne!(before, after);
    }

    #[test]
    fn hash_is_stable_within_a_build_and_not_trivial() {
        assert_ne!(super::LAYOUT_HASH, 0);
        assert_ne!(super::LAYOUT_HASH, super::FNV_OFFSET);
    }
}
