//! The parts of an FMI 2.0 `modelDescription.xml` the importer uses.

use crate::FmuError;
use serde::Deserialize;

/// `fmiModelDescription`.
#[derive(Debug, Clone, Deserialize)]
pub struct ModelDescription {
    /// FMI version ("2.0").
    #[serde(rename = "@fmiVersion")]
    pub fmi_version: String,
    /// Model name.
    #[serde(rename = "@modelName")]
    pub model_name: String,
    /// GUID, passed to fmi2Instantiate.
    #[serde(rename = "@guid")]
    pub guid: String,
    /// Co-Simulation capabilities, if the FMU supports it.
    #[serde(rename = "CoSimulation")]
    pub co_simulation: Option<CoSimulation>,
    /// Model Exchange capabilities, if the FMU supports it.
    #[serde(rename = "ModelExchange")]
    pub model_exchange: Option<ModelExchange>,
    /// The variables.
    #[serde(rename = "ModelVariables")]
    pub model_variables: ModelVariables,
}

/// `CoSimulation`.
#[derive(Debug, Clone, Deserialize)]
pub struct CoSimulation {
    /// Base name of the shared library.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// Whether first-order input derivatives are honoured.
    #[serde(rename = "@canInterpolateInputs", default)]
    pub can_interpolate_inputs: bool,
    /// Whether fmi2Get/SetFMUstate work.
    #[serde(rename = "@canGetAndSetFMUstate", default)]
    pub can_get_and_set_fmu_state: bool,
    /// Whether the step size may vary.
    #[serde(rename = "@canHandleVariableCommunicationStepSize", default)]
    pub can_handle_variable_step: bool,
    /// Whether fmi2GetDirectionalDerivative works (outputs with respect to inputs).
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

/// `ModelExchange`.
#[derive(Debug, Clone, Deserialize)]
pub struct ModelExchange {
    /// Base name of the shared library.
    #[serde(rename = "@modelIdentifier")]
    pub model_identifier: String,
    /// Whether fmi2GetDirectionalDerivative works (outputs and state derivatives with respect
    /// to inputs and continuous states).
    #[serde(rename = "@providesDirectionalDerivative", default)]
    pub provides_directional_derivative: bool,
}

/// `ModelVariables`.
#[derive(Debug, Clone, Deserialize)]
pub struct ModelVariables {
    /// The scalar variables, in order.
    #[serde(rename = "ScalarVariable", default)]
    pub variables: Vec<ScalarVariable>,
}

/// `ScalarVariable`.
#[derive(Debug, Clone, Deserialize)]
pub struct ScalarVariable {
    /// Name.
    #[serde(rename = "@name")]
    pub name: String,
    /// Value reference.
    #[serde(rename = "@valueReference")]
    pub value_reference: u32,
    /// Causality (default "local").
    #[serde(rename = "@causality")]
    pub causality: Option<String>,
    /// Present if the variable is a Real.
    #[serde(rename = "Real")]
    pub real: Option<RealAttributes>,
}

/// `Real` of a scalar variable.
#[derive(Debug, Clone, Deserialize)]
pub struct RealAttributes {
    /// Start value.
    #[serde(rename = "@start")]
    pub start: Option<f64>,
    /// For a state derivative: the index (1-based, in `ModelVariables`) of its state.
    #[serde(rename = "@derivative")]
    pub derivative: Option<usize>,
}

impl ModelDescription {
    /// Parses a description.
    pub fn parse(xml: &str) -> Result<Self, FmuError> {
        // The version first: an FMI 3.0 description (no `guid`, an `instantiationToken`) was
        // refused as "missing field `@guid`", which does not say what is wrong.
        #[derive(Deserialize)]
        struct Version {
            #[serde(rename = "@fmiVersion")]
            fmi_version: String,
        }
        let invalid = |e: quick_xml::DeError| FmuError::InvalidModelDescription(e.to_string());
        let version: Version = quick_xml::de::from_str(xml).map_err(invalid)?;
        if !version.fmi_version.starts_with("2.") {
            return Err(FmuError::InvalidModelDescription(format!(
                "fmiVersion {} is not 2.0 (this importer loads FMI 2.0 FMUs)",
                version.fmi_version
            )));
        }
        quick_xml::de::from_str(xml).map_err(invalid)
    }

    /// The continuous states of a Model Exchange FMU: (state, its derivative) for every Real
    /// with a `derivative` attribute, in the order of the derivatives.
    pub fn states(&self) -> Result<Vec<(&ScalarVariable, &ScalarVariable)>, FmuError> {
        let vars = &self.model_variables.variables;
        vars.iter()
            .filter_map(|d| Some((d, d.real.as_ref()?.derivative?)))
            .map(|(d, i)| {
                let state = i.checked_sub(1).and_then(|i| vars.get(i)).ok_or_else(|| {
                    FmuError::InvalidModelDescription(format!(
                        "`{}` is the derivative of variable {i}, which does not exist",
                        d.name
                    ))
                })?;
                Ok((state, d))
            })
            .collect()
    }

    /// The value reference of the Real variable `name` with causality `causality`.
    pub fn real(&self, name: &str, causality: &str) -> Result<u32, FmuError> {
        let v = self
            .model_variables
            .variables
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| FmuError::Variable {
                name: name.into(),
                reason: "missing from modelDescription.xml".into(),
            })?;
        if v.real.is_none() {
            return Err(FmuError::Variable {
                name: name.into(),
                reason: "is not a Real".into(),
            });
        }
        let found = v.causality.as_deref().unwrap_or("local");
        if found != causality {
            return Err(FmuError::Variable {
                name: name.into(),
                reason: format!("has causality {found}, expected {causality}"),
            });
        }
        Ok(v.value_reference)
    }
}
