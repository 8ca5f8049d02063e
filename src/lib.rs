//! # suspension
//!
//! The changing-stiffness shock absorber: the paper's 3-DOF quarter car (sprung mass m1,
//! unsprung mass m2, a small mass m3 between spring k2 and variable damper c1, the k2–c1 branch
//! in parallel with the main spring k1, tyre k3 with damping c2), the passive 2-DOF car it is
//! compared with, an exact solver, road profiles, ride metrics and the paper's study.
//!
//! One source of truth: the FMUs (`fmu/`), the rapier plugin (`plugin/`) and the CLI call these
//! equations; none of them has a copy.

#![warn(missing_docs)]

pub mod batch;
pub mod control;
#[cfg(all(feature = "cli", feature = "parallel"))]
pub mod control_study;
pub mod damper;
pub mod discretization;
pub mod domain;
pub mod frequency;
pub mod full_car;
pub mod grid;
pub mod lift_off;
pub mod metrics;
pub mod models;
#[cfg(feature = "nonlinear")]
pub mod nonlinear;
pub mod orifice;
pub mod outputs;
pub mod params;
#[cfg(feature = "cli")]
pub mod plot;
pub mod road;
pub mod shock;
pub mod simulate;
pub mod solver;
pub mod state_space;
#[cfg(feature = "cli")]
pub mod study;
#[cfg(feature = "parallel")]
pub mod sweep;
pub mod trig;
pub mod weighting;

pub use batch::{run_batch, simulate_batch, BatchCase};
pub use control::{ControllerSpec, Law, LawKind, SemiActive, Sensors};
pub use discretization::{DiscretizationCache, ExactDiscretization};
pub use models::{ChangingStiffnessModel, PassiveModel, QuarterCarModel};
pub use orifice::c1_for_openings;
pub use outputs::{Outputs, OUTPUT_NAMES};
pub use params::{ChangingStiffnessParams, ParamError, ParameterFile, ParameterSet, PassiveParams};
pub use simulate::{simulate, simulate_into, DamperControl, RunOptions, Trajectory};
pub use solver::{QuarterCarSolver, SolverError, SolverKind};
#[cfg(feature = "parallel")]
pub use sweep::sweep;

/// The README's Rust snippets, compiled and run as doc tests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeSnippets;
