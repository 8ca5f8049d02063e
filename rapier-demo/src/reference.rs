//! The core's standalone quarter car under each corner: what a decoupled corner must match.

use crate::car::{CarParams, Corner};
use crate::road::TwoTrackRoad;
use crate::scenario::DamperSetting;
use crate::DemoError;
use suspension::lift_off::{simulate_with_contact, TireContact};
use suspension::{ChangingStiffnessModel, RunOptions, SolverKind, Trajectory};

/// Simulates the quarter car of `corner` (its sprung mass, Table 1 otherwise) on the road under
/// that wheel, exactly, on the grid `dt` up to `duration`, with the core's slack tyre (the wheel
/// flies instead of the tyre pulling, like the plugin's tyre).
pub fn quarter_car(
    car: &CarParams,
    road: &TwoTrackRoad,
    corner: Corner,
    damper: &DamperSetting,
    duration: f64,
    dt: f64,
) -> Result<Trajectory, DemoError> {
    let model = ChangingStiffnessModel::new(car.quarter_car(corner));
    let under = road.under(car, corner);
    let opts = RunOptions {
        t_end: duration,
        dt,
        solver: SolverKind::Exact,
    };
    Ok(simulate_with_contact(
        &model,
        &under,
        &opts,
        damper.to_core(),
        TireContact::Slack,
    )?)
}

/// RMS of the difference between `a` and `b` over their common samples.
pub fn rms_difference(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = a.iter().zip(b).take(n).map(|(x, y)| (x - y).powi(2)).sum();
    (sum / n as f64).sqrt()
}

/// How far a car corner is from its quarter car: sprung displacement RMS error over the
/// quarter car's peak |z| [%]; `None` when the quarter car does not move (a flat track).
pub fn z_error_percent_of_peak(car_corner: &Trajectory, quarter: &Trajectory) -> Option<f64> {
    let zc = car_corner.series("z");
    let zq = quarter.series("z");
    let peak = suspension::metrics::peak(&zq);
    (peak > 1e-9).then(|| 100.0 * rms_difference(&zc, &zq) / peak)
}
