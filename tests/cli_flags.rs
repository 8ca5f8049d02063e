//! The command line's flags against the core's one table of names and one range check:
//! `--controller` parsed by the core's `LawKind` (its names in the help and the error),
//! controller numbers checked once by `ControllerSpec::build` (the CLI's message is the core's
//! reason under the flag; any sign, inf and NaN reach it), and a flag with two spellings named
//! in errors as the user typed it.
//!
//! Tolerance: none (text equality of one-line messages).

use std::process::Command;
use suspension::control::{ControllerSpec, LawKind};

fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(args)
        .output()
        .expect("run the CLI");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The one error line of a refused command.
fn refused(args: &[&str]) -> String {
    let (ok, _, err) = cli(args);
    assert!(!ok, "{args:?} succeeded");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    lines[0].to_string()
}

/// The core's reason for `spec`.
fn core_reason(spec: ControllerSpec) -> String {
    match spec.build().unwrap_err() {
        suspension::ParamError::Invalid { reason, .. } => reason,
        other => panic!("{other}"),
    }
}

#[test]
fn controller_numbers_are_checked_once_by_the_core() {
    let sky = ControllerSpec::new(LawKind::Skyhook);
    for (value, field) in [
        ("-inf", "-inf"),
        ("1e308", "1e308"),
        ("-5", "-5"),
        ("nan", "NaN"),
    ] {
        let v: f64 = field.parse().unwrap();
        let want = format!(
            "error: --c-sky: {}",
            core_reason(ControllerSpec {
                c_sky: Some(v),
                ..sky.clone()
            })
        );
        let got = refused(&[
            "simulate",
            "--t-end",
            "0.01",
            "--controller",
            "skyhook",
            "--c-sky",
            value,
        ]);
        assert_eq!(got, want, "--c-sky {value}");
    }
    // A negative infinity on a bound and the rate limit reaches the core too.
    let add = ControllerSpec::new(LawKind::Add);
    let got = refused(&["simulate", "--controller", "add", "--rate-limit", "-inf"]);
    let want = core_reason(ControllerSpec {
        rate_limit: Some(f64::NEG_INFINITY),
        ..add.clone()
    });
    assert_eq!(got, format!("error: --rate-limit: {want}"));
    let got = refused(&["simulate", "--controller", "add", "--c1-min", "-inf"]);
    assert!(got.starts_with("error: --c1-min: "), "{got}");
    // Not a number at all: the parser's one line.
    let got = refused(&["simulate", "--controller", "add", "--c1-min", "soft"]);
    assert!(got.contains("`soft` is not a number"), "{got}");
}

#[test]
fn controller_names_are_the_cores() {
    let got = refused(&["simulate", "--controller", "sky"]);
    for k in LawKind::ALL {
        assert!(got.contains(k.name()), "{got}");
    }
    let (ok, help, _) = cli(&["simulate", "--help"]);
    assert!(ok);
    // clap wraps the help: compare without line breaks and indentation.
    let help: String = help.split_whitespace().collect::<Vec<_>>().join(" ");
    for k in LawKind::ALL {
        assert!(
            help.contains(&format!("`{}`: {}", k.name(), k.summary())),
            "{k}: {help}"
        );
    }
    // Every name runs.
    for k in LawKind::ALL {
        let (ok, _, err) = cli(&["simulate", "--t-end", "0.01", "--controller", k.name()]);
        assert!(ok, "{k}: {err}");
    }
}

#[test]
fn errors_name_a_flag_as_typed() {
    for (args, prefix) in [
        (&["sweep", "--speeds", "0"][..], "error: --speeds: "),
        (&["sweep", "--speed", "0"][..], "error: --speed: "),
        (&["sweep", "--classes", "Z"][..], "error: --classes: "),
        (&["sweep", "--class", "Z"][..], "error: --class: "),
        (&["sweep", "--duration", "0"][..], "error: --duration: "),
        (&["sweep", "--t-end", "0"][..], "error: --t-end: "),
        (&["sweep", "--duration=abc"][..], "error: --duration: "),
        (&["control-study", "--speed", "0"][..], "error: --speed: "),
        (&["control-study", "--speeds", "0"][..], "error: --speeds: "),
        (&["control-study", "--class", "C,C"][..], "error: --class: "),
        (&["control-study", "--t-end", "-1"][..], "error: --t-end: "),
        (
            &["control-study", "--duration", "-1"][..],
            "error: --duration: ",
        ),
    ] {
        let got = refused(args);
        assert!(got.starts_with(prefix), "{args:?}: {got}");
    }
}
