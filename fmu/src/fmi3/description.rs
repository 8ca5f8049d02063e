//! The FMI 3.0 `modelDescription.xml`, written from the one variable table of
//! [`crate::variables`] with the FMI 2.0 writer's pieces ([`ModelInfo::model_description`]):
//! Model Exchange and Co-Simulation with the FMI 2.0 model identifier, units, log categories,
//! the DefaultExperiment, the independent variable `time` ([`super::TIME_VR`]), one
//! `<Float64>` per FMI 3.0 variable ([`super::variables`]: causality, variability, initial,
//! unit, the core's min/max, start, `derivative`; an array with its `<Dimension>` and its
//! elements' start values), and a ModelStructure of Outputs, ContinuousStateDerivatives and
//! InitialUnknowns whose dependencies are value references.

use crate::variables::{escape, start_attribute, unit, Causality, ModelInfo};
use std::borrow::Cow;

/// The description with `token` as its instantiation token.
fn xml_with_token(info: &ModelInfo, token: &str) -> String {
    let mut s = info.root_element("3.0", "instantiationToken", token, "");
    // One binary for both interfaces, the same identifier: the instantiate function picks
    // the interface.
    let common = format!(
        "modelIdentifier=\"{}\" needsExecutionTool=\"false\" \
         canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"true\" \
         canSerializeFMUState=\"true\" providesDirectionalDerivatives=\"true\" \
         providesAdjointDerivatives=\"true\" providesPerElementDependencies=\"false\"",
        info.identifier
    );
    s.push_str(&format!(
        "  <ModelExchange {common} needsCompletedIntegratorStep=\"false\" \
         providesEvaluateDiscreteStates=\"false\"/>\n"
    ));
    s.push_str(&format!(
        "  <CoSimulation {common} canHandleVariableCommunicationStepSize=\"true\" \
         maxOutputDerivativeOrder=\"0\" providesIntermediateUpdate=\"false\" \
         mightReturnEarlyFromDoStep=\"false\" canReturnEarlyAfterIntermediateUpdate=\"false\" \
         hasEventMode=\"false\" providesEvaluateDiscreteStates=\"false\"/>\n"
    ));
    // `time` is in seconds.
    s.push_str(&info.unit_definitions(&["s"]));
    // The same categories, with FMI 3.0's names of the statuses and functions.
    s.push_str(&info.log_categories_and_experiment(|d| d.replace("fmi2", "fmi3")));
    s.push_str("  <ModelVariables>\n");
    assert!(
        info.variables.len() < super::TIME_VR as usize,
        "the time's value reference is outside the table"
    );
    s.push_str(&format!(
        "    <Float64 name=\"time\" valueReference=\"{}\" description=\"Simulation time\" \
         causality=\"independent\" variability=\"continuous\" unit=\"s\" \
         displayUnit=\"ms\"/>\n",
        super::TIME_VR
    ));
    for v3 in super::variables(info) {
        let v = v3.scalar;
        let u = unit(v.unit).expect("every variable's unit is in UNITS");
        let (description, start, dimension) = match v3.array {
            None => (
                counted_description(info, v3.vr, v.description),
                start_attribute(v.start.as_slice()),
                None,
            ),
            Some(a) => {
                let starts: Vec<f64> = a
                    .elements()
                    .map(|e| {
                        let el = &info.variables[e as usize];
                        assert_eq!(
                            (el.causality, el.quantity),
                            (v.causality, v.quantity),
                            "an array's elements are alike"
                        );
                        el.start.expect("an array's elements are parameters")
                    })
                    .collect();
                (a.description.into(), start_attribute(&starts), Some(a.len))
            }
        };
        let derivative = v
            .derivative_of
            .map(|n| {
                let of = info.vr(n).expect("a derivative names its state");
                format!(" derivative=\"{of}\"")
            })
            .unwrap_or_default();
        let head = format!(
            "    <Float64 name=\"{}\" valueReference=\"{}\" description=\"{}\" \
             causality=\"{}\" variability=\"{}\"{} unit=\"{}\" \
             displayUnit=\"{}\"{}{start}{derivative}",
            v3.name(),
            v3.vr,
            escape(&description),
            v.causality.as_str(),
            v.causality.variability(),
            v.initial_attribute(),
            u.name,
            u.display,
            v.range_attributes(),
        );
        match dimension {
            None => s.push_str(&format!("{head}/>\n")),
            Some(n) => s.push_str(&format!(
                "{head}>\n      <Dimension start=\"{n}\"/>\n    </Float64>\n"
            )),
        }
    }
    s.push_str("  </ModelVariables>\n");
    s.push_str("  <ModelStructure>\n");
    for vr in info.with_causality(Causality::Output) {
        s.push_str(&unknown(info, "Output", vr));
    }
    for vr in info.derivative_vrs() {
        s.push_str(&unknown(info, "ContinuousStateDerivative", vr));
    }
    for vr in info.initial_unknowns() {
        s.push_str(&format!("    <InitialUnknown valueReference=\"{vr}\"/>\n"));
    }
    // The event indicator's dependencies are left out (all: it switches with the contact).
    if let Some(vr) = info.event_indicator {
        s.push_str(&format!("    <EventIndicator valueReference=\"{vr}\"/>\n"));
    }
    s.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    s
}

/// The description of scalar `vr`; a count of arrays' used elements names the arrays (its
/// table description names the FMI 2.0 scalars they stand for).
fn counted_description(info: &ModelInfo, vr: u32, description: &'static str) -> Cow<'static, str> {
    let counted: Vec<&str> = super::arrays(info)
        .iter()
        .filter(|a| a.count == vr)
        .map(|a| a.name)
        .collect();
    if counted.is_empty() {
        description.into()
    } else {
        format!(
            "{description}. FMI 3.0: the points are the arrays {}",
            counted.join(" and ")
        )
        .into()
    }
}

/// `<{element} valueReference dependencies>` of output or derivative `vr`: the states and
/// inputs it depends on, by value reference.
fn unknown(info: &ModelInfo, element: &str, vr: u32) -> String {
    let deps: Vec<String> = info.dependencies(vr).iter().map(u32::to_string).collect();
    format!(
        "    <{element} valueReference=\"{vr}\" dependencies=\"{}\"/>\n",
        deps.join(" ")
    )
}

/// The instantiation token: a 128-bit FNV-1a hash of the FMI 3.0 description without it, in
/// the GUID's format (see [`ModelInfo::guid`]).
pub fn token(info: &ModelInfo) -> String {
    crate::variables::hash_id(&xml_with_token(info, ""))
}

/// The complete FMI 3.0 `modelDescription.xml` of `info`.
pub fn model_description(info: &ModelInfo) -> String {
    xml_with_token(info, &super::instantiation_token(info))
}
