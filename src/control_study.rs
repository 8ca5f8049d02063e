//! The control study: which damper setting or controller wins where.
//!
//! Every candidate — the CS car at each fixed Table 2 setting, the passive car (ks = k1 and
//! ks = k1 + k2) and the CS car with c1 set by each semi-active controller — drives over ISO 8608
//! roads of several classes, at several speeds, with several random seeds, on a tyre that goes
//! slack instead of pulling ([`TireContact::Slack`]). Each run gives its ride figures
//! ([`ride_metrics`]): Wk RMS, VDV, RMS dynamic tyre load over static, travel RMS and peak, and
//! the airborne share. [`run_control_study`] writes them as one CSV row per run, aggregates them
//! over the seeds (mean ± spread), draws comfort against road holding (Pareto plots, one panel
//! per class, one figure per speed) and states in a markdown report which candidate wins where
//! and by how much the best controller beats the best fixed setting.
//!
//! Each road is an [`IsoRoad`] tabulated once on the run's grid ([`GridSampled`]) and shared by
//! every candidate; the runs go on all cores (rayon), each computed by one thread, so the rows
//! are the same bit for bit whatever the thread count.

use crate::control::{Law, SemiActive};
use crate::domain::{check_run, Quantity};
use crate::lift_off::{simulate_with_contact, TireContact};
use crate::metrics::{ride_metrics, RideMetrics, RideSummary};
use crate::models::{ChangingStiffnessModel, QuarterCarModel};
use crate::params::ParameterSet;
use crate::plot::{scatter_panels, ScatterGroup, ScatterPanel, ScatterPoint};
use crate::road::{GridSampled, IsoClass, IsoRoad};
use crate::simulate::{DamperControl, RunOptions};
use crate::solver::SolverError;
use crate::study::{configurations, Configuration};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// What kind of candidate a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum CandidateKind {
    /// The CS car at one fixed Table 2 setting (c1 from the orifice openings).
    Fixed,
    /// The passive comparison car.
    Passive,
    /// The CS car with c1 set during the run by a semi-active controller.
    Controller,
}

impl CandidateKind {
    /// The kind as written in the CSV column `kind`: `fixed`, `passive` or `controller`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Fixed => "fixed",
            Self::Passive => "passive",
            Self::Controller => "controller",
        }
    }
}

/// One candidate of the study.
pub enum Candidate {
    /// A Table 2 setting or a passive car, as in the paper's study.
    Paper(Configuration),
    /// The CS car `model` with c1 set during the run by a controller.
    Controlled {
        /// Short label, e.g. `skyhook-continuous`.
        label: String,
        /// The car (its c1 is the value before the controller's first call).
        model: ChangingStiffnessModel,
        /// The controller (each run starts from a copy, restarted).
        controller: SemiActive,
    },
}

impl Candidate {
    /// Short label (the CSV column `configuration`): `cs-2` … `cs-10`, `passive-k1`,
    /// `passive-k1+k2`, or the controller's label.
    pub fn label(&self) -> String {
        match self {
            Self::Paper(c) => c.label(),
            Self::Controlled { label, .. } => label.clone(),
        }
    }

    /// The candidate's kind.
    pub fn kind(&self) -> CandidateKind {
        match self {
            Self::Paper(c) if c.is_cs() => CandidateKind::Fixed,
            Self::Paper(_) => CandidateKind::Passive,
            Self::Controlled { .. } => CandidateKind::Controller,
        }
    }

    /// Static tyre load of the candidate's car [N].
    pub fn static_tire_load(&self) -> f64 {
        match self {
            Self::Paper(c) => c.static_tire_load(),
            Self::Controlled { model, .. } => model.static_tire_load(),
        }
    }

    /// The ride metrics of one run over `road` with the slack tyre.
    pub fn run(&self, road: &GridSampled, opts: &RunOptions) -> Result<RideMetrics, SolverError> {
        let traj = match self {
            Self::Paper(c) => c.run_with(road, opts, TireContact::Slack)?,
            Self::Controlled {
                model, controller, ..
            } => simulate_with_contact(
                model,
                road,
                opts,
                DamperControl::Controller(controller.clone()),
                TireContact::Slack,
            )?,
        };
        ride_metrics(&traj, self.static_tire_load())
    }
}

/// Every candidate: the CS car at each Table 2 setting, the passive car with ks = k1 and with
/// ks = k1 + k2 ([`configurations`]), then the CS car under each controller at its default
/// tuning.
pub fn candidates(params: &ParameterSet) -> Vec<Candidate> {
    let mut out: Vec<Candidate> = configurations(params)
        .into_iter()
        .map(Candidate::Paper)
        .collect();
    out.extend(controllers(params));
    out
}

/// The CS car under each semi-active controller of [`crate::control`] at its default tuning:
/// skyhook on-off, continuous skyhook, groundhook and hybrid at
/// [`crate::control::DEFAULT_GAIN`] (hybrid α = [`crate::control::DEFAULT_HYBRID_ALPHA`]), ADD; Table 2's range as bounds, no rate limit.
pub fn controllers(params: &ParameterSet) -> Vec<Candidate> {
    let model = ChangingStiffnessModel::new(params.changing_stiffness);
    let g = crate::control::DEFAULT_GAIN;
    let laws = [
        Law::SkyhookOnOff,
        Law::Skyhook { c_sky: g },
        Law::Groundhook { c_gnd: g },
        Law::Hybrid {
            gain: g,
            alpha: crate::control::DEFAULT_HYBRID_ALPHA,
        },
        Law::Add,
    ];
    laws.into_iter()
        .map(|law| Candidate::Controlled {
            label: law.name().to_string(),
            model,
            controller: SemiActive::new(law).expect("the default tunings are in range"),
        })
        .collect()
}

/// The study's grid: classes × speeds × seeds, each run `duration` long at step `dt`.
#[derive(Debug, Clone, PartialEq)]
pub struct ControlStudyOptions {
    /// ISO 8608 road classes.
    pub classes: Vec<IsoClass>,
    /// Vehicle speeds [m/s].
    pub speeds: Vec<f64>,
    /// Road seeds (each a different road of the same spectrum).
    pub seeds: Vec<u64>,
    /// Length of each run [s].
    pub duration: f64,
    /// Step (and sample interval) [s].
    pub dt: f64,
}

impl ControlStudyOptions {
    /// Default run length [s]: at 10 m/s (600 m of road) the seed-to-seed spread of the Wk RMS
    /// is ≤ 2.5 % for every fixed setting, passive car and class (the mean moves ≤ 1.1 % from 60 to 120 s; see the
    /// README's "Control study" section for the measurement).
    pub const DEFAULT_DURATION: f64 = 60.0;
    /// Most seeds per (class, speed).
    pub const MAX_SEEDS: usize = 1000;
    /// Most speeds.
    pub const MAX_SPEEDS: usize = 100;

    /// Checks every field before any work: at least one class, speed and seed, no repeats,
    /// speeds in [`Quantity::Speed`], the run in [`check_run`]'s domain, at most
    /// [`Self::MAX_SEEDS`] seeds, [`Self::MAX_SPEEDS`] speeds, and `candidates` candidates'
    /// runs within the sweep's bounds ([`crate::sweep::check_size`]: cases and total steps). The error names the option (`--speeds`, `--duration`, …).
    pub fn check(&self, candidates: usize) -> Result<usize, String> {
        let steps = check_run(self.duration, self.dt).map_err(|e| match e {
            crate::ParamError::Invalid { field, reason } => {
                let flag = if field == "dt" { "--dt" } else { "--duration" };
                format!("{flag}: {reason}")
            }
            other => other.to_string(),
        })?;
        if self.classes.is_empty() {
            return Err("--classes: give at least one ISO 8608 class (A–H)".into());
        }
        for (i, c) in self.classes.iter().enumerate() {
            if self.classes[..i].contains(c) {
                return Err(format!("--classes: class {c:?} is given twice"));
            }
        }
        if self.speeds.is_empty() {
            return Err("--speeds: give at least one speed".into());
        }
        if self.speeds.len() > Self::MAX_SPEEDS {
            return Err(format!(
                "--speeds: {} speeds, at most {}",
                self.speeds.len(),
                Self::MAX_SPEEDS
            ));
        }
        for (i, v) in self.speeds.iter().enumerate() {
            Quantity::Speed
                .check("--speeds", *v)
                .map_err(|e| e.to_string())?;
            if self.speeds[..i].contains(v) {
                return Err(format!("--speeds: {v} m/s is given twice"));
            }
        }
        if self.seeds.is_empty() || self.seeds.len() > Self::MAX_SEEDS {
            return Err(format!(
                "--seeds: {} seeds, needs 1 … {}",
                self.seeds.len(),
                Self::MAX_SEEDS
            ));
        }
        // A study is a sweep: the sweep's one bound on cases and total work (each run holds
        // its trajectory while it is summarised).
        let runs = candidates * self.classes.len() * self.speeds.len() * self.seeds.len();
        crate::sweep::check_size(runs, (runs as u64).saturating_mul(steps as u64)).map_err(
            |e| {
                format!(
                    "{runs} runs ({candidates} candidates × {} classes × {} speeds × {} seeds) of \
                 {steps} steps: {}",
                    self.classes.len(),
                    self.speeds.len(),
                    self.seeds.len(),
                    e.message
                )
            },
        )?;
        Ok(steps)
    }
}

impl Default for ControlStudyOptions {
    /// Classes A–D, 10, 20 and 30 m/s, seeds 1–3, [`Self::DEFAULT_DURATION`] at 1 ms.
    fn default() -> Self {
        Self {
            classes: vec![IsoClass::A, IsoClass::B, IsoClass::C, IsoClass::D],
            speeds: vec![10.0, 20.0, 30.0],
            seeds: vec![1, 2, 3],
            duration: Self::DEFAULT_DURATION,
            dt: 1e-3,
        }
    }
}

/// One run's figures (one row of `runs.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// Candidate label.
    pub configuration: String,
    /// Candidate kind.
    pub kind: CandidateKind,
    /// Road class.
    pub class: IsoClass,
    /// Speed [m/s].
    pub speed: f64,
    /// Road seed.
    pub seed: u64,
    /// The run's ride figures ([`METRICS`] and lift-off).
    pub figures: RideSummary,
}

/// The columns of `runs.csv` that say which run a row is, before its [`METRICS`].
pub const KEY_COLUMNS: [&str; 5] = ["configuration", "kind", "class", "speed", "seed"];

/// The columns of `runs.csv`, in order: [`KEY_COLUMNS`] then [`METRICS`].
pub fn run_columns() -> Vec<&'static str> {
    KEY_COLUMNS.iter().chain(&METRICS).copied().collect()
}

impl RunRow {
    /// The row's six figures in [`METRICS`] order.
    pub fn metrics(&self) -> [f64; 6] {
        self.figures.values()
    }

    /// The row as a CSV line ([`run_columns`]; numbers in shortest round-trip form, so every
    /// bit survives).
    pub fn csv_line(&self) -> String {
        let mut s = format!(
            "{},{},{:?},{},{}",
            self.configuration,
            self.kind.name(),
            self.class,
            self.speed,
            self.seed
        );
        for v in self.metrics() {
            let _ = write!(s, ",{:e}", v + 0.0);
        }
        s
    }
}

/// The six figures of a run, as named in the CSV columns (the core's one list,
/// [`RideSummary::NAMES`]).
pub const METRICS: [&str; 6] = RideSummary::NAMES;

/// The road of `class` at `speed` with `seed`, tabulated on a run of `steps` steps of `dt`
/// (the road every candidate of that cell sees).
pub fn study_road(
    class: IsoClass,
    speed: f64,
    seed: u64,
    dt: f64,
    steps: usize,
) -> Result<GridSampled, SolverError> {
    let iso = IsoRoad::new(class, speed, seed).map_err(|e| {
        SolverError::Param(crate::ParamError::Invalid {
            field: "speed".into(),
            reason: e.to_string(),
        })
    })?;
    // Two nodes beyond the end: the last step reads the road at its end node.
    GridSampled::new(&iso, dt, steps + 2).ok_or_else(|| {
        SolverError::Param(crate::ParamError::Invalid {
            field: "duration".into(),
            reason: "the ISO road cannot be tabulated on this grid".into(),
        })
    })
}

/// Runs every candidate on every (class, speed, seed) road; rows in the order class, speed,
/// seed, candidate. On all cores of the current rayon pool; the same rows whatever its size.
pub fn run_rows(
    candidates: &[Candidate],
    options: &ControlStudyOptions,
) -> Result<Vec<RunRow>, String> {
    let steps = options.check(candidates.len())?;
    let opts = RunOptions {
        t_end: options.duration,
        dt: options.dt,
        ..Default::default()
    };
    let mut cells = Vec::new();
    for class in &options.classes {
        for speed in &options.speeds {
            for seed in &options.seeds {
                cells.push((*class, *speed, *seed));
            }
        }
    }
    let per_cell: Vec<Result<Vec<RunRow>, String>> = cells
        .par_iter()
        .map(|&(class, speed, seed)| {
            let road = study_road(class, speed, seed, options.dt, steps)
                .map_err(|e| format!("class {class:?} at {speed} m/s, seed {seed}: {e}"))?;
            candidates
                .par_iter()
                .map(|cand| {
                    let m = cand.run(&road, &opts).map_err(|e| {
                        format!(
                            "{} on class {class:?} at {speed} m/s, seed {seed}: {e}",
                            cand.label()
                        )
                    })?;
                    Ok(RunRow {
                        configuration: cand.label(),
                        kind: cand.kind(),
                        class,
                        speed,
                        seed,
                        figures: m.summary(),
                    })
                })
                .collect()
        })
        .collect();
    let mut rows = Vec::with_capacity(cells.len() * candidates.len());
    for r in per_cell {
        rows.extend(r?);
    }
    Ok(rows)
}

/// Mean and spread over the seeds of one candidate in one (class, speed) cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregate {
    /// Candidate label.
    pub configuration: String,
    /// Candidate kind.
    pub kind: CandidateKind,
    /// Road class.
    pub class: IsoClass,
    /// Speed [m/s].
    pub speed: f64,
    /// Number of seeds.
    pub seeds: usize,
    /// Mean of each figure over the seeds, in [`METRICS`] order.
    pub mean: [f64; 6],
    /// Sample standard deviation (n − 1) of each figure over the seeds (0 for one seed).
    pub std: [f64; 6],
}

impl Aggregate {
    /// Mean Wk RMS [m/s²].
    pub fn wk_rms(&self) -> f64 {
        self.mean[0]
    }
    /// Mean RMS tyre load over static.
    pub fn tire_load_ratio(&self) -> f64 {
        self.mean[2]
    }
    /// Mean travel RMS [m].
    pub fn travel_rms(&self) -> f64 {
        self.mean[3]
    }
}

/// Mean and sample standard deviation (n − 1; 0 for fewer than two values).
pub fn mean_std(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// Aggregates `rows` over their seeds: one entry per (class, speed, candidate), in the order
/// the rows first name them.
pub fn aggregate(rows: &[RunRow]) -> Vec<Aggregate> {
    let mut keys: Vec<(IsoClass, u64, String, CandidateKind)> = Vec::new();
    for r in rows {
        let key = (r.class, r.speed.to_bits(), r.configuration.clone(), r.kind);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .map(|(class, speed, configuration, kind)| {
            let mine: Vec<&RunRow> = rows
                .iter()
                .filter(|r| {
                    r.class == class
                        && r.speed.to_bits() == speed
                        && r.configuration == configuration
                })
                .collect();
            let mut mean = [0.0; 6];
            let mut std = [0.0; 6];
            for (i, (m, s)) in mean.iter_mut().zip(&mut std).enumerate() {
                let v: Vec<f64> = mine.iter().map(|r| r.metrics()[i]).collect();
                (*m, *s) = mean_std(&v);
            }
            Aggregate {
                configuration,
                kind,
                class,
                speed: f64::from_bits(speed),
                seeds: mine.len(),
                mean,
                std,
            }
        })
        .collect()
}

/// Indices of the points on the Pareto front of `points` = (a, b), both to be minimised: the
/// points no other point dominates (≤ in both and < in one). Equal points are all kept; a point
/// with a NaN is never on the front and dominates nothing. In increasing order of index.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<usize> {
    let ok = |p: &(f64, f64)| !p.0.is_nan() && !p.1.is_nan();
    (0..points.len())
        .filter(|&i| {
            let p = points[i];
            ok(&p)
                && !points
                    .iter()
                    .any(|q| ok(q) && q.0 <= p.0 && q.1 <= p.1 && (q.0 < p.0 || q.1 < p.1))
        })
        .collect()
}

/// Everything the study computed.
#[derive(Debug, Clone)]
pub struct ControlStudyResults {
    /// The study's grid.
    pub options: ControlStudyOptions,
    /// Candidate labels and kinds, in order.
    pub candidates: Vec<(String, CandidateKind)>,
    /// One row per run.
    pub rows: Vec<RunRow>,
    /// One entry per (class, speed, candidate).
    pub aggregates: Vec<Aggregate>,
}

/// Runs the study on `options` for `params`'s cars and writes under `out`: `runs.csv` (one row
/// per run), `aggregate.csv` (mean ± spread per class, speed and candidate),
/// `pareto_<speed>mps.svg` (one per speed, a panel per class) and `report.md`.
pub fn run_control_study(
    params: &ParameterSet,
    options: &ControlStudyOptions,
    out: &Path,
) -> Result<ControlStudyResults, String> {
    let cands = candidates(params);
    options.check(cands.len())?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let rows = run_rows(&cands, options)?;
    let aggregates = aggregate(&rows);
    let results = ControlStudyResults {
        options: options.clone(),
        candidates: cands.iter().map(|c| (c.label(), c.kind())).collect(),
        rows,
        aggregates,
    };
    let write = |name: &str, text: String| {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(|e| format!("cannot write {}: {e}", p.display()))
    };
    write("runs.csv", runs_csv(&results.rows))?;
    write("aggregate.csv", aggregate_csv(&results.aggregates))?;
    write_pareto_figures(&results, out)?;
    write("report.md", report(&results))?;
    Ok(results)
}

/// `runs.csv`: a header of [`run_columns`], then one line per row.
pub fn runs_csv(rows: &[RunRow]) -> String {
    let mut s = run_columns().join(",");
    s.push('\n');
    for r in rows {
        s.push_str(&r.csv_line());
        s.push('\n');
    }
    s
}

/// `aggregate.csv`: `configuration, kind, class, speed, seeds`, then `<metric>_mean` and
/// `<metric>_std` for each of [`METRICS`].
pub fn aggregate_csv(aggs: &[Aggregate]) -> String {
    let mut s = format!("{},seeds", KEY_COLUMNS[..4].join(","));
    for m in METRICS {
        let _ = write!(s, ",{m}_mean,{m}_std");
    }
    s.push('\n');
    for a in aggs {
        let _ = write!(
            s,
            "{},{},{:?},{},{}",
            a.configuration,
            a.kind.name(),
            a.class,
            a.speed,
            a.seeds
        );
        for (m, d) in a.mean.iter().zip(&a.std) {
            let _ = write!(s, ",{:e},{:e}", m + 0.0, d + 0.0);
        }
        s.push('\n');
    }
    s
}

/// The aggregates of one (class, speed) cell.
fn cell(r: &ControlStudyResults, class: IsoClass, speed: f64) -> Vec<&Aggregate> {
    r.aggregates
        .iter()
        .filter(|a| a.class == class && a.speed == speed)
        .collect()
}

/// The entry of `of` with the smallest `key` (ties: the first).
fn best<'a>(of: &[&'a Aggregate], key: impl Fn(&Aggregate) -> f64) -> Option<&'a Aggregate> {
    of.iter()
        .copied()
        .filter(|a| !key(a).is_nan())
        .fold(None, |b: Option<&Aggregate>, a| match b {
            Some(b) if key(b) <= key(a) => Some(b),
            _ => Some(a),
        })
}

fn speed_file(speed: f64) -> String {
    format!("pareto_{speed}mps.svg")
}

fn write_pareto_figures(r: &ControlStudyResults, out: &Path) -> Result<(), String> {
    let groups: Vec<ScatterGroup> = r
        .candidates
        .iter()
        .map(|(label, kind)| ScatterGroup {
            label: label.clone(),
            shape: match kind {
                CandidateKind::Fixed => 0,
                CandidateKind::Passive => 1,
                CandidateKind::Controller => 2,
            },
        })
        .collect();
    for &speed in &r.options.speeds {
        let mut panels = Vec::new();
        let travel: Vec<f64> = r
            .aggregates
            .iter()
            .filter(|a| a.speed == speed)
            .map(|a| a.travel_rms())
            .collect();
        let lo = travel.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = travel.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        for &class in &r.options.classes {
            let aggs = cell(r, class, speed);
            let pts: Vec<(f64, f64)> = aggs
                .iter()
                .map(|a| (a.tire_load_ratio(), a.wk_rms()))
                .collect();
            let points = aggs
                .iter()
                .map(|a| ScatterPoint {
                    x: a.tire_load_ratio(),
                    y: a.wk_rms(),
                    x_spread: a.std[2],
                    y_spread: a.std[0],
                    size: if hi > lo {
                        (a.travel_rms() - lo) / (hi - lo)
                    } else {
                        0.5
                    },
                    group: r
                        .candidates
                        .iter()
                        .position(|(l, _)| *l == a.configuration)
                        .unwrap_or(0),
                })
                .collect();
            panels.push(ScatterPanel {
                title: format!("class {class:?}"),
                points,
                front: pareto_front(&pts),
            });
        }
        let path = out.join(speed_file(speed));
        scatter_panels(
            &path,
            &format!(
                "Comfort vs road holding at {speed} m/s (mean over {} seeds, bars ±1 s.d.)",
                r.options.seeds.len()
            ),
            "RMS dynamic tyre load / static",
            "Wk RMS [m/s²]",
            &panels,
            &groups,
            &format!(
                "marker area: travel RMS {:.1}–{:.1} mm; line: Pareto front",
                lo * 1e3,
                hi * 1e3
            ),
        )
        .map_err(|e| format!("cannot draw {}: {e}", path.display()))?;
    }
    Ok(())
}

/// Gain of `new` over `old` in `metric` (index into [`METRICS`]) per seed, as 1 − new/old:
/// (mean, min, max) over the seeds the two share.
fn paired_gain(
    r: &ControlStudyResults,
    new: &Aggregate,
    old: &Aggregate,
    metric: usize,
) -> (f64, f64, f64) {
    let pick = |a: &Aggregate| -> Vec<&RunRow> {
        r.rows
            .iter()
            .filter(|x| {
                x.class == a.class && x.speed == a.speed && x.configuration == a.configuration
            })
            .collect()
    };
    let (n, o) = (pick(new), pick(old));
    let gains: Vec<f64> = n
        .iter()
        .filter_map(|x| {
            o.iter()
                .find(|y| y.seed == x.seed)
                .map(|y| 1.0 - x.metrics()[metric] / y.metrics()[metric])
        })
        .collect();
    let (m, _) = mean_std(&gains);
    let lo = gains.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = gains.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (m, lo, hi)
}

fn pct(g: (f64, f64, f64)) -> String {
    format!(
        "{:+.1} % (seeds {:+.1} … {:+.1} %)",
        100.0 * g.0,
        100.0 * g.1,
        100.0 * g.2
    )
}

/// The markdown report: the grid, then per (class, speed) which candidate wins on comfort, on
/// road holding and on working space, the Pareto front, and how much the best controller gains
/// over the best fixed setting (paired over the seeds); all computed from the rows.
pub fn report(r: &ControlStudyResults) -> String {
    let o = &r.options;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Control study: fixed settings, passive car and controllers\n"
    );
    let _ =
        writeln!(
        s,
        "ISO 8608 classes {}, speeds {} m/s, seeds {}; {} s per run at dt = {} s, exact solver, \
         slack tyre (the wheel may leave the road). {} candidates, {} runs. Figures are means \
         over the seeds; ± is the seeds' standard deviation. Gains are 1 − controller/fixed, \
         computed per seed on the same road and averaged (range over the seeds in brackets).\n",
        o.classes.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", "),
        o.speeds.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "),
        o.seeds.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "),
        o.duration,
        o.dt,
        r.candidates.len(),
        r.rows.len()
    );
    let has_controllers = r
        .candidates
        .iter()
        .any(|c| c.1 == CandidateKind::Controller);
    if !has_controllers {
        let _ = writeln!(
            s,
            "No controller was run: fixed settings and passive cars only.\n"
        );
    }
    let _ = writeln!(s, "## Winners\n");
    let _ = writeln!(
        s,
        "| class | speed [m/s] | best comfort (Wk RMS [m/s²]) | best road holding (tyre load ratio) | least travel RMS [mm] | Pareto front | max airborne [%] |"
    );
    let _ = writeln!(s, "|---|---:|---|---|---|---|---:|");
    let mut gains = String::new();
    let mut summary: Vec<String> = Vec::new();
    for &class in &o.classes {
        for &speed in &o.speeds {
            let aggs = cell(r, class, speed);
            let (Some(comfort), Some(holding), Some(travel)) = (
                best(&aggs, Aggregate::wk_rms),
                best(&aggs, Aggregate::tire_load_ratio),
                best(&aggs, Aggregate::travel_rms),
            ) else {
                continue;
            };
            let pts: Vec<(f64, f64)> = aggs
                .iter()
                .map(|a| (a.tire_load_ratio(), a.wk_rms()))
                .collect();
            let front: Vec<String> = pareto_front(&pts)
                .into_iter()
                .map(|i| format!("`{}`", aggs[i].configuration))
                .collect();
            let airborne = aggs.iter().map(|a| a.mean[5]).fold(0.0, f64::max);
            let _ = writeln!(
                s,
                "| {class:?} | {speed} | `{}` {:.4} ± {:.4} | `{}` {:.4} ± {:.4} | `{}` {:.2} | {} | {:.2} |",
                comfort.configuration,
                comfort.wk_rms(),
                comfort.std[0],
                holding.configuration,
                holding.tire_load_ratio(),
                holding.std[2],
                travel.configuration,
                travel.travel_rms() * 1e3,
                front.join(", "),
                airborne * 100.0
            );
            let of = |k: CandidateKind| -> Vec<&Aggregate> {
                aggs.iter().copied().filter(|a| a.kind == k).collect()
            };
            let fixed = of(CandidateKind::Fixed);
            let ctl = of(CandidateKind::Controller);
            let (Some(fc), Some(fh)) = (
                best(&fixed, Aggregate::wk_rms),
                best(&fixed, Aggregate::tire_load_ratio),
            ) else {
                continue;
            };
            let (Some(cc), Some(ch)) = (
                best(&ctl, Aggregate::wk_rms),
                best(&ctl, Aggregate::tire_load_ratio),
            ) else {
                continue;
            };
            let gc = paired_gain(r, cc, fc, 0);
            let gh = paired_gain(r, ch, fh, 2);
            // A controller that beats every fixed setting on both at once.
            let dominating: Vec<String> = ctl
                .iter()
                .filter(|c| {
                    fixed.iter().all(|f| {
                        c.wk_rms() < f.wk_rms() && c.tire_load_ratio() < f.tire_load_ratio()
                    })
                })
                .map(|c| format!("`{}`", c.configuration))
                .collect();
            let _ = writeln!(
                gains,
                "| {class:?} | {speed} | `{}` {:.4} | `{}` {:.4} | {} | `{}` {:.4} | `{}` {:.4} | {} | {} |",
                fc.configuration,
                fc.wk_rms(),
                cc.configuration,
                cc.wk_rms(),
                pct(gc),
                fh.configuration,
                fh.tire_load_ratio(),
                ch.configuration,
                ch.tire_load_ratio(),
                pct(gh),
                if dominating.is_empty() { "none".into() } else { dominating.join(", ") }
            );
            let verdict = |what: &str, g: (f64, f64, f64), ctl: &str, fixed: &str| {
                if g.0 > 0.0 {
                    format!(
                        "{what}: controller `{ctl}` wins, {:.1} % better than `{fixed}`",
                        100.0 * g.0
                    )
                } else {
                    format!(
                        "{what}: fixed `{fixed}` wins, the best controller (`{ctl}`) is {:.1} % worse",
                        -100.0 * g.0
                    )
                }
            };
            summary.push(format!(
                "class {class:?} at {speed} m/s: {}; {}",
                verdict("comfort", gc, &cc.configuration, &fc.configuration),
                verdict("road holding", gh, &ch.configuration, &fh.configuration)
            ));
        }
    }
    if has_controllers {
        let _ = writeln!(s, "\n## Best controller against the best fixed setting\n");
        let _ = writeln!(
            s,
            "Comfort: the fixed Table 2 setting and the controller with the lowest mean Wk RMS; \
             road holding: those with the lowest mean RMS tyre load ratio. A positive gain means \
             the controller is better. \"Beats every fixed setting on both\": a controller with \
             lower Wk RMS *and* lower tyre load than each fixed setting.\n"
        );
        let _ = writeln!(
            s,
            "| class | speed [m/s] | best fixed, Wk RMS | best controller, Wk RMS | comfort gain | best fixed, tyre load | best controller, tyre load | road-holding gain | beats every fixed setting on both |"
        );
        let _ = writeln!(s, "|---|---:|---|---|---|---|---|---|---|");
        s.push_str(&gains);
        let _ = writeln!(s, "\n## In one line per cell\n");
        for line in summary {
            let _ = writeln!(s, "- {line}");
        }
    }
    let _ = writeln!(s, "\n## Every candidate (mean over seeds)\n");
    for &class in &o.classes {
        let _ = writeln!(s, "### Class {class:?}\n");
        let mut header = "| candidate |".to_string();
        let mut rule = "|---|".to_string();
        for v in &o.speeds {
            let _ = write!(header, " {v} m/s: Wk / tyre / travel mm / air % |");
            rule.push_str("---|");
        }
        let _ = writeln!(s, "{header}\n{rule}");
        for (label, _) in &r.candidates {
            let mut line = format!("| `{label}` |");
            for &v in &o.speeds {
                if let Some(a) = cell(r, class, v).iter().find(|a| a.configuration == *label) {
                    let _ = write!(
                        line,
                        " {:.4} / {:.3} / {:.2} / {:.2} |",
                        a.wk_rms(),
                        a.tire_load_ratio(),
                        a.travel_rms() * 1e3,
                        a.mean[5] * 100.0
                    );
                }
            }
            let _ = writeln!(s, "{line}");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "Figures: {} (x: RMS dynamic tyre load over static, y: Wk RMS, marker area: travel RMS).",
        o.speeds
            .iter()
            .map(|v| format!("`{}`", speed_file(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s
}
