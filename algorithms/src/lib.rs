//! socnav-algorithms: the algorithms several plugins share, kept out of `core` (which holds
//! the contract: messages, stage traits, registry, config, executor, ABI) and out of any one
//! plugin (so no plugin depends on another):
//!
//! - [`kalman`]: a constant-velocity Kalman filter (lidar tracking, the third-party example);
//! - [`distance_field`]: clearance to static obstacles from an occupancy image (DWA, TEB,
//!   the crowd-model robots, routing);
//! - [`grid_route`] and [`route_walk`]: a route around the walls on the image, and a plan
//!   walking it (the `goal` planner, the CNN-CNP's view and fallback, the expert);
//! - [`extrapolation`]: constant-velocity extrapolation (the `constant-velocity` and `static`
//!   forecasters, the LSTM's fallback).
#![warn(missing_docs)]

pub mod distance_field;
pub mod extrapolation;
pub mod grid_route;
pub mod kalman;
pub mod route_walk;
