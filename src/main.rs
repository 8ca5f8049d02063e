//! `suspension`: the paper's study (no arguments) and single runs to CSV.

use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use suspension::control::{ControllerSpec, LawKind};
use suspension::domain::{short, Quantity};
use suspension::frequency::frequency_response;
use suspension::full_car::{simulate_full_car, FullCarDamper};
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::road::{Bump, Chirp, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step};
use suspension::study::{run_study_with, StudyOptions};
use suspension::{
    c1_for_openings, simulate, ChangingStiffnessModel, DamperControl, ParameterFile, ParameterSet,
    PassiveModel, QuarterCarModel, RunOptions, SemiActive, SolverKind, Trajectory, OUTPUT_NAMES,
};

/// Changing-stiffness shock absorber: quarter-car models, exact solver and the paper's study.
///
/// Without a subcommand, runs the paper's study and writes tables, CSVs, SVG figures and a
/// report under `out/`.
#[derive(Parser)]
#[command(version, about, long_about = None, allow_negative_numbers = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Reproduce the paper's study (the default): CS at every Table 2 setting and the passive
    /// car, step and sine roads, frequency response, ISO road; writes under --out.
    Study {
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Parameter file (.toml or .json); missing fields take Table 1 values.
        #[arg(long)]
        params: Option<PathBuf>,
        /// Also write every run's full time series under OUT/csv/ (~400 MB).
        #[arg(long)]
        csv: bool,
    },
    /// Simulate one run and write it to CSV (`time`, then z, z_dot, z_ddot, y, y_dot, z1,
    /// z1_dot, travel, damper_force, spring1_force, spring2_force, tire_force; the full car:
    /// `time, heave, pitch, roll`, then those per corner prefixed fl_, fr_, rl_, rr_).
    Simulate(SimulateArgs),
    /// The control study: every fixed Table 2 setting, the passive car and every controller on
    /// ISO 8608 roads (classes × speeds × seeds, slack tyre); writes runs.csv, aggregate.csv,
    /// pareto_<speed>mps.svg and report.md under --out.
    ControlStudy(ControlStudyArgs),
    /// Print the analytic frequency response of every output (gain |output/x| and phase in
    /// degrees) at given frequencies, as CSV.
    #[command(allow_negative_numbers = true)]
    Response {
        /// Model.
        #[arg(long, value_enum, default_value_t = ModelKind::Cs)]
        model: ModelKind,
        /// Orifice openings (Table 2: 2, 4, 6, 8, 10); sets c1.
        #[arg(long, allow_hyphen_values = true, conflicts_with = "c1", value_parser = openings)]
        openings: Option<u32>,
        /// Damper coefficient c1 (c4 for passive) [N·s/m], 0 … 1e6.
        #[arg(long, allow_hyphen_values = true, value_parser = damping)]
        c1: Option<f64>,
        /// Comma-separated frequencies [Hz], 1e-6 … 1e4.
        #[arg(long, allow_hyphen_values = true, default_value = "0.5,1,2,5,10", value_delimiter = ',', value_parser = frequency)]
        freq: Vec<f64>,
        /// Parameter file (.toml or .json).
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// Run the CS car over a grid of parameters and ISO 8608 roads on all cores: one summary
    /// row per run (ride figures and the case's parameters) to CSV, and to Parquet.
    ///
    /// Every axis takes a comma-separated list; numbers also as ranges `A..B:N` (N evenly
    /// spaced values, both ends included), whole numbers and classes as `A..B`. The grid is
    /// the cartesian product, k2 varying slowest and the seed fastest.
    #[command(long_about = sweep_long_about())]
    Sweep(SweepArgs),
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct SweepArgs {
    /// Central spring k2 values [N/m] (default: the parameter file's).
    #[arg(long, allow_hyphen_values = true)]
    k2: Option<String>,
    /// Inner mass m3 values [kg] (default: the parameter file's).
    #[arg(long, allow_hyphen_values = true)]
    m3: Option<String>,
    /// Orifice openings (Table 2: 2, 4, 6, 8, 10), e.g. `2,6,10` (default: the file's c1).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "c1")]
    openings: Option<String>,
    /// Damper coefficients c1 [N·s/m], e.g. `330..2239.2128:5`.
    #[arg(long, allow_hyphen_values = true)]
    c1: Option<String>,
    /// Factors on the damper's force, ≥ 0: on c1, or with a damper table in --params on the
    /// table's forces (the nonlinear car; give --tire bonded).
    #[arg(long, allow_hyphen_values = true, default_value = "1")]
    damper_scale: String,
    /// Controllers of c1, an axis: `none` (c1 fixed) or law names (`skyhook-on-off`,
    /// `skyhook`, `groundhook`, `hybrid`, `add`) at the --controller flags' defaults, e.g.
    /// `none,skyhook,groundhook`; with a controller the damper setting does not act (the
    /// controller sets c1 from t = 0), so each controller runs once per (k2, m3, class, speed,
    /// seed), at the first setting with scale 1, its `openings`, `c1` and `damper_scale` cells
    /// empty. The column `controller` names the controller of each row.
    #[arg(long)]
    controller: Option<String>,
    // Vehicle speeds [m/s] (`--speeds` as in control-study).
    #[arg(long, allow_hyphen_values = true, visible_alias = "speeds", default_value = "20", help = in_range("Vehicle speeds [m/s], e.g. `10,20` or `10..30:3`", Quantity::Speed, ""))]
    speed: String,
    /// ISO 8608 classes, e.g. `A,B` or `A..D` (`--classes` as in control-study).
    #[arg(long, visible_alias = "classes", default_value = "C")]
    class: String,
    /// Road seeds, each a seed: `3` is seed 3, `1..4` seeds 1 to 4, `1,5` seeds 1 and 5 (as a
    /// list in control-study's --seeds).
    #[arg(long, allow_hyphen_values = true, default_value = "1")]
    seeds: String,
    /// Length of every run [s] (`--duration` as in control-study).
    #[arg(
        long,
        allow_hyphen_values = true,
        visible_alias = "duration",
        default_value = "20"
    )]
    t_end: String,
    /// Step of every run [s].
    #[arg(long, allow_hyphen_values = true, default_value = "0.001", value_parser = step)]
    dt: f64,
    /// Tyre contact: `slack` (the wheel may lift off: the airborne share) or `bonded`.
    #[arg(long, value_enum, default_value_t = TireArg::Slack)]
    tire: TireArg,
    /// Parameter file (.toml or .json) for the other parameters (m1, m2, k1, k3, c2).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Output CSV (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also write the rows as Parquet (the same columns).
    #[arg(long)]
    parquet: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelKind {
    /// The paper's changing-stiffness 3-DOF quarter car.
    Cs,
    /// The passive 2-DOF comparison car.
    Passive,
    /// The linear full car (heave, pitch, roll, four CS corners) on two tracks: `--road` is the
    /// left track, `--road-right` the right one, the rear wheels a wheelbase later at `--speed`.
    FullCar,
}

#[derive(Clone, Copy, ValueEnum)]
enum SolverArg {
    /// Matrix-exponential discretisation, first-order hold on the road (default).
    Exact,
    /// Matrix exponential with a cubic Hermite hold through x and ẋ (O(dt⁴) on smooth roads).
    ExactCubic,
    /// Classic fourth-order Runge–Kutta (explicit; needs a small step).
    Rk4,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum TireArg {
    /// Linear tyre, always in contact.
    Bonded,
    /// No pull: the wheel leaves the road.
    Slack,
}

/// `simulate`'s semi-active controller and its parameters.
#[derive(clap::Args)]
struct ControllerArgs {
    // Semi-active controller of the damper coefficient: a law's name (LawKind's, the core's
    // one table of names), listed with their summaries by `controller_help`.
    #[arg(long, value_parser = law_kind, conflicts_with_all = ["c1", "openings", "c1_schedule"], help = controller_help())]
    controller: Option<LawKind>,
    // The controller's numbers are parsed as numbers only (any sign, inf and NaN reach the
    // core): `ControllerSpec::build` checks each once, and the error names the flag.
    // Skyhook's sky damping c_sky [N·s/m] (--controller skyhook).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = gain_help("Skyhook's sky damping c_sky", "skyhook"))]
    c_sky: Option<f64>,
    // Groundhook's ground damping c_gnd [N·s/m] (--controller groundhook).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = gain_help("Groundhook's ground damping c_gnd", "groundhook"))]
    c_gnd: Option<f64>,
    // Hybrid's gain G [N·s/m] (--controller hybrid).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = gain_help("Hybrid's gain G", "hybrid"))]
    gain: Option<f64>,
    // Hybrid's blend α, 0 (groundhook) … 1 (skyhook) (--controller hybrid).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = format!(
        "Hybrid's blend α, 0 (groundhook) … 1 (skyhook) (--controller hybrid; default {})",
        short(suspension::control::DEFAULT_HYBRID_ALPHA)))]
    alpha: Option<f64>,
    // The controller's lower bound [N·s/m] (default: Table 2's smallest c1).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = in_range("The controller's lower bound [N·s/m]", Quantity::Damping, &format!(
        " (default: Table 2's smallest c1, {})", short(suspension::control::C1_MIN))))]
    c1_min: Option<f64>,
    // The controller's upper bound [N·s/m] (default: Table 2's largest c1).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = in_range("The controller's upper bound [N·s/m]", Quantity::Damping, &format!(
        " (default: Table 2's largest c1, {})", short(suspension::control::C1_MAX))))]
    c1_max: Option<f64>,
    // The controller's rate limit [N·s/m per s] (default: none).
    #[arg(long, value_parser = any_number, allow_hyphen_values = true, help = format!(
        "The controller's rate limit [N·s/m per s], 0 < r ≤ {} (default: none)",
        short(suspension::control::MAX_RATE_LIMIT)))]
    rate_limit: Option<f64>,
}

/// `--controller`'s help: what it does, then every law's name and summary from the core's
/// [`LawKind`] (the one table of names).
fn controller_help() -> String {
    let laws: Vec<String> = LawKind::ALL
        .iter()
        .map(|k| format!("`{}`: {}", k.name(), k.summary()))
        .collect();
    format!(
        "Semi-active controller of the damper coefficient (quarter cars; see README \
         \"Semi-active control\"). v is the damper's rate of extension (ż1 − ẏ in the CS car, \
         ż − ẏ passive). The CSV gains a last column `c1`, the coefficient in force over the \
         step ending at each row. Laws: {}",
        laws.join("; ")
    )
}

/// A law's name as the core's [`LawKind`] parses it (its `FromStr`, the one table of names).
fn law_kind(s: &str) -> Result<LawKind, String> {
    s.parse::<LawKind>().map_err(|e| match e {
        suspension::ParamError::Invalid { reason, .. } => reason,
        other => other.to_string(),
    })
}

/// A number as text (a decimal or a fraction like `1/60`), any sign, inf or NaN: the range is
/// the core's to check (one check, one message style).
fn any_number(s: &str) -> Result<f64, String> {
    let parse = |t: &str| t.trim().parse::<f64>();
    match s.split_once('/') {
        Some((n, d)) => match (parse(n), parse(d)) {
            (Ok(n), Ok(d)) => Ok(n / d),
            _ => Err(format!("`{s}` is not a number or a fraction")),
        },
        None => parse(s).map_err(|_| format!("`{s}` is not a number")),
    }
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct SimulateArgs {
    /// Model.
    #[arg(long, value_enum, default_value_t = ModelKind::Cs)]
    model: ModelKind,
    /// Orifice openings (Table 2: 2, 4, 6, 8, 10); sets c1 of the CS model (all four corners
    /// of the full car).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "c1", value_parser = openings)]
    openings: Option<u32>,
    /// Damper coefficient [N·s/m]: c1 for cs, c4 for passive (default: the parameter file's),
    /// 0 … 1e6.
    #[arg(long, allow_hyphen_values = true, value_parser = damping)]
    c1: Option<f64>,
    /// Damper schedule, `T:C,T:C,...` (from time T [s] use coefficient C [N·s/m]; before the
    /// first T the first C applies). Quarter cars only.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["c1", "openings"])]
    c1_schedule: Option<String>,
    /// Road: `step[:AMP]`, `sine:F[:AMP]`, `chirp[:F0:F1[:T[:AMP]]]`,
    /// `bump[:HEIGHT:LENGTH[:SPEED]]`, `iso:CLASS@SPEED[:SEED]` (class A–H, m/s), or `csv:FILE`
    /// (columns `time`, `x`; linear between samples). Amplitudes default to 0.01 m.
    #[arg(long, default_value = "step")]
    road: String,
    /// End time [s]; at most 1e7 steps per run.
    #[arg(long, allow_hyphen_values = true, default_value = "5", value_parser = duration)]
    t_end: f64,
    /// Time step [s] (also the output interval), 1e-7 … 10, a number or a fraction like `1/60`.
    #[arg(long, allow_hyphen_values = true, default_value = "0.001", value_parser = step)]
    dt: f64,
    /// Solver.
    #[arg(long, value_enum, default_value_t = SolverArg::Exact)]
    solver: SolverArg,
    /// Tyre contact: `bonded` (the paper's linear tyre, which pulls when the wheel would lift)
    /// or `slack` (goes slack instead; the wheel flies). Slack runs use the exact solver.
    #[arg(long, value_enum, default_value_t = TireArg::Bonded)]
    tire: TireArg,
    /// Right track of the full car (same syntax as --road; default: the --road profile).
    #[arg(long)]
    road_right: Option<String>,
    /// Vehicle speed of the full car [m/s] (sets the rear wheels' delay, wheelbase/speed).
    #[arg(long, allow_hyphen_values = true, default_value = "20", value_parser = speed)]
    speed: f64,
    /// Parameter file (.toml or .json); missing fields take Table 1 values.
    #[arg(long)]
    params: Option<PathBuf>,
    /// Output CSV (default: standard output).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    control: Box<ControllerArgs>,
}

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
struct ControlStudyArgs {
    /// Output folder.
    #[arg(long, default_value = "out/control-study")]
    out: PathBuf,
    /// Parameter file (.toml or .json); missing fields take Table 1 values.
    #[arg(long)]
    params: Option<PathBuf>,
    /// ISO 8608 classes (A–H), e.g. `A,B` or `A..D` (`--class` as in sweep).
    #[arg(long, visible_alias = "class", default_value = "A,B,C,D")]
    classes: String,
    // Vehicle speeds [m/s] (`--speed` as in sweep).
    #[arg(long, allow_hyphen_values = true, visible_alias = "speed", default_value = "10,20,30", help = in_range("Vehicle speeds [m/s], e.g. `10,20,30` or `10..30:3` (`--speed` as in sweep)", Quantity::Speed, ""))]
    speeds: String,
    /// Road seeds per class and speed: a count N is seeds 1 … N (`3`: seeds 1, 2, 3); a list
    /// (with `..` or `,`) is those seeds, as in sweep's --seeds (`1..3,7`: seeds 1, 2, 3, 7;
    /// `5,` … is refused: no empty item).
    #[arg(long, allow_hyphen_values = true, default_value = "3")]
    seeds: String,
    /// Length of each run [s] (default: see the README's "Control study"; `--t-end` as in
    /// sweep).
    #[arg(long, allow_hyphen_values = true, visible_alias = "t-end", default_value_t = suspension::control_study::ControlStudyOptions::DEFAULT_DURATION.to_string())]
    duration: String,
    /// Time step [s] (also the sample interval of the metrics).
    #[arg(long, allow_hyphen_values = true, default_value = "0.001", value_parser = step)]
    dt: f64,
}

fn run_control_study(args: &ControlStudyArgs) -> Result<(), String> {
    use suspension::control_study::{run_control_study, ControlStudyOptions};
    use suspension::sweep::{parse_classes, parse_values};
    // The flags with two spellings, named in errors as typed.
    let classes = typed(&["--classes", "--class"]);
    let speeds = typed(&["--speeds", "--speed"]);
    let duration = typed(&["--duration", "--t-end"]);
    let options = ControlStudyOptions {
        classes: parse_classes(classes, &args.classes)?,
        speeds: parse_values(speeds, &args.speeds, Quantity::Speed)?,
        seeds: ControlStudyOptions::parse_seeds("--seeds", &args.seeds)?,
        duration: seconds(&args.duration).map_err(|e| format!("{duration}: {e}"))?,
        dt: args.dt,
    };
    let params = load_params(args.params.as_deref())?;
    out_folder(&args.out)?;
    let started = std::time::Instant::now();
    // The core names the flags by their first spelling.
    let as_typed = |e: String| {
        retag(
            &retag(&retag(&e, "--classes", classes), "--speeds", speeds),
            "--duration",
            duration,
        )
    };
    let r = run_control_study(&params, &options, &args.out).map_err(as_typed)?;
    println!("{}", suspension::control_study::report(&r));
    eprintln!(
        "wrote {} runs ({} candidates) in {:.1} s: runs.csv, aggregate.csv, {} Pareto figure(s) \
         and report.md under {}/",
        r.rows.len(),
        r.candidates.len(),
        started.elapsed().as_secs_f64(),
        options.speeds.len(),
        args.out.display()
    );
    Ok(())
}

/// The spelling of a flag the user typed: the last of `names` (its spellings, canonical
/// first) given on the command line as `NAME` or `NAME=…`; the first when none is.
fn typed(names: &[&'static str]) -> &'static str {
    let mut found = names[0];
    for a in std::env::args_os().skip(1) {
        let a = a.to_string_lossy();
        if a == "--" {
            break;
        }
        for n in names {
            if a == *n || a.strip_prefix(n).is_some_and(|r| r.starts_with('=')) {
                found = n;
            }
        }
    }
    found
}

/// `msg` with a leading `flag` (followed by `:` or a space) spelt `as_typed`.
fn retag(msg: &str, flag: &str, as_typed: &str) -> String {
    match msg.strip_prefix(flag) {
        Some(rest) if rest.starts_with([':', ' ']) => format!("{as_typed}{rest}"),
        _ => msg.to_string(),
    }
}

fn load_params(path: Option<&Path>) -> Result<ParameterSet, String> {
    load_file(path)?.linear_set().map_err(|e| e.to_string())
}

fn load_file(path: Option<&Path>) -> Result<ParameterFile, String> {
    match path {
        Some(p) => ParameterFile::from_file(p).map_err(|e| e.to_string()),
        None => Ok(ParameterFile::default()),
    }
}

/// Parses a number for `what` and checks it against `q` (the core's input domain).
fn number_in(s: &str, what: &str, q: Quantity) -> Result<f64, String> {
    q.parse(what, s)
}

fn number(s: &str, what: &str, q: Quantity) -> Result<f64, String> {
    number_in(s, what, q).map_err(|e| format!("road: {e}"))
}

/// `text`, the interval the core accepts for `q` (its bounds, e.g. "0 … 1e6"), then `tail`.
fn in_range(text: &str, q: Quantity, tail: &str) -> String {
    let (lo, hi) = q.bounds();
    format!("{text}, {} … {}{tail}", short(lo), short(hi))
}

/// The help of a controller's gain flag for `law`, with the core's damping interval and the
/// default gain.
fn gain_help(what: &str, law: &str) -> String {
    in_range(
        &format!("{what} [N·s/m]"),
        Quantity::Damping,
        &format!(
            " (--controller {law}; default {})",
            short(suspension::control::DEFAULT_GAIN)
        ),
    )
}

/// The long help of `suspension sweep`, with the core's bounds on a sweep's size.
fn sweep_long_about() -> String {
    format!(
        "Run the CS car over a grid of parameters and ISO 8608 roads on all cores: one summary \
         row per run (ride figures and the case's parameters) to CSV, and to Parquet.\n\n\
         Every axis takes a comma-separated list; numbers also as ranges `A..B:N` (N evenly \
         spaced values, both ends included), whole numbers and classes as `A..B`. The grid is \
         the cartesian product, k2 varying slowest and the seed fastest; a controller (it sets \
         c1 from t = 0) runs once per (k2, m3, class, speed, seed), not once per damper \
         setting. At most {} cases and {} steps in all. Cases over the same road (class, speed, \
         seed, run length, step) share one tabulation of it.\n\n\
         A damper table in --params (`law = \"table\"`): --damper-scale scales its forces and \
         every case runs the nonlinear car (column `damper_law` = `table`), with --tire bonded \
         (the nonlinear solver has no slack tyre); --openings, --c1 and a --controller law do \
         not apply (`--controller none`, no controller, does).\n\n\
         An axis that gives the same controller twice is refused (it would repeat the same \
         runs).",
        suspension::sweep::MAX_SWEEP_CASES,
        short(suspension::sweep::MAX_SWEEP_STEPS as f64)
    )
}

/// A time in seconds: a decimal number or a fraction such as `1/60` (the flags spelt two
/// ways, whose range the core checks with the run's: see [`typed`]).
fn seconds(s: &str) -> Result<f64, String> {
    suspension::domain::parse_number(s)
}

// The value parsers of the number flags: each parses with the core's one parser and checks
// against the core's domain, naming the flag (clap's own wrapping is undone by
// `suspension::domain::cli_error_line`).

/// `--dt`: a step [s] inside [`Quantity::Step`].
fn step(s: &str) -> Result<f64, String> {
    Quantity::Step.parse("--dt", s)
}

/// `simulate --t-end`: a run's length [s] inside [`Quantity::Duration`].
fn duration(s: &str) -> Result<f64, String> {
    Quantity::Duration.parse("--t-end", s)
}

/// `simulate --speed`: a vehicle speed [m/s] inside [`Quantity::Speed`].
fn speed(s: &str) -> Result<f64, String> {
    Quantity::Speed.parse("--speed", s)
}

/// `--c1`: a damper coefficient [N·s/m] inside [`Quantity::Damping`].
fn damping(s: &str) -> Result<f64, String> {
    number_in(s, "--c1", Quantity::Damping)
}

/// `response --freq`: a frequency [Hz] inside [`Quantity::Frequency`].
fn frequency(s: &str) -> Result<f64, String> {
    number_in(s, "--freq", Quantity::Frequency)
}

/// `--openings`: one of Table 2's counts (the core's [`c1_for_openings`] decides).
fn openings(s: &str) -> Result<u32, String> {
    let n = s.trim().parse::<u32>().map_err(|_| {
        format!("--openings: `{s}` is not a whole number (Table 2: 2, 4, 6, 8, 10)")
    })?;
    c1_for_openings(n).map_err(|e| format!("--openings: {e}"))?;
    Ok(n)
}

/// Parses the road specification of flag `flag` (`--road`, `--road-right`); errors name it.
fn road_of(flag: &str, spec: &str) -> Result<Box<dyn Road>, String> {
    parse_road(spec).map_err(|e| match e.strip_prefix("road: ") {
        Some(rest) => format!("{flag}: {rest}"),
        None => format!("{flag}: {e}"),
    })
}

/// Parses a `--road` specification (errors begin `road: ` or are the core's).
fn parse_road(spec: &str) -> Result<Box<dyn Road>, String> {
    let (kind, rest) = spec.split_once(':').unwrap_or((spec, ""));
    let args: Vec<&str> = if rest.is_empty() {
        Vec::new()
    } else {
        rest.split(':').collect()
    };
    let arg = |i: usize, what: &str, q: Quantity, default: f64| -> Result<f64, String> {
        args.get(i).map_or(Ok(default), |s| number(s, what, q))
    };
    use Quantity::{Displacement, Duration, Frequency, Length, Speed};
    let most = match kind {
        "step" => 1,
        "sine" | "iso" => 2,
        "bump" => 3,
        "chirp" => 4,
        _ => usize::MAX,
    };
    if args.len() > most || (kind != "csv" && args.iter().any(|a| a.trim().is_empty())) {
        return Err(format!(
            "road: `{spec}` has {} field(s) after `{kind}`, at most {most} and none empty \
             (see --help for the road syntax)",
            args.len()
        ));
    }
    Ok(match kind {
        "step" => Box::new(Step {
            amplitude: arg(0, "step amplitude", Displacement, 0.01)?,
            time: 0.0,
        }),
        "sine" => {
            let frequency = args
                .first()
                .ok_or_else(|| "road: sine needs a frequency, e.g. sine:2".to_string())
                .and_then(|s| number(s, "sine frequency", Frequency))?;
            Box::new(Sine {
                amplitude: arg(1, "sine amplitude", Displacement, 0.01)?,
                frequency,
            })
        }
        "chirp" => {
            let duration = arg(2, "chirp duration", Duration, 10.0)?;
            Box::new(Chirp {
                f0: arg(0, "chirp start frequency", Frequency, 0.5)?,
                f1: arg(1, "chirp end frequency", Frequency, 10.0)?,
                duration,
                amplitude: arg(3, "chirp amplitude", Displacement, 0.01)?,
            })
        }
        "bump" => {
            let d = Bump::default();
            let b = Bump {
                height: arg(0, "bump height", Displacement, d.height)?,
                length: arg(1, "bump length", Length, d.length)?,
                speed: arg(2, "bump speed", Speed, d.speed)?,
                start: d.start,
            };
            if b.length <= 0.0 || b.speed <= 0.0 {
                return Err("road: bump length and speed must be positive".into());
            }
            // Its steepest climb, π·h·v/L, is a road velocity like any other.
            let peak_rate = std::f64::consts::PI * b.height.abs() * b.speed / b.length;
            Quantity::Velocity
                .check("bump peak rate", peak_rate)
                .map_err(|e| match e {
                    suspension::ParamError::Invalid { field, reason } => {
                        format!("road: {field}: {reason} (π·height·speed/length)")
                    }
                    other => format!("road: {other}"),
                })?;
            Box::new(b)
        }
        "iso" => {
            let (class, speed) = args
                .first()
                .and_then(|s| s.split_once('@'))
                .ok_or_else(|| "road: iso needs CLASS@SPEED, e.g. iso:C@20".to_string())?;
            let class = IsoClass::from_letter(class)
                .ok_or_else(|| format!("road: ISO 8608 class `{class}` is not one of A–H"))?;
            let speed = number(speed, "iso speed", Speed)?;
            if speed <= 0.0 {
                return Err("road: iso speed must be positive".into());
            }
            let seed = match args.get(1) {
                Some(s) => s
                    .parse::<u64>()
                    .map_err(|_| format!("road: iso seed `{s}` is not a whole number"))?,
                None => 1,
            };
            Box::new(IsoRoad::new(class, speed, seed).map_err(|e| e.to_string())?)
        }
        "csv" => {
            if rest.is_empty() {
                return Err("road: csv needs a file, e.g. csv:road.csv".into());
            }
            Box::new(SampledRoad::from_csv(Path::new(rest)).map_err(|e| e.to_string())?)
        }
        other => {
            return Err(format!(
                "road: unknown kind `{other}` (use step, sine:F, chirp, bump, iso:CLASS@SPEED or csv:FILE)"
            ))
        }
    })
}

/// The run's damper: `--openings` or `--c1` set the model's own coefficient (c1's one home,
/// c4 for the passive car), `--c1-schedule` changes it over time.
fn damper_setting<M: QuarterCarModel<N>, const N: usize>(
    args: &SimulateArgs,
    model: M,
) -> Result<(M, DamperControl), String> {
    let schedule = args
        .c1_schedule
        .as_deref()
        .map(suspension::simulate::parse_schedule)
        .transpose()
        .map_err(|e| suspension::domain::flag_error("--c1-schedule", &e))?;
    let c = match (args.openings, args.c1, &schedule) {
        (Some(n), _, _) => c1_for_openings(n).map_err(|e| e.to_string())?,
        (None, Some(c), _) => c,
        // Before the schedule's first time its first coefficient applies (as documented).
        (None, None, Some(table)) => table.first().map_or(model.nominal_damper(), |e| e.1),
        (None, None, None) => model.nominal_damper(),
    };
    suspension::solver::check_damper(c).map_err(|e| e.to_string())?;
    let control = match (schedule, controller(&args.control)?) {
        (_, Some(ctl)) => DamperControl::Controller(ctl),
        (Some(table), None) => DamperControl::Schedule(table),
        (None, None) => DamperControl::Fixed,
    };
    Ok((model.with_damper(c), control))
}

/// `--controller` and its parameters as a core controller (`None` without one), through the
/// core's [`ControllerSpec`] (the one mapping from names to laws): every value checked by the
/// core, a parameter the chosen law does not take refused; errors name the flag.
fn controller(args: &ControllerArgs) -> Result<Option<SemiActive>, String> {
    let given = [
        ("c-sky", args.c_sky.is_some()),
        ("c-gnd", args.c_gnd.is_some()),
        ("gain", args.gain.is_some()),
        ("alpha", args.alpha.is_some()),
        ("c1-min", args.c1_min.is_some()),
        ("c1-max", args.c1_max.is_some()),
        ("rate-limit", args.rate_limit.is_some()),
    ];
    let Some(kind) = args.controller else {
        return match given.iter().find(|(_, g)| *g) {
            Some((flag, _)) => Err(format!("--{flag} needs a --controller")),
            None => Ok(None),
        };
    };
    let spec = ControllerSpec {
        c_sky: args.c_sky,
        c_gnd: args.c_gnd,
        gain: args.gain,
        alpha: args.alpha,
        c1_min: args.c1_min,
        c1_max: args.c1_max,
        rate_limit: args.rate_limit,
        ..ControllerSpec::new(kind)
    };
    // The spec's field names are the flags' (`control.c_sky` is --c-sky, …).
    spec.build().map(Some).map_err(|e| match e {
        suspension::ParamError::Invalid { field, reason } => {
            let flag = field.trim_start_matches("control.").replace('_', "-");
            if reason.starts_with("does not apply") {
                format!("--{flag} {reason}")
            } else {
                format!("--{flag}: {reason}")
            }
        }
        other => other.to_string(),
    })
}

fn run_simulate(args: &SimulateArgs) -> Result<(), String> {
    check_out("--out", args.out.as_deref())?;
    let file = load_file(args.params.as_deref())?;
    let params = ParameterSet {
        changing_stiffness: *file.changing_stiffness(),
        passive: *file.passive(),
        full_car: *file.full_car(),
    };
    if file.is_nonlinear() && !matches!(args.model, ModelKind::Cs) {
        return Err(
            "the parameter file's damper table or travel stops apply to the cs model only".into(),
        );
    }
    if args.road_right.is_some() && !matches!(args.model, ModelKind::FullCar) {
        return Err("--road-right applies to --model full-car only".into());
    }
    Quantity::Speed
        .check("--speed", args.speed)
        .map_err(|e| e.to_string())?;
    // Every number is checked before any work: the run's length first (cheap), then the road.
    suspension::domain::check_run(args.t_end, args.dt).map_err(|e| match e {
        suspension::ParamError::Invalid { field, reason } => {
            format!("--{}: {reason}", field.replace('_', "-"))
        }
        other => other.to_string(),
    })?;
    // The controller's flags, checked before the road is built (every model).
    controller(&args.control)?;
    let road = road_of("--road", &args.road)?;
    suspension::road::check_resolved(road.as_ref(), args.dt).map_err(|e| match e {
        suspension::ParamError::Invalid { reason, .. } => format!("--dt: {reason}"),
        other => other.to_string(),
    })?;
    let opts = RunOptions {
        t_end: args.t_end,
        dt: args.dt,
        solver: match args.solver {
            SolverArg::Exact => SolverKind::Exact,
            SolverArg::ExactCubic => SolverKind::ExactCubic,
            SolverArg::Rk4 => SolverKind::Rk4,
        },
    };
    let steps = args.t_end / args.dt;
    let mut shown = 0;
    let mut bar = |f: f64| {
        let pct = (f * 100.0) as i32;
        if pct >= shown + 10 {
            shown = pct - pct % 10;
            eprint!("\rsimulating… {shown:>3} %");
            if pct >= 100 {
                eprintln!();
            }
        }
    };
    // Progress only for runs long enough to notice.
    let progress: Option<&mut dyn FnMut(f64)> = if steps > 2e6 { Some(&mut bar) } else { None };
    if args.tire == TireArg::Slack && opts.solver != SolverKind::Exact {
        return Err("--tire slack runs with the exact solver only".into());
    }
    let slack = args.tire == TireArg::Slack;
    let traj: Trajectory = match args.model {
        ModelKind::FullCar => return run_full_car(args, &params, road.as_ref(), &opts),
        ModelKind::Cs if file.is_nonlinear() => {
            return run_nonlinear(args, &file, road.as_ref(), &opts)
        }
        ModelKind::Cs => {
            let (model, control) =
                damper_setting(args, ChangingStiffnessModel::new(params.changing_stiffness))?;
            if slack {
                simulate_with_contact(&model, road.as_ref(), &opts, control, TireContact::Slack)
            } else {
                simulate(&model, road.as_ref(), &opts, control, progress)
            }
        }
        ModelKind::Passive => {
            if args.openings.is_some() {
                return Err("--openings applies to the cs model only (use --c1 for c4)".into());
            }
            let (model, control) = damper_setting(args, PassiveModel::new(params.passive))?;
            if slack {
                simulate_with_contact(&model, road.as_ref(), &opts, control, TireContact::Slack)
            } else {
                simulate(&model, road.as_ref(), &opts, control, progress)
            }
        }
    }
    .map_err(|e| e.to_string())?;
    if args.control.controller.is_some() {
        return write_to(args.out.as_deref(), |w| traj.write_csv_with_damper(w));
    }
    write_trajectory(&traj, args.out.as_deref())
}

/// `simulate --model cs` with a damper table or travel stops in the parameter file: the stiff
/// BDF solver (rtol 1e-9, atol 1e-12), the same columns.
fn run_nonlinear(
    args: &SimulateArgs,
    file: &ParameterFile,
    road: &dyn Road,
    opts: &RunOptions,
) -> Result<(), String> {
    let mut params = *file.changing_stiffness();
    if args.control.controller.is_some() {
        return Err("--controller is not available with a damper table or travel stops".into());
    }
    if args.c1.is_some() || args.openings.is_some() || args.c1_schedule.is_some() {
        if file.damper_table().is_some() {
            return Err(
                "the parameter file's damper is a table: --c1, --openings and \
                        --c1-schedule do not apply"
                    .into(),
            );
        }
        if args.c1_schedule.is_some() {
            return Err("--c1-schedule is not available with travel stops: \
                        give --c1 or --openings"
                .into());
        }
        // Stops with the linear damper: --c1 or --openings set its c1 (c1's one home, the
        // parameters, as for the linear runs).
        let (model, _) = damper_setting(args, ChangingStiffnessModel::new(params))?;
        params.c1 = model.params.c1;
    }
    if args.tire == TireArg::Slack {
        return Err("--tire slack is not available with a damper table or stops".into());
    }
    if opts.solver != SolverKind::Exact {
        return Err(
            "a damper table or stops run on the stiff BDF solver: leave --solver out".into(),
        );
    }
    let traj = suspension::nonlinear::simulate_nonlinear(
        &params,
        file.damper_table(),
        file.stops(),
        road,
        opts,
        &suspension::nonlinear::StiffSettings::default(),
    )
    .map_err(|e| e.to_string())?;
    write_trajectory(&traj, args.out.as_deref())
}

fn write_trajectory(traj: &Trajectory, out: Option<&Path>) -> Result<(), String> {
    write_to(out, |w| traj.write_csv(w))
}

/// Runs `write` on the file `out` or on standard output. A file appears only complete: it is
/// written beside as `.NAME.partial` and renamed when done (removed on error), so a failed or
/// killed run never leaves a CSV that looks whole.
fn write_to(
    out: Option<&Path>,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), String> {
    let Some(p) = out else {
        return write(&mut std::io::stdout().lock()).map_err(|e| format!("writing CSV: {e}"));
    };
    write_file(p, "--out", |f| {
        write(f).map_err(|e| format!("writing CSV: {e}"))
    })
}

/// Checks the output folder of `--out` before any work, naming the flag.
fn out_folder(out: &Path) -> Result<(), String> {
    suspension::domain::check_out_folder(out).map_err(|e| format!("--out {e}"))
}

/// Whether the output paths `a` and `b` name one file: their folders resolved (links, `.`,
/// `..`; both exist, `check_out` saw to it) and their names compared.
fn same_file(a: &Path, b: &Path) -> bool {
    let resolved = |p: &Path| {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::canonicalize(dir)
            .ok()
            .zip(p.file_name())
            .map(|(d, name)| d.join(name))
    };
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => resolved(a).is_some() && resolved(a) == resolved(b),
    }
}

/// Checks before any work that the output file `p` of flag `flag` can be made: not a folder,
/// and its folder exists (a refused call does its work for nothing otherwise).
fn check_out(flag: &str, p: Option<&Path>) -> Result<(), String> {
    let Some(p) = p else { return Ok(()) };
    if p.is_dir() {
        return Err(format!("{flag} {} is a folder", p.display()));
    }
    let dir = match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(format!(
            "{flag} {}: folder {} does not exist",
            p.display(),
            dir.display()
        ));
    }
    Ok(())
}

/// Runs `write` on a new file at `p` (named by option `flag` in errors), which appears only
/// complete: see [`stage_file`].
fn write_file(
    p: &Path,
    flag: &str,
    write: impl FnOnce(&mut std::fs::File) -> Result<(), String>,
) -> Result<(), String> {
    stage_file(p, flag, write)?.commit()
}

/// A file written beside its destination as `.NAME.partial`, not yet in place: [`Staged::commit`]
/// renames it there; dropped uncommitted, it is removed. Two outputs of one command (`sweep
/// --out --parquet`) are both staged before either is committed, so a failed second write
/// leaves neither (before, `--parquet /dev/full` failed after the CSV was in place).
struct Staged {
    /// The partial file, `None` once committed or when the destination was written in place.
    partial: Option<PathBuf>,
    target: PathBuf,
}

impl Staged {
    /// Puts the file in place.
    fn commit(mut self) -> Result<(), String> {
        match self.partial.take() {
            Some(partial) => std::fs::rename(&partial, &self.target).map_err(|e| {
                let _ = std::fs::remove_file(&partial);
                format!("cannot create {}: {e}", self.target.display())
            }),
            None => Ok(()),
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if let Some(partial) = &self.partial {
            let _ = std::fs::remove_file(partial);
        }
    }
}

/// Runs `write` on a new file staged for `p` (named by option `flag` in errors): written beside
/// as `.NAME.partial` and synced (removed on error), put in place by [`Staged::commit`]. A path
/// that exists and is not a regular file or a directory (a device such as `/dev/null` or
/// `/dev/full`, a pipe) is written in place: renaming over it would replace the device with a
/// file (as root, /dev/null itself).
fn stage_file(
    p: &Path,
    flag: &str,
    write: impl FnOnce(&mut std::fs::File) -> Result<(), String>,
) -> Result<Staged, String> {
    let cannot = |e: std::io::Error| format!("cannot create {}: {e}", p.display());
    match std::fs::metadata(p) {
        Ok(m) if m.is_dir() => return Err(format!("{flag} {} is a folder", p.display())),
        Ok(m) if !m.is_file() => {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(p)
                .map_err(cannot)?;
            write(&mut f)?;
            return Ok(Staged {
                partial: None,
                target: p.to_path_buf(),
            });
        }
        _ => {}
    }
    let name = p
        .file_name()
        .ok_or_else(|| format!("{flag} {} is not a file name", p.display()))?;
    let staged = Staged {
        partial: Some(p.with_file_name(format!(".{}.partial", name.to_string_lossy()))),
        target: p.to_path_buf(),
    };
    let partial = staged.partial.as_deref().expect("just set");
    let mut f = std::fs::File::create(partial).map_err(cannot)?;
    write(&mut f)?;
    f.sync_all()
        .map_err(|e| format!("writing {}: {e}", p.display()))?;
    Ok(staged)
}

/// `simulate --model full-car`: columns `time, heave, pitch, roll` then each corner's 12
/// outputs prefixed `fl_`, `fr_`, `rl_`, `rr_`.
fn run_full_car(
    args: &SimulateArgs,
    params: &ParameterSet,
    left: &dyn Road,
    opts: &RunOptions,
) -> Result<(), String> {
    if args.tire == TireArg::Slack {
        return Err("--tire slack is not available for the full car (bonded tyres)".into());
    }
    if args.control.controller.is_some() {
        return Err("--controller applies to the quarter cars (cs, passive)".into());
    }
    if args.c1_schedule.is_some() {
        return Err(
            "--c1-schedule applies to the quarter cars; set the full car's c1 per corner \
                    in the parameter file or with --c1/--openings"
                .into(),
        );
    }
    Quantity::Speed
        .check("--speed", args.speed)
        .map_err(|e| e.to_string())?;
    let right = match &args.road_right {
        Some(spec) => Some(road_of("--road-right", spec)?),
        None => None,
    };
    let right: &dyn Road = right.as_deref().unwrap_or(left);
    let mut car = params.full_car;
    let c1 = match (args.openings, args.c1) {
        (Some(n), _) => Some(c1_for_openings(n).map_err(|e| e.to_string())?),
        (None, c) => c,
    };
    if let Some(c) = c1 {
        for corner in car.corners.iter_mut() {
            corner.c1 = c;
        }
    }
    let traj = simulate_full_car(&car, left, right, args.speed, opts, FullCarDamper::Fixed)
        .map_err(|e| e.to_string())?;
    write_to(args.out.as_deref(), |w| traj.write_csv(w))
}

fn run_response(
    model: ModelKind,
    openings: Option<u32>,
    c1: Option<f64>,
    freq: &[f64],
    params: Option<&Path>,
) -> Result<(), String> {
    let params = load_params(params)?;
    // Every input checked before the first byte is written.
    if let Some(c) = c1 {
        suspension::solver::check_damper(c).map_err(|e| e.to_string())?;
    }
    if let Some(n) = openings {
        if !matches!(model, ModelKind::Cs) {
            return Err("--openings applies to the cs model only (use --c1 for c4)".into());
        }
        c1_for_openings(n).map_err(|e| e.to_string())?;
    }
    if matches!(model, ModelKind::FullCar) {
        return Err("response is for the quarter cars (cs, passive)".into());
    }
    for f in freq {
        Quantity::Frequency
            .check("--freq", *f)
            .map_err(|e| e.to_string())?;
    }
    let mut out = std::io::stdout().lock();
    let mut header = vec!["frequency".to_string()];
    for n in OUTPUT_NAMES {
        header.push(format!("|{n}/x|"));
        header.push(format!("phase_{n}_deg"));
    }
    writeln!(out, "{}", header.join(",")).map_err(|e| e.to_string())?;
    for f in freq {
        let r = match model {
            ModelKind::Cs => {
                let m = ChangingStiffnessModel::new(params.changing_stiffness);
                let c = match openings {
                    Some(n) => c1_for_openings(n).map_err(|e| e.to_string())?,
                    None => c1.unwrap_or(m.nominal_damper()),
                };
                frequency_response(&m.with_damper(c), *f).map_err(|e| e.to_string())?
            }
            ModelKind::Passive => {
                let m = PassiveModel::new(params.passive);
                frequency_response(&m.with_damper(c1.unwrap_or(m.nominal_damper())), *f)
                    .map_err(|e| e.to_string())?
            }
            ModelKind::FullCar => {
                return Err("response is for the quarter cars (cs, passive)".into());
            }
        };
        let row: Vec<String> = std::iter::once(format!("{f}"))
            .chain(r.gains.iter().flat_map(|g| {
                [
                    format!("{:.6e}", g.norm()),
                    format!("{:.3}", g.arg().to_degrees()),
                ]
            }))
            .collect();
        writeln!(out, "{}", row.join(",")).map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// `suspension sweep`: parses every axis strictly, checks every case, then runs them all.
fn run_sweep(args: &SweepArgs) -> Result<(), String> {
    use suspension::sweep::{
        parse_classes, parse_integers, parse_openings, parse_scales, parse_values, sweep_cases,
        DamperSetting, SweepGrid,
    };
    use Quantity::{Damping, Mass, Speed, Stiffness};
    let file = load_file(args.params.as_deref())?;
    if file.stops().is_some() {
        return Err(
            "sweep: the parameter file's travel stops do not apply (a damper table does; use \
             `simulate --model cs` for stops)"
                .into(),
        );
    }
    // A damper table: --damper-scale scales its forces, on the nonlinear car (bonded tyre).
    let table = file.damper_table().cloned();
    if table.is_some() {
        if args.tire == TireArg::Slack {
            return Err(
                "--tire slack: the parameter file's damper table runs on the nonlinear \
                        solver, which has no slack tyre: give --tire bonded"
                    .into(),
            );
        }
        // `--controller none` is the table's own case (no controller: the table's forces
        // act), so only a law is refused.
        let law = match &args.controller {
            Some(t) => suspension::sweep::parse_controllers("--controller", t)?
                .iter()
                .any(Option::is_some),
            None => false,
        };
        for (flag, given) in [
            ("--openings", args.openings.is_some()),
            ("--c1", args.c1.is_some()),
            ("--controller", law),
        ] {
            if given {
                // `none` (no controller: the table acts) is the one controller entry taken.
                let only = if flag == "--controller" {
                    "; only `none` is taken"
                } else {
                    ""
                };
                return Err(format!(
                    "{flag} does not apply: the parameter file's damper is a table (its forces \
                     act; --damper-scale scales them){only}"
                ));
            }
        }
    }
    let speed = typed(&["--speed", "--speeds"]);
    let class = typed(&["--class", "--classes"]);
    let t_end_flag = typed(&["--t-end", "--duration"]);
    let t_end = seconds(&args.t_end).map_err(|e| format!("{t_end_flag}: {e}"))?;
    #[cfg(not(feature = "parquet"))]
    if args.parquet.is_some() {
        return Err("--parquet: this build has no Parquet writer (feature `parquet`)".into());
    }
    let base = *file.changing_stiffness();
    let list = |flag: &str, text: &Option<String>, q: Quantity, default: f64| match text {
        Some(t) => parse_values(flag, t, q),
        None => Ok(vec![default]),
    };
    let damper = match (&args.openings, &args.c1) {
        (Some(t), _) => parse_openings("--openings", t)?,
        (None, Some(t)) => parse_values("--c1", t, Damping)?
            .into_iter()
            .map(DamperSetting::C1)
            .collect(),
        (None, None) => vec![DamperSetting::C1(base.c1)],
    };
    let grid = SweepGrid {
        base: base.into(),
        k2: list("--k2", &args.k2, Stiffness, base.k2)?,
        m3: list("--m3", &args.m3, Mass, base.m3)?,
        damper,
        damper_scale: parse_scales("--damper-scale", &args.damper_scale)?,
        controller: match &args.controller {
            Some(t) => suspension::sweep::parse_controllers("--controller", t)?,
            None => vec![None],
        },
        class: parse_classes(class, &args.class)?,
        speed: parse_values(speed, &args.speed, Speed)?,
        seed: parse_integers("--seeds", &args.seeds)?,
        t_end,
        dt: args.dt,
        slack_tire: args.tire == TireArg::Slack,
        damper_table: table,
    };
    let damper_flag = if args.openings.is_some() {
        "--openings"
    } else {
        "--c1"
    };
    let flag = |m: String| {
        // The grid's fields as the flags that set them (as typed).
        let axes = [
            ("k2:", "--k2"),
            ("m3:", "--m3"),
            ("damper_scale:", "--damper-scale"),
            ("damper:", damper_flag),
            ("controller:", "--controller"),
            ("class:", class),
            ("speed:", speed),
            ("seed:", "--seeds"),
        ];
        for (field, name) in axes {
            if let Some(rest) = m.strip_prefix(field) {
                return format!("{name}:{rest}");
            }
        }
        m.replacen("t_end", t_end_flag, 1)
            .replacen("dt:", "--dt:", 1)
    };
    let cases = grid.cases().map_err(|e| flag(e.message))?;
    check_out("--out", args.out.as_deref())?;
    check_out("--parquet", args.parquet.as_deref())?;
    if let (Some(csv), Some(parquet)) = (&args.out, &args.parquet) {
        // The second write would replace the first: the CSV was lost with exit 0.
        if same_file(csv, parquet) {
            return Err(format!(
                "--parquet {}: the same file as --out {}",
                parquet.display(),
                csv.display()
            ));
        }
    }
    // Every case checked before any work: a refused combination (c1 × scale beyond the
    // damping domain) names its case.
    for (i, c) in cases.iter().enumerate() {
        c.validate()
            .map_err(|e| format!("case {i} (of {}): {e}", cases.len()))?;
    }
    eprintln!(
        "sweep: {} runs of {} s at dt = {} s on {} threads",
        cases.len(),
        t_end,
        args.dt,
        rayon::current_num_threads()
    );
    let rows = sweep_cases(&cases);
    // Both files staged before either is put in place: a failed write leaves neither.
    #[cfg(feature = "parquet")]
    let parquet = match &args.parquet {
        Some(p) => Some(stage_parquet(p, &cases, &rows)?),
        None => None,
    };
    let write_rows = |w: &mut dyn Write| suspension::sweep::write_csv(&cases, &rows, w);
    match args.out.as_deref() {
        Some(p) => stage_file(p, "--out", |f| {
            write_rows(f).map_err(|e| format!("writing CSV: {e}"))
        })?
        .commit()?,
        None => write_to(None, write_rows)?,
    }
    #[cfg(feature = "parquet")]
    if let Some(staged) = parquet {
        staged.commit()?;
    }
    let failed: Vec<usize> = (0..rows.len()).filter(|i| rows[*i].is_err()).collect();
    if let Some(&first) = failed.first() {
        let e = rows[first].as_ref().err().map(|e| e.message.clone());
        return Err(format!(
            "{} of {} runs failed (their rows say why in `error`); case {first}: {}",
            failed.len(),
            rows.len(),
            e.unwrap_or_default()
        ));
    }
    Ok(())
}

/// The sweep's rows as Parquet: one row group, the columns of
/// [`suspension::sweep::SWEEP_COLUMNS`] (doubles, unsigned 64-bit integers, UTF-8 strings,
/// booleans; every column nullable, empty CSV cells are nulls). Staged beside, like the CSV
/// ([`stage_file`]): the caller puts it in place.
#[cfg(feature = "parquet")]
fn stage_parquet(
    path: &Path,
    cases: &[suspension::sweep::SweepCase],
    rows: &[Result<suspension::sweep::SweepRow, suspension::sweep::SweepError>],
) -> Result<Staged, String> {
    use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
    use parquet::file::properties::WriterProperties;
    use parquet::file::writer::SerializedFileWriter;
    use std::sync::Arc;
    use suspension::sweep::{row_cells, Cell, ColumnKind, SWEEP_COLUMNS};
    let fields: Vec<String> = SWEEP_COLUMNS
        .iter()
        .map(|(name, kind)| match kind {
            ColumnKind::Float => format!("OPTIONAL DOUBLE {name};"),
            ColumnKind::Int => format!("OPTIONAL INT64 {name} (INTEGER(64,false));"),
            ColumnKind::Text => format!("OPTIONAL BYTE_ARRAY {name} (UTF8);"),
            ColumnKind::Bool => format!("OPTIONAL BOOLEAN {name};"),
        })
        .collect();
    let schema = parquet::schema::parser::parse_message_type(&format!(
        "message sweep {{ {} }}",
        fields.join(" ")
    ))
    .map_err(|e| format!("parquet schema: {e}"))?;
    let table: Vec<Vec<Cell>> = cases
        .iter()
        .zip(rows)
        .enumerate()
        .map(|(i, (c, r))| row_cells(i, c, r))
        .collect();
    let err = |e: parquet::errors::ParquetError| format!("writing Parquet: {e}");
    stage_file(path, "--parquet", |f| {
        let props = Arc::new(WriterProperties::builder().build());
        let mut w = SerializedFileWriter::new(&mut *f, Arc::new(schema), props).map_err(err)?;
        let mut group = w.next_row_group().map_err(err)?;
        let mut col = 0;
        while let Some(mut cw) = group.next_column().map_err(err)? {
            let cells = || table.iter().map(|row| &row[col]);
            let def: Vec<i16> = cells().map(|c| i16::from(!c.is_null())).collect();
            let def = Some(&def[..]);
            match SWEEP_COLUMNS[col].1 {
                ColumnKind::Float => {
                    let v: Vec<f64> = cells().filter_map(Cell::float).collect();
                    cw.typed::<DoubleType>().write_batch(&v, def, None)
                }
                ColumnKind::Int => {
                    // Unsigned 64-bit values in Parquet's INT64 (the same bits).
                    let v: Vec<i64> = cells().filter_map(|c| c.int().map(|v| v as i64)).collect();
                    cw.typed::<Int64Type>().write_batch(&v, def, None)
                }
                ColumnKind::Text => {
                    let v: Vec<ByteArray> = cells()
                        .filter_map(|c| c.text().map(ByteArray::from))
                        .collect();
                    cw.typed::<ByteArrayType>().write_batch(&v, def, None)
                }
                ColumnKind::Bool => {
                    let v: Vec<bool> = cells().filter_map(Cell::bool).collect();
                    cw.typed::<BoolType>().write_batch(&v, def, None)
                }
            }
            .map_err(err)?;
            cw.close().map_err(err)?;
            col += 1;
        }
        group.close().map_err(err)?;
        w.close().map_err(err)?;
        Ok(())
    })
}

fn run() -> Result<(), String> {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
            // One line: a refused value as `FLAG: reason`, else clap's first line without its
            // usage block.
            _ => return Err(suspension::domain::cli_error_line(&e.to_string())),
        },
    };
    match cli.command.unwrap_or(Command::Study {
        out: PathBuf::from("out"),
        params: None,
        csv: false,
    }) {
        Command::Study { out, params, csv } => {
            let params = load_params(params.as_deref())?;
            out_folder(&out)?;
            let options = StudyOptions { time_series: csv };
            let results = run_study_with(&params, &out, options, &mut |line| eprintln!("{line}"))
                .map_err(|e| e.to_string())?;
            let report = std::fs::read_to_string(out.join("report.md"))
                .map_err(|e| format!("reading report: {e}"))?;
            println!("{report}");
            eprintln!(
                "wrote {} step, {} sine and {} ISO runs (each bonded and slack tyre), figures and \
                 report.md{} under {}/",
                results.step.len(),
                results.sine.len(),
                results.iso.len(),
                if csv { " and every run's CSV" } else { "" },
                out.display()
            );
            Ok(())
        }
        Command::Simulate(args) => run_simulate(&args),
        Command::ControlStudy(args) => run_control_study(&args),
        Command::Response {
            model,
            openings,
            c1,
            freq,
            params,
        } => run_response(model, openings, c1, &freq, params.as_deref()),
        Command::Sweep(args) => run_sweep(&args),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
