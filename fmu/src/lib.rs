//! # suspension-fmu
//!
//! FMI 2.0 and FMI 3.0 FMUs of the changing-stiffness suspension, Co-Simulation and Model
//! Exchange in one archive each (per FMI version), one shared library for both models and both
//! versions:
//!
//! - `ChangingStiffnessQuarterCar` ([`quarter_car`]): the paper's whole quarter car, road in,
//!   body motion out;
//! - `ChangingStiffnessShock` ([`shock`]): the suspension element alone between two mounts;
//! - `PassiveQuarterCar` ([`passive`]): the paper's passive 2-DOF comparison car;
//! - `SemiActiveController` ([`controller`]): the core's semi-active damper controller, sensors
//!   in, c1 out, FMI 2.0 Co-Simulation only (a sampled controller), to close the loop with a
//!   car FMU in a co-simulation master.
//!
//! The physics is the core crate's (`suspension`). Layers, Reference-FMUs style:
//!
//! - [`variables`]: each model's variable table, from which the model description, its GUID,
//!   the ModelStructure and the value-reference dispatch are made;
//! - [`car`]: [`car::LinearCar`], the linear quarter car as a model, written once over the
//!   core's `QuarterCarModel` (the passive car is one; the changing-stiffness car keeps one);
//! - [`model`]: the model layer, independent of the FMI version: a [`model::Model`] maps
//!   variables onto the core's solver (configure, inputs, outputs, step, continuous states,
//!   derivatives, Jacobian); [`model::Glued`] adds the glue every model needs, written once
//!   (rollback, damper ramp, finiteness checks, directional derivatives);
//! - the FMI 2.0 layer: [`instance`] (both state machines, value checks against the core's
//!   domain, FMU state) and [`exports`] (the C ABI, typed by the shared `fmi-types` crate,
//!   re-exported as [`fmi2`]);
//! - the FMI 3.0 layer, [`fmi3`]: its state machine, exports, model description and
//!   archives over the same instance and model layer (the `fmi3…` functions are exported
//!   from the same shared library);
//! - [`package`] writes the `.fmu` archives.
//!
//! The library picks the model by the GUID passed to `fmi2Instantiate` (the instantiation
//! token passed to `fmi3Instantiate…`), the interface by its fmuType (by the function).

#![warn(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod car;
pub mod controller;
pub mod exports;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod model;
pub mod package;
pub mod passive;
pub mod quarter_car;
pub mod shock;
pub mod variables;

use std::sync::OnceLock;
use variables::ModelInfo;

/// The models of every interface (FMI 2.0 and 3.0, Co-Simulation and Model Exchange): quarter
/// car, shock, passive car.
pub fn models() -> [&'static ModelInfo; 3] {
    [&quarter_car::INFO, &shock::INFO, &passive::INFO]
}

/// Every FMI 2.0 model: [`models`] and the controller (FMI 2.0 Co-Simulation only).
pub fn fmi2_models() -> [&'static ModelInfo; 4] {
    [
        &quarter_car::INFO,
        &shock::INFO,
        &passive::INFO,
        &controller::INFO,
    ]
}

/// The GUIDs of (quarter car, shock, passive car, controller), computed once.
pub fn guids() -> &'static (String, String, String, String) {
    static GUIDS: OnceLock<(String, String, String, String)> = OnceLock::new();
    GUIDS.get_or_init(|| {
        (
            quarter_car::INFO.guid(),
            shock::INFO.guid(),
            passive::INFO.guid(),
            controller::INFO.guid(),
        )
    })
}

/// The GUID of `info` (cached for this library's models).
pub fn guid_of(info: &ModelInfo) -> std::borrow::Cow<'static, str> {
    let (qc, shock, passive, controller) = guids();
    if *info == quarter_car::INFO {
        qc.as_str().into()
    } else if *info == shock::INFO {
        shock.as_str().into()
    } else if *info == passive::INFO {
        passive.as_str().into()
    } else if *info == controller::INFO {
        controller.as_str().into()
    } else {
        info.guid().into()
    }
}
