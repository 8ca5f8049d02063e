//! The tyre: a stiff vertical spring-damper between a wheel and the road, implicit through a
//! rapier joint motor, that goes slack instead of pulling when the wheel lifts off.
//!
//! The tyre is a joint between a fixed ground body and the wheel with no locked axis and one
//! `MotorModel::ForceBased` motor along the up axis. Rapier solves a motor implicitly: the force
//! it applies over a step is an affine function of the end-of-step velocity, so with the end
//! deflection `δ' = x' + y_d − (s + h·ṡ')` (road height x' at the end of the step, wheel height s,
//! design height above the road y_d) the wheel gets exactly
//!
//! ```text
//! F_up = L + k3·δ' + c2·(ẋ − ṡ'),   ẋ = (x' − x)/h  (the road linear over the step)
//! ```
//!
//! with L the static load. The force applied over a step is `(1 − θ)·F_up(start) + θ·F_up(end)`
//! ([`crate::linearize::implicitness`], at least [`MIN_IMPLICITNESS`]): nearly explicit where the
//! step resolves the wheel hop (1 ms), implicit where it does not: the 28 Hz wheel hop is stable
//! at 1/60 s. The part that depends on the end velocity is carried by the motor (damping
//! θ·(k3·h + c2), target velocity the current one), the rest is applied as a force, so that an
//! unconverged Gauss–Seidel solve errs only on the velocity change over the step.
//!
//! Contact is decided before each step. For a wheel of mass m under the other forces F_o (held
//! over the step), the implicit tyre force is `F_up = (A + B·v_free)/(1 − B·h/m)` with
//! `F_up = A + B·ṡ'` the tyre law above and `v_free = ṡ + h·F_o/m` the velocity the wheel would
//! reach in free flight. Its sign is that of the tyre law at `v_free`: the motor is on for the
//! step when the tyre would push at the free-flight velocity, and off (force 0: the wheel flies)
//! when it would pull. F_o is estimated from the last step (m·Δṡ/h minus the tyre's own force).

use crate::linearize::implicitness;
use crate::terrain::Terrain;
use crate::PluginError;
use rapier3d_f64::prelude::*;
use std::sync::Arc;
use suspension::domain::short;

/// The least weight of the end-of-step force in the tyre. Fully explicit (θ = 0) the undamped
/// wheel hop, coupled through the shock to the chassis and m3, gained energy slowly at 1 ms
/// (+10 % over 60 s with c1 = c2 = 0); θ = 0.005 removes that growth at a numerical damping of
/// about 2 % of Table 1's tyre damping.
pub const MIN_IMPLICITNESS: f64 = 0.005;

/// A tyre's constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreParams {
    /// Vertical stiffness k3 [N/m].
    pub stiffness: f64,
    /// Damping c2 [N·s/m].
    pub damping: f64,
    /// Load the tyre carries at the design position, so that the car at rest under gravity sits
    /// at its design height \[N\] (e.g. the corner's sprung and unsprung weight).
    pub static_load: f64,
}

impl TyreParams {
    /// Checks that stiffness is positive and the rest non-negative and finite.
    pub fn validate(&self) -> Result<(), PluginError> {
        if !(self.stiffness.is_finite() && self.stiffness > 0.0) {
            return Err(PluginError::InvalidParameter {
                field: "tyre stiffness",
                reason: format!("must be positive and finite, got {}", short(self.stiffness)),
            });
        }
        for (field, v) in [
            ("tyre damping", self.damping),
            ("tyre static load", self.static_load),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(PluginError::InvalidParameter {
                    field,
                    reason: format!("must be non-negative and finite, got {}", short(v)),
                });
            }
        }
        Ok(())
    }
}

/// What the tyre reports after a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TyreOutputs {
    /// Force the road applied to the wheel over the last step, up positive \[N\] (0 in flight).
    pub force: f64,
    /// Compression beyond the design compression at the end of the step \[m\].
    pub deflection: f64,
    /// Road height under the wheel at the end of the step \[m\].
    pub road: f64,
    /// Whether the tyre was in contact over the last step.
    pub in_contact: bool,
}

/// A tyre between a fixed ground body and a wheel body.
pub struct Tyre {
    params: TyreParams,
    wheel: RigidBodyHandle,
    joint: ImpulseJointHandle,
    up: Vector,
    ground_origin: Vector,
    design_height: f64,
    terrain: Arc<dyn Terrain>,
    road_start: f64,
    road_end: f64,
    last_velocity: Option<f64>,
    /// Road height at the start of the previous step.
    previous_road: Option<f64>,
    explicit: f64,
    outputs: TyreOutputs,
    /// Road height at the end of the coming step given by the caller (a ray cast), in place of
    /// the terrain's.
    road_override: Option<f64>,
    /// The wheel's height, its rate, position and velocity as [`Tyre::finish`] read them, for
    /// the [`Tyre::prepare`] of the same [`crate::SuspensionSet`] call (the bodies cannot move
    /// in between); forgotten at the start of every completion.
    measured: Option<WheelState>,
}

/// [`Tyre::wheel_height`]'s reading: height along up, its rate, position, velocity.
type WheelState = (f64, f64, Vector, Vector);

impl Tyre {
    /// Attaches a tyre under `wheel` (acting at the wheel body's origin, along `up`), creating its
    /// joint to the fixed body `ground`. The wheel's current height over the terrain at time
    /// `t0` is its design height, where the tyre carries `params.static_load`.
    #[allow(clippy::too_many_arguments)]
    pub fn attach(
        bodies: &RigidBodySet,
        joints: &mut ImpulseJointSet,
        ground: RigidBodyHandle,
        wheel: RigidBodyHandle,
        up: Vector,
        params: TyreParams,
        terrain: Arc<dyn Terrain>,
        t0: f64,
    ) -> Result<Self, PluginError> {
        params.validate()?;
        let g = bodies
            .get(ground)
            .ok_or_else(|| PluginError::InvalidHandle("ground body not in the set".into()))?;
        if !g.is_fixed() {
            return Err(PluginError::InvalidHandle(
                "the tyre's ground body must be fixed".into(),
            ));
        }
        let w = bodies
            .get(wheel)
            .ok_or_else(|| PluginError::InvalidHandle("wheel body not in the set".into()))?;
        let len = up.length();
        if !(len.is_finite() && len > 0.0) {
            return Err(PluginError::InvalidParameter {
                field: "up",
                reason: "must be a non-zero finite vector".into(),
            });
        }
        let up = up / len;
        let ground_origin = g.position().translation;
        let local_axis = g.position().rotation.inverse() * up;
        let data = GenericJointBuilder::new(JointAxesMask::empty())
            .local_anchor1(Vector::ZERO)
            .local_axis1(local_axis)
            .local_anchor2(Vector::ZERO)
            .local_axis2(w.position().rotation.inverse() * up)
            .motor_model(JointAxis::LinX, MotorModel::ForceBased)
            .motor_max_force(JointAxis::LinX, 0.0)
            .contacts_enabled(false)
            .build();
        let joint = joints.insert(ground, wheel, data, true);
        let p = w.position().translation;
        let road = terrain.height_before(p, t0);
        let s = (p - ground_origin).dot(up);
        Ok(Self {
            params,
            wheel,
            joint,
            up,
            ground_origin,
            design_height: s - road,
            terrain,
            road_start: road,
            road_end: road,
            last_velocity: None,
            previous_road: None,
            explicit: 0.0,
            outputs: TyreOutputs {
                force: params.static_load,
                deflection: 0.0,
                road,
                in_contact: true,
            },
            road_override: None,
            measured: None,
        })
    }

    /// Makes `road` the road height now and the wheel's design height above it
    /// `design_height`: the tyre carries its static load when the wheel is that high above
    /// the road (a vehicle's tyres: the wheel radius over a road found by ray casts).
    pub(crate) fn rebase(&mut self, road: f64, design_height: f64) {
        self.design_height = design_height;
        self.road_start = road;
        self.road_end = road;
        self.previous_road = None;
        self.outputs.road = road;
    }

    /// The road height at the end of the coming step, used by the next prepare instead of the
    /// terrain's.
    pub(crate) fn set_next_road(&mut self, road: f64) {
        self.road_override = Some(road);
    }

    /// The wheel's design height above the road \[m\].
    pub fn design_height(&self) -> f64 {
        self.design_height
    }

    /// Its constants.
    pub fn params(&self) -> &TyreParams {
        &self.params
    }

    /// Changes its constants from the next step on.
    pub fn set_params(&mut self, params: TyreParams) -> Result<(), PluginError> {
        params.validate()?;
        self.params = params;
        Ok(())
    }

    /// The wheel body.
    pub fn wheel(&self) -> RigidBodyHandle {
        self.wheel
    }

    /// The joint carrying the tyre force.
    pub fn joint(&self) -> ImpulseJointHandle {
        self.joint
    }

    /// The outputs of the last step.
    pub fn outputs(&self) -> TyreOutputs {
        self.outputs
    }

    /// Wheel height along up from the ground origin, and its rate.
    fn wheel_height(&self, bodies: &RigidBodySet) -> Result<WheelState, PluginError> {
        let w = bodies
            .get(self.wheel)
            .ok_or_else(|| PluginError::InvalidHandle("wheel body removed".into()))?;
        // The wheel centre is the body's origin: its translation (no rotation of a zero
        // offset).
        let position = w.translation();
        let velocity = w.velocity_at_point(position);
        Ok((
            (position - self.ground_origin).dot(self.up),
            velocity.dot(self.up),
            position,
            velocity,
        ))
    }

    /// Refuses the tyre's wheel body or joint removed from these sets (what would make
    /// [`Tyre::prepare`] fail).
    pub(crate) fn check(
        &self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
    ) -> Result<(), PluginError> {
        if bodies.get(self.wheel).is_none() {
            return Err(PluginError::InvalidHandle("wheel body removed".into()));
        }
        if joints.get(self.joint).is_none() {
            return Err(PluginError::InvalidHandle("tyre joint removed".into()));
        }
        Ok(())
    }

    /// Sets the motor for the step from `t` to `t + h` (the wheel and joint found by
    /// [`Tyre::check`]; without them it does nothing).
    pub(crate) fn prepare(
        &mut self,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
        t: f64,
        h: f64,
    ) {
        let measured = match self.measured.take() {
            Some(m) => Ok(m),
            None => self.wheel_height(bodies),
        };
        let Ok((s, s_dot, p, v)) = measured else {
            return;
        };
        // Without waking the joint's bodies: that queues both in a hash set every step for the
        // pipeline to wake; the wheel is woken by the forces it gets (the strut's, this
        // tyre's), the ground is fixed.
        let Some(joint) = joints.get_mut(self.joint, false) else {
            return;
        };
        let mass = bodies.get(self.wheel).map_or(0.0, |b| b.mass());
        // Free-flight velocity at the end of the step, from the other forces of the last step.
        let v_free = match self.last_velocity {
            Some(v_last) if mass > 0.0 => s_dot + (s_dot - v_last) - h * self.outputs.force / mass,
            _ => s_dot,
        };
        let last_velocity = self.last_velocity.replace(s_dot);
        let previous_road = self.previous_road.replace(self.road_start);
        let p_end = p + v * h;
        self.road_end = match self.road_override.take() {
            Some(road) => road,
            None => self.terrain.height(p_end, t + h),
        };
        let x_dot = (self.road_end - self.road_start) / h;
        let TyreParams {
            stiffness: k,
            damping: c,
            static_load: load,
        } = self.params;
        let theta = if mass > 0.0 {
            implicitness(h * (k * h + c) / mass).max(MIN_IMPLICITNESS)
        } else {
            0.5
        };
        // Over the step: F_up = (1 − θ)·F_start + θ·F_end(ṡ') = a − θ·(k·h + c)·ṡ'.
        // The damping at the step's start: rapier's wheel velocity belongs half a step
        // earlier and the road's slope over the step half a step later. Where the step
        // resolves the wheel hop (θ at its floor), both are taken at the start ((3·ṡ − ṡ₋)/2
        // and the centred difference of the road), which takes the damping's time lag out.
        let resolved = theta <= MIN_IMPLICITNESS;
        let (s_dot_c, x_dot_c) = match (last_velocity, previous_road) {
            (Some(v), Some(r)) if resolved => {
                (1.5 * s_dot - 0.5 * v, (self.road_end - r) / (2.0 * h))
            }
            _ => (s_dot, x_dot),
        };
        let f_start =
            load + k * (self.road_start + self.design_height - s) + c * (x_dot_c - s_dot_c);
        let a = (1.0 - theta) * f_start
            + theta * (load + k * (self.road_end + self.design_height - s) + c * x_dot);
        let slope = theta * (k * h + c);
        let contact = a - slope * v_free > 0.0;
        let mut explicit = 0.0;
        if contact && slope > 0.0 {
            // F_up = (a − slope·v_free) − slope·(ṡ' − v_free): the first part as a force, the
            // motor (damping slope, target velocity v_free) only for the deviation.
            explicit = a - slope * s_dot;
            joint
                .data
                .set_motor(JointAxis::LinX, 0.0, s_dot, 0.0, slope)
                .set_motor_max_force(JointAxis::LinX, Real::INFINITY);
        } else {
            joint
                .data
                .set_motor(JointAxis::LinX, 0.0, 0.0, 0.0, 0.0)
                .set_motor_max_force(JointAxis::LinX, 0.0);
            if contact {
                explicit = a;
            }
        }
        self.explicit = explicit;
        if explicit != 0.0 {
            if let Some(w) = bodies.get_mut(self.wheel) {
                w.add_force(self.up * explicit, true);
            }
        }
        self.outputs.in_contact = contact;
    }

    /// Records the step just taken (of length `h`).
    pub(crate) fn finish(
        &mut self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
        h: f64,
    ) -> Result<(), PluginError> {
        let measured = self.wheel_height(bodies)?;
        let s = measured.0;
        let joint = joints
            .get(self.joint)
            .ok_or_else(|| PluginError::InvalidHandle("tyre joint removed".into()))?;
        let impulse = joint.data.motors[JointAxis::LinX as usize].impulse;
        self.outputs.force = if self.outputs.in_contact {
            self.explicit - impulse / h
        } else {
            0.0
        };
        self.outputs.deflection = self.road_end + self.design_height - s;
        self.outputs.road = self.road_end;
        self.road_start = self.road_end;
        self.measured = Some(measured);
        Ok(())
    }

    /// Forgets the wheel state [`Tyre::finish`] read (the bodies may move before the next
    /// [`Tyre::prepare`]).
    pub(crate) fn forget_measurement(&mut self) {
        self.measured = None;
    }
}
