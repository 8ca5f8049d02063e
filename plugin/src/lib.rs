//! # suspension-rapier
//!
//! The changing-stiffness shock absorber as a force element for `rapier3d-f64` 0.36, with an
//! implicit tyre.
//!
//! - [`SuspensionSet`]: the elements of a scene; call [`SuspensionSet::step`] before every
//!   `PhysicsPipeline::step`.
//! - [`Strut`]: one shock along a prismatic joint between a chassis body and a wheel body. Its
//!   computation is a [`ShockBackend`]: [`NativeShock`] (the core's exact element) or
//!   [`FmuShock`] (any FMI 2.0 Co-Simulation FMU with the Shock interface).
//! - [`Tyre`]: a stiff vertical tyre between a wheel and a [`Terrain`], implicit through a joint
//!   motor, slack when the wheel lifts off.
//! - [`Vehicle`]: a car built like rapier's `DynamicRayCastVehicleController` from these parts
//!   (corners added with a [`CornerBuilder`]), with road-plane tyres ([`grip`]: Magic Formula,
//!   friction ellipse, slip relaxation, wheel spin) and ground from a function or from the
//!   scene's colliders ([`Ground`]); one [`Vehicle::update`] before every pipeline step.
//! - [`QuarterCarRig`]: the paper's quarter car built from these parts, for validation.
//!
//! The shock's equations are the core's (`suspension::shock`); this crate only couples them to
//! rapier.

#![warn(missing_docs)]

pub mod backend;
pub mod error;
pub mod fmu;
pub mod grip;
pub mod ground;
pub mod kinematics;
pub mod linearize;
pub mod m3_load;
pub mod rig;
pub mod set;
pub mod strut;
pub mod terrain;
pub mod tyre;
pub mod vehicle;

pub use backend::{NativeShock, ShockBackend};
pub use error::{FmuError, PluginError};
pub use fmu::{FmuShock, FmuShockOptions};
pub use grip::{GripParams, MagicFormula, SlipState};
pub use ground::{Ground, GroundHit};
pub use m3_load::{apply_m3_loads, M3Load};
pub use rig::{QuarterCarRig, RigOptions, RigSample};
pub use set::{StrutHandle, SuspensionSet, TyreHandle};
pub use strut::Strut;
pub use terrain::{Flat, HeightField, RoadProfile, Terrain};
pub use tyre::{Tyre, TyreOutputs, TyreParams};
pub use vehicle::{
    CornerBuilder, CornerControl, CornerHandle, CornerOutputs, CornerState, DamperController,
    Vehicle,
};

pub use rapier3d_f64;

/// The README's Rust snippets, compiled and run as doc tests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeSnippets;
pub use suspension::shock::{MountMotion, ShockOutputs, ShockParams};

/// The core's full-car corner names (front left, front right, rear left, rear right).
pub use suspension::full_car::Corner;
/// The core's road profiles (`Step`, `Sine`, `Bump`, `IsoRoad`, `SampledRoad` ...) for
/// [`RoadProfile`].
pub use suspension::road;
/// Standard gravity [m/s²] and the paper's quarter-car parameters (Table 1).
pub use suspension::{params::GRAVITY, ChangingStiffnessParams};
