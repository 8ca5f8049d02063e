//! Every bad input gets a clear error naming the field (or option) and the reason.

use std::io::Write;
use std::process::Command;
use suspension::road::SampledRoad;
use suspension::solver::QuarterCarSolver;
use suspension::{c1_for_openings, ChangingStiffnessModel, ParamError, ParameterSet, SolverKind};

fn toml_err(text: &str) -> String {
    ParameterSet::from_toml_str(text).unwrap_err().to_string()
}

#[test]
fn non_positive_mass_is_named() {
    let e = toml_err("[changing_stiffness]\nm1 = 0.0\n");
    assert_eq!(
        e,
        "parameter `changing_stiffness.m1`: must be positive, got 0"
    );
    let e = toml_err("[passive]\nm4 = -3.0\n");
    assert!(
        e.contains("`passive.m4`") && e.contains("must be positive"),
        "{e}"
    );
}

#[test]
fn negative_stiffness_is_named() {
    let e = toml_err("[changing_stiffness]\nk2 = -1.0\n");
    assert_eq!(
        e,
        "parameter `changing_stiffness.k2`: must not be negative, got -1"
    );
}

#[test]
fn nan_is_named() {
    let e = toml_err("[changing_stiffness]\nc2 = nan\n");
    assert!(
        e.contains("`changing_stiffness.c2`") && e.contains("finite"),
        "{e}"
    );
    let e = toml_err("[passive]\nks = inf\n");
    assert!(e.contains("`passive.ks`") && e.contains("finite"), "{e}");
}

#[test]
fn unknown_field_is_named() {
    let e = toml_err("[changing_stiffness]\nk4 = 1.0\n");
    assert!(e.contains("unknown field `k4`"), "{e}");
    let e = toml_err("[tyre]\nk = 1.0\n");
    assert!(e.contains("unknown field `tyre`"), "{e}");
    let e = ParameterSet::from_json_str(r#"{"passive": {"mass": 3}}"#)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `mass`"), "{e}");
}

#[test]
fn wrong_type_is_reported() {
    let e = toml_err("[changing_stiffness]\nm1 = \"heavy\"\n");
    assert!(e.contains("m1") || e.contains("invalid type"), "{e}");
}

#[test]
fn files_load_by_extension_and_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("p.json");
    std::fs::write(&good, r#"{"changing_stiffness": {"m1": 250.0}}"#).unwrap();
    let set = ParameterSet::from_file(&good).unwrap();
    assert_eq!(set.changing_stiffness.m1, 250.0);
    assert_eq!(set.changing_stiffness.k1, 5190.0);
    let bad = dir.path().join("p.yaml");
    std::fs::write(&bad, "x").unwrap();
    let e = ParameterSet::from_file(&bad).unwrap_err();
    assert!(matches!(e, ParamError::File { .. }));
    assert!(e.to_string().contains("p.yaml") && e.to_string().contains(".toml or .json"));
    let missing = dir.path().join("none.toml");
    assert!(ParameterSet::from_file(&missing)
        .unwrap_err()
        .to_string()
        .contains("none.toml"));
}

#[test]
fn unknown_openings_are_refused() {
    assert_eq!(c1_for_openings(6).unwrap(), 1000.0);
    let e = c1_for_openings(3).unwrap_err().to_string();
    assert!(e.contains("3 orifice openings is not in Table 2"), "{e}");
}

#[test]
fn solver_refuses_bad_values_and_keeps_its_state() {
    let mut s = QuarterCarSolver::new(
        ChangingStiffnessModel::default().with_damper(1000.0),
        SolverKind::Exact,
    )
    .unwrap();
    s.advance(1e-3, 0.01, 0.0).unwrap();
    let before = s.snapshot();
    assert!(s.set_damper(f64::NAN).is_err());
    assert!(s.set_damper(-1.0).is_err());
    assert!(s.advance(0.0, 0.0, 0.0).is_err());
    assert!(s.advance(-1e-3, 0.0, 0.0).is_err());
    assert!(s.advance(1e-3, f64::INFINITY, 0.0).is_err());
    assert!(s.set_road(f64::NAN, 0.0).is_err());
    assert_eq!(s.snapshot(), before);
    assert!(QuarterCarSolver::new(
        ChangingStiffnessModel::default().with_damper(f64::NAN),
        SolverKind::Exact
    )
    .is_err());
}

#[test]
fn bad_road_samples_are_refused_with_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("road.csv");
    std::fs::write(&p, "time,x\n0,0\n0.1,0.01\n0.1,0.02\n").unwrap();
    let e = SampledRoad::from_csv(&p).unwrap_err().to_string();
    assert!(
        e.contains("increase strictly") && e.contains("sample 3"),
        "{e}"
    );
    std::fs::write(&p, "time,x\n0,0\n0.1,abc\n").unwrap();
    let e = SampledRoad::from_csv(&p).unwrap_err().to_string();
    assert!(e.contains("line 3") && e.contains("`abc`"), "{e}");
    std::fs::write(&p, "t,height\n0,0\n").unwrap();
    let e = SampledRoad::from_csv(&p).unwrap_err().to_string();
    assert!(e.contains("no `time` column"), "{e}");
}

#[path = "common/cli.rs"]
mod cli_run;
use cli_run::cli;

#[test]
fn cli_errors_are_one_clear_line_with_non_zero_exit() {
    for (args, needle) in [
        (vec!["simulate", "--road", "wave"], "unknown kind `wave`"),
        (vec!["simulate", "--road", "sine"], "sine needs a frequency"),
        (
            vec!["simulate", "--road", "iso:Z@20"],
            "class `Z` is not one of A–H",
        ),
        (
            vec!["simulate", "--openings", "3"],
            "3 orifice openings is not in Table 2",
        ),
        (vec!["simulate", "--dt", "0"], "--dt: must be positive"),
        (vec!["simulate", "--c1", "-5"], "c1: must not be negative"),
        (
            vec!["simulate", "--road", "csv:/nonexistent.csv"],
            "/nonexistent.csv",
        ),
        (
            vec!["simulate", "--c1-schedule", "0:100,0:50"],
            "times must increase",
        ),
    ] {
        let (ok, _, err) = cli(&args);
        assert!(!ok, "{args:?} should fail");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{args:?}: {err}"
        );
    }
    let mut f = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    writeln!(f, "[changing_stiffness]\nm3 = -1.0").unwrap();
    let (ok, _, err) = cli(&["simulate", "--params", f.path().to_str().unwrap()]);
    assert!(!ok);
    assert!(
        err.contains("`changing_stiffness.m3`: must be positive"),
        "{err}"
    );
}

#[test]
fn cli_simulate_writes_the_documented_columns() {
    let (ok, out, err) = cli(&[
        "simulate",
        "--road",
        "sine:2",
        "--t-end",
        "0.01",
        "--openings",
        "4",
    ]);
    assert!(ok, "{err}");
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,z,z_dot,z_ddot,y,y_dot,z1,z1_dot,travel,damper_force,spring1_force,spring2_force,tire_force"
    );
    assert_eq!(lines.count(), 11);
}

/// Runs the CLI with a deadline: a hang is a failure, not a stuck test.
fn cli_within(args: &[&str], seconds: u64) -> (Option<i32>, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_suspension"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(seconds);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let out = child.wait_with_output().unwrap();
            return (
                status.code(),
                String::from_utf8_lossy(&out.stdout).into_owned(),
                String::from_utf8_lossy(&out.stderr).into_owned(),
            );
        }
        if std::time::Instant::now() > deadline {
            child.kill().ok();
            panic!("{args:?} did not finish within {seconds} s (hang)");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

/// The absurd inputs the core issue measured (23 of 24 were mishandled: hangs, allocation
/// aborts, NaN CSVs with exit 0): each is refused with one `error:` line, exit code 1, no output
/// file, well within a second or two.
#[test]
fn absurd_inputs_are_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let out_s = out.to_str().unwrap();
    let huge_k2 = dir.path().join("k2.toml");
    std::fs::write(&huge_k2, "[changing_stiffness]\nk2 = 1e100\n").unwrap();
    let tiny_m3 = dir.path().join("m3.toml");
    std::fs::write(&tiny_m3, "[changing_stiffness]\nm3 = 1e-60\n").unwrap();
    let huge_road = dir.path().join("road.csv");
    std::fs::write(&huge_road, "time,x\n0,0\n1,1e308\n").unwrap();
    let (k2s, m3s, roads) = (
        format!("--params={}", huge_k2.display()),
        format!("--params={}", tiny_m3.display()),
        format!("--road=csv:{}", huge_road.display()),
    );
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["simulate", "--c1", "1e80"], "c1"),
        (vec!["simulate", "--c1", "1e308"], "c1"),
        (vec!["simulate", "--c1", "inf"], "c1"),
        (vec!["simulate", "--c1", "nan"], "c1"),
        (vec!["simulate", &k2s], "changing_stiffness.k2"),
        (vec!["simulate", &m3s], "changing_stiffness.m3"),
        (vec!["simulate", "--dt", "1e-9", "--t-end", "1"], "--dt"),
        (vec!["simulate", "--t-end", "1e7"], "--t-end"),
        (vec!["simulate", "--t-end", "1e308"], "--t-end"),
        (vec!["simulate", "--t-end", "-1"], "--t-end"),
        (
            vec!["simulate", "--road", "csv:/dev/zero"],
            "not a regular file",
        ),
        (vec!["simulate", &roads], "outside"),
        (vec!["simulate", "--solver", "rk4", "--dt", "1"], "unstable"),
        (
            vec!["simulate", "--solver", "rk4", "--dt", "2e-3"],
            "unstable",
        ),
        (
            vec!["simulate", "--dt", "10", "--t-end", "1"],
            "longer than the run",
        ),
        (vec!["simulate", "--dt", "1e308"], "--dt"),
        (vec!["simulate", "--dt", "1/0"], "finite"),
        (vec!["response", "--c1", "nan"], "c1"),
        (vec!["response", "--freq", "1e300"], "--freq"),
        (vec!["simulate", "--c1-schedule", "nan:1"], "c1-schedule"),
        (vec!["simulate", "--c1-schedule", "0:1e80"], "c1-schedule"),
        (vec!["simulate", "--road", "step:1e308"], "step amplitude"),
        (vec!["simulate", "--road", "sine:1e300"], "sine frequency"),
        (vec!["simulate", "--road", "iso:C@1e9"], "iso speed"),
        (
            vec!["simulate", "--road", "bump:0.05:1e-300:10"],
            "bump length",
        ),
        (
            vec!["simulate", "--road", "chirp:1:2:1e300"],
            "chirp duration",
        ),
    ];
    for (mut args, needle) in cases {
        args.extend(["--out", out_s]);
        if args[0] == "response" {
            args.truncate(args.len() - 2);
        }
        let (code, stdout, err) = cli_within(&args, 20);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} wrote {out_s}");
        assert!(
            !dir.path().join(".run.csv.partial").exists(),
            "{args:?} left a partial file"
        );
        assert!(
            !stdout.contains("NaN") && !stdout.contains("inf"),
            "{args:?} printed {stdout}"
        );
    }
    // `response` checks everything before it writes its header.
    let (code, stdout, _) = cli_within(&["response", "--openings", "3"], 20);
    assert_eq!(code, Some(1));
    assert!(stdout.is_empty(), "{stdout}");
    // The same run at a sane step works, and `--dt` takes a fraction.
    let (code, _, err) = cli_within(
        &["simulate", "--dt", "1/60", "--t-end", "1", "--out", out_s],
        20,
    );
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(text.lines().count(), 62, "1 s at 1/60 s: header + 61 rows");
    // Written beside and renamed when complete: nothing partial is left.
    assert!(!dir.path().join(".run.csv.partial").exists());
    assert!(!text.contains("NaN"));
}

/// `simulate --controller`: every absurd parameter refused with one line naming its flag, no
/// output file; a parameter the law does not take, or no controller, refused too; a good run
/// writes the `c1` column inside its bounds.
#[test]
fn cli_controller_flags_are_checked_and_the_c1_column_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run.csv");
    let out_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--controller", "skyhook", "--c-sky", "-5"], "--c-sky"),
        (vec!["--controller", "skyhook", "--c-sky", "nan"], "--c-sky"),
        (
            vec!["--controller", "skyhook", "--c-sky", "1e308"],
            "--c-sky",
        ),
        (
            vec!["--controller", "groundhook", "--c-gnd", "inf"],
            "--c-gnd",
        ),
        (vec!["--controller", "hybrid", "--gain", "1e80"], "--gain"),
        (vec!["--controller", "hybrid", "--alpha", "1.5"], "--alpha"),
        (vec!["--controller", "hybrid", "--alpha", "-0.1"], "--alpha"),
        (
            vec!["--controller", "add", "--rate-limit", "0"],
            "--rate-limit",
        ),
        (
            vec!["--controller", "add", "--rate-limit", "-1"],
            "--rate-limit",
        ),
        (
            vec!["--controller", "add", "--rate-limit", "1e308"],
            "--rate-limit",
        ),
        (
            vec!["--controller", "add", "--rate-limit", "nan"],
            "--rate-limit",
        ),
        (vec!["--controller", "add", "--c1-min", "-1"], "--c1-min"),
        (vec!["--controller", "add", "--c1-max", "1e300"], "--c1-max"),
        (
            vec!["--controller", "add", "--c1-min", "900", "--c1-max", "800"],
            "--c1-min: 900 is above the upper bound 800",
        ),
        (
            vec!["--controller", "add", "--c-sky", "100"],
            "--c-sky does not apply",
        ),
        (
            vec!["--controller", "skyhook", "--alpha", "0.5"],
            "--alpha does not apply",
        ),
        (vec!["--c-sky", "100"], "--c-sky needs a --controller"),
        (
            vec!["--rate-limit", "1e4"],
            "--rate-limit needs a --controller",
        ),
        (
            vec!["--controller", "add", "--c1", "500"],
            "cannot be used with",
        ),
        (
            vec!["--controller", "add", "--c1-schedule", "0:500"],
            "cannot be used with",
        ),
        (
            vec!["--controller", "add", "--openings", "4"],
            "cannot be used with",
        ),
        (
            vec!["--controller", "add", "--model", "full-car"],
            "--controller applies to the quarter cars",
        ),
        (
            vec!["--controller", "wave"],
            "--controller: `wave` is not one of",
        ),
    ];
    for (flags, needle) in cases {
        let mut args = vec!["simulate", "--t-end", "0.05"];
        args.extend(flags);
        args.extend(["--out", out_s]);
        let (code, _, err) = cli_within(&args, 20);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "{args:?} wrote {out_s}");
    }
    // A good run: the documented columns plus `c1`, inside the bounds given, rate-limited to
    // 1e5 N·s/m per s (100 per 1 ms row; the CSV prints every bit, so the bound is exact
    // up to the grid's dt rounding, 1e-9 relative).
    let (code, _, err) = cli_within(
        &[
            "simulate",
            "--road",
            "iso:C@20",
            "--t-end",
            "2",
            "--controller",
            "skyhook",
            "--c-sky",
            "3000",
            "--c1-min",
            "400",
            "--c1-max",
            "2000",
            "--rate-limit",
            "1e5",
            "--tire",
            "slack",
            "--out",
            out_s,
        ],
        60,
    );
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,z,z_dot,z_ddot,y,y_dot,z1,z1_dot,travel,damper_force,spring1_force,spring2_force,tire_force,c1"
    );
    let c1: Vec<f64> = lines
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(c1.len(), 2001);
    assert!(c1.iter().all(|c| (400.0..=2000.0).contains(c)));
    assert!(c1
        .windows(2)
        .all(|w| (w[1] - w[0]).abs() <= 100.0 * (1.0 + 1e-9)));
    assert!(
        c1.iter().any(|c| *c > 1000.0),
        "skyhook stiffens on this road"
    );
    // Without --controller the columns are unchanged (tested above): no `c1`.
}

/// `control-study` checks every option before any run and before it creates its folder.
#[test]
fn control_study_refuses_absurd_options_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cs");
    let out_s = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--speeds", "nan"], "finite"),
        (vec!["--speeds", "1e9"], "--speeds"),
        (vec!["--speeds", "0"], "--speeds"),
        (vec!["--speeds", "-10"], "--speeds"),
        (vec!["--speeds", "10,10"], "twice"),
        (vec!["--duration", "1e308"], "--duration"),
        (vec!["--duration", "-1"], "--duration"),
        (vec!["--duration", "0"], "--duration"),
        (vec!["--duration", "inf"], "finite"),
        (vec!["--dt", "1e-9"], "--dt"),
        (vec!["--dt", "100", "--duration", "1"], "--dt"),
        (vec!["--seeds", "0"], "--seeds"),
        (vec!["--seeds", "99999999999"], "--seeds"),
        (vec!["--seeds", "-1"], "seeds"),
        (vec!["--seeds", "1e9"], "seeds"),
        (vec!["--classes", "Z"], "--classes"),
        (vec!["--classes", "C,C"], "twice"),
        (vec!["--classes", ""], "--classes"),
        (vec!["--params", "/nonexistent.toml"], "nonexistent"),
    ];
    for (mut args, needle) in cases {
        args.insert(0, "control-study");
        args.extend(["--out", out_s]);
        let (code, stdout, err) = cli_within(&args, 20);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{args:?}: {err}"
        );
        assert!(stdout.is_empty(), "{args:?} printed {stdout}");
        assert!(!out.exists(), "{args:?} created {out_s}");
    }
}

/// `suspension sweep`: every bad axis, combination or size is refused with one `error:` line
/// naming the flag, exit code 1, before any run (within seconds) and without an output file.
#[test]
fn sweep_refuses_bad_grids_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("rows.csv");
    let parquet = dir.path().join("rows.parquet");
    let table = dir.path().join("table.toml");
    std::fs::write(
        &table,
        "[changing_stiffness.damper]\nlaw = \"table\"\nvelocity = [-1.0, 1.0]\nforce = [-900.0, 900.0]\n",
    )
    .unwrap();
    let params = format!("--params={}", table.display());
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["--k2", "abc"], "--k2: `abc` is not a number"),
        (vec!["--k2", "1,,2"], "--k2: `1,,2` has an empty item"),
        (vec!["--k2", "1e100"], "--k2: 1e100 is outside [0, 1e8] N/m"),
        (vec!["--m3", "0"], "--m3: must be positive, got 0"),
        (vec!["--m3", "nan"], "--m3: `nan` is not a finite number"),
        (
            vec!["--m3", "1..2"],
            "--m3: `1..2` is not a number or a range A..B:N",
        ),
        (
            vec!["--openings", "3"],
            "--openings: 3 orifice openings is not in Table 2",
        ),
        (
            vec!["--openings", "2", "--c1", "500"],
            "cannot be used with",
        ),
        (vec!["--c1", "-5"], "--c1: must not be negative, got -5"),
        (
            vec!["--class", "Z"],
            "--class: ISO 8608 class `Z` is not one of A–H",
        ),
        (
            vec!["--seeds", "4..1"],
            "--seeds: range `4..1` runs backwards",
        ),
        (
            vec!["--seeds", "1.5"],
            "--seeds: `1.5` is not a whole number",
        ),
        (
            vec!["--speed", "300"],
            "--speed: 300 is outside [0.001, 200] m/s",
        ),
        (
            vec!["--damper-scale", "-1"],
            "--damper-scale: must not be negative",
        ),
        (
            vec!["--damper-scale", "inf"],
            "--damper-scale: `inf` is not a finite number",
        ),
        (
            vec!["--c1", "900000", "--damper-scale", "1,2"],
            "case 1 (of 2): c1: 1.8e6 is outside [0, 1e6] N.s/m (damper_scale 2",
        ),
        (vec!["--t-end", "0"], "--t-end: must be positive"),
        (vec!["--dt", "1e308"], "--dt: 1e308 is outside"),
        (
            vec!["--seeds", "1..200001"],
            "--seeds: more than 100000 values",
        ),
        (
            vec!["--seeds", "1..1000", "--t-end", "10000"],
            "1.000e10 steps in all, more than the 1e9 one sweep may take",
        ),
        // A damper table runs on the nonlinear car, which has no slack tyre (the default).
        (vec![&params], "--tire slack: the parameter file's damper table runs on the nonlinear solver, which has no slack tyre"),
    ];
    for (args, needle) in cases {
        let mut all = vec!["sweep", "--out", out.to_str().unwrap()];
        all.extend(["--parquet", parquet.to_str().unwrap()]);
        all.extend(&args);
        let (code, _, err) = cli_within(&all, 10);
        assert_eq!(code, Some(1), "{args:?}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{args:?}: {err} (wanted {needle})"
        );
        assert!(
            std::fs::read_dir(dir.path()).unwrap().count() == 1,
            "{args:?} left a file"
        );
    }
}

// The command line's flags against the core's one table of names and one range check:
// `--controller` parsed by the core's `LawKind` (its names in the help and the error),
// controller numbers checked once by `ControllerSpec::build` (the CLI's message is the core's
// reason under the flag; any sign, inf and NaN reach it), and a flag with two spellings named
// in errors as the user typed it. Tolerance: none (text equality of one-line messages).

/// The one error line of a refused command.
fn refused_line(args: &[&str]) -> String {
    let (ok, _, err) = cli(args);
    assert!(!ok, "{args:?} succeeded");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: {err}");
    lines[0].to_string()
}

/// The core's reason for `spec`.
fn core_reason(spec: suspension::control::ControllerSpec) -> String {
    match spec.build().unwrap_err() {
        suspension::ParamError::Invalid { reason, .. } => reason,
        other => panic!("{other}"),
    }
}

#[test]
fn controller_numbers_are_checked_once_by_the_core() {
    let sky = suspension::control::ControllerSpec::new(suspension::control::LawKind::Skyhook);
    for (value, field) in [
        ("-inf", "-inf"),
        ("1e308", "1e308"),
        ("-5", "-5"),
        ("nan", "NaN"),
    ] {
        let v: f64 = field.parse().unwrap();
        let want = format!(
            "error: --c-sky: {}",
            core_reason(suspension::control::ControllerSpec {
                c_sky: Some(v),
                ..sky.clone()
            })
        );
        let got = refused_line(&[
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
    let add = suspension::control::ControllerSpec::new(suspension::control::LawKind::Add);
    let got = refused_line(&["simulate", "--controller", "add", "--rate-limit", "-inf"]);
    let want = core_reason(suspension::control::ControllerSpec {
        rate_limit: Some(f64::NEG_INFINITY),
        ..add.clone()
    });
    assert_eq!(got, format!("error: --rate-limit: {want}"));
    let got = refused_line(&["simulate", "--controller", "add", "--c1-min", "-inf"]);
    assert!(got.starts_with("error: --c1-min: "), "{got}");
    // Not a number at all: the parser's one line.
    let got = refused_line(&["simulate", "--controller", "add", "--c1-min", "soft"]);
    assert!(got.contains("`soft` is not a number"), "{got}");
}

#[test]
fn controller_names_are_the_cores() {
    let got = refused_line(&["simulate", "--controller", "sky"]);
    for k in suspension::control::LawKind::ALL {
        assert!(got.contains(k.name()), "{got}");
    }
    let (ok, help, _) = cli(&["simulate", "--help"]);
    assert!(ok);
    // clap wraps the help: compare without line breaks and indentation.
    let help: String = help.split_whitespace().collect::<Vec<_>>().join(" ");
    for k in suspension::control::LawKind::ALL {
        assert!(
            help.contains(&format!("`{}`: {}", k.name(), k.summary())),
            "{k}: {help}"
        );
    }
    // Every name runs.
    for k in suspension::control::LawKind::ALL {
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
        let got = refused_line(args);
        assert!(got.starts_with(prefix), "{args:?}: {got}");
    }
}

/// The review's small items: a run's length shows the interval that applies (a duration's,
/// open at 0, not the time axis' [-1e9, 1e9]); every number flag of every subcommand refuses in
/// one style (`--dt nan` like `--duration nan`); a controller given twice is refused; `--controller
/// none` (no controller) is taken beside a damper table, where it changes nothing.
#[test]
fn review_items_durations_one_style_duplicates_and_none_with_a_table() {
    for args in [
        &["simulate", "--t-end", "1e308"][..],
        &["sweep", "--t-end", "1e308"],
        &["sweep", "--duration", "1e308"],
        &["control-study", "--duration", "1e308"],
        &["control-study", "--t-end", "1e308"],
    ] {
        let (ok, _, err) = cli(args);
        assert!(!ok, "{args:?}");
        assert!(
            err.contains(&format!("{}: 1e308 is outside (0, 1e9] s", args[1]))
                && !err.contains("-1e9"),
            "{args:?}: {err}"
        );
    }
    for (sub, flag) in [
        ("control-study", "--dt"),
        ("control-study", "--duration"),
        ("sweep", "--dt"),
        ("sweep", "--t-end"),
        ("simulate", "--dt"),
        ("simulate", "--t-end"),
        ("simulate", "--speed"),
        ("simulate", "--c1"),
        ("response", "--freq"),
        ("response", "--c1"),
    ] {
        let (ok, _, err) = cli(&[sub, flag, "nan"]);
        assert!(!ok);
        assert_eq!(
            err,
            format!("error: {flag}: `nan` is not a finite number\n"),
            "{sub} {flag}"
        );
    }
    let (ok, _, err) = cli(&["sweep", "--controller", "skyhook,skyhook", "--t-end", "0.1"]);
    assert!(
        !ok && err.contains("--controller: `skyhook` is given twice"),
        "{err}"
    );
    // A damper table: `none` runs the table's case, row for row the run without the flag.
    // The shipped sample: the issue's damper table, no stops.
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/data/damper-table.toml");
    let base = ["sweep", "--params", p, "--tire", "bonded", "--t-end", "0.2"];
    let (ok, without, err) = cli(&base);
    assert!(ok, "{err}");
    let (ok, with_none, err) = cli(&[&base[..], &["--controller", "none"]].concat());
    assert!(ok, "{err}");
    assert_eq!(with_none, without);
    assert_eq!(with_none.lines().count(), 2);
    let (ok, _, err) = cli(&[&base[..], &["--controller", "none,skyhook"]].concat());
    assert!(!ok && err.lines().count() == 1, "{err}");
    assert!(
        err.contains("--controller does not apply") && err.contains("only `none` is taken"),
        "{err}"
    );
}

/// A trajectory that cannot be had is refused as `OutOfMemory`, never an abort, and the
/// trajectory is left as it was.
#[test]
fn an_impossible_reservation_is_refused_and_changes_nothing() {
    use suspension::full_car::FullCarTrajectory;
    use suspension::simulate::Trajectory;
    use suspension::solver::SolverError;
    let mut t = Trajectory::default();
    assert!(matches!(
        t.try_reserve(usize::MAX / 2),
        Err(SolverError::OutOfMemory(n)) if n == usize::MAX / 2
    ));
    assert!(t.time.is_empty() && t.outputs.capacity() == 0);
    t.try_reserve(100).unwrap();
    assert!(t.time.capacity() >= 100 && t.airborne.capacity() >= 100);
    let mut f = FullCarTrajectory::default();
    assert!(matches!(
        f.try_reserve(usize::MAX / 2),
        Err(SolverError::OutOfMemory(_))
    ));
    f.try_reserve(10).unwrap();
    assert!(f.dampers.capacity() >= 10);
}
