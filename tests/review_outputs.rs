//! Outputs and refusals a review found wanting: repeated JSON keys, the passive car's missing
//! outputs in a CSV, an output folder that is a file, and a second output that cannot be written.

use std::path::Path;
use suspension::ParameterSet;

#[path = "common/cli.rs"]
mod cli_run;
use cli_run::cli;

/// A JSON object that names a key twice is refused, at the top and nested (a JSON reader keeps
/// the last one silently; TOML refuses it itself). The same keys once each are taken.
#[test]
fn json_keys_given_twice_are_refused() {
    for text in [
        r#"{"passive": {"m1": 250.0, "m1": 260.0}}"#,
        r#"{"passive": {"m1": 250.0}, "passive": {"m1": 260.0}}"#,
        r#"{"changing_stiffness": {"damper": {"law": "linear", "law": "linear"}}}"#,
    ] {
        let e = ParameterSet::from_json_str(text).unwrap_err().to_string();
        assert!(e.contains("given twice"), "{text}: {e}");
    }
    let once = ParameterSet::from_json_str(r#"{"passive": {"m1": 260.0}}"#).unwrap();
    assert_eq!(once.passive.m1, 260.0);
    let e = ParameterSet::from_toml_str("[passive]\nm1 = 250.0\nm1 = 260.0\n").unwrap_err();
    assert!(e.to_string().contains("duplicate"), "{e}");
}

/// The passive car has no m3 point: its z1, z1_dot and spring2_force are empty cells in the
/// CSV (never `NaN`), every other cell a finite number.
#[test]
fn the_passive_csv_holds_no_non_finite_number() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("passive.csv");
    let (ok, _, err) = cli(&[
        "simulate",
        "--model",
        "passive",
        "--t-end",
        "0.05",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let empty = ["z1", "z1_dot", "spring2_force"];
    let mut rows = 0;
    for line in lines {
        rows += 1;
        for (name, cell) in header.iter().zip(line.split(',')) {
            if empty.contains(name) {
                assert_eq!(cell, "", "{name}: {line}");
            } else {
                assert!(cell.parse::<f64>().unwrap().is_finite(), "{name}: {line}");
            }
        }
    }
    assert_eq!(rows, 51);
}

/// `study` and `control-study` refuse an `--out` that is a file before any work, naming the
/// flag, and leave the file as it was.
#[test]
fn an_output_folder_that_is_a_file_is_refused_under_out() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("taken");
    std::fs::write(&file, "mine").unwrap();
    let f = file.to_str().unwrap();
    for args in [
        vec!["study", "--out", f],
        vec![
            "control-study",
            "--out",
            f,
            "--duration",
            "1",
            "--seeds",
            "1",
        ],
    ] {
        let (ok, _, err) = cli(&args);
        assert!(!ok);
        assert_eq!(
            err,
            format!("error: --out {f} exists and is not a folder\n"),
            "{args:?}"
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    }
}

/// `sweep --out FILE --parquet DEVICE` where the device refuses the bytes (`/dev/full`): the
/// command fails and leaves no CSV that looks whole (before, the CSV stood complete beside the
/// failed Parquet), and no partial file.
#[test]
fn a_failed_second_output_leaves_neither() {
    if !Path::new("/dev/full").exists() || !cfg!(feature = "parquet") {
        return; // Linux's always-full device; not every system has one.
    }
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("ok.csv");
    let sweep = |parquet: &str| {
        cli(&[
            "sweep",
            "--t-end",
            "0.1",
            "--out",
            csv.to_str().unwrap(),
            "--parquet",
            parquet,
        ])
    };
    let (ok, _, err) = sweep("/dev/full");
    assert!(!ok, "{err}");
    // The progress line, then one error.
    let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error:")).collect();
    assert_eq!(errors.len(), 1, "{err}");
    assert!(errors[0].contains("writing Parquet"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
    // And both written when both can be.
    let pq = dir.path().join("ok.parquet");
    let (ok, _, err) = sweep(pq.to_str().unwrap());
    assert!(ok, "{err}");
    assert!(csv.is_file() && pq.is_file());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 2);
}
