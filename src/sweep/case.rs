//! The design sweep's cases: one CS car over an ISO 8608 road each, run alone
//! ([`run_case`]) or many on all cores ([`sweep_cases`]).

use super::{check_size, SweepError};
use crate::control::ControllerSpec;
use crate::damper::DamperTable;
use crate::domain::{check_run, short, Quantity};
use crate::lift_off::{simulate_with_contact, TireContact};
use crate::metrics::{ride_metrics, RideSummary};
use crate::models::ChangingStiffnessModel;
use crate::orifice::c1_for_openings;
use crate::params::{ChangingStiffnessParams, ParamError};
use crate::road::{GridSampled, IsoClass, IsoRoad};
use crate::simulate::{DamperControl, RunOptions};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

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

/// The car of a sweep case apart from what the case sets itself (k2, m3 and c1): m1, m2, k1,
/// k3 and c2. Serialised as those five fields; any other field (k2, m3 or c1 included) is
/// refused by name, so a base cannot carry a value the case would silently replace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepBase {
    /// Sprung mass m1 \[kg\].
    pub m1: f64,
    /// Unsprung mass m2 \[kg\].
    pub m2: f64,
    /// Peripheral (main) spring k1 [N/m].
    pub k1: f64,
    /// Tyre rate k3 [N/m].
    pub k3: f64,
    /// Tyre damping c2 [N·s/m].
    pub c2: f64,
}

impl SweepBase {
    /// The full car: this base with `k2`, `m3` and `c1` (unchecked; see
    /// [`ChangingStiffnessParams::validate`]).
    pub fn with(&self, k2: f64, m3: f64, c1: f64) -> ChangingStiffnessParams {
        ChangingStiffnessParams {
            m1: self.m1,
            m2: self.m2,
            m3,
            k1: self.k1,
            k2,
            k3: self.k3,
            c1,
            c2: self.c2,
        }
    }
}

impl From<ChangingStiffnessParams> for SweepBase {
    /// `p`'s m1, m2, k1, k3 and c2 (its k2, m3 and c1 are left out).
    fn from(p: ChangingStiffnessParams) -> Self {
        Self {
            m1: p.m1,
            m2: p.m2,
            k1: p.k1,
            k3: p.k3,
            c2: p.c2,
        }
    }
}

impl Default for SweepBase {
    /// Table 1's m1, m2, k1, k3 and c2.
    fn default() -> Self {
        ChangingStiffnessParams::default().into()
    }
}

/// One run of a sweep: the CS car `base` with the case's k2, m3 and c1, over an ISO 8608 road,
/// from static equilibrium. Plain data (`Clone`, `Send`, serialisable), so a case can be sent
/// to another process or machine and run there with the same result, bit for bit.
///
/// The run ([`run_case`]): c1 = `damper`'s c1 × `damper_scale`, or with a `controller` the
/// controller's c1 at every step from t = 0 (the damper setting then does not act), or with a
/// `damper_table` the table's forces × `damper_scale` on the nonlinear car (`crate::nonlinear::NonlinearCar`,
/// its stiff solver at its default settings, bonded tyre; c1 then does not act); the road is
/// `IsoRoad::new(class, speed, seed)` tabulated on the run's grid ([`GridSampled`], t = k·dt
/// for k = 0…n + 1 with n = t_end/dt, as the study does); [`simulate_with_contact`] with the
/// slack tyre (or the bonded one) or the nonlinear car's `simulate` for a table, and
/// [`ride_metrics`] of the trajectory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepCase {
    /// The car's other parameters (m1, m2, k1, k3, c2).
    pub base: SweepBase,
    /// Central spring k2 [N/m].
    pub k2: f64,
    /// Inner mass m3 \[kg\].
    pub m3: f64,
    /// The damper setting.
    pub damper: DamperSetting,
    /// Factor on the damper's force, ≥ 0: on c1 (the run's c1 is the setting's times it), or
    /// with a `damper_table` on the table's forces ([`DamperTable::scaled`]).
    pub damper_scale: f64,
    /// ISO 8608 roughness class.
    #[serde(with = "class_letter")]
    pub class: IsoClass,
    /// Vehicle speed [m/s].
    pub speed: f64,
    /// Seed of the road's random phases.
    pub seed: u64,
    /// Run length \[s\].
    pub t_end: f64,
    /// Step and sample interval \[s\].
    pub dt: f64,
    /// Whether the tyre goes slack instead of pulling (the wheel may lift off; see
    /// [`crate::lift_off`]). `false`: the paper's bonded tyre.
    pub slack_tire: bool,
    /// A semi-active controller of c1 (the core's closed loop, [`DamperControl::Controller`]),
    /// or `None` (absent in JSON): c1 fixed. With a controller `damper_scale` must be 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<ControllerSpec>,
    /// A damper force table replacing c1·v (a parameter file's `[changing_stiffness.damper]`
    /// `law = "table"`), its forces scaled by `damper_scale`; or `None` (absent in JSON): the
    /// linear damper. With a table `damper`'s c1 is checked but does not act, the tyre must be
    /// bonded (the nonlinear solver has no slack tyre) and there is no controller.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damper_table: Option<DamperTable>,
}

/// [`IsoClass`] as its letter in serialised cases and rows.
pub(super) mod class_letter {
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

impl SweepCase {
    /// A case of Table 1's car (k2, m3 and c1 at 2 openings as Table 1 and 2 give them) on an
    /// ISO class C road at 20 m/s, seed 1, 20 s at 1 ms with the slack tyre.
    pub fn table_1() -> Self {
        let base = ChangingStiffnessParams::default();
        Self {
            base: base.into(),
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
            controller: None,
            damper_table: None,
        }
    }

    /// The linear damper's c1: the setting's times the scale [N·s/m] (validate first). What
    /// the run uses unless a controller or a damper table sets the damper ([`Self::run_c1`]).
    pub fn c1(&self) -> Result<f64, SweepError> {
        Ok(self.damper.c1()? * self.damper_scale)
    }

    /// The fixed c1 the run uses [N·s/m] (the `c1` column): [`Self::c1`], or `None` when the
    /// damper setting does not act (a controller sets c1 at every step, or a damper table's
    /// forces act).
    pub fn run_c1(&self) -> Result<Option<f64>, SweepError> {
        if self.controller.is_some() || self.damper_table.is_some() {
            return Ok(None);
        }
        self.c1().map(Some)
    }

    /// The opening count of the setting (the `openings` column), `None` for a c1 given directly
    /// or when the setting does not act (a controller or a damper table).
    pub fn run_openings(&self) -> Option<u32> {
        if self.controller.is_some() || self.damper_table.is_some() {
            return None;
        }
        self.damper.openings()
    }

    /// The damper table the run uses: `damper_table`'s forces × `damper_scale`, validated (the
    /// error names `damper_table.<field>`, and the scale when the scaled table leaves the
    /// domain); `None` for the linear damper.
    pub fn scaled_table(&self) -> Result<Option<DamperTable>, SweepError> {
        let Some(table) = &self.damper_table else {
            return Ok(None);
        };
        const FIELD: &str = "damper_table.";
        table.validate_as(FIELD)?;
        let scaled = table.scaled(self.damper_scale);
        scaled.validate_as(FIELD).map_err(|e| {
            let e = SweepError::from(e);
            SweepError::new(format!(
                "{e} (damper_scale {} × the table's forces)",
                short(self.damper_scale)
            ))
        })?;
        Ok(Some(scaled))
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
        // A table's scale acts on the table ([`Self::scaled_table`]); c1 is then the setting's.
        let c1 = if self.damper_table.is_some() {
            self.damper.c1()?
        } else {
            self.c1()?
        };
        Quantity::Damping.check("c1", c1).map_err(|e| {
            let e = SweepError::from(e);
            SweepError::new(format!(
                "{e} (damper_scale {} × the setting's c1)",
                short(scale)
            ))
        })?;
        let p = self.base.with(self.k2, self.m3, c1);
        p.validate()?;
        Ok(p)
    }

    /// Checks every input of the case (parameters, speed, run length and step) before any
    /// work, and returns its parameters and number of steps.
    pub fn validate(&self) -> Result<(ChangingStiffnessParams, usize), SweepError> {
        let p = self.params()?;
        if self.scaled_table()?.is_some() {
            if cfg!(not(feature = "nonlinear")) {
                return Err(no_nonlinear_solver());
            }
            if self.slack_tire {
                return Err(SweepError::new(
                    "slack_tire: a damper table runs on the nonlinear solver, which has no slack \
                     tyre: use the bonded tyre",
                ));
            }
            if self.controller.is_some() {
                return Err(SweepError::new(
                    "controller: a damper table runs on the nonlinear solver, which takes no \
                     controller (a table's forces are fixed)",
                ));
            }
        }
        self.damper_control()?;
        Quantity::Speed.check("speed", self.speed)?;
        let steps = check_run(self.t_end, self.dt)?;
        Ok((p, steps))
    }

    /// How c1 is set during the run: fixed, or the case's controller built by
    /// [`ControllerSpec::build`] (its error names the field); a controller with a damper
    /// scale other than 1 is refused (the controller's c1 replaces the scaled setting).
    pub fn damper_control(&self) -> Result<DamperControl, SweepError> {
        let Some(spec) = &self.controller else {
            return Ok(DamperControl::Fixed);
        };
        if self.damper_scale != 1.0 {
            return Err(SweepError::new(format!(
                "damper_scale: must be 1 with a controller (the controller sets c1), got {}",
                short(self.damper_scale)
            )));
        }
        Ok(DamperControl::Controller(spec.build()?))
    }

    /// The controller column's text: `none`, the law's name at its default tuning, or the name
    /// followed by the parameters given, e.g. `groundhook c_gnd=3000 rate_limit=200000`.
    pub fn controller_label(&self) -> String {
        let Some(spec) = &self.controller else {
            return "none".into();
        };
        let mut label = spec.law.name().to_string();
        for (name, v) in spec.given() {
            label.push_str(&format!(" {name}={v}"));
        }
        label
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
        let traj = match self.scaled_table()? {
            Some(table) => table_run(params, &table, road, &opts)?,
            None => simulate_with_contact(&model, road, &opts, self.damper_control()?, self.tire())
                .map_err(SweepError::new)?,
        };
        let m = ride_metrics(&traj, params.static_tire_load()).map_err(SweepError::new)?;
        let metrics = m.summary();
        if let Some(name) = metrics.first_non_finite() {
            return Err(SweepError::new(format!("the run's {name} is not finite")));
        }
        Ok(SweepRow {
            case: self.clone(),
            c1: self.run_c1()?,
            metrics,
        })
    }
}

/// The run of a damper-table case: the nonlinear car with `table` (already scaled) on its
/// stiff solver at its default settings, bonded tyre.
#[cfg(feature = "nonlinear")]
fn table_run(
    params: &ChangingStiffnessParams,
    table: &DamperTable,
    road: &GridSampled,
    opts: &RunOptions,
) -> Result<crate::Trajectory, SweepError> {
    use crate::nonlinear::{NonlinearCar, StiffSettings};
    let car = NonlinearCar::new(params, Some(table), None)?;
    let (traj, _) = car
        .simulate(road, opts, &StiffSettings::default())
        .map_err(SweepError::new)?;
    Ok(traj)
}

/// Without the `nonlinear` feature a damper-table case is refused (see [`SweepCase::validate`]).
#[cfg(not(feature = "nonlinear"))]
fn table_run(
    _: &ChangingStiffnessParams,
    _: &DamperTable,
    _: &GridSampled,
    _: &RunOptions,
) -> Result<crate::Trajectory, SweepError> {
    Err(no_nonlinear_solver())
}

/// The refusal of a damper-table case in a build without the nonlinear solver.
fn no_nonlinear_solver() -> SweepError {
    SweepError::new(
        "damper_table: this build has no nonlinear solver (feature `nonlinear`) to run a damper \
         table",
    )
}

/// The ride figures of one sweep row (the core's one summary of a run's
/// [`crate::metrics::RideMetrics`]).
pub type SweepMetrics = RideSummary;

/// One summary row: the case, the c1 it ran with, and its ride figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// The case run.
    pub case: SweepCase,
    /// The fixed c1 the run used (the setting's times the scale) [N·s/m]; `None` when a
    /// controller or a damper table set the damper ([`SweepCase::run_c1`]).
    pub c1: Option<f64>,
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

/// Runs every case on all cores (rayon's pool, see [`sweep`](crate::sweep::sweep)) and returns, in case order,
/// each case's row or error: what [`run_case`] gives for it, bit for bit, whatever the thread
/// count. Every case is checked before any run starts; a refused case gets its error and the
/// others run. Cases over the same road (class, speed, seed, t_end, dt) share one tabulation
/// of it (built once, dropped after its cases; at most one road per thread of the pool at a
/// time). A list beyond [`MAX_SWEEP_CASES`](crate::sweep::MAX_SWEEP_CASES) cases or
/// [`MAX_SWEEP_STEPS`](crate::sweep::MAX_SWEEP_STEPS) steps is refused as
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
    // Cases grouped by road (in the order of the road's key).
    let mut groups: BTreeMap<(u8, u64, u64, u64, u64), Vec<usize>> = BTreeMap::new();
    for (i, c) in checked.iter().enumerate() {
        if c.is_ok() {
            groups.entry(cases[i].road_key()).or_default().push(i);
        }
    }
    let groups: Vec<Vec<usize>> = groups.into_values().collect();
    // As many roads at once as the pool has threads: each is built once, shared by its
    // group's runs (in parallel too) and dropped when they are done, so memory stays bounded
    // by one road per thread however many roads the sweep holds.
    let width = rayon::current_num_threads().max(1);
    let mut ran: Vec<(usize, Result<SweepRow, SweepError>)> = Vec::with_capacity(cases.len());
    for chunk in groups.chunks(width) {
        let done: Vec<Vec<(usize, Result<SweepRow, SweepError>)>> = chunk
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
        ran.extend(done.into_iter().flatten());
    }
    // Refused cases keep their error; every checked case is in exactly one group.
    let mut out: Vec<Option<Result<SweepRow, SweepError>>> =
        checked.into_iter().map(|c| c.err().map(Err)).collect();
    for (i, r) in ran {
        out[i] = Some(r);
    }
    out.into_iter()
        .map(|r| r.expect("every checked case ran"))
        .collect()
}
