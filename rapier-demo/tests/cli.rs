//! The command line: `--help` lists every scenario, and a run writes every output it promises.

use std::process::Command;

fn demo() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rapier-demo"))
}

#[test]
fn help_lists_every_scenario() {
    let out = demo().arg("--help").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for name in ["bump-both", "bump-one", "sine", "iso", "csv", "step"] {
        assert!(
            text.contains(&format!("- {name}:")),
            "--help misses {name}:\n{text}"
        );
    }
    for flag in [
        "--backend",
        "--speed",
        "--dt",
        "--openings",
        "--c1",
        "--c1-schedule",
    ] {
        assert!(text.contains(flag), "--help misses {flag}");
    }
}

#[test]
fn a_run_writes_csvs_metrics_plots_and_the_replay_file() {
    let dir = std::env::temp_dir().join(format!("rapier-demo-cli-{}", std::process::id()));
    let out = demo()
        .args([
            "--scenario",
            "bump-one",
            "--duration",
            "1",
            "--openings",
            "6",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for corner in ["fl", "fr", "rl", "rr"] {
        for prefix in ["car", "raycast", "quarter"] {
            let csv = std::fs::read_to_string(dir.join(format!("{prefix}_{corner}.csv"))).unwrap();
            assert_eq!(
                csv.lines().count(),
                1002,
                "{prefix}_{corner}.csv: header + 1001 rows"
            );
            assert!(csv.starts_with("time,z,z_dot,z_ddot"));
            // Never a non-finite number: what a car does not have is an empty cell.
            assert!(
                !csv.contains("NaN") && !csv.contains("inf"),
                "{prefix}_{corner}"
            );
            let row: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
            assert_eq!(row.len(), 15, "{prefix}_{corner}");
            assert_eq!(row[0], "0.001000000", "time with 9 decimals");
            // y_dot, z1, z1_dot, damper_force, spring1_force, spring2_force.
            let empty = [5, 6, 7, 9, 10, 11].map(|i| row[i].is_empty());
            assert_eq!(
                empty,
                [prefix == "raycast"; 6],
                "{prefix}_{corner}: {row:?}"
            );
        }
        let svg = std::fs::read_to_string(dir.join(format!("{corner}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("sprung displacement"));
        assert!(svg.contains("quarter car") && svg.contains("ray-cast car"));
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["scenario"], "bump-one");
    assert_eq!(m["damper"], "c1 = 1000 N·s/m");
    for car in ["shock_car", "raycast_car"] {
        let fl = &m[car]["corners"]["fl"];
        assert!(fl["ride"]["wk_rms"].as_f64().unwrap() > 0.0, "{car}");
        assert!(fl["ride"]["travel_peak"].as_f64().unwrap() > 0.0, "{car}");
        assert!(
            m[car]["chassis"]["roll_peak_deg"].as_f64().unwrap() > 0.0,
            "{car}"
        );
    }
    let replay: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("trajectory.json")).unwrap())
            .unwrap();
    assert_eq!(
        replay["frames"].as_array().unwrap().len(),
        61,
        "60 Hz over 1 s"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_refused_with_a_reason() {
    let out = demo()
        .args(["--scenario", "sine", "--openings", "3"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("Table 2"));
    let out = demo().args(["--scenario", "csv"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("--road-csv"));
}

/// The absurd inputs and every other number and path flag: each is refused before any
/// work (within seconds and 1 GiB of address space, `ulimit -v`), exit code 1, one error line
/// `rapier-demo: FLAG: …` naming the flag, no output folder; `--dt 1/60` is accepted.
#[test]
fn absurd_numbers_are_refused_before_any_work() {
    let dir = std::env::temp_dir().join(format!("rapier-demo-absurd-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["--duration", "inf"],
            "--duration: `inf` is not a finite number",
        ),
        (
            &["--duration", "-inf"],
            "--duration: `-inf` is not a finite number",
        ),
        (
            &["--duration", "1e308"],
            "--duration: 1e308 is outside (0, 1e9] s",
        ),
        (
            &["--duration", "1e6"],
            "--duration: 1e6 s at dt = 0.001 s is 1.000e9 steps",
        ),
        (
            &["--duration", "1e6", "--dt", "1e-12"],
            "--dt: 1e-12 is outside [1e-7, 10] s",
        ),
        (
            &["--duration", "nan"],
            "--duration: `nan` is not a finite number",
        ),
        (&["--duration", "0"], "--duration: must be positive, got 0"),
        (
            &["--duration", "-1"],
            "--duration: must be positive, got -1",
        ),
        (
            &["--speed", "1e308"],
            "--speed: 1e308 is outside [0.001, 200] m/s",
        ),
        (&["--speed", "0"], "--speed: must be positive, got 0"),
        (&["--speed", "nan"], "--speed: `nan` is not a finite number"),
        (&["--dt", "1e40"], "--dt: 1e40 is outside [1e-7, 10] s"),
        (&["--dt", "0"], "--dt: must be positive, got 0"),
        (&["--dt", "-1"], "--dt: must be positive, got -1"),
        (&["--dt", "1/0"], "--dt: `1/0` is not a finite number"),
        (
            &["--step-height", "inf"],
            "--step-height: `inf` is not a finite number",
        ),
        (
            &["--step-height", "-inf"],
            "--step-height: `-inf` is not a finite number",
        ),
        (
            &["--bump-height", "nan"],
            "--bump-height: `nan` is not a finite number",
        ),
        (
            &["--bump-height", "1e308"],
            "--bump-height: 1e308 is outside",
        ),
        (&["--c1", "1e80"], "--c1: 1e80 is outside [0, 1e6] N.s/m"),
        (&["--c1", "-1"], "--c1: must not be negative, got -1"),
        (
            &["--openings", "3"],
            "--openings: 3 orifice openings is not in Table 2",
        ),
        (
            &["--openings", "-1"],
            "--openings: `-1` is not a whole number",
        ),
        (
            &["--c1-schedule", "0:nan"],
            "--c1-schedule: coefficient: `nan`",
        ),
        (
            &["--c1-schedule", "0:1e80"],
            "--c1-schedule: coefficient: 1e80 is outside",
        ),
        (
            &["--frequency", "nan"],
            "--frequency: `nan` is not a finite number",
        ),
        (&["--frequency", "1e308"], "--frequency: 1e308 is outside"),
        (&["--seed", "-1"], "--seed: `-1` is not a whole number"),
        (&["--iso-class", "Z"], "--iso-class must be one of A–H"),
        (
            &["--front-fraction", "nan"],
            "--front-fraction: `nan` is not a finite number",
        ),
        (
            &["--front-fraction", "1e308"],
            "--front-fraction: must lie in (0, 1), got 1e308",
        ),
        (
            &["--pitch-index", "inf"],
            "--pitch-index: `inf` is not a finite number",
        ),
        (
            &["--pitch-index", "1e308"],
            "--pitch-index: the chassis' pitch inertia must be a finite number",
        ),
        (
            &["--pitch-index", "1e-300"],
            "--pitch-index: the chassis' pitch inertia",
        ),
        (
            &["--roll-index", "1e-300"],
            "--roll-index: the chassis' roll inertia",
        ),
        (
            &["--scenario", "csv", "--road-csv", "/dev/zero"],
            "road profile /dev/zero: not a regular file",
        ),
        (
            &["--scenario", "csv", "--road-csv", "/no/such.csv"],
            "road profile /no/such.csv",
        ),
        (
            &["--backend", "fmu", "--fmu", "/dev/zero"],
            "/dev/zero: not a regular file",
        ),
        (
            &["--backend", "fmu", "--fmu", "/no/such.fmu"],
            "/no/such.fmu",
        ),
    ];
    for (flags, needle) in cases {
        let started = std::time::Instant::now();
        // The step scenario unless the case names its own.
        let mut args = if flags.contains(&"--scenario") {
            vec![]
        } else {
            vec!["--scenario", "step"]
        };
        args.extend_from_slice(flags);
        args.extend(["--out", d]);
        // Under `ulimit -v` 1 GiB: a refusal must not allocate its way there.
        let out = Command::new("sh")
            .arg("-c")
            .arg("ulimit -v 1048576 && exec \"$0\" \"$@\"")
            .arg(env!("CARGO_BIN_EXE_rapier-demo"))
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            started.elapsed().as_secs_f64() < 10.0,
            "{args:?}: took {:?}",
            started.elapsed()
        );
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {err}");
        assert!(
            lines[0].starts_with("rapier-demo: ") && lines[0].contains(needle),
            "{args:?}: `{}` lacks `{needle}`",
            lines[0]
        );
        assert!(!dir.exists(), "{args:?}: wrote {}", dir.display());
    }
    // An output path that is a file or a device is refused before the run.
    let out = demo()
        .args([
            "--scenario",
            "step",
            "--duration",
            "0.1",
            "--out",
            "/dev/zero",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "rapier-demo: --out /dev/zero exists and is not a folder\n"
    );
    let out = demo()
        .args([
            "--scenario",
            "step",
            "--dt",
            "1/60",
            "--duration",
            "0.5",
            "--no-raycast",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A `$SUSPENSION_SHOCK_FMU` naming no file is refused, not passed over for another FMU found
/// further down the search list (it was: exit 0 with the build tree's FMU).
#[test]
fn a_missing_fmu_named_by_the_environment_is_refused() {
    let out = demo()
        .env("SUSPENSION_SHOCK_FMU", "/nonexistent/shock.fmu")
        .args([
            "--scenario",
            "step",
            "--backend",
            "fmu",
            "--duration",
            "0.1",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("$SUSPENSION_SHOCK_FMU = /nonexistent/shock.fmu: not a file")
            && err.lines().count() == 1,
        "{err}"
    );
}
