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

/// The absurd inputs: each is refused before any work (within seconds, a non-zero exit,
/// one error line naming the flag, no output folder), and `--dt 1/60` is accepted.
#[test]
fn absurd_numbers_are_refused_before_any_work() {
    let dir = std::env::temp_dir().join(format!("rapier-demo-absurd-{}", std::process::id()));
    for (flag, value) in [
        ("--duration", "inf"),
        ("--duration", "1e6"),
        ("--duration", "nan"),
        ("--duration", "0"),
        ("--duration", "-1"),
        ("--speed", "1e308"),
        ("--speed", "0"),
        ("--dt", "1e40"),
        ("--dt", "0"),
        ("--dt", "1/0"),
        ("--step-height", "inf"),
        ("--bump-height", "nan"),
        ("--c1", "1e80"),
        ("--c1", "-1"),
        ("--frequency", "nan"),
        ("--front-fraction", "nan"),
        ("--pitch-index", "inf"),
    ] {
        let started = std::time::Instant::now();
        let out = demo()
            .args(["--scenario", "step", flag, value, "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{flag} {value} accepted");
        assert!(
            started.elapsed().as_secs_f64() < 10.0,
            "{flag} {value}: took {:?}",
            started.elapsed()
        );
        let name = flag.trim_start_matches('-').replace('-', "_");
        let names_it = err.contains(flag) || err.contains(&name) || err.contains("t_end");
        assert!(names_it, "{flag} {value}: error does not name it: {err}");
        assert!(!dir.exists(), "{flag} {value}: wrote {}", dir.display());
    }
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
