//! A road refused part-way through a run, for the batch tests (`tests/batch.rs`,
//! `tests/batch_observe.rs`): included by path.

use suspension::road::Road;

/// A 1 cm sine of 7 rad/s whose displacement is NaN (a refused road value) after `.0` s.
pub struct NanAfter(pub f64);

impl Road for NanAfter {
    fn x(&self, t: f64) -> f64 {
        if t > self.0 {
            f64::NAN
        } else {
            0.01 * (7.0 * t).sin()
        }
    }
    fn x_dot(&self, t: f64) -> f64 {
        0.07 * (7.0 * t).cos()
    }
    fn describe(&self) -> String {
        format!("NaN after {} s", self.0)
    }
}
