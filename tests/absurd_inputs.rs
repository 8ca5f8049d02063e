//! Every number- and path-taking flag of every `suspension` subcommand, fed absurd values:
//! NaN, ±inf, 1e308, −1, 0, steps and durations beyond a run's bounds, fractions, devices
//! and missing paths. Each refusal is one `error:` line on stderr naming the flag, exit code 1,
//! no file left in the working folder (where every output goes), within a few seconds and
//! 1 GiB of address space (`ulimit -v`). The accepted edge values (`--dt 1/60`, c1 = 0, a
//! damper scale 0) run. Cheap: 157 short processes, ~2 s in all; a hang fails
//! its case at the 20 s deadline instead of stalling CI.
//!
//! (`rapier-demo`'s flags: `rapier-demo/tests/cli.rs`.)

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Address space a refused (or tiny) run may use [KiB]: 1 GiB.
const MEMORY_KIB: u64 = 1 << 20;
/// Deadline of one case [s]: a refusal takes milliseconds; a hang or a run is a failure.
const DEADLINE_S: u64 = 20;

struct Outcome {
    code: Option<i32>,
    stdout: String,
    stderr: String,
}

/// Runs `suspension ARGS` in `cwd` under `ulimit -v` with a deadline.
fn run_in(cwd: &Path, args: &[&str]) -> Outcome {
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {MEMORY_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_suspension"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(DEADLINE_S);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            child.kill().ok();
            panic!("{args:?} did not finish within {DEADLINE_S} s");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().unwrap();
    Outcome {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// The files `dir` holds (hidden ones too: a `.NAME.partial` left behind counts).
fn files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// Each case: the arguments (outputs relative to the working folder) and what the one error
/// line must contain after `error: ` (the flag it names, then the reason's key words).
const REFUSED: &[(&[&str], &str)] = &[
    // The longest run the domain allows (1e7 steps) needs ~1.3 GB of samples: under the 1 GiB
    // limit it is refused before its first step instead of aborting on allocation.
    (
        &["simulate", "--t-end", "9999", "--out", "o.csv"],
        "cannot allocate memory for a run of 9999001 samples",
    ),
    (
        &[
            "simulate", "--tire", "slack", "--t-end", "9999", "--out", "o.csv",
        ],
        "cannot allocate memory for a run of 9999001 samples",
    ),
    (
        &[
            "simulate", "--model", "full-car", "--t-end", "9999", "--out", "o.csv",
        ],
        "cannot allocate memory for a run of 9999001 samples",
    ),
    // simulate: the run's length and step.
    (
        &["simulate", "--t-end", "1e308"],
        "--t-end: 1e308 is outside (0, 1e9] s",
    ),
    (
        &["simulate", "--t-end", "nan"],
        "--t-end: `nan` is not a finite number",
    ),
    (
        &["simulate", "--t-end", "inf"],
        "--t-end: `inf` is not a finite number",
    ),
    (
        &["simulate", "--t-end", "-inf"],
        "--t-end: `-inf` is not a finite number",
    ),
    (
        &["simulate", "--t-end", "-1"],
        "--t-end: must be positive, got -1",
    ),
    (
        &["simulate", "--t-end", "0"],
        "--t-end: must be positive, got 0",
    ),
    (
        &["simulate", "--t-end", "1e6"],
        "--t-end: 1e6 s at dt = 0.001 s is 1.000e9 steps",
    ),
    (
        &["simulate", "--t-end", "1e6", "--dt", "1e-12"],
        "--dt: 1e-12 is outside [1e-7, 10] s",
    ),
    (
        &["simulate", "--dt", "nan"],
        "--dt: `nan` is not a finite number",
    ),
    (
        &["simulate", "--dt", "-inf"],
        "--dt: `-inf` is not a finite number",
    ),
    (&["simulate", "--dt", "0"], "--dt: must be positive, got 0"),
    (
        &["simulate", "--dt", "-1"],
        "--dt: must be positive, got -1",
    ),
    (
        &["simulate", "--dt", "1e308"],
        "--dt: 1e308 is outside [1e-7, 10] s",
    ),
    (
        &["simulate", "--dt", "1/0"],
        "--dt: `1/0` is not a finite number",
    ),
    (
        &["simulate", "--dt", "10", "--t-end", "1"],
        "--dt: step 10 s is longer than the run",
    ),
    // simulate: the car's numbers.
    (
        &["simulate", "--speed", "nan"],
        "--speed: `nan` is not a finite number",
    ),
    (
        &["simulate", "--speed", "1e308"],
        "--speed: 1e308 is outside [0.001, 200] m/s",
    ),
    (
        &["simulate", "--speed", "0"],
        "--speed: must be positive, got 0",
    ),
    (
        &["simulate", "--speed", "-1"],
        "--speed: must be positive, got -1",
    ),
    (
        &["simulate", "--speed", "abc"],
        "--speed: `abc` is not a number",
    ),
    (
        &["simulate", "--openings", "nan"],
        "--openings: `nan` is not a whole number",
    ),
    (
        &["simulate", "--openings", "-1"],
        "--openings: `-1` is not a whole number",
    ),
    (
        &["simulate", "--openings", "0"],
        "--openings: 0 orifice openings is not in Table 2",
    ),
    (
        &["simulate", "--openings", "1e308"],
        "--openings: `1e308` is not a whole number",
    ),
    (
        &["simulate", "--c1", "nan"],
        "--c1: `nan` is not a finite number",
    ),
    (
        &["simulate", "--c1", "-1"],
        "--c1: must not be negative, got -1",
    ),
    (
        &["simulate", "--c1", "1e308"],
        "--c1: 1e308 is outside [0, 1e6] N.s/m",
    ),
    (
        &["simulate", "--c1", "-inf"],
        "--c1: `-inf` is not a finite number",
    ),
    (
        &["simulate", "--c1-schedule", "0:nan"],
        "--c1-schedule: coefficient: `nan`",
    ),
    (
        &["simulate", "--c1-schedule", "inf:1"],
        "--c1-schedule: time: `inf`",
    ),
    (
        &["simulate", "--c1-schedule", "0:-1"],
        "--c1-schedule: coefficient: must not be negative",
    ),
    (
        &["simulate", "--c1-schedule", "1e308:1"],
        "--c1-schedule: time: 1e308 is outside",
    ),
    // simulate: the controller's numbers.
    (
        &["simulate", "--controller", "skyhook", "--c-sky", "nan"],
        "--c-sky: must be a finite number",
    ),
    (
        &["simulate", "--controller", "skyhook", "--c-sky", "-1"],
        "--c-sky: must not be negative",
    ),
    (
        &["simulate", "--controller", "skyhook", "--c-sky", "1e308"],
        "--c-sky: 1e308 is outside",
    ),
    (
        &["simulate", "--controller", "groundhook", "--c-gnd", "inf"],
        "--c-gnd: must be a finite number",
    ),
    (
        &["simulate", "--controller", "hybrid", "--gain", "-inf"],
        "--gain: must be a finite number",
    ),
    (
        &["simulate", "--controller", "hybrid", "--alpha", "nan"],
        "--alpha: must be in [0, 1]",
    ),
    (
        &["simulate", "--controller", "hybrid", "--alpha", "-1"],
        "--alpha: must be in [0, 1]",
    ),
    (
        &["simulate", "--controller", "skyhook", "--c1-min", "1e308"],
        "--c1-min: 1e308 is outside",
    ),
    (
        &["simulate", "--controller", "skyhook", "--c1-max", "-1"],
        "--c1-max: must not be negative",
    ),
    (
        &["simulate", "--controller", "skyhook", "--rate-limit", "0"],
        "--rate-limit: must be positive",
    ),
    (
        &["simulate", "--controller", "skyhook", "--rate-limit", "nan"],
        "--rate-limit: must be positive",
    ),
    // simulate: the road's numbers and files.
    (
        &["simulate", "--road", "step:nan"],
        "--road: step amplitude: `nan`",
    ),
    (
        &["simulate", "--road", "step:1e308"],
        "--road: step amplitude: 1e308 is outside",
    ),
    (
        &["simulate", "--road", "sine:0"],
        "--road: sine frequency: must be positive",
    ),
    (
        &["simulate", "--road", "sine:inf"],
        "--road: sine frequency: `inf`",
    ),
    (
        &["simulate", "--road", "sine:2:-1e308"],
        "--road: sine amplitude: -1e308 is outside",
    ),
    (
        &["simulate", "--road", "chirp:nan"],
        "--road: chirp start frequency: `nan`",
    ),
    (
        &["simulate", "--road", "chirp:1:2:0"],
        "--road: chirp duration: must be positive",
    ),
    (
        &["simulate", "--road", "chirp:1:2:1e308"],
        "--road: chirp duration: 1e308 is outside (0, 1e9] s",
    ),
    (
        &["simulate", "--road", "bump:nan"],
        "--road: bump height: `nan`",
    ),
    (
        &["simulate", "--road", "bump:0.05:0"],
        "--road: bump length: must be positive",
    ),
    (
        &["simulate", "--road", "bump:0.05:1:-1"],
        "--road: bump speed: must be positive",
    ),
    (
        &["simulate", "--road", "iso:C@nan"],
        "--road: iso speed: `nan`",
    ),
    (
        &["simulate", "--road", "iso:C@1e308"],
        "--road: iso speed: 1e308 is outside",
    ),
    (
        &["simulate", "--road", "iso:C@20:-1"],
        "--road: iso seed `-1` is not a whole number",
    ),
    (
        &["simulate", "--road", "csv:/dev/zero"],
        "--road: road profile /dev/zero: not a regular file",
    ),
    (
        &["simulate", "--road", "csv:missing.csv"],
        "--road: road profile missing.csv:",
    ),
    (
        &["simulate", "--road", "csv:/"],
        "--road: road profile /: not a regular file",
    ),
    (
        &[
            "simulate",
            "--model",
            "full-car",
            "--road-right",
            "csv:/dev/zero",
        ],
        "--road-right: road profile /dev/zero",
    ),
    (
        &[
            "simulate",
            "--model",
            "full-car",
            "--road-right",
            "step:nan",
        ],
        "--road-right: step amplitude",
    ),
    (
        &["simulate", "--params", "/dev/zero"],
        "parameter file `/dev/zero`: not a regular file",
    ),
    (
        &["simulate", "--params", "missing.toml"],
        "parameter file `missing.toml`",
    ),
    (
        &["simulate", "--out", "no/such/folder/run.csv"],
        "--out no/such/folder/run.csv: folder no/such/folder does not exist",
    ),
    (&["simulate", "--out", "/"], "--out / is a folder"),
    (
        &["simulate", "--solver", "rk4", "--dt", "0.01"],
        "RK4 is unstable at dt = 0.01 s",
    ),
    // response.
    (
        &["response", "--c1", "nan"],
        "--c1: `nan` is not a finite number",
    ),
    (
        &["response", "--c1", "-1"],
        "--c1: must not be negative, got -1",
    ),
    (&["response", "--c1", "1e308"], "--c1: 1e308 is outside"),
    (
        &["response", "--openings", "nan"],
        "--openings: `nan` is not a whole number",
    ),
    (
        &["response", "--openings", "3"],
        "--openings: 3 orifice openings is not in Table 2",
    ),
    (
        &["response", "--freq", "nan"],
        "--freq: `nan` is not a finite number",
    ),
    (
        &["response", "--freq", "0"],
        "--freq: must be positive, got 0",
    ),
    (
        &["response", "--freq", "-1"],
        "--freq: must be positive, got -1",
    ),
    (
        &["response", "--freq", "1,inf"],
        "--freq: `inf` is not a finite number",
    ),
    (
        &["response", "--freq", "1e308"],
        "--freq: 1e308 is outside [1e-6, 10000] Hz",
    ),
    (
        &["response", "--params", "/dev/zero"],
        "parameter file `/dev/zero`",
    ),
    (
        &["response", "--params", "missing.toml"],
        "parameter file `missing.toml`",
    ),
    // study.
    (
        &["study", "--params", "/dev/zero", "--out", "out"],
        "parameter file `/dev/zero`",
    ),
    (
        &["study", "--params", "missing.toml", "--out", "out"],
        "parameter file `missing.toml`",
    ),
    (
        &["study", "--out", "/dev/zero"],
        "/dev/zero exists and is not a folder",
    ),
    // sweep: the run's length and step (both spellings).
    (
        &["sweep", "--t-end", "1e308"],
        "--t-end: 1e308 is outside (0, 1e9] s",
    ),
    (
        &["sweep", "--duration", "1e308"],
        "--duration: 1e308 is outside (0, 1e9] s",
    ),
    (
        &["sweep", "--t-end", "nan"],
        "--t-end: `nan` is not a finite number",
    ),
    (
        &["sweep", "--t-end", "-inf"],
        "--t-end: `-inf` is not a finite number",
    ),
    (
        &["sweep", "--t-end", "-1"],
        "--t-end: must be positive, got -1",
    ),
    (
        &["sweep", "--t-end", "0"],
        "--t-end: must be positive, got 0",
    ),
    (
        &["sweep", "--t-end", "1e6"],
        "--t-end: 1e6 s at dt = 0.001 s is 1.000e9 steps",
    ),
    (
        &["sweep", "--t-end", "1e6", "--dt", "1e-12"],
        "--dt: 1e-12 is outside [1e-7, 10] s",
    ),
    (
        &["sweep", "--dt", "nan"],
        "--dt: `nan` is not a finite number",
    ),
    (&["sweep", "--dt", "0"], "--dt: must be positive, got 0"),
    (&["sweep", "--dt", "-1"], "--dt: must be positive, got -1"),
    (
        &["sweep", "--dt", "1e308"],
        "--dt: 1e308 is outside [1e-7, 10] s",
    ),
    // sweep: the axes.
    (
        &["sweep", "--k2", "nan"],
        "--k2: `nan` is not a finite number",
    ),
    (
        &["sweep", "--k2", "-1"],
        "--k2: must not be negative, got -1",
    ),
    (
        &["sweep", "--k2", "1e308"],
        "--k2: 1e308 is outside [0, 1e8] N/m",
    ),
    (
        &["sweep", "--k2", "1..2:1e308"],
        "--k2: `1..2:1e308` is not a number or a range",
    ),
    (
        &["sweep", "--k2", "1..nan:3"],
        "--k2: `nan` is not a finite number in `1..nan:3`",
    ),
    (&["sweep", "--m3", "0"], "--m3: must be positive, got 0"),
    (
        &["sweep", "--m3", "-inf"],
        "--m3: `-inf` is not a finite number",
    ),
    (
        &["sweep", "--c1", "nan"],
        "--c1: `nan` is not a finite number",
    ),
    (
        &["sweep", "--c1", "-1"],
        "--c1: must not be negative, got -1",
    ),
    (
        &["sweep", "--c1", "1e308"],
        "--c1: 1e308 is outside [0, 1e6] N.s/m",
    ),
    (
        &["sweep", "--openings", "3"],
        "--openings: 3 orifice openings is not in Table 2",
    ),
    (
        &["sweep", "--openings", "-1"],
        "--openings: `-1` is not a whole number",
    ),
    (
        &["sweep", "--openings", "0..1e308"],
        "--openings: `1e308` is not a whole number",
    ),
    (
        &["sweep", "--damper-scale", "nan"],
        "--damper-scale: `nan` is not a finite number",
    ),
    (
        &["sweep", "--damper-scale", "-1"],
        "--damper-scale: must not be negative, got -1",
    ),
    (
        &["sweep", "--damper-scale", "1e308"],
        "case 0 (of 1): c1: must be a finite number",
    ),
    (
        &["sweep", "--speed", "nan"],
        "--speed: `nan` is not a finite number",
    ),
    (
        &["sweep", "--speed", "0"],
        "--speed: must be positive, got 0",
    ),
    (
        &["sweep", "--speeds", "1e308"],
        "--speeds: 1e308 is outside [0.001, 200] m/s",
    ),
    (
        &["sweep", "--seeds", "nan"],
        "--seeds: `nan` is not a whole number",
    ),
    (
        &["sweep", "--seeds", "-1"],
        "--seeds: `-1` is not a whole number",
    ),
    (
        &["sweep", "--seeds", "0..18446744073709551615"],
        "--seeds: more than 100000 values",
    ),
    (
        &["sweep", "--class", "Z"],
        "--class: ISO 8608 class `Z` is not one of A–H",
    ),
    (
        &["sweep", "--controller", "skyhook,skyhook"],
        "--controller: `skyhook` is given twice",
    ),
    (
        &["sweep", "--controller", "none,groundhook,none"],
        "--controller: `none` is given twice",
    ),
    (
        &["sweep", "--k2", "1..2:100000", "--m3", "1..2:100"],
        "the sweep has 10000000 cases",
    ),
    (
        &["sweep", "--t-end", "10000", "--seeds", "1..200"],
        "the sweep takes 2.000e9 steps in all",
    ),
    // sweep: files (the outputs checked before the runs).
    (
        &["sweep", "--params", "/dev/zero"],
        "parameter file `/dev/zero`",
    ),
    (
        &["sweep", "--params", "missing.toml"],
        "parameter file `missing.toml`",
    ),
    (
        &["sweep", "--t-end", "0.1", "--out", "no/such/s.csv"],
        "--out no/such/s.csv: folder no/such does not exist",
    ),
    (
        &[
            "sweep",
            "--t-end",
            "0.1",
            "--out",
            "s.csv",
            "--parquet",
            "no/such/s.parquet",
        ],
        "--parquet no/such/s.parquet: folder no/such does not exist",
    ),
    // An axis value twice: every case ran twice (exit 0) before this was refused.
    (
        &["sweep", "--t-end", "0.1", "--k2", "40000,4e4"],
        "--k2: `40000` is given twice (it would repeat the same runs)",
    ),
    (
        &["sweep", "--t-end", "0.1", "--seeds", "1..3,2"],
        "--seeds: `2` is given twice",
    ),
    (
        &["sweep", "--t-end", "0.1", "--classes", "A..C,b"],
        "--classes: `B` is given twice",
    ),
    (
        &["sweep", "--t-end", "0.1", "--openings", "2..6,4"],
        "--openings: `4 openings` is given twice",
    ),
    (
        &["sweep", "--t-end", "0.1", "--damper-scale", "1..1:3"],
        "--damper-scale: `1` is given twice",
    ),
    // One file for both: the Parquet write replaced the CSV (exit 0) before this was refused.
    (
        &[
            "sweep",
            "--t-end",
            "0.1",
            "--out",
            "same.csv",
            "--parquet",
            "./same.csv",
        ],
        "--parquet ./same.csv: the same file as --out same.csv",
    ),
    (
        &["sweep", "--t-end", "0.1", "--out", "/"],
        "--out / is a folder",
    ),
    // control-study: the run's length and step (both spellings).
    (
        &["control-study", "--dt", "nan"],
        "--dt: `nan` is not a finite number",
    ),
    (
        &["control-study", "--dt", "0"],
        "--dt: must be positive, got 0",
    ),
    (
        &["control-study", "--dt", "-1"],
        "--dt: must be positive, got -1",
    ),
    (
        &["control-study", "--dt", "1e308"],
        "--dt: 1e308 is outside [1e-7, 10] s",
    ),
    (
        &["control-study", "--duration", "nan"],
        "--duration: `nan` is not a finite number",
    ),
    (
        &["control-study", "--duration", "1e308"],
        "--duration: 1e308 is outside (0, 1e9] s",
    ),
    (
        &["control-study", "--t-end", "1e308"],
        "--t-end: 1e308 is outside (0, 1e9] s",
    ),
    (
        &["control-study", "--duration", "-1"],
        "--duration: must be positive, got -1",
    ),
    (
        &["control-study", "--duration", "0"],
        "--duration: must be positive, got 0",
    ),
    (
        &["control-study", "--duration", "-inf"],
        "--duration: `-inf` is not a finite number",
    ),
    (
        &["control-study", "--duration", "1e6", "--dt", "1e-12"],
        "--dt: 1e-12 is outside [1e-7, 10] s",
    ),
    (
        &["control-study", "--duration", "1e6"],
        "--duration: 1e6 s at dt = 0.001 s is 1.000e9 steps",
    ),
    // control-study: the grid and files.
    (
        &["control-study", "--speeds", "nan"],
        "--speeds: `nan` is not a finite number",
    ),
    (
        &["control-study", "--speed", "-1"],
        "--speed: must be positive, got -1",
    ),
    (
        &["control-study", "--speeds", "1e308"],
        "--speeds: 1e308 is outside [0.001, 200] m/s",
    ),
    (
        &["control-study", "--seeds", "0"],
        "--seeds: 0 seeds, needs 1 … 1000",
    ),
    (
        &["control-study", "--seeds", "-1"],
        "--seeds: `-1` is not a whole number",
    ),
    (
        &["control-study", "--seeds", "99999999999"],
        "--seeds: 99999999999 seeds, needs 1 … 1000",
    ),
    (
        &["control-study", "--classes", "Z"],
        "--classes: ISO 8608 class `Z` is not one of A–H",
    ),
    (
        &["control-study", "--params", "/dev/zero"],
        "parameter file `/dev/zero`",
    ),
    (
        &["control-study", "--params", "missing.toml"],
        "parameter file `missing.toml`",
    ),
    (
        &[
            "control-study",
            "--out",
            "/dev/zero",
            "--duration",
            "1",
            "--classes",
            "A",
            "--speeds",
            "10",
            "--seeds",
            "1",
        ],
        "/dev/zero exists and is not a folder",
    ),
];

#[test]
fn every_flag_refuses_absurd_values_with_one_line_and_no_file() {
    let started = Instant::now();
    let mut slowest = (0.0, "");
    for (args, needle) in REFUSED {
        let dir = tempfile::tempdir().unwrap();
        let t = Instant::now();
        let o = run_in(dir.path(), args);
        let took = t.elapsed().as_secs_f64();
        if took > slowest.0 {
            slowest = (took, needle);
        }
        assert_eq!(o.code, Some(1), "{args:?}: {}", o.stderr);
        let lines: Vec<&str> = o.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {}", o.stderr);
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{args:?}: `{}` lacks `{needle}`",
            lines[0]
        );
        assert!(
            files(dir.path()).is_empty(),
            "{args:?} left {:?}",
            files(dir.path())
        );
        assert!(
            !o.stdout.contains("NaN") && !o.stdout.contains("inf"),
            "{args:?} printed {}",
            o.stdout
        );
    }
    // Measured here (load ~10): 148 cases in 1.9-2.1 s, the slowest 0.03 s (151 with the three
    // memory refusals: 1.8 s).
    eprintln!(
        "{} refusals in {:.1} s, slowest {:.2} s ({})",
        REFUSED.len(),
        started.elapsed().as_secs_f64(),
        slowest.0,
        slowest.1
    );
}

/// The edge values inside the domain run: `--dt 1/60` (a fraction), c1 = 0, a damper scale 0,
/// a fractional speed, `--controller none` beside a law.
#[test]
fn edge_values_inside_the_domain_run() {
    for (args, output) in [
        (
            &[
                "simulate", "--dt", "1/60", "--t-end", "1", "--out", "run.csv",
            ][..],
            Some(("run.csv", 62)),
        ),
        (
            &[
                "simulate", "--c1", "0", "--t-end", "0.01", "--out", "run.csv",
            ][..],
            Some(("run.csv", 12)),
        ),
        (
            &[
                "simulate", "--model", "full-car", "--speed", "1/60", "--t-end", "0.1", "--out",
                "run.csv",
            ][..],
            Some(("run.csv", 102)),
        ),
        (&["response", "--freq", "1/60"][..], None),
        (
            &["sweep", "--dt", "1/60", "--t-end", "1", "--out", "s.csv"][..],
            Some(("s.csv", 2)),
        ),
        (
            &[
                "sweep",
                "--damper-scale",
                "0",
                "--t-end",
                "0.1",
                "--out",
                "s.csv",
            ][..],
            Some(("s.csv", 2)),
        ),
        (
            &[
                "sweep",
                "--controller",
                "none,skyhook",
                "--t-end",
                "0.1",
                "--out",
                "s.csv",
            ][..],
            Some(("s.csv", 3)),
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let o = run_in(dir.path(), args);
        assert_eq!(o.code, Some(0), "{args:?}: {}", o.stderr);
        if let Some((name, lines)) = output {
            let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
            assert_eq!(text.lines().count(), lines, "{args:?}");
            assert!(!text.contains("NaN") && !text.contains("inf"), "{args:?}");
            assert_eq!(files(dir.path()), vec![name.to_string()], "{args:?}");
        } else {
            assert!(files(dir.path()).is_empty(), "{args:?}");
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let o = run_in(
        dir.path(),
        &[
            "control-study",
            "--dt",
            "1/60",
            "--duration",
            "1",
            "--classes",
            "A",
            "--speeds",
            "10",
            "--seeds",
            "1",
            "--out",
            "cs",
        ],
    );
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    for f in ["runs.csv", "aggregate.csv", "pareto_10mps.svg", "report.md"] {
        assert!(dir.path().join("cs").join(f).exists(), "{f}");
    }
}

/// An `--out` that is not a regular file (a pipe here; `/dev/null` or `/dev/full` alike) is
/// written in place, not replaced by a renamed file (as root, the rename replaced the device:
/// measured with `--out /dev/full`, which then became a 27 kB file and the run exited 0); a
/// write that fails (the reader gone: a broken pipe) is one error line and exit code 1.
#[test]
fn a_pipe_as_out_is_written_in_place_and_a_failed_write_is_refused() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("fifo");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    // A reader that takes everything: the whole CSV arrives through the pipe.
    let path = fifo.clone();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        std::fs::File::open(path)
            .unwrap()
            .read_to_string(&mut text)
            .unwrap();
        text
    });
    let o = run_in(dir.path(), &["simulate", "--t-end", "0.1", "--out", "fifo"]);
    assert_eq!(o.code, Some(0), "{}", o.stderr);
    assert_eq!(reader.join().unwrap().lines().count(), 102);
    // A reader that leaves after one byte: the 5 s run's ~1 MB cannot fit the pipe's buffer.
    let path = fifo.clone();
    let reader = std::thread::spawn(move || {
        let mut b = [0u8; 1];
        std::fs::File::open(path)
            .unwrap()
            .read_exact(&mut b)
            .unwrap();
    });
    let o = run_in(dir.path(), &["simulate", "--out", "fifo"]);
    reader.join().unwrap();
    assert_eq!(o.code, Some(1), "{}", o.stderr);
    let lines: Vec<&str> = o.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{}", o.stderr);
    assert!(lines[0].starts_with("error: writing CSV: "), "{}", lines[0]);
    // Still a pipe, and nothing else appeared beside it.
    let kind = std::fs::metadata(&fifo).unwrap().file_type();
    assert!(!kind.is_file() && !kind.is_dir());
    assert_eq!(files(dir.path()), vec!["fifo".to_string()]);
}

/// A named pipe given as a road profile is refused at once: opening it would block until a
/// writer came (it hung at the 30 s deadline of a review before the check moved ahead of the
/// open), for the left track and the full car's right track alike.
#[test]
fn a_pipe_as_road_profile_is_refused_without_opening_it() {
    let dir = tempfile::tempdir().unwrap();
    assert!(Command::new("mkfifo")
        .arg(dir.path().join("road.csv"))
        .status()
        .unwrap()
        .success());
    for args in [
        &["simulate", "--road", "csv:road.csv"][..],
        &[
            "simulate",
            "--model",
            "full-car",
            "--road-right",
            "csv:road.csv",
        ][..],
    ] {
        let o = run_in(dir.path(), args);
        assert_eq!(o.code, Some(1), "{args:?}: {}", o.stderr);
        assert!(
            o.stderr
                .contains("road profile road.csv: not a regular file")
                && o.stderr.lines().count() == 1,
            "{args:?}: {}",
            o.stderr
        );
        assert_eq!(files(dir.path()), vec!["road.csv".to_string()]);
    }
}
