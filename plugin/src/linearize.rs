//! The end-of-step forces of a shock as an affine function of the end-of-step mount velocities.
//!
//! Over one step of length h the mounts move as rapier moves bodies (symplectic Euler: the end
//! position is the start position plus h times the end velocity), so the end mount motion is a
//! function of the two end velocities (v_c, v_w) along the axis alone. The shock is linear in its
//! mount motion, so its end forces are exactly affine in (v_c, v_w):
//! `f = f(p) + J·((v_c, v_w) − p)`. Three probe steps through the backend (saved and restored
//! around them) give `f(p)` and `J`, whatever the backend: the same code serves the core's
//! element and any FMU with the Shock interface. A backend that can compute the response without
//! stepping ([`ShockBackend::end_response`]: an FMU with directional derivatives) is asked first.

use crate::backend::ShockBackend;
use crate::PluginError;
use suspension::shock::MountMotion;

/// The end-of-step mount motion for end velocities `v_c`, `v_w` along the axis, from `start`.
pub fn end_mounts(start: &MountMotion, h: f64, v_c: f64, v_w: f64) -> MountMotion {
    MountMotion {
        x_chassis: start.x_chassis + h * v_c,
        v_chassis: v_c,
        x_wheel: start.x_wheel + h * v_w,
        v_wheel: v_w,
    }
}

/// End-of-step forces (chassis, wheel) around a predicted pair of end velocities.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepResponse {
    /// Predicted end velocities (chassis mount, wheel mount) along the axis [m/s].
    pub predicted: [f64; 2],
    /// End forces (on chassis, on wheel) at the predicted velocities \[N\].
    pub force: [f64; 2],
    /// ∂(force on body i)/∂(end velocity of mount j) [N·s/m]; j = 0 chassis, 1 wheel.
    pub jacobian: [[f64; 2]; 2],
}

impl StepResponse {
    /// The end forces (chassis, wheel) for end velocities `v`.
    pub fn forces_at(&self, v: [f64; 2]) -> [f64; 2] {
        let d = [v[0] - self.predicted[0], v[1] - self.predicted[1]];
        [
            self.force[0] + self.jacobian[0][0] * d[0] + self.jacobian[0][1] * d[1],
            self.force[1] + self.jacobian[1][0] * d[0] + self.jacobian[1][1] * d[1],
        ]
    }
}

/// The Jacobian of the last full probe, reused while the step and the damper are unchanged:
/// the Shock interface is linear, so J depends on (h, c1) only; later steps probe only the force
/// at the predicted velocities, and only when the step needs the end-of-step force (θ > 0).
#[derive(Debug, Clone, Copy, Default)]
pub struct JacobianCache {
    key: Option<(u64, u64)>,
    jacobian: [[f64; 2]; 2],
}

impl JacobianCache {
    /// The cached Jacobian for step `h` and damper `c1`, if any.
    pub fn get(&self, h: f64, c1: f64) -> Option<[[f64; 2]; 2]> {
        (self.key == Some((h.to_bits(), c1.to_bits()))).then_some(self.jacobian)
    }

    /// Stores the Jacobian of step `h` with damper `c1`.
    pub fn insert(&mut self, h: f64, c1: f64, jacobian: [[f64; 2]; 2]) {
        self.key = Some((h.to_bits(), c1.to_bits()));
        self.jacobian = jacobian;
    }
}

/// The end-of-step forces of `backend` over a step `h` at end velocities `v` (one probe step),
/// leaving it as it was (from [`ShockBackend::end_response`] where the backend has one).
pub fn probe_force(
    backend: &mut dyn ShockBackend,
    h: f64,
    v: [f64; 2],
) -> Result<[f64; 2], PluginError> {
    if let Some(r) = backend.end_response(h, v)? {
        return Ok(r.force);
    }
    let start = backend.mounts();
    backend.save()?;
    let r = backend.advance(h, end_mounts(&start, h, v[0], v[1]));
    let out = backend.outputs();
    backend.restore()?;
    r?;
    Ok([out.f_chassis, out.f_wheel])
}

/// Probes `backend` over a step `h` around predicted end velocities `predicted` (three probe
/// steps, or [`ShockBackend::end_response`] where the backend has one) and leaves it as it was.
pub fn probe_step(
    backend: &mut dyn ShockBackend,
    h: f64,
    predicted: [f64; 2],
) -> Result<StepResponse, PluginError> {
    if let Some(r) = backend.end_response(h, predicted)? {
        return Ok(r);
    }
    let start = backend.mounts();
    backend.save()?;
    let mut run = |v_c: f64, v_w: f64| -> Result<[f64; 2], PluginError> {
        let r = backend.advance(h, end_mounts(&start, h, v_c, v_w));
        let out = backend.outputs();
        backend.restore()?;
        r?;
        Ok([out.f_chassis, out.f_wheel])
    };
    // Unit probes: the response is affine, so the size only matters for rounding.
    let dv = 1.0;
    let f0 = run(predicted[0], predicted[1])?;
    let fc = run(predicted[0] + dv, predicted[1])?;
    let fw = run(predicted[0], predicted[1] + dv)?;
    Ok(StepResponse {
        predicted,
        force: f0,
        jacobian: [
            [(fc[0] - f0[0]) / dv, (fw[0] - f0[0]) / dv],
            [(fc[1] - f0[1]) / dv, (fw[1] - f0[1]) / dv],
        ],
    })
}

/// The weight θ of the end-of-step force in the force applied over a step:
/// `f = (1 − θ)·f(start) + θ·f(end)`, from the element's stiffness number
/// `n = h·(−∂f_end/∂v_rel)/m` (m the mass it drives).
///
/// With rapier's symplectic Euler (x' = x + h·v') a spring of stiffness number b under this
/// weighting has |det| = 1/(1 + θ·b) per step and is stable iff b·(1 − 2θ) < 4; a damper iff
/// d·(1 − 2θ) < 2. θ = 0 (explicit, no numerical dissipation) where that holds with a factor 2
/// margin for two elements sharing a body, otherwise the smallest θ that keeps the margin
/// (1/2 − 1/(2n), tending to 1/2): the wheel hop keeps its light damping at 1 ms, and the stiff
/// tyre and damper stay stable at 1/60 s.
pub fn implicitness(n: f64) -> f64 {
    if n.is_finite() && n > 0.0 {
        (0.5 - 0.5 / n).clamp(0.0, 0.5)
    } else if n.is_finite() {
        0.0
    } else {
        0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::NativeShock;
    use suspension::shock::ShockParams;

    #[test]
    fn implicitness_is_explicit_when_resolved_and_tends_to_one_half() {
        assert_eq!(implicitness(0.5), 0.0);
        assert_eq!(implicitness(1.0), 0.0);
        assert!((implicitness(4.0) - 0.375).abs() < 1e-15);
        assert!(implicitness(1e9) < 0.5 && implicitness(1e9) > 0.4999);
        assert_eq!(implicitness(f64::INFINITY), 0.5);
        // The margin: 2n·(1 − 2θ) ≤ 2 wherever θ > 0.
        for n in [1.5, 3.0, 8.6, 100.0] {
            assert!(2.0 * n * (1.0 - 2.0 * implicitness(n)) <= 2.0 + 1e-12);
        }
    }

    #[test]
    fn probed_response_is_exact_for_the_linear_shock() {
        let params = ShockParams {
            preload: 1962.0,
            ..ShockParams::default()
        };
        let mut shock = NativeShock::new(params, 2239.2128).unwrap();
        let h = 1.0 / 60.0;
        let r = probe_step(&mut shock, h, [0.1, -0.2]).unwrap();
        assert_eq!(shock.time(), 0.0, "probing moved the backend");
        // Any other end velocities: the affine model equals a real step.
        let v = [-0.3, 0.7];
        let predicted = r.forces_at(v);
        shock
            .advance(h, end_mounts(&shock.mounts(), h, v[0], v[1]))
            .unwrap();
        let out = shock.outputs();
        assert!((predicted[0] - out.f_chassis).abs() < 1e-9 * out.f_chassis.abs().max(1.0));
        assert!((predicted[1] - out.f_wheel).abs() < 1e-9 * out.f_wheel.abs().max(1.0));
    }
}
