//! Ride metrics: step-response figures, RMS and peaks, ISO 2631-1 comfort, working space and
//! tyre load.

use crate::outputs::OUTPUT_NAMES;
use crate::simulate::Trajectory;
use crate::solver::SolverError;
use crate::weighting::wk_filter;
use serde::Serialize;
use std::collections::BTreeMap;

/// Root mean square.
pub fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// Largest absolute value.
pub fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Peak overshoot of a step response over its final value [%] (0 if it never exceeds it).
pub fn overshoot_percent(v: &[f64], final_value: f64) -> f64 {
    let max = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    ((max - final_value) / final_value.abs() * 100.0).max(0.0)
}

/// Time after which `v` stays within `band`·|final| of `final_value`; `None` if it is still
/// outside at the last sample.
pub fn settling_time(time: &[f64], v: &[f64], final_value: f64, band: f64) -> Option<f64> {
    let tol = band * final_value.abs();
    match v.iter().rposition(|x| (x - final_value).abs() > tol) {
        None => time.first().copied(),
        Some(i) if i + 1 < time.len() => Some(time[i + 1]),
        Some(_) => None,
    }
}

/// Vibration dose value (∫a⁴dt)^¼ [m/s^1.75] of samples `a` taken every `dt` seconds.
///
/// `dt` must be a step of the input domain ([`crate::solver::check_step`]: positive, finite,
/// at most 10 s), else [`SolverError::InvalidStep`]. A sample that is not finite, or so large
/// that a⁴ overflows, is [`SolverError::NonFinite`] at its time k·dt: a NaN or infinite dose is
/// never reported as a value.
pub fn vdv(a: &[f64], dt: f64) -> Result<f64, SolverError> {
    crate::solver::check_step(dt)?;
    let mut sum = 0.0;
    for (k, x) in a.iter().enumerate() {
        sum += x.powi(4);
        if !sum.is_finite() {
            return Err(SolverError::NonFinite(k as f64 * dt));
        }
    }
    Ok((sum * dt).powf(0.25))
}

/// The ride figures of one run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RideMetrics {
    /// Wk-weighted RMS sprung acceleration [m/s²] (ISO 2631-1).
    pub wk_rms: f64,
    /// Wk-weighted vibration dose value [m/s^1.75].
    pub vdv: f64,
    /// RMS suspension travel (working space) \[m\].
    pub travel_rms: f64,
    /// Peak suspension travel \[m\].
    pub travel_peak: f64,
    /// RMS dynamic tyre load over the static load.
    pub tire_load_ratio: f64,
    /// Whether the wheel left the road: the tyre would have had to pull (dynamic load beyond
    /// the static load), or, with a slack tyre, it did lift.
    pub lift_off: bool,
    /// Fraction of the samples with the wheel in the air (slack tyre; 0 for a bonded tyre).
    pub airborne_fraction: f64,
    /// Peak |value| of every output.
    pub peak: BTreeMap<String, f64>,
    /// RMS of every output.
    pub rms: BTreeMap<String, f64>,
}

/// The scalar ride figures of one run (of [`RideMetrics`]), as the sweep's rows and the control
/// study's tables report them: their one list of names is [`RideSummary::NAMES`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct RideSummary {
    /// Wk-weighted RMS sprung acceleration [m/s²] (ISO 2631-1).
    pub wk_rms: f64,
    /// Wk-weighted vibration dose value [m/s^1.75].
    pub vdv: f64,
    /// RMS dynamic tyre load over the static load.
    pub tire_load_ratio: f64,
    /// RMS suspension travel (working space) \[m\].
    pub travel_rms: f64,
    /// Peak suspension travel \[m\].
    pub travel_peak: f64,
    /// Share of the samples with the wheel in the air (0 for the bonded tyre).
    pub airborne_fraction: f64,
    /// Whether the wheel left the road (or the bonded tyre would have had to pull).
    pub lift_off: bool,
}

impl RideSummary {
    /// The names of the numeric figures, in [`RideSummary::values`] order (the column names of
    /// every summary table).
    pub const NAMES: [&'static str; 6] = [
        "wk_rms",
        "vdv",
        "tire_load_ratio",
        "travel_rms",
        "travel_peak",
        "airborne_fraction",
    ];

    /// The numeric figures in [`RideSummary::NAMES`] order.
    pub fn values(&self) -> [f64; 6] {
        [
            self.wk_rms,
            self.vdv,
            self.tire_load_ratio,
            self.travel_rms,
            self.travel_peak,
            self.airborne_fraction,
        ]
    }

    /// The name of the first figure that is not finite, if any (a run with one is an error,
    /// never a row).
    pub fn first_non_finite(&self) -> Option<&'static str> {
        self.values()
            .iter()
            .position(|v| !v.is_finite())
            .map(|i| Self::NAMES[i])
    }
}

impl RideMetrics {
    /// The scalar figures ([`RideSummary`]).
    pub fn summary(&self) -> RideSummary {
        RideSummary {
            wk_rms: self.wk_rms,
            vdv: self.vdv,
            tire_load_ratio: self.tire_load_ratio,
            travel_rms: self.travel_rms,
            travel_peak: self.travel_peak,
            airborne_fraction: self.airborne_fraction,
            lift_off: self.lift_off,
        }
    }
}

/// Ride metrics of `traj` for a tyre that carries `static_load` \[N\] at rest (an error if its
/// sample step is one the Wk filter cannot be discretised at).
pub fn ride_metrics(traj: &Trajectory, static_load: f64) -> Result<RideMetrics, SolverError> {
    let dt = if traj.time.len() > 1 {
        traj.time[1] - traj.time[0]
    } else {
        1.0
    };
    let acc = traj.series("z_ddot");
    let weighted = wk_filter(&acc, dt)?;
    let travel = traj.series("travel");
    let tire = traj.series("tire_force");
    let mut peaks = BTreeMap::new();
    let mut rmss = BTreeMap::new();
    for name in OUTPUT_NAMES {
        let s = traj.series(name);
        peaks.insert(name.to_string(), peak(&s));
        rmss.insert(name.to_string(), rms(&s));
    }
    Ok(RideMetrics {
        wk_rms: rms(&weighted),
        vdv: vdv(&weighted, dt)?,
        travel_rms: rms(&travel),
        travel_peak: peak(&travel),
        tire_load_ratio: rms(&tire) / static_load,
        lift_off: tire.iter().any(|f| *f > static_load) || traj.airborne.iter().any(|a| *a),
        airborne_fraction: if traj.airborne.is_empty() {
            0.0
        } else {
            traj.airborne.iter().filter(|a| **a).count() as f64 / traj.airborne.len() as f64
        },
        peak: peaks,
        rms: rmss,
    })
}
