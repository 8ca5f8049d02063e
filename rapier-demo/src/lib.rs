//! # rapier-demo
//!
//! A full rigid-body car in rapier (`rapier3d-f64` 0.36) on four changing-stiffness shocks from
//! the `suspension-rapier` plugin, driven over a two-track road and compared with the core's
//! standalone quarter car and with rapier's own `DynamicRayCastVehicleController`.
//!
//! Conventions (rapier's): **Y up, X forward, Z to the right**; SI units; all `f64`.
//!
//! Modules, one job each:
//! - [`car`]: the car's description (masses, inertia, geometry, corners).
//! - [`road`]: the two-track road and the road under each wheel.
//! - [`scenario`]: the named runs the CLI offers.
//! - [`shock_car`]: the car in rapier as the plugin's `Vehicle` with vertical-only corners
//!   (shocks native or FMU).
//! - [`raycast_car`]: the same chassis on rapier's ray-cast vehicle controller.
//! - [`record`]: what a run records, per corner, as the core's [`suspension::Trajectory`].
//! - [`reference`](mod@reference): the core's quarter car under each corner.
//! - [`report`]: metrics JSON, per-corner CSVs, SVG plots.
//! - [`experiment`]: one scenario on all three models, with its outputs.
//! - [`replay`]: the trajectory file for the three.js replay and a tiny static file server.

#![warn(missing_docs)]
// Units are written in brackets, `[m]`, `[N·s/m]`: they are not links.
#![allow(rustdoc::broken_intra_doc_links)]

pub mod car;
pub mod experiment;
pub mod raycast_car;
pub mod record;
pub mod reference;
pub mod replay;
pub mod report;
pub mod road;
pub mod scenario;
pub mod shock_car;

/// Anything that can stop a run.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// A core solver refused an input.
    #[error("solver: {0}")]
    Solver(#[from] suspension::SolverError),
    /// A road profile could not be read.
    #[error("{0}")]
    Road(#[from] suspension::road::RoadError),
    /// The plugin refused something (FMU load, parameters…).
    #[error("plugin: {0}")]
    Plugin(String),
    /// The simulation produced a non-finite state (instability).
    #[error("unstable at t = {time} s: {what}")]
    Unstable {
        /// Simulated time \[s\].
        time: f64,
        /// What went non-finite or out of bounds.
        what: String,
    },
    /// Bad command-line or configuration input.
    #[error("{0}")]
    Config(String),
    /// Writing an output failed.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
}
