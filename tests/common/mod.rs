//! Helpers shared by the controller tests (`tests/control.rs`, `tests/mutants_control.rs`).

use suspension::control::{SemiActive, Sensors};

/// The sensor readings of a controller.
pub fn sensors(z_dot: f64, y_dot: f64, damper_velocity: f64, z_ddot: f64) -> Sensors {
    Sensors {
        z_dot,
        y_dot,
        damper_velocity,
        z_ddot,
    }
}

/// The first update of a copy of `c` (no rate limit applies).
pub fn once(c: &SemiActive, s: Sensors) -> f64 {
    c.clone().update(1e-3, &s).unwrap()
}
