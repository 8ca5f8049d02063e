//! The checked-in `modelDescription/` files must be what the code's variable tables generate,
//! and they must say what the tables say.

use quick_xml::events::Event;
use suspension_fmu::variables::ModelInfo;

fn checked_in(info: &ModelInfo) -> String {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../modelDescription/{}.xml", info.identifier));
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
