//! Many runs on all cores: [`sweep`] hands batches of [`LANES`] cases to rayon's thread pool and
//! keeps of each run only what `summarize` makes of it, so a sweep of thousands of runs holds at
//! most one batch of trajectories per thread.
//!
//! The thread count is rayon's: all cores by default, `RAYON_NUM_THREADS`, or a pool of your own
//! (`rayon::ThreadPoolBuilder::new().num_threads(n).build()?.install(|| sweep(..))`). Results are
//! in case order and do not depend on the thread count (each run is computed by one thread,
//! bit for bit as [`crate::simulate()`] computes it).

use crate::batch::{simulate_batch, BatchCase, LANES};
use crate::models::QuarterCarModel;
use crate::simulate::{RunOptions, Trajectory};
use crate::solver::SolverError;
use rayon::prelude::*;

/// Runs every case (see [`simulate_batch`]) on all cores and returns, in case order,
/// `summarize(case index, trajectory)` or the run's error.
pub fn sweep<M, R, F, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
    summarize: F,
) -> Vec<Result<R, SolverError>>
where
    M: QuarterCarModel<N> + Clone + Sync,
    R: Send,
    F: Fn(usize, &Trajectory) -> R + Sync,
{
    cases
        .par_chunks(LANES)
        .enumerate()
        .flat_map_iter(|(c, chunk)| {
            let summarize = &summarize;
            simulate_batch(chunk, opts)
                .into_iter()
                .enumerate()
                .map(move |(l, r)| r.map(|t| summarize(c * LANES + l, &t)))
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Design sweeps: grids of CS cars over ISO 8608 roads, one summary row per run.
// ---------------------------------------------------------------------------------------------

use crate::domain::{check_run, short, Quantity};
use crate::lift_off::{simulate_with_contact, TireContact};
use crate::metrics::{ride_metrics, RideSummary};
use crate::models::ChangingStiffnessModel;
use crate::orifice::c1_for_openings;
use crate::params::{ChangingStiffnessParams, ParamError};
use crate::road::{GridSampled, IsoClass, IsoRoad};
use crate::simulate::DamperControl;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Most cases one sweep may hold (a grid that expands beyond it is refused before any work).
pub const MAX_SWEEP_CASES: usize = 100_000;

/// Most time steps one sweep may take in all, Σ t_end/dt over its cases: 10⁹, a few hours on
/// two cores at the ~20 µs a slack-tyre step costs here (`benches/sweep.rs`).
pub const MAX_SWEEP_STEPS: u64 = 1_000_000_000;

/// How a case sets the variable damper c1 (before [`SweepCase::damper_scale`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DamperSetting {
    /// Orifice openings, c1 from the paper's Table 2 ([`c1_for_openings`]).
    Openings(u32),
    /// c1 directly [N·s/m].
    C1(f64),
}

impl DamperSetting {
    /// The setting's c1 [N·s/m] (unscaled); an opening count Table 2 does not list is an
    /// error naming `openings`.
    pub fn c1(self) -> Result<f64, ParamError> {
        match self {
            Self::C1(c) => Ok(c),
            Self::Openings(n) => c1_for_openings(n).map_err(|e| ParamError::Invalid {
                field: "openings".into(),
                reason: e.to_string(),
            }),
        }
    }

    /// The opening count, `None` for a c1 given directly.
    pub fn openings(self) -> Option<u32> {
        match self {
            Self::Openings(n) => Some(n),
            Self::C1(_) => None,
        }
    }
}

/// One run of a sweep: the CS car `base` with k2, m3 and c1 replaced, over an ISO 8608 road,
/// from static equilibrium. Plain data (`Clone`, `Send`, serialisable), so a case can be sent
/// to another process or machine and run there with the same result, bit for bit.
///
/// The run ([`run_case`]): c1 = `damper`'s c1 × `damper_scale`; the road is
/// `IsoRoad::new(class, speed, seed)` tabulated on the run's grid ([`GridSampled`], t = k·dt
/// for k = 0…n + 1 with n = t_end/dt, as the study does); [`simulate_with_contact`] with the
/// slack tyre (or the bonded one), and [`ride_metrics`] of the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepCase {
    /// The car's other parameters (m1, m2, k1, k3, c2); its k2, m3 and c1 are replaced.
    pub base: ChangingStiffnessParams,
    /// Central spring k2 [N/m].
    pub k2: f64,
    /// Inner mass m3 [kg].
    pub m3: f64,
    /// The damper setting.
    pub damper: DamperSetting,
    /// Factor on the damper's force (on c1: the run's c1 is the setting's times it), ≥ 0.
    pub damper_scale: f64,
    /// ISO 8608 roughness class.
    #[serde(with = "class_letter")]
    pub class: IsoClass,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Seed of the road's random phases.
    pub seed: u64,
    /// Run length [s].
    pub t_end: f64,
    /// Step and sample interval [s].
    pub dt: f64,
    /// Whether the tyre goes slack instead of pulling (the wheel may lift off; see
    /// [`crate::lift_off`]). `false`: the paper's bonded tyre.
    pub slack_tire: bool,
}

/// [`IsoClass`] as its letter in serialised cases and rows.
mod class_letter {
    use crate::road::IsoClass;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(c: &IsoClass, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&format!("{c:?}"))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<IsoClass, D::Error> {
        let s = String::deserialize(d)?;
        IsoClass::from_letter(&s).ok_or_else(|| {
            serde::de::Error::custom(format!("ISO 8608 class `{s}` is not one of A–H"))
        })
    }
}

/// Why a case did not give a row: its input (the field named) or its run. Plain data.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
#[error("{message}")]
pub struct SweepError {
    /// One line: the field and the reason, or what stopped the run.
    pub message: String,
}

impl SweepError {
    fn new(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
        }
    }
}

impl From<ParamError> for SweepError {
    fn from(e: ParamError) -> Self {
        Self::new(match e {
            ParamError::Invalid { field, reason } => format!("{field}: {reason}"),
            other => other.to_string(),
        })
    }
}

impl SweepCase {
    /// A case of Table 1's car (k2, m3 and c1 at 2 openings as Table 1 and 2 give them) on an
    /// ISO class C road at 20 m/s, seed 1, 20 s at 1 ms with the slack tyre.
    pub fn table_1() -> Self {
        let base = ChangingStiffnessParams::default();
        Self {
            base,
            k2: base.k2,
            m3: base.m3,
            damper: DamperSetting::Openings(2),
            damper_scale: 1.0,
            class: IsoClass::C,
            speed: 20.0,
            seed: 1,
            t_end: 20.0,
            dt: 1e-3,
            slack_tire: true,
        }
    }

    /// The c1 the run uses: the setting's times the scale [N·s/m] (validate first).
    pub fn c1(&self) -> Result<f64, SweepError> {
        Ok(self.damper.c1()? * self.damper_scale)
    }

    /// The car's parameters: `base` with this case's k2, m3 and c1, every field checked
    /// against [`crate::domain`] (the error names it).
    pub fn params(&self) -> Result<ChangingStiffnessParams, SweepError> {
        let scale = self.damper_scale;
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(SweepError::new(format!(
                "damper_scale: must be a finite number ≥ 0, got {}",
                short(scale)
            )));
        }
        let c1 = self.c1()?;
        Quantity::Damping.check("c1", c1).map_err(|e| {
            let e = SweepError::from(e);
            SweepError::new(format!(
                "{e} (damper_scale {} × the setting's c1)",
                short(scale)
            ))
        })?;
        let mut p = self.base;
        p.k2 = self.k2;
        p.m3 = self.m3;
        p.c1 = c1;
        p.validate()?;
        Ok(p)
    }

    /// Checks every input of the case (parameters, speed, run length and step) before any
    /// work, and returns its parameters and number of steps.
    pub fn validate(&self) -> Result<(ChangingStiffnessParams, usize), SweepError> {
        let p = self.params()?;
        Quantity::Speed.check("speed", self.speed)?;
        let steps = check_run(self.t_end, self.dt)?;
        Ok((p, steps))
    }

    /// The case's tyre contact.
    pub fn tire(&self) -> TireContact {
        if self.slack_tire {
            TireContact::Slack
        } else {
            TireContact::Bonded
        }
    }

    /// What identifies the case's road: two cases with equal keys run over the same road.
    fn road_key(&self) -> (u8, u64, u64, u64, u64) {
        (
            self.class as u8,
            self.speed.to_bits(),
            self.seed,
            self.dt.to_bits(),
            self.t_end.to_bits(),
        )
    }

    /// The case's road (validate first): the ISO road tabulated on the run's grid.
    fn road(&self, steps: usize) -> Result<GridSampled, SweepError> {
        let iso = IsoRoad::new(self.class, self.speed, self.seed).map_err(SweepError::new)?;
        GridSampled::new(&iso, self.dt, steps + 2)
            .ok_or_else(|| SweepError::new("the ISO road cannot be tabulated on the run's grid"))
    }

    /// Runs the (validated) case over `road`.
    fn run_on(
        &self,
        params: &ChangingStiffnessParams,
        road: &GridSampled,
    ) -> Result<SweepRow, SweepError> {
        let model = ChangingStiffnessModel::new(*params);
        let opts = RunOptions {
            t_end: self.t_end,
            dt: self.dt,
            solver: crate::solver::SolverKind::Exact,
        };
        let traj = simulate_with_contact(&model, road, &opts, DamperControl::Fixed, self.tire())
            .map_err(SweepError::new)?;
        let m = ride_metrics(&traj, params.static_tire_load()).map_err(SweepError::new)?;
        let metrics = m.summary();
        if let Some(name) = metrics.first_non_finite() {
            return Err(SweepError::new(format!("the run's {name} is not finite")));
        }
        Ok(SweepRow {
            case: self.clone(),
            c1: params.c1,
            metrics,
        })
    }
}

/// The ride figures of one sweep row (the core's one summary of a run's
/// [`crate::metrics::RideMetrics`]).
pub type SweepMetrics = RideSummary;

/// One summary row: the case, the c1 it ran with, and its ride figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The case run.
    pub case: SweepCase,
    /// The c1 the run used (the setting's times the scale) [N·s/m].
    pub c1: f64,
    /// Its ride figures.
    pub metrics: SweepMetrics,
}

/// Runs one case: checks it, builds its road, simulates and summarises it (see
/// [`SweepCase`]). A refused case does no work.
pub fn run_case(case: &SweepCase) -> Result<SweepRow, SweepError> {
    let (params, steps) = case.validate()?;
    let road = case.road(steps)?;
    case.run_on(&params, &road)
}

/// Runs every case on all cores (rayon's pool, see [`sweep`]) and returns, in case order,
/// each case's row or error: what [`run_case`] gives for it, bit for bit, whatever the thread
/// count. Every case is checked before any run starts; a refused case gets its error and the
/// others run. Cases over the same road (class, speed, seed, t_end, dt) share one tabulation
/// of it. A list beyond [`MAX_SWEEP_CASES`] cases or [`MAX_SWEEP_STEPS`] steps is refused as
/// a whole (every row gets the error).
pub fn sweep_cases(cases: &[SweepCase]) -> Vec<Result<SweepRow, SweepError>> {
    let checked: Vec<_> = cases.iter().map(SweepCase::validate).collect();
    let steps: u64 = checked
        .iter()
        .filter_map(|c| c.as_ref().ok())
        .map(|(_, n)| *n as u64)
        .fold(0u64, u64::saturating_add);
    if let Err(e) = check_size(cases.len(), steps) {
        return cases.iter().map(|_| Err(e.clone())).collect();
    }
    // Cases grouped by road, in order of first appearance.
    let mut groups: BTreeMap<(u8, u64, u64, u64, u64), Vec<usize>> = BTreeMap::new();
    for (i, c) in checked.iter().enumerate() {
        if c.is_ok() {
            groups.entry(cases[i].road_key()).or_default().push(i);
        }
    }
    let groups: Vec<Vec<usize>> = groups.into_values().collect();
    let ran: Vec<Vec<(usize, Result<SweepRow, SweepError>)>> = groups
        .par_iter()
        .map(|members| {
            let first = members[0];
            let (_, n) = checked[first].as_ref().expect("checked");
            match cases[first].road(*n) {
                Ok(road) => members
                    .par_iter()
                    .map(|&i| {
                        let (p, _) = checked[i].as_ref().expect("checked");
                        (i, cases[i].run_on(p, &road))
                    })
                    .collect(),
                Err(e) => members.iter().map(|&i| (i, Err(e.clone()))).collect(),
            }
        })
        .collect();
    // Refused cases keep their error; every checked case is in exactly one group.
    let mut out: Vec<Option<Result<SweepRow, SweepError>>> =
        checked.into_iter().map(|c| c.err().map(Err)).collect();
    for (i, r) in ran.into_iter().flatten() {
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|r| r.expect("every checked case ran"))
        .collect()
}

/// Refuses a sweep of more than [`MAX_SWEEP_CASES`] cases or [`MAX_SWEEP_STEPS`] steps.
pub fn check_size(cases: usize, steps: u64) -> Result<(), SweepError> {
    if cases > MAX_SWEEP_CASES {
        return Err(SweepError::new(format!(
            "the sweep has {cases} cases, more than the {MAX_SWEEP_CASES} one sweep may hold"
        )));
    }
    if steps > MAX_SWEEP_STEPS {
        return Err(SweepError::new(format!(
            "the sweep takes {steps:.3e} steps in all, more than the {MAX_SWEEP_STEPS:.0e} one \
             sweep may take (fewer cases, shorter runs or a longer step)"
        )));
    }
    Ok(())
}

/// A grid of cases: every combination of the axes' values (the cartesian product), the rest
/// from `base` and the run settings.
///
/// Order ([`SweepGrid::cases`]): k2, then m3, damper, damper_scale, class, speed and seed,
/// the last axis varying fastest (like nested loops in that order); within an axis its
/// values in the order given. The order is part of the interface: row i of a sweep is case i.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepGrid {
    /// The car's other parameters (m1, m2, k1, k3, c2).
    pub base: ChangingStiffnessParams,
    /// k2 values [N/m].
    pub k2: Vec<f64>,
    /// m3 values [kg].
    pub m3: Vec<f64>,
    /// Damper settings.
    pub damper: Vec<DamperSetting>,
    /// Damper scales.
    pub damper_scale: Vec<f64>,
    /// Road classes.
    #[serde(with = "class_letters")]
    pub class: Vec<IsoClass>,
    /// Speeds [m/s].
    pub speed: Vec<f64>,
    /// Road seeds.
    pub seed: Vec<u64>,
    /// Run length of every case [s].
    pub t_end: f64,
    /// Step of every case [s].
    pub dt: f64,
    /// The slack tyre for every case (`false`: bonded).
    pub slack_tire: bool,
}

/// A list of [`IsoClass`] as letters.
mod class_letters {
    use crate::road::IsoClass;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(c: &[IsoClass], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(c.iter().map(|c| format!("{c:?}")))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<IsoClass>, D::Error> {
        Vec::<String>::deserialize(d)?
            .iter()
            .map(|s| {
                IsoClass::from_letter(s).ok_or_else(|| {
                    serde::de::Error::custom(format!("ISO 8608 class `{s}` is not one of A–H"))
                })
            })
            .collect()
    }
}

impl SweepGrid {
    /// The grid of the single case `case` (every axis one value): extend its axes.
    pub fn of(case: &SweepCase) -> Self {
        Self {
            base: case.base,
            k2: vec![case.k2],
            m3: vec![case.m3],
            damper: vec![case.damper],
            damper_scale: vec![case.damper_scale],
            class: vec![case.class],
            speed: vec![case.speed],
            seed: vec![case.seed],
            t_end: case.t_end,
            dt: case.dt,
            slack_tire: case.slack_tire,
        }
    }

    /// The number of cases, refused if an axis is empty or the grid holds more than
    /// [`MAX_SWEEP_CASES`] cases or [`MAX_SWEEP_STEPS`] steps (checked before expanding).
    pub fn case_count(&self) -> Result<usize, SweepError> {
        let axes = [
            ("k2", self.k2.len()),
            ("m3", self.m3.len()),
            ("damper", self.damper.len()),
            ("damper_scale", self.damper_scale.len()),
            ("class", self.class.len()),
            ("speed", self.speed.len()),
            ("seed", self.seed.len()),
        ];
        let mut n: usize = 1;
        for (name, len) in axes {
            if len == 0 {
                return Err(SweepError::new(format!("{name}: the axis has no values")));
            }
            n = n.saturating_mul(len);
        }
        let steps = check_run(self.t_end, self.dt)?;
        check_size(n, (n as u64).saturating_mul(steps as u64))?;
        Ok(n)
    }

    /// Every case, in the documented order. The grid's size is checked first; the cases'
    /// values are checked by [`sweep_cases`] (each in its own row).
    pub fn cases(&self) -> Result<Vec<SweepCase>, SweepError> {
        let mut out = Vec::with_capacity(self.case_count()?);
        for &k2 in &self.k2 {
            for &m3 in &self.m3 {
                for &damper in &self.damper {
                    for &damper_scale in &self.damper_scale {
                        for &class in &self.class {
                            for &speed in &self.speed {
                                for &seed in &self.seed {
                                    out.push(SweepCase {
                                        base: self.base,
                                        k2,
                                        m3,
                                        damper,
                                        damper_scale,
                                        class,
                                        speed,
                                        seed,
                                        t_end: self.t_end,
                                        dt: self.dt,
                                        slack_tire: self.slack_tire,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

/// The type of a column of the summary table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A double.
    Float,
    /// A whole number (unsigned, 64 bits).
    Int,
    /// UTF-8 text.
    Text,
    /// `true` / `false`.
    Bool,
}

/// The summary table's columns, in order: the row's index in the sweep (`case`), the case's
/// parameters (`openings` empty where c1 was given; `c1` the coefficient run, after the
/// scale), the run settings, the base car, the ride figures (empty on a refused or failed
/// row) and `error` (empty on a row that ran). Names and order are stable: add, never rename.
pub const SWEEP_COLUMNS: [(&str, ColumnKind); 25] = {
    use ColumnKind::{Bool, Float, Int, Text};
    [
        ("case", Int),
        ("k2", Float),
        ("m3", Float),
        ("openings", Int),
        ("c1", Float),
        ("damper_scale", Float),
        ("class", Text),
        ("speed", Float),
        ("seed", Int),
        ("t_end", Float),
        ("dt", Float),
        ("tire", Text),
        ("m1", Float),
        ("m2", Float),
        ("k1", Float),
        ("k3", Float),
        ("c2", Float),
        ("wk_rms", Float),
        ("vdv", Float),
        ("tire_load_ratio", Float),
        ("travel_rms", Float),
        ("travel_peak", Float),
        ("airborne_fraction", Float),
        ("lift_off", Bool),
        ("error", Text),
    ]
};

/// One value of the summary table (`None`: empty / null).
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A [`ColumnKind::Float`] value.
    Float(Option<f64>),
    /// A [`ColumnKind::Int`] value.
    Int(Option<u64>),
    /// A [`ColumnKind::Text`] value.
    Text(Option<String>),
    /// A [`ColumnKind::Bool`] value.
    Bool(Option<bool>),
}

impl Cell {
    /// Whether the cell is empty (null).
    pub fn is_null(&self) -> bool {
        matches!(
            self,
            Cell::Float(None) | Cell::Int(None) | Cell::Text(None) | Cell::Bool(None)
        )
    }

    /// The value of a float cell.
    pub fn float(&self) -> Option<f64> {
        match self {
            Cell::Float(v) => *v,
            _ => None,
        }
    }

    /// The value of a whole-number cell.
    pub fn int(&self) -> Option<u64> {
        match self {
            Cell::Int(v) => *v,
            _ => None,
        }
    }

    /// The value of a text cell.
    pub fn text(&self) -> Option<&str> {
        match self {
            Cell::Text(v) => v.as_deref(),
            _ => None,
        }
    }

    /// The value of a boolean cell.
    pub fn bool(&self) -> Option<bool> {
        match self {
            Cell::Bool(v) => *v,
            _ => None,
        }
    }
}

/// Row `index` of the summary table, [`SWEEP_COLUMNS`]' values for `case` and its result.
pub fn row_cells(
    index: usize,
    case: &SweepCase,
    result: &Result<SweepRow, SweepError>,
) -> Vec<Cell> {
    let f = |v: f64| Cell::Float(Some(v));
    let ok = result.as_ref().ok();
    let c1 = match ok {
        Some(r) => Some(r.c1),
        None => case.c1().ok(),
    };
    let b = &case.base;
    let mut cells = vec![
        Cell::Int(Some(index as u64)),
        f(case.k2),
        f(case.m3),
        Cell::Int(case.damper.openings().map(u64::from)),
        Cell::Float(c1),
        f(case.damper_scale),
        Cell::Text(Some(format!("{:?}", case.class))),
        f(case.speed),
        Cell::Int(Some(case.seed)),
        f(case.t_end),
        f(case.dt),
        Cell::Text(Some(
            if case.slack_tire { "slack" } else { "bonded" }.into(),
        )),
        f(b.m1),
        f(b.m2),
        f(b.k1),
        f(b.k3),
        f(b.c2),
    ];
    match ok {
        Some(r) => cells.extend(r.metrics.values().map(f)),
        None => cells.extend([None; 6].map(Cell::Float)),
    }
    cells.push(Cell::Bool(ok.map(|r| r.metrics.lift_off)));
    cells.push(Cell::Text(result.as_ref().err().map(|e| e.message.clone())));
    debug_assert_eq!(cells.len(), SWEEP_COLUMNS.len());
    cells
}

/// Writes the summary table as CSV: a header of [`SWEEP_COLUMNS`], one row per case in
/// case order (`results[i]` is case i's), numbers in shortest round-trip form (every bit
/// survives), empty cells for missing values, text quoted where it holds a comma or quote.
pub fn write_csv<W: std::io::Write>(
    cases: &[SweepCase],
    results: &[Result<SweepRow, SweepError>],
    w: W,
) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(w);
    let header: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.0).collect();
    writeln!(w, "{}", header.join(","))?;
    for (i, (case, r)) in cases.iter().zip(results).enumerate() {
        let cells: Vec<String> = row_cells(i, case, r)
            .into_iter()
            .map(|c| match c {
                // `+ 0.0` writes −0 as 0.
                Cell::Float(v) => v.map_or(String::new(), |v| format!("{}", v + 0.0)),
                Cell::Int(v) => v.map_or(String::new(), |v| v.to_string()),
                Cell::Bool(v) => v.map_or(String::new(), |v| v.to_string()),
                Cell::Text(v) => v.map_or(String::new(), |t| csv_text(&t)),
            })
            .collect();
        writeln!(w, "{}", cells.join(","))?;
    }
    w.flush()
}

/// A CSV field: as is, or quoted (quotes doubled) if it holds a comma, quote or line break.
fn csv_text(t: &str) -> String {
    if t.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}

/// Parses a list of numbers for axis `field`: comma-separated items, each a number (see
/// [`crate::domain::parse_number`]) or a range `A..B:N` (N ≥ 2 evenly spaced values from A to
/// B, both included). Every value is checked against `q`; at most [`MAX_SWEEP_CASES`]
/// values. The error is one line naming the field and the item.
pub fn parse_values(field: &str, text: &str, q: Quantity) -> Result<Vec<f64>, String> {
    parse_values_with(field, text, |v| {
        q.check(field, v).map_err(|e| SweepError::from(e).message)
    })
}

/// Parses damper scales (see [`parse_values`]): finite and ≥ 0 (the scaled c1 is checked
/// per case).
pub fn parse_scales(field: &str, text: &str) -> Result<Vec<f64>, String> {
    parse_values_with(field, text, |v| {
        if v >= 0.0 {
            Ok(())
        } else {
            Err(format!("{field}: must not be negative, got {}", short(v)))
        }
    })
}

fn parse_values_with(
    field: &str,
    text: &str,
    check: impl Fn(f64) -> Result<(), String>,
) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for item in items(field, text)? {
        let values = match item.split_once("..") {
            None => vec![crate::domain::parse_number(item).map_err(|e| format!("{field}: {e}"))?],
            Some((a, rest)) => {
                let bad = || format!("{field}: `{item}` is not a number or a range A..B:N");
                let (b, n) = rest.split_once(':').ok_or_else(bad)?;
                let num = |s: &str| {
                    crate::domain::parse_number(s).map_err(|e| format!("{field}: {e} in `{item}`"))
                };
                let (a, b) = (num(a)?, num(b)?);
                let n: usize = n.trim().parse().map_err(|_| bad())?;
                if !(2..=MAX_SWEEP_CASES).contains(&n) {
                    return Err(format!(
                        "{field}: `{item}` asks for {n} values, 2 … {MAX_SWEEP_CASES}"
                    ));
                }
                (0..n)
                    .map(|i| {
                        if i + 1 == n {
                            b
                        } else {
                            a + (b - a) * (i as f64 / (n - 1) as f64)
                        }
                    })
                    .collect()
            }
        };
        for v in &values {
            check(*v)?;
        }
        out.extend(values);
        if out.len() > MAX_SWEEP_CASES {
            return Err(format!("{field}: more than {MAX_SWEEP_CASES} values"));
        }
    }
    Ok(out)
}

/// The comma-separated items of `text`, none empty.
fn items<'t>(field: &str, text: &'t str) -> Result<Vec<&'t str>, String> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.iter().any(|s| s.is_empty()) {
        return Err(format!("{field}: `{text}` has an empty item"));
    }
    Ok(items)
}

/// Parses whole numbers for axis `field`: comma-separated items, each a number or an
/// inclusive range `A..B` (A ≤ B); at most [`MAX_SWEEP_CASES`] values.
pub fn parse_integers(field: &str, text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for item in items(field, text)? {
        let int = |s: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| format!("{field}: `{s}` is not a whole number ≥ 0 (in `{item}`)"))
        };
        let (a, b) = match item.split_once("..") {
            None => (int(item)?, int(item)?),
            Some((a, b)) => (int(a)?, int(b)?),
        };
        if b < a {
            return Err(format!("{field}: range `{item}` runs backwards"));
        }
        if b - a >= MAX_SWEEP_CASES as u64 || out.len() + ((b - a) as usize) >= MAX_SWEEP_CASES {
            return Err(format!("{field}: more than {MAX_SWEEP_CASES} values"));
        }
        out.extend(a..=b);
    }
    Ok(out)
}

/// Parses orifice openings: comma-separated counts, each one of Table 2's, or ranges `A..B`
/// (inclusive), which stand for Table 2's counts from A to B (`2..10`: 2, 4, 6, 8, 10).
pub fn parse_openings(field: &str, text: &str) -> Result<Vec<DamperSetting>, String> {
    let mut out = Vec::new();
    for item in items(field, text)? {
        let Some((a, b)) = item.split_once("..") else {
            for n in parse_integers(field, item)? {
                let n = u32::try_from(n).map_err(|_| format!("{field}: {n} is not in Table 2"))?;
                c1_for_openings(n).map_err(|e| format!("{field}: {e}"))?;
                out.push(DamperSetting::Openings(n));
            }
            continue;
        };
        let (a, b) = (parse_integers(field, a)?, parse_integers(field, b)?);
        let (a, b) = (a[0], b[0]);
        if b < a {
            return Err(format!("{field}: range `{item}` runs backwards"));
        }
        let counts: Vec<u32> = crate::orifice::TABLE_2
            .iter()
            .map(|(n, _)| *n)
            .filter(|n| (a..=b).contains(&u64::from(*n)))
            .collect();
        if counts.is_empty() {
            return Err(format!(
                "{field}: range `{item}` holds none of Table 2's counts (2, 4, 6, 8, 10)"
            ));
        }
        out.extend(counts.into_iter().map(DamperSetting::Openings));
    }
    Ok(out)
}

/// Parses ISO 8608 classes: comma-separated letters A–H or ranges `A..D` (either case).
pub fn parse_classes(field: &str, text: &str) -> Result<Vec<IsoClass>, String> {
    const ALL: [IsoClass; 8] = [
        IsoClass::A,
        IsoClass::B,
        IsoClass::C,
        IsoClass::D,
        IsoClass::E,
        IsoClass::F,
        IsoClass::G,
        IsoClass::H,
    ];
    let mut out = Vec::new();
    for item in items(field, text)? {
        let class = |s: &str| {
            IsoClass::from_letter(s.trim())
                .ok_or_else(|| format!("{field}: ISO 8608 class `{}` is not one of A–H", s.trim()))
        };
        match item.split_once("..") {
            None => out.push(class(item)?),
            Some((a, b)) => {
                let (a, b) = (class(a)? as usize, class(b)? as usize);
                if b < a {
                    return Err(format!("{field}: range `{item}` runs backwards"));
                }
                out.extend_from_slice(&ALL[a..=b]);
            }
        }
    }
    Ok(out)
}
