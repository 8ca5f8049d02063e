//! The checked-in `modelDescription/` files (FMI 2.0) and `modelDescription/fmi3/` files
//! (FMI 3.0) must be what the code's variable tables generate, and they must say what the
//! tables say.

use quick_xml::events::Event;
use suspension_fmu::variables::ModelInfo;

fn checked_in(info: &ModelInfo) -> String {
    read_checked_in(&format!("{}.xml", info.identifier))
}

fn read_checked_in(name: &str) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../modelDescription")
        .join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn checked_in_descriptions_are_the_generated_ones() {
    for info in suspension_fmu::models() {
        assert!(
            checked_in(info) == info.model_description(),
            "modelDescription/{}.xml differs from the code: run `cargo run --release -p suspension-fmu --bin package-fmu -- --update-model-descriptions`",
            info.identifier
        );
    }
}

/// (name, valueReference, causality) of every ScalarVariable, and the GUID.
fn parse(xml: &str) -> (String, Vec<(String, u32, String)>) {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut vars = Vec::new();
    let mut guid = String::new();
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let attr = |k: &str| {
                    e.try_get_attribute(k)
                        .unwrap()
                        .map(|a| a.unescape_value().unwrap().into_owned())
                };
                match e.name().as_ref() {
                    b"fmiModelDescription" => guid = attr("guid").unwrap(),
                    b"ScalarVariable" => vars.push((
                        attr("name").unwrap(),
                        attr("valueReference").unwrap().parse().unwrap(),
                        attr("causality").unwrap(),
                    )),
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (guid, vars)
}

#[test]
fn descriptions_agree_with_the_tables_and_the_core() {
    for info in suspension_fmu::models() {
        let (guid, vars) = parse(&checked_in(info));
        assert_eq!(guid, info.guid());
        assert_eq!(vars.len(), info.variables.len());
        for (vr, (v, (name, r, causality))) in info.variables.iter().zip(&vars).enumerate() {
            assert_eq!(
                (v.name, vr as u32, v.causality.as_str()),
                (name.as_str(), *r, causality.as_str())
            );
        }
    }
    let qc = &suspension_fmu::quarter_car::INFO;
    let outs: Vec<&str> = qc
        .with_causality(suspension_fmu::variables::Causality::Output)
        .iter()
        .map(|&vr| qc.variables[vr as usize].name)
        .collect();
    assert_eq!(
        outs,
        suspension::OUTPUT_NAMES.to_vec(),
        "the quarter car's outputs are the core's, in order"
    );
    assert_ne!(suspension_fmu::guids().0, suspension_fmu::guids().1);
}

#[test]
fn the_guid_changes_with_the_description() {
    let mut info = suspension_fmu::quarter_car::INFO;
    let g = info.guid();
    info.default_experiment.1 = 3.0;
    assert_ne!(info.guid(), g);
}

#[test]
fn checked_in_fmi3_descriptions_are_the_generated_ones() {
    for info in suspension_fmu::models() {
        assert!(
            read_checked_in(&format!("fmi3/{}.xml", info.identifier))
                == suspension_fmu::fmi3::description::model_description(info),
            "modelDescription/fmi3/{}.xml differs from the code: run `cargo run --release -p suspension-fmu --bin package-fmu -- --update-model-descriptions`",
            info.identifier
        );
    }
}

/// (instantiationToken, [(name, valueReference, causality, min, max, derivative)],
/// [(element, valueReference, dependencies)]) of an FMI 3.0 description.
#[allow(clippy::type_complexity)]
fn parse3(
    xml: &str,
) -> (
    String,
    Vec<(String, u32, String, Option<f64>, Option<f64>, Option<u32>)>,
    Vec<(String, u32, Option<Vec<u32>>)>,
) {
    let mut reader = quick_xml::Reader::from_str(xml);
    let (mut token, mut vars, mut structure) = (String::new(), Vec::new(), Vec::new());
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let attr = |k: &str| {
                    e.try_get_attribute(k)
                        .unwrap()
                        .map(|a| a.unescape_value().unwrap().into_owned())
                };
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "fmiModelDescription" => {
                        assert_eq!(attr("fmiVersion").unwrap(), "3.0");
                        token = attr("instantiationToken").unwrap();
                    }
                    "Float64" => vars.push((
                        attr("name").unwrap(),
                        attr("valueReference").unwrap().parse().unwrap(),
                        attr("causality").unwrap(),
                        attr("min").map(|v| v.parse().unwrap()),
                        attr("max").map(|v| v.parse().unwrap()),
                        attr("derivative").map(|v| v.parse().unwrap()),
                    )),
                    "Output" | "ContinuousStateDerivative" | "InitialUnknown" => structure.push((
                        name.clone(),
                        attr("valueReference").unwrap().parse().unwrap(),
                        attr("dependencies")
                            .map(|d| d.split_whitespace().map(|x| x.parse().unwrap()).collect()),
                    )),
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (token, vars, structure)
}

#[test]
fn fmi3_descriptions_agree_with_the_tables_and_the_fmi2_ones() {
    use suspension_fmu::variables::Causality;
    let mut tokens = Vec::new();
    for info in suspension_fmu::models() {
        let xml = suspension_fmu::fmi3::description::model_description(info);
        let (token, vars, structure) = parse3(&xml);
        assert_eq!(token, suspension_fmu::fmi3::instantiation_token(info));
        assert_ne!(
            token,
            info.guid(),
            "the token is the FMI 3.0 text's, not the GUID"
        );
        tokens.push(token);
        assert!(xml.contains(&format!(
            "<CoSimulation modelIdentifier=\"{}\"",
            info.identifier
        )));
        assert!(xml.contains(&format!(
            "<ModelExchange modelIdentifier=\"{}\"",
            info.identifier
        )));
        // The independent variable first, then the same variables, value references,
        // causalities and core ranges as FMI 2.0, but for the arrays that stand for runs of
        // scalars (the quarter car's damper table: fmu/tests/fmi3.rs checks the mapping).
        let (time, vars) = vars.split_first().unwrap();
        assert_eq!(
            (time.0.as_str(), time.1, time.2.as_str()),
            ("time", suspension_fmu::fmi3::TIME_VR, "independent")
        );
        let vars3 = suspension_fmu::fmi3::variables(info);
        let n_arrays = suspension_fmu::fmi3::arrays(info).len();
        assert_eq!(vars.len(), vars3.len());
        assert_eq!(
            vars3.len() + n_arrays * (suspension_fmu::quarter_car::TABLE_POINTS - 1),
            info.variables.len()
        );
        for (v3, (name, r, causality, min, max, der)) in vars3.iter().zip(vars) {
            let v = v3.scalar;
            assert_eq!(
                (v3.name(), v3.vr, v.causality.as_str()),
                (name.as_str(), *r, causality.as_str())
            );
            assert_eq!(v.bounds(), min.zip(*max), "{}", v.name);
            assert_eq!(der.is_some(), v.derivative_of.is_some(), "{}", v.name);
            if let (Some(d), Some(state)) = (der, v.derivative_of) {
                assert_eq!(info.variables[*d as usize].name, state);
            }
        }
        // ModelStructure: every output, then every state derivative in state order (their
        // dependencies the table's, as value references), then the initial unknowns.
        let outputs = info.with_causality(Causality::Output);
        let derivatives = info.derivative_vrs();
        let want: Vec<(&str, u32)> = outputs
            .iter()
            .map(|&vr| ("Output", vr))
            .chain(
                derivatives
                    .iter()
                    .map(|&vr| ("ContinuousStateDerivative", vr)),
            )
            .collect();
        let got: Vec<(&str, u32)> = structure
            .iter()
            .filter(|(e, ..)| e != "InitialUnknown")
            .map(|(e, vr, _)| (e.as_str(), *vr))
            .collect();
        assert_eq!(got, want);
        for (_, vr, deps) in structure.iter().filter(|(e, ..)| e != "InitialUnknown") {
            let v = &info.variables[*vr as usize];
            let mut expect: Vec<u32> = v
                .depends_on_states
                .iter()
                .chain(v.depends_on)
                .map(|n| info.vr(n).unwrap())
                .collect();
            expect.sort_unstable();
            assert_eq!(deps.as_ref(), Some(&expect), "{}", v.name);
        }
        let initial: Vec<u32> = structure
            .iter()
            .filter(|(e, ..)| e == "InitialUnknown")
            .map(|(_, vr, _)| *vr)
            .collect();
        for vr in outputs.iter().chain(&info.state_vrs()).chain(&derivatives) {
            assert!(
                initial.contains(vr),
                "{} is an initial unknown",
                info.variables[*vr as usize].name
            );
        }
    }
    assert_ne!(tokens[0], tokens[1]);
}

/// The FMI 2.0 schema's order of fmiModelDescription's children (fmi2ModelDescription.xsd: a
/// sequence). libcosim's FMI Library skips an element out of order (a ModelExchange after the
/// CoSimulation element was skipped with an error on every load).
#[test]
fn fmi2_top_level_elements_follow_the_schemas_order() {
    const ORDER: [&str; 9] = [
        "ModelExchange",
        "CoSimulation",
        "UnitDefinitions",
        "TypeDefinitions",
        "LogCategories",
        "DefaultExperiment",
        "VendorAnnotations",
        "ModelVariables",
        "ModelStructure",
    ];
    for info in suspension_fmu::fmi2_models() {
        let xml = checked_in(info);
        let mut reader = quick_xml::Reader::from_str(&xml);
        let (mut depth, mut seen) = (0usize, Vec::new());
        loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Start(e) => {
                    if depth == 1 {
                        seen.push(String::from_utf8_lossy(e.name().as_ref()).into_owned());
                    }
                    depth += 1;
                }
                Event::Empty(e) if depth == 1 => {
                    seen.push(String::from_utf8_lossy(e.name().as_ref()).into_owned());
                }
                Event::End(_) => depth -= 1,
                Event::Eof => break,
                _ => {}
            }
        }
        let ranks: Vec<usize> = seen
            .iter()
            .map(|n| {
                ORDER
                    .iter()
                    .position(|o| o == n)
                    .unwrap_or_else(|| panic!("{n}"))
            })
            .collect();
        assert!(
            ranks.windows(2).all(|w| w[0] < w[1]),
            "{}: {seen:?} is not in the schema's order",
            info.identifier
        );
        assert!(seen.contains(&"CoSimulation".to_string()));
    }
}
