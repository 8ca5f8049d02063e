//! # suspension-fmu
//!
//! FMI 2.0 Co-Simulation FMUs of the changing-stiffness suspension, one shared library for both:
//!
//! - `ChangingStiffnessQuarterCar` ([`quarter_car`]): the paper's whole quarter car, road in,
//!   body motion out;
//! - `ChangingStiffnessShock` ([`shock`]): the suspension element alone between two mounts.
//!
//! The physics is the core crate's (`suspension`): a model here maps variables onto the core's
//! exact solver. [`variables`] holds each model's variable table, from which the model
//! description and its GUID are generated; [`instance`] is the FMI state machine; [`exports`]
//! the C ABI; [`package`] writes the `.fmu` archives. The library picks the model by the GUID
//! passed to `fmi2Instantiate`.

#![warn(missing_docs, clippy::undocumented_unsafe_blocks)]

pub mod exports;
pub mod fmi2;
pub mod instance;
pub mod model;
pub mod package;
pub mod quarter_car;
pub mod shock;
pub mod variables;

use std::sync::OnceLock;
use variables::ModelInfo;

/// Both models' descriptions: quarter car, shock.
pub fn models() -> [&'static ModelInfo; 2] {
    [&quarter_car::INFO, &shock::INFO]
}

/// The GUIDs of (quarter car, shock), computed once.
pub fn guids() -> &'static (String, String) {
    static GUIDS: OnceLock<(String, String)> = OnceLock::new();
    GUIDS.get_or_init(|| (quarter_car::INFO.guid(), shock::INFO.guid()))
}

/// The GUID of `info` (cached for this library's two models).
pub fn guid_of(info: &ModelInfo) -> std::borrow::Cow<'static, str> {
    let (qc, shock) = guids();
    if *info == quarter_car::INFO {
        qc.as_str().into()
    } else if *info == shock::INFO {
        shock.as_str().into()
    } else {
        info.guid().into()
    }
}
