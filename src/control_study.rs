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

use crate::control::{ControllerSpec, LawKind, SemiActive};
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

    /// Static tyre load of the candidate's car \[N\].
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
    // The defaults are ControllerSpec's, the one mapping from a law's name to a controller.
    LawKind::ALL
        .into_iter()
        .map(|kind| Candidate::Controlled {
            label: kind.name().to_string(),
            model,
            controller: ControllerSpec::new(kind)
                .build()
                .expect("the default tunings are in range"),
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
    /// Length of each run \[s\].
    pub duration: f64,
    /// Step (and sample interval) \[s\].
    pub dt: f64,
}

impl ControlStudyOptions {
    /// Default run length \[s\]: at 10 m/s (600 m of road) the seed-to-seed spread of the Wk RMS
    /// is ≤ 2.5 % for every fixed setting, passive car and class (the mean moves ≤ 1.1 % from 60 to 120 s; see the
    /// README's "Control study" section for the measurement).
    pub const DEFAULT_DURATION: f64 = 60.0;
    /// Most seeds per (class, speed).
    pub const MAX_SEEDS: usize = 1000;
    /// Most speeds.
    pub const MAX_SPEEDS: usize = 100;

    /// Parses the study's seeds for option `field`: a count N is seeds 1 … N (`3`: 1, 2, 3),
    /// text with `..` or `,` a list of seeds as the sweep reads its seeds
    /// ([`crate::sweep::parse_integers`]: `1..3,7` is 1, 2, 3, 7). A count is 1 …
    /// [`Self::MAX_SEEDS`] (a list is checked by [`Self::check`]).
    pub fn parse_seeds(field: &str, text: &str) -> Result<Vec<u64>, String> {
        if text.contains("..") || text.contains(',') {
            return crate::sweep::parse_integers(field, text);
        }
        let n = crate::sweep::parse_integers(field, text)?[0];
        if !(1..=Self::MAX_SEEDS as u64).contains(&n) {
            return Err(format!(
                "{field}: {n} seeds, needs 1 … {} (a list of seeds: `1..3` or `1,5`)",
                Self::MAX_SEEDS
            ));
        }
        Ok((1..=n).collect())
    }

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
        for (i, s) in self.seeds.iter().enumerate() {
            if self.seeds[..i].contains(s) {
                return Err(format!("--seeds: seed {s} is given twice"));
            }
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
    /// Mean travel RMS \[m\].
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
    crate::domain::create_out_folder(out)?;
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
/// `<metric>_std` for each of [`METRICS`] (`_std` empty over a single seed).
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
            let _ = write!(s, ",{:e},", m + 0.0);
            // One seed has no sample spread: an empty cell, not a 0 that reads as "no scatter".
            if a.seeds >= 2 {
                let _ = write!(s, "{:e}", d + 0.0);
            }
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

/// One candidate's figures in one (class, speed) cell over the seeds every candidate of the
/// cell ran ([`PairedCell::seeds`]): the one basis of every comparison in the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Paired {
    /// Candidate label.
    pub configuration: String,
    /// Candidate kind.
    pub kind: CandidateKind,
    /// The six figures ([`METRICS`] order) of each shared seed, in the order of the seeds.
    pub per_seed: Vec<[f64; 6]>,
    /// Mean of each figure over the shared seeds.
    pub mean: [f64; 6],
    /// Sample standard deviation (n − 1) over the shared seeds (0 for one seed).
    pub std: [f64; 6],
}

/// Every candidate of one (class, speed) cell on the seeds they all ran.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedCell {
    /// The seeds every candidate of the cell ran (in the order the first candidate's rows
    /// give them); empty when they share none.
    pub seeds: Vec<u64>,
    /// One entry per candidate of the cell, in the order of the aggregates.
    pub candidates: Vec<Paired>,
}

impl PairedCell {
    /// The cell of `class` at `speed` in `r`: its candidates' figures on their shared seeds.
    pub fn of(r: &ControlStudyResults, class: IsoClass, speed: f64) -> Self {
        #[cfg(test)]
        tests::CELLS_BUILT.with(|n| n.set(n.get() + 1));
        let aggs = cell(r, class, speed);
        let mut figures: std::collections::HashMap<(&str, u64), [f64; 6]> =
            std::collections::HashMap::new();
        let mut first_seeds: Vec<u64> = Vec::new();
        for x in r
            .rows
            .iter()
            .filter(|x| x.class == class && x.speed == speed)
        {
            figures
                .entry((&x.configuration, x.seed))
                .or_insert(x.metrics());
            if aggs
                .first()
                .is_some_and(|a| a.configuration == x.configuration)
                && !first_seeds.contains(&x.seed)
            {
                first_seeds.push(x.seed);
            }
        }
        let seeds: Vec<u64> = first_seeds
            .into_iter()
            .filter(|s| {
                aggs.iter()
                    .all(|a| figures.contains_key(&(a.configuration.as_str(), *s)))
            })
            .collect();
        let candidates = aggs
            .iter()
            .map(|a| {
                let per_seed: Vec<[f64; 6]> = seeds
                    .iter()
                    .map(|s| figures[&(a.configuration.as_str(), *s)])
                    .collect();
                let mut mean = [f64::NAN; 6];
                let mut std = [f64::NAN; 6];
                for i in 0..6 {
                    let v: Vec<f64> = per_seed.iter().map(|f| f[i]).collect();
                    (mean[i], std[i]) = mean_std(&v);
                }
                Paired {
                    configuration: a.configuration.clone(),
                    kind: a.kind,
                    per_seed,
                    mean,
                    std,
                }
            })
            .collect();
        Self { seeds, candidates }
    }

    /// The candidates for which `keep` holds.
    fn of_kind(&self, keep: impl Fn(CandidateKind) -> bool) -> Vec<&Paired> {
        self.candidates.iter().filter(|p| keep(p.kind)).collect()
    }
}

/// The entry of `of` with the smallest mean of `metric` (index into [`METRICS`]) over the
/// shared seeds (ties: the first; NaN never wins).
fn best<'a>(of: &[&'a Paired], metric: usize) -> Option<&'a Paired> {
    of.iter()
        .copied()
        .filter(|a| !a.mean[metric].is_nan())
        .fold(None, |b: Option<&Paired>, a| match b {
            Some(b) if b.mean[metric] <= a.mean[metric] => Some(b),
            _ => Some(a),
        })
}

/// `p`'s mean of `metric` (scaled by `scale`) with its spread over the seeds, or "1 seed, no
/// spread".
fn with_spread(p: &Paired, metric: usize, scale: f64, digits: usize) -> String {
    let m = p.mean[metric] * scale;
    if p.per_seed.len() < 2 {
        format!("{m:.digits$} (1 seed, no spread)")
    } else {
        format!("{m:.digits$} ± {:.digits$}", p.std[metric] * scale)
    }
}

fn speed_file(speed: f64) -> String {
    format!("pareto_{speed}mps.svg")
}

/// The comfort–road-holding points of a cell on the report's one basis (means over the seeds
/// every candidate ran, [`PairedCell`]): per candidate (RMS tyre load ratio, Wk RMS), in the
/// cell's candidate order, and the indices of their Pareto front. The report's front and the
/// figure's both come from here, so they name the same front.
pub fn paired_front(pc: &PairedCell) -> (Vec<(f64, f64)>, Vec<usize>) {
    let pts: Vec<(f64, f64)> = pc
        .candidates
        .iter()
        .map(|a| (a.mean[2], a.mean[0]))
        .collect();
    let front = pareto_front(&pts);
    (pts, front)
}

/// The panels of `pareto_<speed>mps.svg`, one per class: every candidate at its paired means
/// ([`paired_front`]: the basis of the report), bars ±1 s.d. over the shared seeds, marker area
/// from the travel RMS (scaled over the speed's cells), the Pareto front joined. A cell whose
/// candidates share no seed gets an empty panel that says so.
pub fn pareto_panels(r: &ControlStudyResults, speed: f64) -> Vec<ScatterPanel> {
    panels_of(r, &speed_cells(r, speed))
}

/// The panels of one speed's paired cells and travel range (see [`pareto_panels`]).
fn panels_of(
    r: &ControlStudyResults,
    (cells, (lo, hi)): &(Vec<(IsoClass, PairedCell)>, (f64, f64)),
) -> Vec<ScatterPanel> {
    let (lo, hi) = (*lo, *hi);
    cells
        .iter()
        .map(|(class, pc)| {
            if pc.seeds.is_empty() {
                return ScatterPanel {
                    title: format!("class {class:?}: no paired seeds"),
                    points: Vec::new(),
                    front: Vec::new(),
                };
            }
            let (_, front) = paired_front(pc);
            let points = pc
                .candidates
                .iter()
                .map(|a| ScatterPoint {
                    x: a.mean[2],
                    y: a.mean[0],
                    x_spread: a.std[2],
                    y_spread: a.std[0],
                    size: if hi > lo {
                        (a.mean[3] - lo) / (hi - lo)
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
            ScatterPanel {
                title: format!(
                    "class {class:?} ({} seed{})",
                    pc.seeds.len(),
                    if pc.seeds.len() == 1 { "" } else { "s" }
                ),
                points,
                front,
            }
        })
        .collect()
}

/// The paired cells of every class at `speed`, and the least and largest paired mean travel
/// RMS among them [m] (the figure's marker-area scale).
fn speed_cells(r: &ControlStudyResults, speed: f64) -> (Vec<(IsoClass, PairedCell)>, (f64, f64)) {
    let cells: Vec<(IsoClass, PairedCell)> = r
        .options
        .classes
        .iter()
        .map(|&class| (class, PairedCell::of(r, class, speed)))
        .collect();
    let range = cells
        .iter()
        .flat_map(|(_, pc)| pc.candidates.iter().map(|a| a.mean[3]))
        .filter(|t| !t.is_nan())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
            (lo.min(t), hi.max(t))
        });
    (cells, range)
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
        // Each speed's paired cells built once, for the panels and the marker scale.
        let cells = speed_cells(r, speed);
        let panels = panels_of(r, &cells);
        let (lo, hi) = cells.1;
        let path = out.join(speed_file(speed));
        scatter_panels(
            &path,
            &format!(
                "Comfort vs road holding at {speed} m/s (mean over the seeds every candidate \
                 ran, bars ±1 s.d.)"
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

/// Gain of `new` over `old` in `metric` (index into [`METRICS`]) on the shared seeds:
/// 1 − mean(new)/mean(old) of the means over the same seeds (so its sign says which of the two
/// means is lower, the basis the winners are picked on), and the least and largest per-seed
/// gain 1 − new/old.
pub fn paired_gain(new: &Paired, old: &Paired, metric: usize) -> (f64, f64, f64) {
    let g = 1.0 - new.mean[metric] / old.mean[metric];
    let per_seed = new
        .per_seed
        .iter()
        .zip(&old.per_seed)
        .map(|(n, o)| 1.0 - n[metric] / o[metric]);
    let lo = per_seed.clone().fold(f64::INFINITY, f64::min);
    let hi = per_seed.fold(f64::NEG_INFINITY, f64::max);
    (g, lo, hi)
}

/// A gain in percent, with the per-seed range when there are several seeds.
fn pct(g: (f64, f64, f64), seeds: usize) -> String {
    if seeds < 2 {
        format!("{:+.1} % (1 seed)", 100.0 * g.0)
    } else {
        format!(
            "{:+.1} % (seeds {:+.1} … {:+.1} %)",
            100.0 * g.0,
            100.0 * g.1,
            100.0 * g.2
        )
    }
}

/// `kind `label``, e.g. "passive `passive-k1+k2`".
fn named(p: &Paired) -> String {
    format!("{} `{}`", p.kind.name(), p.configuration)
}

/// The one-line verdict on `what` (metric index `metric`) between the best controller `ctl`
/// and the best other candidate `other` (fixed setting or passive car).
fn verdict(what: &str, metric: usize, ctl: &Paired, other: &Paired) -> String {
    let g = paired_gain(ctl, other, metric);
    if g.0 > 0.0 {
        format!(
            "{what}: controller `{}` wins, {:.1} % better than the best other candidate, {}",
            ctl.configuration,
            100.0 * g.0,
            named(other)
        )
    } else {
        format!(
            "{what}: {} wins (best of every fixed setting and passive car), the best controller \
             (`{}`) is {:.1} % worse",
            named(other),
            ctl.configuration,
            -100.0 * g.0
        )
    }
}

/// The markdown report: the grid, then per (class, speed) which candidate wins on comfort, on
/// road holding and on working space, the Pareto front, and how much the best controller gains
/// over the best other candidate (every fixed setting and passive car). Every comparison is on
/// one basis, the means over the seeds every candidate of the cell ran ([`PairedCell`]); a
/// cell whose candidates share no seed says so instead.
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
         slack tyre (the wheel may leave the road). {} candidates, {} runs.\n\n\
         Every comparison below (winners, Pareto front, gains, verdicts) is on one basis: per \
         class and speed, the means over the seeds every candidate ran (paired: the same \
         roads). ± is the seeds' standard deviation. A gain is 1 − controller/other of those \
         means (positive: the controller is better); in brackets the range of the per-seed \
         gains.\n",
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
        "| class | speed [m/s] | seeds | best comfort (Wk RMS [m/s²]) | best road holding (tyre load ratio) | least travel RMS [mm] | Pareto front | max airborne [%] |"
    );
    let _ = writeln!(s, "|---|---:|---:|---|---|---|---|---:|");
    let mut gains = String::new();
    let mut summary: Vec<String> = Vec::new();
    for &class in &o.classes {
        for &speed in &o.speeds {
            let pc = PairedCell::of(r, class, speed);
            if pc.candidates.is_empty() {
                continue;
            }
            if pc.seeds.is_empty() {
                let _ = writeln!(
                    s,
                    "| {class:?} | {speed} | 0 | no paired seeds: the candidates share no road seed | | | | |"
                );
                summary.push(format!(
                    "class {class:?} at {speed} m/s: no paired seeds (the candidates share no \
                     road seed), no verdict"
                ));
                continue;
            }
            let all: Vec<&Paired> = pc.candidates.iter().collect();
            let (Some(comfort), Some(holding), Some(travel)) =
                (best(&all, 0), best(&all, 2), best(&all, 3))
            else {
                continue;
            };
            let front: Vec<String> = paired_front(&pc)
                .1
                .into_iter()
                .map(|i| format!("`{}`", all[i].configuration))
                .collect();
            let airborne = all.iter().map(|a| a.mean[5]).fold(0.0, f64::max);
            let _ = writeln!(
                s,
                "| {class:?} | {speed} | {} | `{}` {} | `{}` {} | `{}` {:.2} | {} | {:.2} |",
                pc.seeds.len(),
                comfort.configuration,
                with_spread(comfort, 0, 1.0, 4),
                holding.configuration,
                with_spread(holding, 2, 1.0, 4),
                travel.configuration,
                travel.mean[3] * 1e3,
                front.join(", "),
                airborne * 100.0
            );
            let others = pc.of_kind(|k| k != CandidateKind::Controller);
            let ctl = pc.of_kind(|k| k == CandidateKind::Controller);
            let (Some(oc), Some(oh), Some(cc), Some(ch)) = (
                best(&others, 0),
                best(&others, 2),
                best(&ctl, 0),
                best(&ctl, 2),
            ) else {
                continue;
            };
            // A controller that beats every other candidate on both at once.
            let dominating: Vec<String> = ctl
                .iter()
                .filter(|c| {
                    others
                        .iter()
                        .all(|f| c.mean[0] < f.mean[0] && c.mean[2] < f.mean[2])
                })
                .map(|c| format!("`{}`", c.configuration))
                .collect();
            let n = pc.seeds.len();
            let _ = writeln!(
                gains,
                "| {class:?} | {speed} | {} {:.4} | `{}` {:.4} | {} | {} {:.4} | `{}` {:.4} | {} | {} |",
                named(oc),
                oc.mean[0],
                cc.configuration,
                cc.mean[0],
                pct(paired_gain(cc, oc, 0), n),
                named(oh),
                oh.mean[2],
                ch.configuration,
                ch.mean[2],
                pct(paired_gain(ch, oh, 2), n),
                if dominating.is_empty() { "none".into() } else { dominating.join(", ") }
            );
            summary.push(format!(
                "class {class:?} at {speed} m/s: {}; {}",
                verdict("comfort", 0, cc, oc),
                verdict("road holding", 2, ch, oh)
            ));
        }
    }
    if has_controllers {
        let _ = writeln!(s, "\n## Best controller against the best other candidate\n");
        let _ = writeln!(
            s,
            "Comfort: of every fixed Table 2 setting and passive car (\"other\"), and of the \
             controllers, the one with the lowest mean Wk RMS; road holding: those with the \
             lowest mean RMS tyre load ratio. A positive gain means the controller is better. \
             \"Beats every other on both\": a controller with lower Wk RMS *and* lower tyre \
             load than each fixed setting and passive car.\n"
        );
        let _ = writeln!(
            s,
            "| class | speed [m/s] | best other, Wk RMS | best controller, Wk RMS | comfort gain | best other, tyre load | best controller, tyre load | road-holding gain | beats every other on both |"
        );
        let _ = writeln!(s, "|---|---:|---|---|---|---|---|---|---|");
        s.push_str(&gains);
        let _ = writeln!(s, "\n## In one line per cell\n");
        for line in summary {
            let _ = writeln!(s, "- {line}");
        }
    } else if summary.iter().any(|l| l.contains("no paired seeds")) {
        let _ = writeln!(s);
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

#[cfg(test)]
mod tests {
    use super::*;

    thread_local! {
        /// How many [`PairedCell`]s this thread has built (counted by [`PairedCell::of`]).
        pub(super) static CELLS_BUILT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
    }

    /// `write_pareto_figures` builds each speed's paired cells once: one per class and speed
    /// (it built them twice, once for the panels and once for the marker scale). A count, exact.
    #[test]
    fn pareto_figures_build_each_cell_once() {
        let options = ControlStudyOptions {
            classes: vec![IsoClass::A, IsoClass::B],
            speeds: vec![10.0, 20.0, 30.0],
            seeds: vec![1],
            duration: 0.05,
            dt: 1e-3,
        };
        let cands = candidates(&ParameterSet::default());
        let rows = run_rows(&cands, &options).unwrap();
        let aggregates = aggregate(&rows);
        let r = ControlStudyResults {
            options,
            candidates: cands.iter().map(|c| (c.label(), c.kind())).collect(),
            rows,
            aggregates,
        };
        let dir = tempfile::tempdir().unwrap();
        CELLS_BUILT.with(|n| n.set(0));
        write_pareto_figures(&r, dir.path()).unwrap();
        assert_eq!(CELLS_BUILT.with(|n| n.get()), 2 * 3);
        for speed in [10.0, 20.0, 30.0] {
            assert!(dir.path().join(speed_file(speed)).exists());
        }
    }
}
