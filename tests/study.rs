//! The paper study end to end: files written, numbers consistent with the analytic response,
//! and the report's verdicts computed from the numbers.

use suspension::study::{run_study, SINE_FREQUENCIES};
use suspension::ParameterSet;

#[test]
fn study_writes_its_outputs_and_matches_the_analytic_response() {
    let dir = tempfile::tempdir().unwrap();
    let r = run_study(&ParameterSet::default(), dir.path(), &mut |_| {}).unwrap();
    for f in [
        "report.md",
        "results.json",
        "frequency_response.svg",
        "fig05_damper_force_sine.svg",
        "fig06_z_sine.svg",
        "fig07_z_dot_sine.svg",
        "fig08_damper_force_step.svg",
        "fig09_z_step.svg",
        "fig10_z_dot_step.svg",
        "csv/step_cs-2.csv",
        "csv/step_passive-k1.csv",
    ] {
        let p = dir.path().join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} missing"
        );
    }
    assert_eq!(r.step.len(), 7);
    assert_eq!(r.sine.len(), 7 * SINE_FREQUENCIES.len());
    for row in &r.sine {
        let rel = (row.simulated_transmissibility - row.analytic_transmissibility).abs()
            / row.analytic_transmissibility;
        // Sampled peak at dt = 1 ms: error ≤ (ωdt)²/8 + FOH error, ≈ 0.6 % at 10 Hz.
        assert!(rel < 1e-2, "{} at {} Hz: {rel}", row.label, row.frequency);
    }
    let svg = std::fs::read_to_string(dir.path().join("fig09_z_step.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("cs-2") && svg.contains("passive-k1"));
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("The paper's claims against these numbers"));
    // The overshoot verdict follows from the table, whichever way it goes.
    let passive = r.step.iter().find(|s| s.label == "passive-k1").unwrap();
    let cs: Vec<_> = r
        .step
        .iter()
        .filter(|s| s.label.starts_with("cs-"))
        .collect();
    let less = cs
        .iter()
        .filter(|s| s.overshoot_percent < passive.overshoot_percent)
        .count();
    let claim = report
        .lines()
        .find(|l| l.starts_with("1. "))
        .expect("overshoot verdict");
    let expected = if less == cs.len() {
        "Supported at every setting."
    } else if less == 0 {
        "Contradicted at every setting."
    } else {
        "Supported only at some settings"
    };
    assert!(claim.contains(expected), "{claim}");
}
