//! Model parameters (the paper's Table 1), their validation, and loading from TOML or JSON.
//!
//! Every parameter set is validated before use: a wrong value is reported as a
//! [`ParamError`] naming the field and the reason, never silently accepted.

use crate::domain::Quantity::{Damping, Mass, Stiffness};
use serde::{Deserialize, Serialize};

/// Standard gravity used for static loads [m/s²].
pub const GRAVITY: f64 = 9.80665;

/// A parameter that failed validation or a parameter file that could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A field holds a value the model cannot use.
    #[error("parameter `{field}`: {reason}")]
    Invalid {
        /// Dotted path of the offending field, e.g. `changing_stiffness.m1`.
        field: String,
        /// Why the value is refused.
        reason: String,
    },
    /// The file could not be read or parsed (unknown fields are reported here by name).
    #[error("parameter file `{path}`: {reason}")]
    File {
        /// The file that was being read.
        path: String,
        /// What went wrong, including the field name where the parser knows it.
        reason: String,
    },
}

/// Parameters of the changing-stiffness (CS) 3-DOF quarter car, equations (1)–(3).
///
/// Defaults are the paper's Table 1; `c1` defaults to the 2-opening setting of Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ChangingStiffnessParams {
    /// Sprung mass m1 [kg].
    pub m1: f64,
    /// Unsprung mass m2 [kg].
    pub m2: f64,
    /// Mass m3 between spring 2 and damper 1 [kg].
    pub m3: f64,
    /// Peripheral (main) spring k1 [N/m], between sprung and unsprung mass.
    pub k1: f64,
    /// Central spring k2 [N/m], between sprung mass and m3.
    pub k2: f64,
    /// Tyre rate k3 [N/m].
    pub k3: f64,
    /// Variable damper c1 [N·s/m], between m3 and the unsprung mass.
    pub c1: f64,
    /// Tyre damping c2 [N·s/m].
    pub c2: f64,
}

/// The paper's Table 1 for the CS model (c1 at 2 openings), usable in `const` tables.
pub const TABLE_1_CS: ChangingStiffnessParams = ChangingStiffnessParams {
    m1: 200.0,
    m2: 12.0,
    m3: 1.0,
    k1: 5190.0,
    k2: 49050.0,
    k3: 365_600.0,
    c1: 2239.2128,
    c2: 100.0,
};

impl Default for ChangingStiffnessParams {
    fn default() -> Self {
        TABLE_1_CS
    }
}

impl ChangingStiffnessParams {
    /// Validates every field; the error names the first bad one (prefixed by `prefix`).
    pub fn validate_as(&self, prefix: &str) -> Result<(), ParamError> {
        let f = |name: &str| format!("{prefix}{name}");
        Mass.check(&f("m1"), self.m1)?;
        Mass.check(&f("m2"), self.m2)?;
        Mass.check(&f("m3"), self.m3)?;
        Stiffness.check(&f("k1"), self.k1)?;
        Stiffness.check(&f("k2"), self.k2)?;
        Stiffness.check(&f("k3"), self.k3)?;
        Damping.check(&f("c1"), self.c1)?;
        Damping.check(&f("c2"), self.c2)?;
        Ok(())
    }

    /// Validates every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_as("")
    }

    /// Static tyre load (m1 + m2 + m3)·g [N]: what the tyre carries at rest.
    pub fn static_tire_load(&self) -> f64 {
        (self.m1 + self.m2 + self.m3) * GRAVITY
    }
}

/// Parameters of the passive 2-DOF comparison quarter car (the paper's Fig. 3).
///
/// The paper does not give the passive suspension spring. `ks` defaults to k1 = 5190 N/m, the
/// only spring of the CS model that carries static load (like for like); k1 + k2 = 54240 N/m, the
/// CS model's locked stiffness, is the other natural choice. The tyre damping is not given either
/// and defaults to 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PassiveParams {
    /// Sprung mass m1 [kg] (shared with the CS model in the paper).
    pub m1: f64,
    /// Unsprung mass m4 [kg].
    pub m4: f64,
    /// Suspension spring ks [N/m] (assumption, see the type's docs).
    pub ks: f64,
    /// Suspension damping c4 [N·s/m].
    pub c4: f64,
    /// Tyre rate k5 [N/m].
    pub k5: f64,
    /// Tyre damping [N·s/m] (not in the paper; default 0).
    pub c_tire: f64,
}

/// The paper's Table 1 for the passive model, with the assumed ks = k1 and no tyre damping.
pub const TABLE_1_PASSIVE: PassiveParams = PassiveParams {
    m1: 200.0,
    m4: 37.5,
    ks: 5190.0,
    c4: 1697.0,
    k5: 270_800.0,
    c_tire: 0.0,
};

impl Default for PassiveParams {
    fn default() -> Self {
        TABLE_1_PASSIVE
    }
}

impl PassiveParams {
    /// Validates every field; the error names the first bad one (prefixed by `prefix`).
    pub fn validate_as(&self, prefix: &str) -> Result<(), ParamError> {
        let f = |name: &str| format!("{prefix}{name}");
        Mass.check(&f("m1"), self.m1)?;
        Mass.check(&f("m4"), self.m4)?;
        Stiffness.check(&f("ks"), self.ks)?;
        Damping.check(&f("c4"), self.c4)?;
        Stiffness.check(&f("k5"), self.k5)?;
        Damping.check(&f("c_tire"), self.c_tire)?;
        Ok(())
    }

    /// Validates every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_as("")
    }

    /// Static tyre load (m1 + m4)·g [N].
    pub fn static_tire_load(&self) -> f64 {
        (self.m1 + self.m4) * GRAVITY
    }
}

/// A parameter file: every model, each section optional (missing fields take Table 1 values;
/// the full car's defaults are four Table 1 corners, see [`crate::full_car::FullCarParams`]).
///
/// ```toml
/// [changing_stiffness]
/// m1 = 250.0
/// c1 = 1000.0
///
/// [passive]
/// ks = 54240.0
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ParameterSet {
    /// The changing-stiffness model.
    pub changing_stiffness: ChangingStiffnessParams,
    /// The passive comparison model.
    pub passive: PassiveParams,
    /// The linear full car (`simulate --model full-car`).
    pub full_car: crate::full_car::FullCarParams,
}

impl ParameterSet {
    /// Validates both sections; the error names the field as `section.field`.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.changing_stiffness.validate_as("changing_stiffness.")?;
        self.passive.validate_as("passive.")?;
        self.full_car.validate().map_err(|e| match e {
            ParamError::Invalid { field, reason } => ParamError::Invalid {
                field: format!("full_car.{field}"),
                reason,
            },
            other => other,
        })
    }

    /// Parses TOML text and validates it.
    #[cfg(feature = "io")]
    pub fn from_toml_str(text: &str) -> Result<Self, ParamError> {
        let set: Self = toml::from_str(text).map_err(|e| ParamError::File {
            path: "<toml>".into(),
            reason: e.message().to_string(),
        })?;
        set.validate()?;
        Ok(set)
    }

    /// Parses JSON text and validates it.
    #[cfg(feature = "io")]
    pub fn from_json_str(text: &str) -> Result<Self, ParamError> {
        let set: Self = serde_json::from_str(text).map_err(|e| ParamError::File {
            path: "<json>".into(),
            reason: e.to_string(),
        })?;
        set.validate()?;
        Ok(set)
    }

    /// Reads a `.toml` or `.json` file (chosen by extension) and validates it.
    #[cfg(feature = "io")]
    pub fn from_file(path: &std::path::Path) -> Result<Self, ParamError> {
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| ParamError::File {
            path: shown.clone(),
            reason: e.to_string(),
        })?;
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let parsed = match ext.to_ascii_lowercase().as_str() {
            "toml" => Self::from_toml_str(&text),
            "json" => Self::from_json_str(&text),
            other => {
                return Err(ParamError::File {
                    path: shown,
                    reason: format!("unknown extension `{other}`: use .toml or .json"),
                })
            }
        };
        parsed.map_err(|e| match e {
            ParamError::File { reason, .. } => ParamError::File {
                path: shown,
                reason,
            },
            other => other,
        })
    }
}

/// Checks that `value` is finite and > 0 (transitional: new code checks against
/// [`crate::domain::Quantity`]).
pub fn check_positive(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field: field.into(),
            reason: format!("must be a finite positive number, got {value}"),
        })
    }
}

/// Checks that `value` is finite and ≥ 0 (transitional: new code checks against
/// [`crate::domain::Quantity`]).
pub fn check_non_negative(field: &str, value: f64) -> Result<(), ParamError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field: field.into(),
            reason: format!("must be a finite non-negative number, got {value}"),
        })
    }
}
