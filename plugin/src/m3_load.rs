//! What a shock's m3 puts on the chassis beyond the element's own forces: its weight, and its
//! inertia across the strut, at the strut's chassis mount.
//!
//! The core's element has no gravity on m3 and moves m3 only along the strut. Its weight m3·g
//! reaches the chassis mount through the k2 branch at rest (the damper carries nothing in
//! equilibrium, so a constant force on m3 is exactly a constant force on the chassis mount, the
//! m3 state offset by m3·g/k2); across the strut m3 moves with the mount, so the chassis also
//! carries −m3·a⊥, a⊥ the mount's acceleration across the strut axis. a⊥ is taken over the last
//! step (explicit, a step late: a feedback gain of m3 over the chassis' mass, 1/800 a corner of
//! Table 1's car), so a velocity set on the chassis by hand is felt by m3 as one step's
//! acceleration.
//!
//! [`crate::Vehicle`] applies these loads itself; a car assembled by hand from a
//! [`crate::SuspensionSet`] calls [`apply_m3_loads`] once per step, after
//! [`crate::SuspensionSet::step`] (which clears the user forces of the bodies it drives) and
//! before the pipeline's step.

use crate::PluginError;
use rapier3d_f64::prelude::*;
use suspension::solver::check_step;

/// One shock's m3 at its chassis mount (module docs). The strut's axis is the chassis' Y axis,
/// as every strut of this crate is mounted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct M3Load {
    hard_point: Vector,
    m3: f64,
    /// The mount's world velocity at the last call and the step then taken.
    last: Option<(Vector, f64)>,
}

impl M3Load {
    /// The m3 of a shock mounted on the chassis at `hard_point` (chassis frame, finite), `m3`
    /// \[kg\] (finite, ≥ 0: a shock's parameters, see [`suspension::shock::ShockParams`]).
    pub fn new(hard_point: Vector, m3: f64) -> Result<Self, PluginError> {
        let invalid =
            |field: &'static str, reason: String| PluginError::InvalidParameter { field, reason };
        if !(m3.is_finite() && m3 >= 0.0) {
            return Err(invalid(
                "m3",
                format!("must be finite and ≥ 0 kg, got {m3}"),
            ));
        }
        if !hard_point.is_finite() {
            return Err(invalid(
                "hard_point",
                format!("must be finite, got {hard_point:?}"),
            ));
        }
        Ok(Self {
            hard_point,
            m3,
            last: None,
        })
    }

    /// The mount in the chassis frame.
    pub fn hard_point(&self) -> Vector {
        self.hard_point
    }

    /// The force on the chassis at the mount for the step `h` about to be taken from `pose`
    /// (the chassis' velocity `velocity_at` its points), under gravity `gravity` [m/s²]:
    /// (the mount's world point, m3·g − m3·a⊥). Remembers the mount's velocity for the next
    /// step's a⊥ (none on the first call: weight only). `h` must be a step of the core's
    /// domain ([`check_step`]) and `gravity` finite; a refused call changes nothing.
    pub fn force(
        &mut self,
        pose: &Pose,
        velocity_at: impl Fn(Vector) -> Vector,
        gravity: Vector,
        h: f64,
    ) -> Result<(Vector, Vector), PluginError> {
        check_inputs(gravity, h)?;
        Ok(self.checked_force(pose, pose.rotation * Vector::Y, velocity_at, gravity, h))
    }

    /// [`M3Load::force`] with `gravity` and `h` checked and the strut axis `axis` (the chassis'
    /// up, the same for every load of a chassis) given.
    fn checked_force(
        &mut self,
        pose: &Pose,
        axis: Vector,
        velocity_at: impl Fn(Vector) -> Vector,
        gravity: Vector,
        h: f64,
    ) -> (Vector, Vector) {
        let mount = pose.transform_point(self.hard_point);
        let v = velocity_at(mount);
        let mut w = gravity * self.m3;
        if let Some((last, last_h)) = self.last {
            let a = (v - last) / last_h;
            w -= (a - axis * a.dot(axis)) * self.m3;
        }
        self.last = Some((v, h));
        (mount, w)
    }
}

/// Adds the m3 loads of `loads` to `chassis` for the step `h` about to be taken (module docs):
/// their sum at the centre of mass and its moment about it, levers from the current pose. Does
/// nothing (and does not wake the body) when they sum to zero (no m3 and no motion). A step
/// or gravity [`M3Load::force`] refuses is refused before any load is touched.
pub fn apply_m3_loads<'a>(
    chassis: &mut RigidBody,
    loads: impl IntoIterator<Item = &'a mut M3Load>,
    gravity: Vector,
    h: f64,
) -> Result<(), PluginError> {
    let (force, torque) = m3_loads(chassis, loads, gravity, h)?;
    add_m3_loads(chassis, force, torque);
    Ok(())
}

/// What [`apply_m3_loads`] adds to `chassis`: the loads' sum at its centre of mass and their
/// moment about it (each load remembers its mount's velocity, see [`M3Load::force`]). A step or
/// gravity [`M3Load::force`] refuses is refused before any load is touched.
pub fn m3_loads<'a>(
    chassis: &RigidBody,
    loads: impl IntoIterator<Item = &'a mut M3Load>,
    gravity: Vector,
    h: f64,
) -> Result<(Vector, Vector), PluginError> {
    check_inputs(gravity, h)?;
    let pose = *chassis.position();
    let com = pose.transform_point(chassis.local_center_of_mass());
    let axis = pose.rotation * Vector::Y;
    let (mut force, mut torque) = (Vector::ZERO, Vector::ZERO);
    for load in loads {
        let (mount, w) =
            load.checked_force(&pose, axis, |p| chassis.velocity_at_point(p), gravity, h);
        force += w;
        torque += (mount - com).cross(w);
    }
    Ok((force, torque))
}

/// Adds [`m3_loads`]' force and torque to `chassis` (nothing, and no wake-up, when both are
/// zero).
pub fn add_m3_loads(chassis: &mut RigidBody, force: Vector, torque: Vector) {
    if force != Vector::ZERO {
        chassis.add_force(force, true);
        chassis.add_torque(torque, true);
    }
}

/// Refuses a step that is not positive and finite, or a gravity that is not finite.
fn check_inputs(gravity: Vector, h: f64) -> Result<(), PluginError> {
    check_step(h)?;
    if !gravity.is_finite() {
        return Err(PluginError::InvalidParameter {
            field: "gravity",
            reason: format!("must be finite, got {gravity:?}"),
        });
    }
    Ok(())
}
