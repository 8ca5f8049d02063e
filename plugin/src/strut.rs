//! One shock between a chassis body and a wheel body, along a prismatic joint's axis.
//!
//! Each step (see [`crate::SuspensionSet::step`]):
//! 1. the shock's end-of-step forces are an affine function of the mounts' end velocities: the
//!    Jacobian is probed once per (step, c1) ([`crate::linearize`]), the force at the predicted
//!    (current) velocities every step where it is needed;
//! 2. the force applied over the step is `(1 − θ)·f(start) + θ·f(end)`, θ from the element's
//!    stiffness number ([`crate::linearize::implicitness`]): 0 (explicit, no numerical
//!    dissipation) where the step resolves it, towards 1/2 where it does not;
//! 3. its value at the predicted velocities is applied as forces on the chassis and wheel
//!    anchors (they differ by m3's inertia: f_chassis + f_wheel = −m3·z̈1), and for θ > 0 the
//!    strut joint's `ForceBased` motor carries the dependence on the relative velocity
//!    ṡ' = v_w' − v_c' (the stiff part: c1 and k1·h acting on the wheel), damping
//!    −θ·∂f_wheel/∂v_w around the predicted ṡ, so rapier applies it implicitly;
//! 4. after the rigid-body step the backend advances its m3 state exactly over the mount motion
//!    that actually happened (measured from positions), so no error accumulates in the shock.

use crate::backend::ShockBackend;
use crate::kinematics::point_state;
use crate::linearize::{implicitness, probe_force, probe_step, JacobianCache, StepResponse};
use crate::PluginError;
use rapier3d_f64::prelude::*;
use suspension::shock::{MountMotion, ShockOutputs};
use suspension::solver::check_damper;

/// Stiffness number h·|∂f_wheel/∂v_w|/m up to which the step resolves the element well
/// enough for its velocities to be extrapolated to the step's end (Table 1: 0.2 at 1 ms).
const RESOLVED: f64 = 0.25;

/// Relative damping below which the motor is not used (the whole force is then explicit).
const MIN_MOTOR_DAMPING: f64 = 1e-9;

/// Angular frequency of the drift frame \[rad/s\] (see `Strut::finish`): the element's mount
/// coordinates are taken relative to a frame that follows the chassis mount's motion below
/// about 0.005 Hz (critically damped), so that they stay bounded under a steady acceleration
/// along the axis (steady cornering with roll: 0.23 m/s² drove them 11 m in 10 s, quadratically,
/// and the FMU refuses mounts beyond 1e4 m).
pub const DRIFT_OMEGA: f64 = 0.03;

/// Mount motion measured from the bodies.
#[derive(Debug, Clone, Copy)]
struct Measured {
    /// Joint coordinate s = (wheel anchor − chassis anchor)·axis \[m\].
    s: f64,
    /// Chassis anchor velocity along the axis [m/s].
    v_c: f64,
    /// Wheel anchor velocity along the axis [m/s].
    v_w: f64,
    /// World chassis anchor velocity [m/s].
    vel_c: Vector,
    /// World axis.
    axis: Vector,
    /// World chassis anchor.
    anchor_c: Vector,
    /// World wheel anchor.
    anchor_w: Vector,
}

/// Where the strut's anchors and axis are in its bodies.
#[derive(Debug, Clone, Copy)]
struct Geometry {
    chassis: RigidBodyHandle,
    wheel: RigidBodyHandle,
    anchor_c: Vector,
    anchor_w: Vector,
    axis_c: Vector,
}

impl Geometry {
    fn measure(&self, bodies: &RigidBodySet) -> Result<Measured, PluginError> {
        let (c, w) = match (bodies.get(self.chassis), bodies.get(self.wheel)) {
            (Some(c), Some(w)) => (c, w),
            _ => return Err(PluginError::InvalidHandle("strut body removed".into())),
        };
        let axis = c.position().rotation * self.axis_c;
        let pc = point_state(c, self.anchor_c);
        let pw = point_state(w, self.anchor_w);
        Ok(Measured {
            s: (pw.position - pc.position).dot(axis),
            v_c: pc.velocity.dot(axis),
            v_w: pw.velocity.dot(axis),
            vel_c: pc.velocity,
            axis,
            anchor_c: pc.position,
            anchor_w: pw.position,
        })
    }
}

/// A strut's damper as [`Strut::set_c1`] changes it (to take a change back).
#[derive(Debug, Clone, Copy)]
pub(crate) struct DamperState {
    c1: f64,
    switched_from: Option<ShockOutputs>,
}

/// A strut's coming step, computed by [`Strut::plan`] and applied by [`Strut::apply`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct StrutPlan {
    response: StepResponse,
    theta: f64,
    resolved: bool,
    /// Chassis and wheel forces along the axis \[N\].
    a_c: f64,
    a_w: f64,
    /// The motor's damping [N·s/m].
    damping: f64,
    axis: Vector,
    anchor_c: Vector,
    anchor_w: Vector,
}

/// A changing-stiffness shock acting along a prismatic strut joint.
pub struct Strut {
    joint: ImpulseJointHandle,
    geometry: Geometry,
    design_s: f64,
    backend: Box<dyn ShockBackend>,
    response: StepResponse,
    theta: f64,
    jacobian_cache: JacobianCache,
    last_anchor_c: Vector,
    /// World axis at the end of the last step.
    last_axis: Vector,
    /// ∫ v_c·d(axis): what turning the axis under the chassis mount's world velocity adds to
    /// v_c·axis without any acceleration along the axis [m/s]. The element's mount motion is
    /// taken relative to it (see [`Strut::finish`]).
    frame_velocity: f64,
    /// The drift frame's velocity G and acceleration Ġ along the axis [m/s, m/s²]: the
    /// element's mount motion is taken relative to it as well; m3's inertia in it, −m3·Ġ, is
    /// applied at the chassis mount (see [`Strut::finish`]).
    drift: [f64; 2],
    /// The shock's outputs just before a change of c1 (the step's force is then the mean of
    /// the old and new damper's, see [`Strut::prepare`]).
    switched_from: Option<ShockOutputs>,
    /// Whether the last step resolved the element (stiffness number ≤ [`RESOLVED`]).
    resolved: bool,
    /// Whether the joint's motor may be on (it starts as the joint was built).
    motor_on: bool,
    /// The mounts as [`Strut::finish`] measured them, for the [`Strut::plan`] of the same
    /// [`crate::SuspensionSet`] call (the bodies cannot move in between); forgotten at the
    /// start of every completion.
    measured: Option<Measured>,
}

impl Strut {
    /// A shock on the strut `joint` (body1 the chassis, body2 the wheel; the motion along the
    /// joint's axis is the shock's travel), with its computation in `backend`. The joint's
    /// current coordinate is the design position, where the shock carries its preload.
    pub fn new(
        bodies: &RigidBodySet,
        joints: &mut ImpulseJointSet,
        joint: ImpulseJointHandle,
        mut backend: Box<dyn ShockBackend>,
    ) -> Result<Self, PluginError> {
        let j = joints
            .get_mut(joint, true)
            .ok_or_else(|| PluginError::InvalidHandle("strut joint not in the set".into()))?;
        let (chassis, wheel) = (j.body1(), j.body2());
        let anchor_c = j.data.local_frame1.translation;
        let anchor_w = j.data.local_frame2.translation;
        // Not `local_axis1()`: in rapier 0.36 it is `local_frame1 * X`, which adds the anchor's
        // translation to the axis when the anchor is not at the origin.
        let axis_c = j.data.local_frame1.rotation * Vector::X;
        j.data
            .set_motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .set_motor(JointAxis::LinX, 0.0, 0.0, 0.0, 0.0)
            .set_motor_max_force(JointAxis::LinX, 0.0);
        for (h, what) in [(chassis, "chassis"), (wheel, "wheel")] {
            if !bodies.get(h).is_some_and(|b| b.is_dynamic()) {
                return Err(PluginError::InvalidHandle(format!(
                    "the strut's {what} body must be a dynamic body in the set"
                )));
            }
        }
        let geometry = Geometry {
            chassis,
            wheel,
            anchor_c,
            anchor_w,
            axis_c,
        };
        let m = geometry.measure(bodies)?;
        backend.set_mounts(MountMotion {
            x_chassis: 0.0,
            v_chassis: m.v_c,
            x_wheel: 0.0,
            v_wheel: m.v_w,
        })?;
        Ok(Self {
            joint,
            geometry,
            design_s: m.s,
            backend,
            response: StepResponse::default(),
            theta: 0.0,
            jacobian_cache: JacobianCache::default(),
            last_anchor_c: m.anchor_c,
            last_axis: m.axis,
            frame_velocity: 0.0,
            drift: [0.0; 2],
            switched_from: None,
            resolved: false,
            motor_on: true,
            measured: None,
        })
    }

    /// The chassis body (the joint's body1).
    pub fn chassis(&self) -> RigidBodyHandle {
        self.geometry.chassis
    }

    /// The wheel body (the joint's body2).
    pub fn wheel(&self) -> RigidBodyHandle {
        self.geometry.wheel
    }

    /// The strut joint.
    pub fn joint(&self) -> ImpulseJointHandle {
        self.joint
    }

    /// The shock's computation.
    pub fn backend(&self) -> &dyn ShockBackend {
        self.backend.as_ref()
    }

    /// The shock's forces and state after the last completed step.
    pub fn outputs(&self) -> ShockOutputs {
        self.backend.outputs()
    }

    /// The mount motion after the last completed step.
    pub fn mounts(&self) -> MountMotion {
        self.backend.mounts()
    }

    /// The damper coefficient in force [N·s/m].
    pub fn c1(&self) -> f64 {
        self.backend.c1()
    }

    /// Changes the damper coefficient from the next step on (semi-active control).
    ///
    /// A refused change changes nothing: an invalid c1 is refused before the backend is
    /// touched, and a backend that fails while taking a valid one (an FMU's fmi2SetReal or the
    /// outputs read after it) is brought back to the state saved just before the call
    /// ([`ShockBackend::save`], [`ShockBackend::restore`]). Only a backend that fails to save or
    /// to restore as well is left as its failure leaves it (an FMU then reports
    /// [`crate::FmuError::Terminated`] until reset). The same c1 again calls nothing.
    pub fn set_c1(&mut self, c1: f64) -> Result<(), PluginError> {
        if c1 == self.backend.c1() {
            return Ok(());
        }
        check_damper(c1)?;
        let before = self.backend.outputs();
        self.backend.save()?;
        if let Err(e) = self.backend.set_c1(c1) {
            // The error is the call's; a failing restore leaves the backend failed.
            let _ = self.backend.restore();
            return Err(e);
        }
        if self.switched_from.is_none() {
            self.switched_from = Some(before);
        }
        Ok(())
    }

    /// What [`Strut::set_c1`] changes, to take a change back with [`Strut::revert_c1`].
    pub(crate) fn damper_state(&self) -> DamperState {
        DamperState {
            c1: self.backend.c1(),
            switched_from: self.switched_from,
        }
    }

    /// Takes back the damper changes made since `saved` was read ([`Strut::damper_state`]).
    pub(crate) fn revert_c1(&mut self, saved: DamperState) -> Result<(), PluginError> {
        self.set_c1(saved.c1)?;
        self.switched_from = saved.switched_from;
        Ok(())
    }

    /// The end-of-step force response probed for the last step.
    pub fn step_response(&self) -> &StepResponse {
        &self.response
    }

    /// The weight of the end-of-step force used in the last step (see
    /// [`crate::linearize::implicitness`]).
    pub fn implicitness(&self) -> f64 {
        self.theta
    }

    /// Energy stored in the shock (springs and m3's kinetic energy) \[J\], preload excluded.
    pub fn stored_energy(&self) -> f64 {
        let o = self.backend.outputs();
        suspension::shock::stored_energy(
            &self.backend.params(),
            &self.backend.mounts(),
            o.z1,
            o.z1_dot,
        )
    }

    /// Computes the coming step's forces and motor without applying them: the one part of
    /// preparing a step that can fail (the backend's probes, which leave it as it was; or a
    /// body or the joint removed). Changes nothing but the Jacobian cache (a function of h and
    /// c1 only: the element is linear).
    pub(crate) fn plan(
        &mut self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
        h: f64,
    ) -> Result<StrutPlan, PluginError> {
        if joints.get(self.joint).is_none() {
            return Err(PluginError::InvalidHandle("strut joint removed".into()));
        }
        let m = match self.measured.take() {
            Some(m) => m,
            None => self.geometry.measure(bodies)?,
        };
        let mut start = self.backend.outputs();
        if let Some(old) = self.switched_from {
            // Rapier's step is a kick at its start between velocities that belong half a step
            // before and after it: a damper switched now acts over half of that kick.
            start.f_chassis = 0.5 * (start.f_chassis + old.f_chassis);
            start.f_wheel = 0.5 * (start.f_wheel + old.f_wheel);
        }
        let frame = self.frame_velocity + self.drift[0];
        let predicted = [m.v_c - frame, m.v_w - frame];
        let c1 = self.backend.c1();
        let (jacobian, fresh) = match self.jacobian_cache.get(h, c1) {
            Some(j) => (j, None),
            None => {
                let r = probe_step(self.backend.as_mut(), h, predicted)?;
                self.jacobian_cache.insert(h, c1, r.jacobian);
                (r.jacobian, Some(r))
            }
        };
        let mass = reduced_mass(bodies, self.geometry.chassis, self.geometry.wheel);
        let n = mass.map_or(f64::INFINITY, |m| h * (-jacobian[1][1]) / m);
        let theta = match mass {
            Some(_) => implicitness(n),
            None => 0.5,
        };
        let response = match fresh {
            Some(r) => r,
            None => StepResponse {
                predicted,
                // The end-of-step force is only needed where it carries weight (θ > 0).
                force: if theta > 0.0 {
                    probe_force(self.backend.as_mut(), h, predicted)?
                } else {
                    [start.f_chassis, start.f_wheel]
                },
                jacobian,
            },
        };
        // Force over the step: (1 − θ)·f(start) + θ·f(end), the end affine in the velocities;
        // on the chassis also m3's inertia in the drift frame, −m3·Ġ (quasi-static: a slowly
        // varying force on m3 reaches the chassis mount through k2, as m3's weight does).
        let a_c = (1.0 - theta) * start.f_chassis + theta * response.force[0]
            - self.backend.params().m3 * self.drift[1];
        let a_w = (1.0 - theta) * start.f_wheel + theta * response.force[1];
        Ok(StrutPlan {
            damping: -theta * response.jacobian[1][1],
            response,
            theta,
            resolved: n <= RESOLVED,
            a_c,
            a_w,
            axis: m.axis,
            anchor_c: m.anchor_c,
            anchor_w: m.anchor_w,
        })
    }

    /// Sets the coming step's forces and motor from `plan` (the caller has reset the bodies'
    /// forces once). Cannot fail: [`Strut::plan`] found the joint and bodies in these sets.
    pub(crate) fn apply(
        &mut self,
        plan: StrutPlan,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
    ) {
        self.switched_from = None;
        self.theta = plan.theta;
        self.resolved = plan.resolved;
        let s_dot_p = plan.response.predicted[1] - plan.response.predicted[0];
        self.response = plan.response;
        if plan.damping > MIN_MOTOR_DAMPING {
            // Wheel force = a_w + θ·J_ww·(ṡ' − ṡ_p) at the predicted chassis velocity. The
            // constant part is applied as a force and the motor (damping −θ·J_ww, target
            // velocity ṡ_p) carries only the deviation from the prediction, so that an
            // unconverged Gauss–Seidel solve errs on that deviation, not on the whole force.
            // The joint's bodies are woken by the forces applied below, not queued by it.
            if let Some(j) = joints.get_mut(self.joint, false) {
                j.data
                    .set_motor(JointAxis::LinX, 0.0, s_dot_p, 0.0, plan.damping)
                    .set_motor_max_force(JointAxis::LinX, Real::INFINITY);
            }
            self.motor_on = true;
        } else if self.motor_on {
            // Off once, not every step: each `ImpulseJointSet::get_mut` makes rapier rebuild
            // part of its joint assembly.
            if let Some(j) = joints.get_mut(self.joint, false) {
                j.data
                    .set_motor(JointAxis::LinX, 0.0, 0.0, 0.0, 0.0)
                    .set_motor_max_force(JointAxis::LinX, 0.0);
            }
            self.motor_on = false;
        }
        if let Some(c) = bodies.get_mut(self.geometry.chassis) {
            c.add_force_at_point(plan.axis * plan.a_c, plan.anchor_c, true);
        }
        if let Some(w) = bodies.get_mut(self.geometry.wheel) {
            w.add_force_at_point(plan.axis * plan.a_w, plan.anchor_w, true);
        }
    }

    /// Advances the shock over the step of length `h` the bodies just took.
    pub(crate) fn finish(&mut self, bodies: &RigidBodySet, h: f64) -> Result<(), PluginError> {
        let m = self.geometry.measure(bodies)?;
        let start = self.backend.mounts();
        // The element is one-dimensional along the axis: its mount coordinates must move with
        // the mount's acceleration along the axis. v_c·axis also changes when the axis turns
        // under a mount moving sideways (a car at speed V pitching by θ: −V·θ), which would
        // shake m3 by a spurious V·θ̇; the frame velocity ∫v_c·d(axis) takes that out.
        // Displacement from positions (rapier's position update is not exactly x + h·v' when
        // constraints stabilise positions), along the start axis, less the frame's motion
        // (exact for the axis turning uniformly over the step).
        //
        // A steady acceleration along the axis (steady cornering with roll: the centripetal
        // acceleration has a part a_y·sin φ along the tilted axis) would drive both mounts'
        // coordinates without bound and, with the unresolved step's half-step lag between
        // positions and velocities, leave the damper a steady force c1·a·h/2 (4.2 N per corner
        // at 1/60 s in steady cornering). So they are also taken relative to a drift frame
        // whose velocity G follows the chassis mount below DRIFT_OMEGA (Ġ = 2ω·u + ω²·ξ of the
        // fed chassis velocity u and displacement ξ, critically damped; u also holds a steady
        // velocity along a turning axis, e.g. a sideslip across a rolled strut); m3's inertia
        // in it is applied at the chassis mount (see `prepare`: quasi-static, which at a
        // frequency f passes a share 2π·f·c1/k2 of it to the wheel instead, so ω is low).
        // Nothing of the strut changes before the backend has advanced (a refused advance
        // leaves the strut as it was, to be completed again).
        let frame_old = self.frame_velocity + self.drift[0];
        let x_chassis =
            start.x_chassis + (m.anchor_c - self.last_anchor_c).dot(self.last_axis) - h * frame_old;
        let frame_velocity = self.frame_velocity + m.vel_c.dot(m.axis - self.last_axis);
        let travel = self.design_s - m.s;
        let frame = frame_velocity + self.drift[0];
        let mut v = [m.v_c - frame, m.v_w - frame];
        if self.resolved {
            // Rapier's velocities after a step belong to its middle (symplectic Euler moves
            // the positions by h·v'). Fed as end-of-step values, the damper would integrate
            // the wheel's motion half a step late and the k2–c1 branch keep that lag as a
            // spring force (0.4 % of peak after a c1 switch at 1 ms). Extrapolated to the
            // step's end, (3·v' − v)/2, the hold's displacement over a step is h·v' to second
            // order. Only where the step resolves the element well (the extrapolation amplifies
            // what it does not resolve: 8 Hz at 1/60 s went from 11 % to 24 % of peak).
            let p = self.response.predicted;
            v = [1.5 * v[0] - 0.5 * p[0], 1.5 * v[1] - 0.5 * p[1]];
        }
        let end = MountMotion {
            x_chassis,
            v_chassis: v[0],
            x_wheel: x_chassis - travel,
            v_wheel: v[1],
        };
        self.backend.advance(h, end)?;
        self.frame_velocity = frame_velocity;
        self.last_axis = m.axis;
        self.last_anchor_c = m.anchor_c;
        // The drift frame for the next step (semi-implicit, so stable at any h·ω).
        let w = DRIFT_OMEGA;
        let accel =
            (2.0 * w * v[0] + w * w * (x_chassis + h * v[0])) / (1.0 + 2.0 * w * h + w * w * h * h);
        self.drift = [self.drift[0] + h * accel, accel];
        self.measured = Some(m);
        Ok(())
    }

    /// Forgets the mounts [`Strut::finish`] measured (the bodies may move before the next
    /// [`Strut::plan`]).
    pub(crate) fn forget_measurement(&mut self) {
        self.measured = None;
    }
}

/// The reduced mass of two bodies (None while rapier still reports a zero mass).
pub(crate) fn reduced_mass(
    bodies: &RigidBodySet,
    a: RigidBodyHandle,
    b: RigidBodyHandle,
) -> Option<f64> {
    let ma = bodies.get(a)?.mass();
    let mb = bodies.get(b)?.mass();
    (ma > 0.0 && mb > 0.0).then(|| ma * mb / (ma + mb))
}
