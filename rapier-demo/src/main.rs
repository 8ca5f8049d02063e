//! `rapier-demo`: a full rigid-body car on four changing-stiffness shocks, against the quarter
//! car and rapier's ray-cast vehicle. See `--help`.

use clap::Parser;
use rapier_demo::car::{CarParams, Corner};
use rapier_demo::experiment::Experiment;
use rapier_demo::scenario::{DamperSetting, ScenarioKind, ScenarioSpec};
use rapier_demo::shock_car::{Backend, ShockCarOptions};
use std::path::PathBuf;
use suspension::domain::Quantity;
use suspension::road::IsoClass;

/// Backend choice on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum BackendArg {
    /// The core's shock element, in process.
    Native,
    /// The ChangingStiffnessShock FMU (FMI 2.0 Co-Simulation).
    Fmu,
}

/// Drive the rapier car on four changing-stiffness shocks over a scenario's road; write
/// per-corner CSVs, metrics.json, one SVG per corner against the standalone quarter car, and
/// trajectory.json for the 3D replay.
#[derive(Parser, Debug)]
#[command(name = "rapier-demo", version, allow_negative_numbers = true)]
struct Args {
    /// The road.
    #[arg(long, value_enum)]
    scenario: ScenarioKind,
    /// Where the shock's equations are computed.
    #[arg(long, value_enum, default_value = "native")]
    backend: BackendArg,
    /// FMU for --backend fmu [default: $SUSPENSION_SHOCK_FMU, else fmu/ChangingStiffnessShock.fmu
    /// beside the executable's folder (cargo's target/fmu/), else ./target/fmu/].
    #[arg(long)]
    fmu: Option<PathBuf>,
    /// Vehicle speed [m/s] (default: 20 for iso, 10 otherwise).
    #[arg(long, allow_hyphen_values = true, value_parser = speed)]
    speed: Option<f64>,
    /// Rigid-body step [s], a number or a fraction like `1/60` (rapier's default).
    #[arg(long, allow_hyphen_values = true, default_value = "0.001", value_parser = step)]
    dt: f64,
    /// Simulated time [s] (default per scenario: 3 to 10 s; at most 10⁷ steps).
    #[arg(long, allow_hyphen_values = true, value_parser = time)]
    duration: Option<f64>,
    /// Table 2 setting: number of orifice openings (2, 4, 6, 8, 10).
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["c1", "c1_schedule"], value_parser = openings)]
    openings: Option<u32>,
    /// Damper coefficient c1 [N·s/m] (default: 2 openings, 2239.2128).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "c1_schedule", value_parser = damping)]
    c1: Option<f64>,
    /// Semi-active schedule `time:c1,time:c1,…` [s:N·s/m], e.g. `0:2239.2128,1.0:330`.
    #[arg(long, allow_hyphen_values = true)]
    c1_schedule: Option<String>,
    /// Sine frequency [Hz] (sine scenario).
    #[arg(long, allow_hyphen_values = true, default_value = "1", value_parser = frequency)]
    frequency: f64,
    /// Bump height [m] (bump scenarios).
    #[arg(long, allow_hyphen_values = true, default_value = "0.05", value_parser = bump_height)]
    bump_height: f64,
    /// Step height [m] (step scenario; the paper's 0.01 m).
    #[arg(long, allow_hyphen_values = true, default_value = "0.01", value_parser = step_height)]
    step_height: f64,
    /// ISO 8608 class A–H (iso scenario).
    #[arg(long, default_value = "C")]
    iso_class: String,
    /// Random seed of the ISO road's left track (right: seed + 1).
    #[arg(long, allow_hyphen_values = true, default_value = "1", value_parser = seed)]
    seed: u64,
    /// CSV road (columns `time`, `x`) for the left track (csv scenario).
    #[arg(long)]
    road_csv: Option<PathBuf>,
    /// CSV road for the right track (csv scenario; default: the left one).
    #[arg(long)]
    road_csv_right: Option<PathBuf>,
    /// Share of the sprung mass on the front axle (0.5: the decoupled car).
    #[arg(long, allow_hyphen_values = true, default_value = "0.5", value_parser = front_fraction)]
    front_fraction: f64,
    /// Dynamic index in pitch, I_pitch / (M·a·b) (1: the decoupled car).
    #[arg(long, allow_hyphen_values = true, default_value = "1", value_parser = suspension::domain::parse_number)]
    pitch_index: f64,
    /// Dynamic index in roll, I_roll / (M·(T/2)²) (1: the decoupled car).
    #[arg(long, allow_hyphen_values = true, default_value = "1", value_parser = suspension::domain::parse_number)]
    roll_index: f64,
    /// Skip the ray-cast baseline.
    #[arg(long)]
    no_raycast: bool,
    /// Output folder [default: target/rapier-demo/SCENARIO].
    #[arg(long)]
    out: Option<PathBuf>,
}

// Every number is parsed and checked against the core's input domain before any work (one
// line of error, exit code 1).
fn speed(s: &str) -> Result<f64, String> {
    Quantity::Speed.parse("--speed", s)
}
fn step(s: &str) -> Result<f64, String> {
    Quantity::Step.parse("--dt", s)
}
fn time(s: &str) -> Result<f64, String> {
    Quantity::Duration.parse("--duration", s)
}
fn damping(s: &str) -> Result<f64, String> {
    Quantity::Damping.parse("--c1", s)
}
fn frequency(s: &str) -> Result<f64, String> {
    Quantity::Frequency.parse("--frequency", s)
}
fn bump_height(s: &str) -> Result<f64, String> {
    Quantity::Displacement.parse("--bump-height", s)
}
fn step_height(s: &str) -> Result<f64, String> {
    Quantity::Displacement.parse("--step-height", s)
}
fn openings(s: &str) -> Result<u32, String> {
    let n = s.trim().parse::<u32>().map_err(|_| {
        format!("--openings: `{s}` is not a whole number (Table 2: 2, 4, 6, 8, 10)")
    })?;
    suspension::c1_for_openings(n).map_err(|e| format!("--openings: {e}"))?;
    Ok(n)
}
fn front_fraction(s: &str) -> Result<f64, String> {
    let v = suspension::domain::parse_number(s).map_err(|e| format!("--front-fraction: {e}"))?;
    if v > 0.0 && v < 1.0 {
        Ok(v)
    } else {
        Err(format!(
            "--front-fraction: must lie in (0, 1), got {}",
            suspension::domain::short(v)
        ))
    }
}
fn seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse::<u64>()
        .map_err(|_| format!("--seed: `{s}` is not a whole number ≥ 0"))
}

fn damper(args: &Args) -> Result<DamperSetting, Box<dyn std::error::Error>> {
    Ok(if let Some(n) = args.openings {
        DamperSetting::Constant(suspension::c1_for_openings(n)?)
    } else if let Some(c) = args.c1 {
        DamperSetting::Constant(c)
    } else if let Some(s) = &args.c1_schedule {
        DamperSetting::parse_schedule(s)
            .map_err(|e| suspension::domain::flag_error("--c1-schedule", &e.to_string()))?
    } else {
        DamperSetting::Constant(suspension::c1_for_openings(2)?)
    })
}

fn main() -> std::process::ExitCode {
    let args = match Args::try_parse() {
        Ok(args) => args,
        Err(e) if !e.use_stderr() => e.exit(),
        Err(e) => {
            eprintln!(
                "rapier-demo: {}",
                suspension::domain::cli_error_line(&e.to_string())
            );
            return std::process::ExitCode::FAILURE;
        }
    };
    match run(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("rapier-demo: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let mut spec = ScenarioSpec::new(args.scenario);
    if let Some(v) = args.speed {
        spec.speed = v;
    }
    if let Some(d) = args.duration {
        spec.duration = d;
    }
    // The run's length against its step (positive, at most 10⁷ steps) before any work.
    suspension::domain::check_run(spec.duration, args.dt).map_err(|e| match e {
        suspension::ParamError::Invalid { field, reason } => {
            let flag = if field == "dt" { "--dt" } else { "--duration" };
            format!("{flag}: {reason}")
        }
        other => other.to_string(),
    })?;
    spec.frequency = args.frequency;
    spec.bump_height = args.bump_height;
    spec.step_height = args.step_height;
    spec.iso_class = IsoClass::from_letter(&args.iso_class)
        .ok_or_else(|| format!("--iso-class must be one of A–H, got {}", args.iso_class))?;
    spec.seed = args.seed;
    spec.road_csv = args.road_csv.clone();
    spec.road_csv_right = args.road_csv_right.clone();
    let backend = match args.backend {
        BackendArg::Native => Backend::Native,
        BackendArg::Fmu => Backend::Fmu(match &args.fmu {
            Some(p) => p.clone(),
            None => Backend::find_fmu()?,
        }),
    };
    let car = CarParams {
        front_fraction: args.front_fraction,
        pitch_index: args.pitch_index,
        roll_index: args.roll_index,
        ..CarParams::decoupled()
    };
    // The chassis inertias the dynamic indices give, refused under the index's flag.
    car.check_inertias()
        .map_err(|(field, reason)| format!("--{}: {reason}", field.replace('_', "-")))?;
    car.validate()?;
    let exp = Experiment {
        scenario: spec,
        car,
        damper: damper(&args)?,
        backend,
        dt: args.dt,
        raycast: !args.no_raycast,
        pgs_iterations: ShockCarOptions::default().pgs_iterations,
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("target/rapier-demo").join(args.scenario.name()));
    // The output folder is checked before the run: a file or device there is refused now,
    // not after the work.
    if out.exists() && !out.is_dir() {
        return Err(format!("--out {} exists and is not a folder", out.display()).into());
    }
    let outcome = exp.run()?;
    outcome.write(&out, &exp.car)?;
    print_summary(&outcome, &out).or_else(|e| {
        // A closed pipe (`| head`) ends the summary quietly; the files are written.
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            Ok(())
        } else {
            Err(e)
        }
    })?;
    Ok(())
}

/// The run's summary on stdout: a header, one line per corner, the chassis and the ray-cast car.
fn print_summary(
    outcome: &rapier_demo::experiment::Outcome,
    out: &std::path::Path,
) -> std::io::Result<()> {
    use std::io::Write;
    let mut w = std::io::stdout().lock();
    let m = &outcome.metrics;
    writeln!(
        w,
        "{} — {}; {}; dt = {} s",
        m.scenario, m.road, m.damper, m.dt
    )?;
    writeln!(
        w,
        "{:<6} {:>10} {:>10} {:>10} {:>10} {:>9}",
        "corner", "Wk [m/s²]", "travel pk", "tyre/stat", "off road", "z err %"
    )?;
    for c in Corner::ALL {
        let k = &m.shock_car.corners[c.name()];
        writeln!(
            w,
            "{:<6} {:>10.4} {:>10.4} {:>10.3} {:>9.3}s {:>9}",
            c.name(),
            k.ride.wk_rms,
            k.ride.travel_peak,
            k.ride.tire_load_ratio,
            k.time_off_road,
            k.z_error_vs_quarter_car_percent
                .filter(|e| e.is_finite())
                .map_or("—".to_string(), |e| format!("{e:.3}"))
        )?;
    }
    let ch = &m.shock_car.chassis;
    writeln!(
        w,
        "chassis: Wk at CG {:.4} m/s², pitch pk {:.3}°, roll pk {:.3}°; {:.1} µs/step, {:.1}× real time",
        ch.wk_rms_cg, ch.pitch_peak_deg, ch.roll_peak_deg, m.shock_car.step_cost_us,
        m.shock_car.real_time_factor
    )?;
    if let Some(r) = &m.raycast_car {
        writeln!(
            w,
            "ray-cast car: Wk at CG {:.4} m/s², pitch pk {:.3}°, roll pk {:.3}°; {:.1} µs/step",
            r.chassis.wk_rms_cg, r.chassis.pitch_peak_deg, r.chassis.roll_peak_deg, r.step_cost_us
        )?;
    }
    writeln!(w, "wrote {}", out.display())?;
    w.flush()
}
