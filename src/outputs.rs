//! The named outputs every model reports at each sample (the same names the FMUs export).

use serde::Serialize;

/// Output names in CSV column order (after `time`).
pub const OUTPUT_NAMES: [&str; 12] = [
    "z",
    "z_dot",
    "z_ddot",
    "y",
    "y_dot",
    "z1",
    "z1_dot",
    "travel",
    "damper_force",
    "spring1_force",
    "spring2_force",
    "tire_force",
];

/// One sample of a quarter car's outputs, all relative to static equilibrium.
///
/// Forces are tension-positive: positive when the element's ends are further apart than at rest.
/// The tyre's compression is therefore `static load − tire_force`; the tyre would have to pull
/// (lift-off) when `tire_force` exceeds the static load. Quantities a model does not have (the
/// passive model has no m3 point and no spring 2) are `NaN`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Outputs {
    /// Sprung-mass displacement z \[m\].
    pub z: f64,
    /// Sprung-mass velocity ż [m/s].
    pub z_dot: f64,
    /// Sprung-mass acceleration z̈ [m/s²].
    pub z_ddot: f64,
    /// Unsprung-mass displacement y \[m\].
    pub y: f64,
    /// Unsprung-mass velocity ẏ [m/s].
    pub y_dot: f64,
    /// Displacement of the m3 point z1 \[m\].
    pub z1: f64,
    /// Velocity of the m3 point ż1 [m/s].
    pub z1_dot: f64,
    /// Suspension travel z − y \[m\].
    pub travel: f64,
    /// Damper force c1·(ż1 − ẏ) \[N\] (c4·(ż − ẏ) for the passive model).
    pub damper_force: f64,
    /// Main spring force k1·(z − y) \[N\] (ks·(z − y) for the passive model).
    pub spring1_force: f64,
    /// Central spring force k2·(z − z1) \[N\].
    pub spring2_force: f64,
    /// Dynamic tyre force k3·(y − x) + c2·(ẏ − ẋ) \[N\].
    pub tire_force: f64,
}

impl Outputs {
    /// The values in [`OUTPUT_NAMES`] order.
    pub fn values(&self) -> [f64; 12] {
        [
            self.z,
            self.z_dot,
            self.z_ddot,
            self.y,
            self.y_dot,
            self.z1,
            self.z1_dot,
            self.travel,
            self.damper_force,
            self.spring1_force,
            self.spring2_force,
            self.tire_force,
        ]
    }

    /// The outputs with `values` in [`OUTPUT_NAMES`] order (the inverse of [`Self::values`]).
    pub fn from_values(values: [f64; 12]) -> Self {
        let [z, z_dot, z_ddot, y, y_dot, z1, z1_dot, travel, damper_force, spring1_force, spring2_force, tire_force] =
            values;
        Self {
            z,
            z_dot,
            z_ddot,
            y,
            y_dot,
            z1,
            z1_dot,
            travel,
            damper_force,
            spring1_force,
            spring2_force,
            tire_force,
        }
    }

    /// The value of the output called `name`, if there is one.
    pub fn get(&self, name: &str) -> Option<f64> {
        OUTPUT_NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| self.values()[i])
    }
}
