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
    /// Sprung mass m1 \[kg\].
    pub m1: f64,
    /// Unsprung mass m2 \[kg\].
    pub m2: f64,
    /// Mass m3 between spring 2 and damper 1 \[kg\].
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

    /// Static tyre load (m1 + m2 + m3)·g \[N\]: what the tyre carries at rest.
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
    /// Sprung mass m1 \[kg\] (shared with the CS model in the paper).
    pub m1: f64,
    /// Unsprung mass m4 \[kg\].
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

    /// Static tyre load (m1 + m4)·g \[N\].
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

    /// Parses TOML text and validates it (a damper table or stops are refused here: read such
    /// a file with [`ParameterFile`]).
    #[cfg(feature = "io")]
    pub fn from_toml_str(text: &str) -> Result<Self, ParamError> {
        ParameterFile::from_toml_str(text)?.linear_set()
    }

    /// Parses JSON text and validates it (see [`Self::from_toml_str`]).
    #[cfg(feature = "io")]
    pub fn from_json_str(text: &str) -> Result<Self, ParamError> {
        ParameterFile::from_json_str(text)?.linear_set()
    }

    /// Reads a `.toml` or `.json` file (chosen by extension) and validates it (see
    /// [`Self::from_toml_str`]).
    #[cfg(feature = "io")]
    pub fn from_file(path: &std::path::Path) -> Result<Self, ParamError> {
        ParameterFile::from_file(path)?.linear_set()
    }
}

/// A whole parameter file: every model's parameters and the CS car's damper law and travel
/// stops (`[changing_stiffness.damper]`, `[changing_stiffness.stops]`).
///
/// c1 has one home, the damper law ([`Self::damper`]): a linear law's c1 is held once, as the
/// CS parameters' c1 (the home the solver API reads, [`ChangingStiffnessParams::c1`]); a table
/// law has no c1. In the file, `changing_stiffness.c1 = …` is the linear law's short form (what
/// existing files say); `[changing_stiffness.damper] law = "linear"` with `c1` says the same;
/// giving both with different values, or a flat c1 beside a table law, is refused. The fields
/// are private so that no caller can hold two c1s that disagree; every constructor and setter
/// validates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParameterFile {
    /// Every model's parameters; under the linear law `set.changing_stiffness.c1` is its c1.
    set: ParameterSet,
    /// A table law; `None`: the linear law.
    table: Option<crate::damper::DamperTable>,
    /// The CS car's travel stops, if any.
    stops: Option<crate::damper::TravelStops>,
}

impl ParameterFile {
    /// The file of a linear parameter set (damper law linear with the set's c1, no stops),
    /// validated.
    pub fn from_set(set: ParameterSet) -> Result<Self, ParamError> {
        set.validate()?;
        Ok(Self {
            set,
            table: None,
            stops: None,
        })
    }

    /// Sets the CS car's damper law to `law` (a linear law sets c1), validated first: a refused
    /// law changes nothing.
    pub fn set_damper(&mut self, law: crate::damper::DamperLaw) -> Result<(), ParamError> {
        law.validate()?;
        match law.linear_coefficient() {
            Some(c1) => {
                self.set.changing_stiffness.c1 = c1;
                self.table = None;
            }
            None => self.table = law.table().cloned(),
        }
        Ok(())
    }

    /// Sets the CS car's travel stops (`None`: none), validated first: refused stops change
    /// nothing.
    pub fn set_stops(
        &mut self,
        stops: Option<crate::damper::TravelStops>,
    ) -> Result<(), ParamError> {
        if let Some(s) = &stops {
            s.validate()?;
        }
        self.stops = stops;
        Ok(())
    }

    /// The CS car's damper law: c1's one home in a file.
    pub fn damper(&self) -> crate::damper::DamperLaw {
        match &self.table {
            Some(table) => crate::damper::DamperLaw::Table(table.clone()),
            None => crate::damper::DamperLaw::linear(self.set.changing_stiffness.c1),
        }
    }

    /// The CS car's damper table, `None` under the linear law (whose c1 is
    /// [`Self::changing_stiffness`]'s): with it and [`Self::stops`] the nonlinear car
    /// ([`crate::nonlinear::NonlinearCar::new`]) holds c1 once too.
    pub fn damper_table(&self) -> Option<&crate::damper::DamperTable> {
        self.table.as_ref()
    }

    /// The CS car's travel stops, if any.
    pub fn stops(&self) -> Option<&crate::damper::TravelStops> {
        self.stops.as_ref()
    }

    /// The CS car's masses, springs and tyre. Its `c1` is the linear law's; under a table law
    /// it is Table 1's and does not act (the nonlinear car takes [`Self::damper_table`]).
    pub fn changing_stiffness(&self) -> &ChangingStiffnessParams {
        &self.set.changing_stiffness
    }

    /// The passive comparison model.
    pub fn passive(&self) -> &PassiveParams {
        &self.set.passive
    }

    /// The linear full car.
    pub fn full_car(&self) -> &crate::full_car::FullCarParams {
        &self.set.full_car
    }

    /// Whether the CS car needs the nonlinear solver (a table law or stops).
    pub fn is_nonlinear(&self) -> bool {
        self.table.is_some() || self.stops.is_some()
    }

    /// The parameter set, refusing what it cannot carry (a table law, stops).
    pub fn linear_set(self) -> Result<ParameterSet, ParamError> {
        if self.is_nonlinear() {
            return Err(ParamError::Invalid {
                field: "changing_stiffness.damper".into(),
                reason: "a damper table or travel stops need the nonlinear solver: \
                         `suspension simulate --model cs` runs them; the study and the \
                         quarter-car API are linear"
                    .into(),
            });
        }
        Ok(self.set)
    }
}

#[cfg(feature = "io")]
impl ParameterFile {
    /// Builds the file from its two optional subsections and the rest, already split
    /// (`flat_c1`: the file gave `changing_stiffness.c1`).
    fn assemble(
        set: ParameterSet,
        flat_c1: bool,
        damper: Option<crate::damper::DamperLaw>,
        stops: Option<crate::damper::TravelStops>,
    ) -> Result<Self, ParamError> {
        let mut file = Self::from_set(set)?;
        match damper {
            None => {}
            Some(law) => {
                match law.linear_coefficient() {
                    Some(c1) if flat_c1 && c1.to_bits() != set.changing_stiffness.c1.to_bits() => {
                        return Err(ParamError::Invalid {
                            field: "changing_stiffness.damper.c1".into(),
                            reason: format!(
                                "{c1} disagrees with changing_stiffness.c1 = {}: give c1 once",
                                set.changing_stiffness.c1
                            ),
                        });
                    }
                    None if flat_c1 => {
                        return Err(ParamError::Invalid {
                            field: "changing_stiffness.c1".into(),
                            reason: "a table damper law has no c1: remove changing_stiffness.c1"
                                .into(),
                        });
                    }
                    _ => {}
                }
                file.set_damper(law)?;
            }
        }
        file.set_stops(stops)?;
        Ok(file)
    }

    /// Parses TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, ParamError> {
        let file_err = |reason: String| ParamError::File {
            path: "<toml>".into(),
            reason,
        };
        let mut table: toml::Table =
            toml::from_str(text).map_err(|e| file_err(e.message().to_string()))?;
        let (mut damper, mut stops, mut flat_c1) = (None, None, false);
        if let Some(toml::Value::Table(cs)) = table.get_mut("changing_stiffness") {
            flat_c1 = cs.contains_key("c1");
            if let Some(v) = cs.remove("damper") {
                damper = Some(v.try_into().map_err(|e: toml::de::Error| {
                    file_err(format!("changing_stiffness.damper: {}", e.message()))
                })?);
            }
            if let Some(v) = cs.remove("stops") {
                stops = Some(v.try_into().map_err(|e: toml::de::Error| {
                    file_err(format!("changing_stiffness.stops: {}", e.message()))
                })?);
            }
        }
        let set: ParameterSet = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| file_err(e.message().to_string()))?;
        Self::assemble(set, flat_c1, damper, stops)
    }

    /// Parses JSON text and validates it (same layout as the TOML file).
    pub fn from_json_str(text: &str) -> Result<Self, ParamError> {
        let file_err = |reason: String| ParamError::File {
            path: "<json>".into(),
            reason,
        };
        // JSON objects keep the last of repeated keys; a file that gives m1 twice is refused,
        // as TOML refuses it.
        serde_json::from_str::<NoRepeatedKeys>(text).map_err(|e| file_err(e.to_string()))?;
        let mut value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| file_err(e.to_string()))?;
        let (mut damper, mut stops, mut flat_c1) = (None, None, false);
        if let Some(serde_json::Value::Object(cs)) = value.get_mut("changing_stiffness") {
            flat_c1 = cs.contains_key("c1");
            if let Some(v) = cs.remove("damper") {
                damper = Some(
                    serde_json::from_value(v)
                        .map_err(|e| file_err(format!("changing_stiffness.damper: {e}")))?,
                );
            }
            if let Some(v) = cs.remove("stops") {
                stops = Some(
                    serde_json::from_value(v)
                        .map_err(|e| file_err(format!("changing_stiffness.stops: {e}")))?,
                );
            }
        }
        let set: ParameterSet =
            serde_json::from_value(value).map_err(|e| file_err(e.to_string()))?;
        Self::assemble(set, flat_c1, damper, stops)
    }

    /// Reads a `.toml` or `.json` file (chosen by extension) and validates it.
    pub fn from_file(path: &std::path::Path) -> Result<Self, ParamError> {
        let shown = path.display().to_string();
        let file_err = |reason: String| ParamError::File {
            path: shown.clone(),
            reason,
        };
        // Bounded before reading: a device or a huge file would exhaust memory.
        let meta = std::fs::metadata(path).map_err(|e| file_err(e.to_string()))?;
        if !meta.is_file() || meta.len() > 16 << 20 {
            return Err(file_err("not a regular file of at most 16 MiB".into()));
        }
        let text = std::fs::read_to_string(path).map_err(|e| file_err(e.to_string()))?;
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

/// Any JSON value, read only to refuse an object that names one key twice (a JSON parser keeps
/// the last silently).
#[cfg(feature = "io")]
struct NoRepeatedKeys;

#[cfg(feature = "io")]
impl<'de> serde::Deserialize<'de> for NoRepeatedKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NoRepeatedKeys)
    }
}

#[cfg(feature = "io")]
impl<'de> serde::de::Visitor<'de> for NoRepeatedKeys {
    type Value = NoRepeatedKeys;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_i64<E>(self, _: i64) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_u64<E>(self, _: u64) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_f64<E>(self, _: f64) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_str<E>(self, _: &str) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_unit<E>(self) -> Result<Self, E> {
        Ok(self)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self, A::Error> {
        while seq.next_element::<NoRepeatedKeys>()?.is_some() {}
        Ok(self)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self, A::Error> {
        let mut seen = std::collections::HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            map.next_value::<NoRepeatedKeys>()?;
            if !seen.insert(key.clone()) {
                return Err(serde::de::Error::custom(format!("key `{key}` given twice")));
            }
        }
        Ok(self)
    }
}
