//! A car built like rapier's `DynamicRayCastVehicleController`, on the plugin's parts: made on a
//! chassis body, corners added with a [`CornerBuilder`], one [`Vehicle::update`] per step
//! before `PhysicsPipeline::step`.
//!
//! Each corner is a wheel body (the unsprung mass m2) on a prismatic strut along the chassis'
//! up axis (its local +Y), a changing-stiffness shock on that strut ([`crate::Strut`], computed
//! by any [`ShockBackend`]: [`crate::NativeShock`] or [`crate::FmuShock`]), the paper's
//! vertical tyre k3/c2 that goes slack in flight ([`crate::Tyre`]) and a road-plane tyre
//! ([`crate::grip`]: Magic Formula, friction ellipse, slip relaxation, the wheel's spin).
//!
//! - **Axes.** Up is the chassis' +Y, forward its +X, lateral (left) up × forward = −Z, as
//!   rapier's ray-cast vehicle. Gravity must act along −up at creation (the shocks' preload and
//!   the tyres' static loads hold the car at its design height, see **m3's weight**).
//! - **Wheels.** The wheel body does not spin or steer: like the ray-cast vehicle, steering
//!   turns the direction of the road-plane force about up and the spin is a state of the corner
//!   ([`crate::grip::SlipState`]). Its inertia is locked to the chassis by the strut.
//! - **Vertical-only corners.** [`CornerBuilder::vertical_only`] leaves out the road-plane
//!   tyre: the corner then acts on the road only through the vertical tyre, as the core's
//!   quarter car and linear full car do (a ride model: the car keeps its speed and heading).
//! - **No chassis–wheel contacts.** The strut joint is built with `contacts_enabled(false)`,
//!   so colliders on the chassis and on its wheels never push each other apart; a collider
//!   given to [`CornerBuilder::collider`] also gets solver groups `none` (queries and events
//!   only: the tyre is the wheel's one contact with the road) and density 0 (the wheel's mass is
//!   the builder's). Colliders you attach to a wheel yourself must do the same, or the road
//!   pushes the wheel as well as the tyre.
//! - **Ground.** [`Ground::Terrain`] (the plugin's function terrains) or [`Ground::Colliders`]
//!   (ray casts against the scene, see [`crate::ground`]); the casts never see the vehicle's
//!   own bodies.
//! - **Slopes.** The vertical tyre acts along up; its force F_up is taken as the vertical part
//!   of the road's reaction along the ground normal n (the cast's hit normal, or
//!   [`crate::Terrain::normal`]): the normal load is N = F_up/(n·up), the road-plane forces act
//!   in the plane normal to n, and F_up·(n/(n·up) − up) is added at the contact (the downhill
//!   push). Faces steeper than n·up = [`MIN_NORMAL_UP`] count as level.
//! - **Design height.** A wheel centre `radius` above the road carries its tyre's static load.
//! - **m3's weight.** The core's element has no gravity on m3; the vehicle applies each shock's
//!   m3·g at its chassis mount every step, where the k2 branch hands it over at rest (the damper
//!   carries nothing in equilibrium, so a constant force on m3 is exactly a constant force on the
//!   chassis mount, the m3 state offset by m3·g/k2). So the car carries W = (M + Σm3)·g as the
//!   core's full car does ([`suspension::full_car`]), and sits at its design height with the
//!   shock's preload (m1 + m3)·g and the tyre's static load (m1 + m2 + m3)·g. Gravity is
//!   [`crate::GRAVITY`] along −up, or the world's in [`Vehicle::update_world`], or
//!   [`Vehicle::set_gravity`].
//! - **m3's inertia.** Along the strut m3's inertia is the element's; across it the vehicle
//!   applies −m3·a⊥ at the chassis mount, a⊥ the mount's acceleration across the axis over the
//!   last step (explicit, a step late: a feedback gain of m3 over the chassis' mass). So the
//!   car resists braking, driving and cornering with M + Σm2 + Σm3 (without it Table 1's
//!   4 × 1 kg were missing: accelerations from drive or brake forces and rolling downhill
//!   0.45 % high, locked-wheel braking 0.42 %, the steady-cornering yaw rate 0.05 %). A
//!   velocity set on the chassis by hand is felt by m3 as one step's acceleration.

use crate::backend::ShockBackend;
use crate::grip::{GripParams, SlipState, WheelInputs};
use crate::ground::{cast, Ground, GroundHit};
use crate::m3_load::{add_m3_loads, m3_loads, M3Load};
use crate::set::{check_integration, StrutHandle, SuspensionSet, TyreHandle};
use crate::strut::{DamperState, Strut};
use crate::terrain::Flat;
use crate::tyre::{Tyre, TyreOutputs, TyreParams};
use crate::PluginError;
use rapier3d_f64::prelude::*;
use std::sync::Arc;
/// The core's semi-active controllers, for [`semi_active`] and [`CornerBuilder::semi_active`].
pub use suspension::control::{Law, SemiActive, Sensors};
use suspension::domain::short;
use suspension::shock::{MountMotion, ShockOutputs};
use suspension::solver::{check_damper, check_step};

/// The least n·up of a ground normal n the tyre acts along (a steeper face, e.g. a kerb's
/// side, is taken as level).
pub const MIN_NORMAL_UP: f64 = 0.5;

/// Index of a corner in its [`Vehicle`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct CornerHandle(pub usize);

/// What a corner's damper controller sees before each step (the state after the last one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CornerState {
    /// The corner.
    pub corner: CornerHandle,
    /// Simulated time \[s\].
    pub time: f64,
    /// The shock's forces and m3 state.
    pub shock: ShockOutputs,
    /// The shock's mount motion (chassis and wheel along the strut) as its element sees it:
    /// from the design position, relative to the strut's drift frame, which follows the chassis
    /// mount below [`crate::strut::DRIFT_OMEGA`] (0.005 Hz) so that a steady acceleration
    /// along the strut cannot drive the coordinates without bound. So x_chassis reads the
    /// mount's rise less the frame's displacement ≈ 2ω·∫x dt (over Table 1's car on a 2 cm
    /// bump, 0.25 s in: 0.014365 m for a rise of 0.014438 m), and the velocities less the
    /// frame's ≈ 2ω·x; the velocities are also extrapolated to the step's end where the step
    /// resolves the element ([`crate::Strut`]: (3·v' − v)/2 of rapier's mid-step v'). The
    /// damper's rate ż1 − ẏ is the same in any frame.
    pub mounts: MountMotion,
    /// The vertical tyre.
    pub tyre: TyreOutputs,
    /// The damper coefficient in force [N·s/m].
    pub c1: f64,
}

impl CornerState {
    /// The corner's semi-active sensors ([`suspension::control::Sensors`]): ż and ẏ the chassis
    /// and wheel mounts' velocities along the strut, the damper's rate of extension ż1 − ẏ (it
    /// sits between m3 and the wheel, as in the core's quarter car), and the given chassis-mount
    /// acceleration `z_ddot` [m/s²] (the state carries none; [`semi_active`] differences ż).
    pub fn sensors(&self, z_ddot: f64) -> Sensors {
        Sensors {
            z_dot: self.mounts.v_chassis,
            y_dot: self.mounts.v_wheel,
            damper_velocity: self.shock.z1_dot - self.mounts.v_wheel,
            z_ddot,
        }
    }
}

/// A corner's damper controller: the corner's c1 [N·s/m] for the coming step from its state.
///
/// [`Vehicle::update`] calls every corner's controller in place, once per update, and when
/// the update is refused after a controller's [`CornerControl::c1`] returned (another corner's
/// controller refused, its own value was refused, or a backend failed to take the new c1s or
/// to probe the step) it calls that controller's [`CornerControl::rollback`]: nothing is
/// copied in an accepted update. [`semi_active`] rolls back exactly (it saves the law's few
/// numbers before each call). A closure `FnMut(&CornerState) -> f64 + Send` is a controller
/// too (its value is checked by the update: finite and ≥ 0, else the update is refused), but
/// a closure cannot be rolled back: a refused update that had called it leaves what the call
/// did to its captures (at most one call per update). Implement [`CornerControl`] for a
/// controller whose memory must follow only accepted steps.
pub trait CornerControl: Send {
    /// The c1 for the coming step; an error refuses the vehicle's update and must leave the
    /// controller as it was (it is not rolled back).
    fn c1(&mut self, state: &CornerState) -> Result<f64, PluginError>;
    /// Takes back the last successful [`CornerControl::c1`] call: the update that made it was
    /// refused after it. Called at most once after each such call, before the next one. The
    /// default takes nothing back (like a closure's): implement it when the controller keeps
    /// state that a refused update must not leave changed.
    fn rollback(&mut self) {}
}

impl<F> CornerControl for F
where
    F: FnMut(&CornerState) -> f64 + Send + 'static,
{
    fn c1(&mut self, state: &CornerState) -> Result<f64, PluginError> {
        Ok(self(state))
    }
    /// A closure cannot be taken back (see [`CornerControl`]).
    fn rollback(&mut self) {}
}

/// A boxed damper controller (see [`CornerControl`]).
pub type DamperController = Box<dyn CornerControl>;

/// A corner's damper controller running the core's semi-active law `controller` (skyhook,
/// groundhook, hybrid, ADD; its bounds and rate limit): one [`SemiActive::update`] per step,
/// with dt the time since the last call (0 at the first) and [`CornerState::sensors`]. The
/// chassis-mount acceleration, which only ADD reads, is the backward difference of ż over the
/// last step (0 at the first call): an accelerometer half a step late. A reading the law
/// refuses (non-finite, or beyond its domain) is its error, naming the reading, and
/// [`Vehicle::update`] refuses the step with it.
pub fn semi_active(controller: SemiActive) -> DamperController {
    Box::new(SemiActiveCorner {
        controller,
        last: None,
        before: None,
    })
}

/// [`semi_active`]'s controller: the law and the (time, ż) of its last accepted update.
struct SemiActiveCorner {
    controller: SemiActive,
    last: Option<(f64, f64)>,
    /// Both as they were before the last successful call (for [`CornerControl::rollback`]:
    /// the law is a few numbers, copied without allocating).
    before: Option<(SemiActive, Option<(f64, f64)>)>,
}

impl CornerControl for SemiActiveCorner {
    fn c1(&mut self, s: &CornerState) -> Result<f64, PluginError> {
        let (dt, z_ddot) = match self.last {
            Some((t0, v0)) if s.time > t0 => {
                (s.time - t0, (s.mounts.v_chassis - v0) / (s.time - t0))
            }
            _ => (0.0, 0.0),
        };
        let before = (self.controller.clone(), self.last);
        // The core's law checks everything before it changes its memory.
        let c1 = self
            .controller
            .update(dt, &s.sensors(z_ddot))
            .map_err(|e| PluginError::Controller {
                corner: s.corner.0,
                time: s.time,
                reason: e.to_string(),
            })?;
        self.before = Some(before);
        self.last = Some((s.time, s.mounts.v_chassis));
        Ok(c1)
    }
    fn rollback(&mut self) {
        if let Some((controller, last)) = self.before.take() {
            self.controller = controller;
            self.last = last;
        }
    }
}

/// What a corner's road-plane tyre did over the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CornerOutputs {
    /// Longitudinal force along the wheel's heading \[N\].
    pub f_x: f64,
    /// Lateral force (left positive) \[N\].
    pub f_y: f64,
    /// The normal load it was computed with (the vertical tyre's force of the step before) \[N\].
    pub f_z: f64,
    /// Spin and relaxed slips.
    pub slip: SlipState,
    /// The road found under the wheel (for [`Ground::Colliders`]; the terrain's height with
    /// normal up otherwise).
    pub ground: Option<GroundHit>,
}

/// The description of one corner, consumed by [`Vehicle::add_corner`].
pub struct CornerBuilder {
    hard_point: Vector,
    rest_length: f64,
    radius: f64,
    wheel_mass: f64,
    wheel_inertia: f64,
    backend: Box<dyn ShockBackend>,
    tyre: TyreParams,
    grip: Option<GripParams>,
    controller: Option<DamperController>,
    collider: Option<ColliderBuilder>,
}

impl CornerBuilder {
    /// A corner whose strut is mounted on the chassis at `hard_point` (chassis frame), its shock
    /// computed by `backend` (its preload: the corner's sprung weight and the shock's m3 weight,
    /// (m1 + m3)·g, which the vehicle applies at the chassis mount), with the vertical tyre
    /// `tyre` (its static load: (m1 + m2 + m3)·g, the corner's whole weight). Defaults: rest length
    /// 0 (the wheel centre at the hard point at the design position), wheel radius 0.3 m, mass
    /// 12 kg, inertia 1 kg·m², dry-tarmac grip, no controller, no collider.
    pub fn new(hard_point: Vector, backend: Box<dyn ShockBackend>, tyre: TyreParams) -> Self {
        Self {
            hard_point,
            rest_length: 0.0,
            radius: 0.3,
            wheel_mass: 12.0,
            wheel_inertia: 1.0,
            backend,
            tyre,
            grip: Some(GripParams::default()),
            controller: None,
            collider: None,
        }
    }

    /// The wheel centre's distance below the hard point along up at the design position \[m\].
    pub fn rest_length(mut self, length: f64) -> Self {
        self.rest_length = length;
        self
    }

    /// Wheel radius: its centre's height above the road at the design position \[m\].
    pub fn radius(mut self, radius: f64) -> Self {
        self.radius = radius;
        self
    }

    /// The wheel body's mass m2 \[kg\] and inertia [kg·m²] (its spin inertia, and the body's about
    /// every axis).
    pub fn wheel(mut self, mass: f64, inertia: f64) -> Self {
        self.wheel_mass = mass;
        self.wheel_inertia = inertia;
        self
    }

    /// The road-plane tyre.
    pub fn grip(mut self, grip: GripParams) -> Self {
        self.grip = Some(grip);
        self
    }

    /// No road-plane tyre: the corner's only contact with the road is the vertical tyre
    /// k3/c2 along up (the quarter car's, and the linear full-car model's), with no
    /// longitudinal, lateral or slope force and no spin. Its engine force, brake and
    /// steering then act on nothing, and its [`CornerOutputs`] report zero road-plane forces,
    /// as F_z the vertical tyre's force along up, and the spin it was built with (no ground
    /// normal is looked up for it). Undone by [`CornerBuilder::grip`].
    pub fn vertical_only(mut self) -> Self {
        self.grip = None;
        self
    }

    /// A damper controller called before every step (see [`Vehicle::set_controller`] and
    /// [`CornerControl`]: a closure, not rolled back when an update is refused; another
    /// [`CornerControl`] through [`Vehicle::set_controller`]).
    pub fn controller(
        mut self,
        controller: impl FnMut(&CornerState) -> f64 + Send + 'static,
    ) -> Self {
        self.controller = Some(Box::new(controller));
        self
    }

    /// A semi-active damper controller (see [`semi_active`]) called before every step.
    pub fn semi_active(mut self, controller: SemiActive) -> Self {
        self.controller = Some(semi_active(controller));
        self
    }

    /// A collider for the wheel body (queries and events only: see the module docs).
    pub fn collider(mut self, collider: ColliderBuilder) -> Self {
        self.collider = Some(collider);
        self
    }
}

/// One corner of a vehicle.
struct VehicleCorner {
    wheel: RigidBodyHandle,
    /// The shock's m3 at the strut's chassis mount (its weight and its inertia across the
    /// strut act there).
    m3: M3Load,
    strut: StrutHandle,
    tyre: TyreHandle,
    collider: Option<ColliderHandle>,
    radius: f64,
    inertia: f64,
    /// The road-plane tyre (none for a vertical-only corner).
    grip: Option<GripParams>,
    slip: SlipState,
    steering: f64,
    /// The rotation by `steering` about the vehicle's up (made when the angle is set, not
    /// every step).
    steer: Rotation,
    engine_force: f64,
    brake_torque: f64,
    controller: Option<DamperController>,
    outputs: CornerOutputs,
}

/// A car on changing-stiffness shocks (module docs).
pub struct Vehicle {
    chassis: RigidBodyHandle,
    anchor: RigidBodyHandle,
    up: Vector,
    /// Gravity's acceleration [m/s²] (m3's weight).
    gravity: Vector,
    ground: Ground,
    set: SuspensionSet,
    corners: Vec<VehicleCorner>,
    /// Every body of the vehicle (the casts exclude their colliders).
    own: Vec<RigidBodyHandle>,
    started: bool,
    /// The controllers' c1s of the update under way (kept to reuse its allocation).
    trial: Vec<Trial>,
    /// The m3 loads of the update under way (as `trial`).
    m3_next: Vec<M3Load>,
}

/// One controlled corner's new c1 in an update, and its damper before it once taken.
struct Trial {
    corner: usize,
    c1: f64,
    saved: Option<DamperState>,
}

impl Vehicle {
    /// A vehicle on the dynamic body `chassis` (at its design position), on `ground`. Creates
    /// a fixed body without colliders that the tyres' joints act against.
    pub fn new(
        bodies: &mut RigidBodySet,
        chassis: RigidBodyHandle,
        ground: Ground,
    ) -> Result<Self, PluginError> {
        let c = bodies
            .get(chassis)
            .ok_or_else(|| PluginError::InvalidHandle("chassis body not in the set".into()))?;
        if !c.is_dynamic() {
            return Err(PluginError::InvalidHandle(
                "the chassis must be a dynamic body".into(),
            ));
        }
        let up = c.position().rotation * Vector::Y;
        let anchor = bodies.insert(RigidBodyBuilder::fixed());
        Ok(Self {
            chassis,
            anchor,
            up,
            gravity: -up * crate::GRAVITY,
            ground,
            set: SuspensionSet::new(),
            corners: Vec::new(),
            own: vec![chassis],
            started: false,
            trial: Vec::new(),
            m3_next: Vec::new(),
        })
    }

    /// Adds a corner: creates its wheel body at the design position (moving with the chassis),
    /// the prismatic strut (contacts between chassis and wheel disabled), the shock, the tyre
    /// and, if given, the wheel's collider.
    pub fn add_corner(
        &mut self,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        joints: &mut ImpulseJointSet,
        corner: CornerBuilder,
    ) -> Result<CornerHandle, PluginError> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(PluginError::InvalidParameter {
                    field,
                    reason: format!("must be positive and finite, got {}", short(v)),
                })
            }
        };
        positive("wheel radius", corner.radius)?;
        positive("wheel mass", corner.wheel_mass)?;
        positive("wheel inertia", corner.wheel_inertia)?;
        if !corner.rest_length.is_finite() {
            return Err(PluginError::InvalidParameter {
                field: "rest length",
                reason: format!("must be finite, got {}", short(corner.rest_length)),
            });
        }
        if let Some(grip) = &corner.grip {
            grip.validate()?;
        }
        corner.tyre.validate()?;
        let c = bodies
            .get(self.chassis)
            .ok_or_else(|| PluginError::InvalidHandle("chassis body removed".into()))?;
        let pose = *c.position();
        let local_centre = corner.hard_point - Vector::Y * corner.rest_length;
        let centre = pose.transform_point(local_centre);
        let velocity = c.velocity_at_point(centre);
        let wheel = bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose)
                .translation(centre)
                .linvel(velocity)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    corner.wheel_mass,
                    Vector::splat(corner.wheel_inertia),
                ))
                .can_sleep(false),
        );
        let collider = corner.collider.map(|b| {
            colliders.insert_with_parent(
                b.density(0.0).solver_groups(InteractionGroups::none()),
                wheel,
                bodies,
            )
        });
        // Rapier computes a body's mass properties (and the world centre of mass that
        // `add_force_at_point` takes levers from) in its first step: until then a body whose mass
        // is additional reports zero mass and its centre of mass at the world origin, which
        // made the first step's strut forces on the wheels torques about the origin (a pitch
        // kick wherever the front and rear ones do not cancel). Computed now for both bodies.
        for b in [wheel, self.chassis] {
            bodies
                .get_mut(b)
                .expect("the chassis and the wheel just added")
                .recompute_mass_properties_from_colliders(colliders);
        }
        let joint = PrismaticJointBuilder::new(Vector::Y)
            .local_anchor1(corner.hard_point)
            .local_anchor2(Vector::Y * corner.rest_length)
            .contacts_enabled(false);
        let joint = joints.insert(self.chassis, wheel, joint, true);
        let m3 = corner.backend.params().m3;
        let strut = self
            .set
            .insert_strut(bodies, joints, joint, corner.backend)?;
        let terrain = match &self.ground {
            Ground::Terrain(t) => t.clone(),
            Ground::Colliders => Arc::new(Flat),
        };
        let tyre = self.set.insert_tyre(
            bodies,
            joints,
            self.anchor,
            wheel,
            self.up,
            corner.tyre,
            terrain.clone(),
        )?;
        let s = centre.dot(self.up);
        let road = match &self.ground {
            Ground::Terrain(t) => t.height_before(centre, self.set.time()),
            // Found by the first update's cast; until then the road is where the design puts it.
            Ground::Colliders => s - corner.radius,
        };
        self.set
            .tyre_mut(tyre)
            .expect("the tyre just added")
            .rebase(road, corner.radius);
        // The spin of a wheel rolling with the chassis.
        let forward = pose.rotation * Vector::X;
        let omega = velocity.dot(forward) / corner.radius;
        self.own.push(wheel);
        self.corners.push(VehicleCorner {
            wheel,
            m3: M3Load::new(corner.hard_point, m3)?,
            strut,
            tyre,
            collider,
            radius: corner.radius,
            inertia: corner.wheel_inertia,
            grip: corner.grip,
            slip: SlipState {
                omega,
                ..SlipState::default()
            },
            steering: 0.0,
            steer: Rotation::from_axis_angle(self.up, 0.0),
            engine_force: 0.0,
            brake_torque: 0.0,
            controller: corner.controller,
            outputs: CornerOutputs::default(),
        });
        Ok(CornerHandle(self.corners.len() - 1))
    }

    fn corner(&self, h: CornerHandle) -> Result<&VehicleCorner, PluginError> {
        self.corners
            .get(h.0)
            .ok_or_else(|| PluginError::InvalidHandle(format!("no corner {}", h.0)))
    }

    fn corner_mut(&mut self, h: CornerHandle) -> Result<&mut VehicleCorner, PluginError> {
        self.corners
            .get_mut(h.0)
            .ok_or_else(|| PluginError::InvalidHandle(format!("no corner {}", h.0)))
    }

    /// The chassis body.
    pub fn chassis(&self) -> RigidBodyHandle {
        self.chassis
    }

    /// The world up axis (the chassis' +Y at creation).
    pub fn up(&self) -> Vector {
        self.up
    }

    /// Gravity's acceleration used for the shocks' m3 weight [m/s²] (default
    /// [`crate::GRAVITY`] along −up; [`Vehicle::update_world`] takes the world's).
    pub fn gravity(&self) -> Vector {
        self.gravity
    }

    /// The largest accepted gravity magnitude [m/s²] (100 g: beyond it m3's weight would
    /// dwarf every force the shocks are validated for).
    pub const MAX_GRAVITY: f64 = 1e3;

    /// Sets the gravity used for the shocks' m3 weight from the next update on [m/s²] (for
    /// [`Vehicle::update`]; [`Vehicle::update_world`] takes the world's gravity).
    /// Refused (nothing changed) unless finite with |g| ≤ [`Vehicle::MAX_GRAVITY`].
    pub fn set_gravity(&mut self, gravity: Vector) -> Result<(), PluginError> {
        check_gravity(gravity)?;
        self.gravity = gravity;
        Ok(())
    }

    /// Every corner, in the order added.
    pub fn corners(&self) -> impl Iterator<Item = CornerHandle> {
        (0..self.corners.len()).map(CornerHandle)
    }

    /// The suspension elements inside (shocks and vertical tyres).
    pub fn suspension(&self) -> &SuspensionSet {
        &self.set
    }

    /// Simulated time of the last completed step \[s\].
    pub fn time(&self) -> f64 {
        self.set.time()
    }

    /// A corner's wheel body.
    pub fn wheel(&self, h: CornerHandle) -> Result<RigidBodyHandle, PluginError> {
        Ok(self.corner(h)?.wheel)
    }

    /// A corner's wheel collider (the one given to [`CornerBuilder::collider`]).
    pub fn wheel_collider(&self, h: CornerHandle) -> Result<Option<ColliderHandle>, PluginError> {
        Ok(self.corner(h)?.collider)
    }

    /// A corner's shock.
    pub fn strut(&self, h: CornerHandle) -> Result<&Strut, PluginError> {
        let s = self.corner(h)?.strut;
        Ok(self.set.strut(s).expect("the corner's strut"))
    }

    /// A corner's vertical tyre.
    pub fn tyre(&self, h: CornerHandle) -> Result<&Tyre, PluginError> {
        let t = self.corner(h)?.tyre;
        Ok(self.set.tyre(t).expect("the corner's tyre"))
    }

    /// What a corner's road-plane tyre did over the last step.
    pub fn outputs(&self, h: CornerHandle) -> Result<CornerOutputs, PluginError> {
        Ok(self.corner(h)?.outputs)
    }

    /// Changes a corner's damper from the next step on (overridden by its controller, if any).
    pub fn set_c1(&mut self, h: CornerHandle, c1: f64) -> Result<(), PluginError> {
        let s = self.corner(h)?.strut;
        self.set
            .strut_mut(s)
            .expect("the corner's strut")
            .set_c1(c1)
    }

    /// Changes every corner's damper from the next step on (each overridden by its controller,
    /// if any), all or none: a c1 outside the damping domain is refused before any corner is
    /// touched, and a backend refusing it has the corners changed before it taken back
    /// ([`SuspensionSet::set_c1_all`]). A loop of [`Vehicle::set_c1`] over the corners is not
    /// atomic: a refusal on the last corner leaves the others changed.
    pub fn set_c1_all(&mut self, c1: f64) -> Result<(), PluginError> {
        self.set.set_c1_all(c1)
    }

    /// Sets (or with `None` removes) a corner's damper controller, called at every
    /// [`Vehicle::update`] with the corner's state after the last step; its c1 acts over the
    /// coming step.
    pub fn set_controller(
        &mut self,
        h: CornerHandle,
        controller: Option<DamperController>,
    ) -> Result<(), PluginError> {
        self.corner_mut(h)?.controller = controller;
        Ok(())
    }

    /// A corner's steering angle about up, left positive \[rad\].
    pub fn set_steering(&mut self, h: CornerHandle, angle: f64) -> Result<(), PluginError> {
        finite("steering angle", angle)?;
        let up = self.up;
        let c = self.corner_mut(h)?;
        c.steering = angle;
        c.steer = Rotation::from_axis_angle(up, angle);
        Ok(())
    }

    /// A corner's engine force: drive torque force × radius on its spin \[N\].
    pub fn set_engine_force(&mut self, h: CornerHandle, force: f64) -> Result<(), PluginError> {
        finite("engine force", force)?;
        self.corner_mut(h)?.engine_force = force;
        Ok(())
    }

    /// A corner's brake torque capacity [N·m] (≥ 0): a friction torque on its spin that locks
    /// the wheel when it can hold it.
    pub fn set_brake_torque(&mut self, h: CornerHandle, torque: f64) -> Result<(), PluginError> {
        if !(torque.is_finite() && torque >= 0.0) {
            return Err(PluginError::InvalidParameter {
                field: "brake torque",
                reason: format!("must be non-negative and finite, got {torque}"),
            });
        }
        self.corner_mut(h)?.brake_torque = torque;
        Ok(())
    }

    /// A corner's brake as a force at the road \[N\] (torque = force × radius).
    pub fn set_brake_force(&mut self, h: CornerHandle, force: f64) -> Result<(), PluginError> {
        let r = self.corner(h)?.radius;
        self.set_brake_torque(h, force * r)
    }

    /// Prepares the coming step: completes the last one (every shock advanced over the motion
    /// its bodies made), runs the damper controllers, finds the road under each wheel, resets
    /// the forces of the vehicle's bodies and applies the shocks', the tyres' and the road-plane
    /// forces. Call it once before every `PhysicsPipeline::step`, with the pipeline's
    /// integration parameters (`num_solver_iterations` must be 1) and a query pipeline over the
    /// scene (`broad_phase.as_query_pipeline_mut(narrow_phase.query_dispatcher(), &mut bodies,
    /// &mut colliders, filter)`, as for rapier's ray-cast vehicle; it is only queried with
    /// [`Ground::Colliders`]). Add your own forces to the vehicle's bodies after it.
    ///
    /// **Refusals.** Completing the last step comes first and stays done (as after
    /// [`Vehicle::sync`]); from there a refused update changes nothing: the bodies' forces,
    /// the joints' motors, every shock (its c1 included), tyre, slip state and output, and
    /// every controller (but a closure's captures, see [`CornerControl`]) are as completing the
    /// last step left them. Refused so:
    /// - before anything, a step outside the core's domain, substeps, or a body or joint of the
    ///   vehicle removed;
    /// - after completing the last step, a controller's error or refused c1 (the controllers
    ///   called are rolled back), or a backend failing to take its new c1 or to probe the
    ///   coming step (the new c1s are taken back as well, see [`Strut::set_c1`]). Nothing
    ///   can fail after that.
    ///
    /// Completing the last step can itself fail (a backend refusing the motion the bodies
    /// made): the shocks before the failing one stay completed, the step stays pending, and
    /// every update (or [`Vehicle::sync`]) resumes it at the shock that failed, so none is
    /// advanced twice ([`SuspensionSet::sync`]); an FMU that failed so refuses every call until
    /// reset or restored, and the vehicle with it. A backend that fails again while its c1 is
    /// taken back (an FMU failing twice) is left failed (see [`crate::FmuShock::failed`]).
    pub fn update(
        &mut self,
        params: &IntegrationParameters,
        joints: &mut ImpulseJointSet,
        queries: QueryPipelineMut<'_>,
    ) -> Result<(), PluginError> {
        self.update_with(params, joints, queries, self.gravity)
    }

    /// [`Vehicle::update`] under `gravity` (checked first; kept only if the update is not
    /// refused).
    fn update_with(
        &mut self,
        params: &IntegrationParameters,
        joints: &mut ImpulseJointSet,
        queries: QueryPipelineMut<'_>,
        gravity: Vector,
    ) -> Result<(), PluginError> {
        let h = params.dt;
        // The checks of everything that needs no computation (and the only checks
        // `apply_m3_loads` makes: it cannot fail after them).
        check_gravity(gravity)?;
        check_step(h)?;
        check_integration(params)?;
        let QueryPipelineMut {
            dispatcher,
            bvh,
            bodies,
            colliders,
            filter,
        } = queries;
        for body in &self.own {
            if bodies.get(*body).is_none() {
                return Err(PluginError::InvalidHandle(
                    "a body of the vehicle was removed".into(),
                ));
            }
        }
        self.set.sync(bodies, joints)?;
        let time = self.set.time();
        // Each shock's m3 weight and its inertia across the strut at its chassis mount (module
        // docs, [`crate::m3_load`]), on copies of the loads (kept if the update is accepted).
        let mut m3 = std::mem::take(&mut self.m3_next);
        m3.clear();
        m3.extend(self.corners.iter().map(|c| c.m3));
        let chassis = bodies
            .get(self.chassis)
            .expect("the vehicle's bodies were found");
        let (m3_force, m3_torque) = m3_loads(chassis, m3.iter_mut(), gravity, h)?;
        // The controllers, in place (rolled back if the update is refused after them).
        let mut trial = std::mem::take(&mut self.trial);
        trial.clear();
        let mut refusal = None;
        for (k, c) in self.corners.iter_mut().enumerate() {
            let Some(control) = &mut c.controller else {
                continue;
            };
            let strut = self.set.strut(c.strut).expect("the corner's strut");
            let state = CornerState {
                corner: CornerHandle(k),
                time,
                shock: strut.outputs(),
                mounts: strut.mounts(),
                tyre: self.set.tyre(c.tyre).expect("the corner's tyre").outputs(),
                c1: strut.c1(),
            };
            match control.c1(&state) {
                Ok(c1) => {
                    trial.push(Trial {
                        corner: k,
                        c1,
                        saved: None,
                    });
                    if let Err(e) = check_damper(c1) {
                        refusal = Some(PluginError::Controller {
                            corner: k,
                            time,
                            reason: e.to_string(),
                        });
                        break;
                    }
                }
                Err(e) => {
                    refusal = Some(e);
                    break;
                }
            }
        }
        // The new c1s, each saved first (a refusal takes them back).
        if refusal.is_none() {
            for t in &mut trial {
                let strut = self
                    .set
                    .strut_mut(self.corners[t.corner].strut)
                    .expect("the corner's strut");
                let saved = strut.damper_state();
                if let Err(e) = strut.set_c1(t.c1) {
                    refusal = Some(e);
                    break;
                }
                t.saved = Some(saved);
            }
        }
        // Every backend probe of the coming step.
        let plan = match refusal {
            None => match self.set.plan(bodies, joints, params) {
                Ok(plan) => Some(plan),
                Err(e) => {
                    refusal = Some(e);
                    None
                }
            },
            Some(_) => None,
        };
        let Some(plan) = plan else {
            self.take_back(&trial);
            self.trial = trial;
            self.m3_next = m3;
            return Err(refusal.expect("a refusal without a plan"));
        };
        self.trial = trial;
        // Nothing below can fail.
        self.gravity = gravity;
        for (c, load) in self.corners.iter_mut().zip(&m3) {
            c.m3 = *load;
        }
        self.m3_next = m3;
        if let Ground::Colliders = self.ground {
            let q = QueryPipeline {
                dispatcher,
                bvh,
                bodies: &*bodies,
                colliders: &*colliders,
                filter,
            };
            for c in &mut self.corners {
                let w = bodies
                    .get(c.wheel)
                    .expect("the vehicle's bodies were found");
                let centre = w.translation();
                if !self.started {
                    let now = cast(&q, &self.own, centre, self.up, c.radius, false);
                    self.set
                        .tyre_mut(c.tyre)
                        .expect("the corner's tyre")
                        .rebase(now.height, c.radius);
                }
                // The tyre reads the road at the wheel's predicted end-of-step position.
                let hit = cast(
                    &q,
                    &self.own,
                    centre + w.linvel() * h,
                    self.up,
                    c.radius,
                    self.started,
                );
                self.set
                    .tyre_mut(c.tyre)
                    .expect("the corner's tyre")
                    .set_next_road(hit.height);
                c.outputs.ground = Some(hit);
            }
        }
        self.started = true;
        self.set.apply(plan, bodies, joints);
        let chassis = bodies
            .get_mut(self.chassis)
            .expect("the vehicle's bodies were found");
        add_m3_loads(chassis, m3_force, m3_torque);
        let up = self.up;
        // Per step, not per corner: the chassis' forward axis, and the level ground's normal
        // (up normalised) with its n·up.
        let chassis_forward = chassis.position().rotation * Vector::X;
        let level = up.normalize();
        let level = (level, level.dot(up));
        let time = self.set.time();
        for c in &mut self.corners {
            let tyre = self.set.tyre(c.tyre).expect("the corner's tyre").outputs();
            // The vertical tyre's force (of the last step) is the vertical part of the road's
            // reaction along the ground normal n: N = F_up/(n·up), and F_up·(n/(n·up) − up) is
            // its part in the level plane (downhill on a slope).
            let f_up = if tyre.in_contact { tyre.force } else { 0.0 };
            let ground = match self.ground {
                Ground::Colliders => c.outputs.ground,
                Ground::Terrain(_) => None,
            };
            let Some(grip) = &c.grip else {
                // Vertical-only: the tyre's force along up is all the road does.
                c.outputs = CornerOutputs {
                    f_z: f_up,
                    slip: c.slip,
                    ground,
                    ..CornerOutputs::default()
                };
                continue;
            };
            let w = bodies
                .get_mut(c.wheel)
                .expect("the vehicle's bodies were found");
            // Both grounds give the normal where the tyre reads the road: under the wheel's
            // predicted end-of-step centre. None is level; a face steeper than MIN_NORMAL_UP
            // counts as up itself.
            let normal = match &self.ground {
                Ground::Colliders => c.outputs.ground.map(|g| g.normal),
                Ground::Terrain(t) => t.normal(w.translation() + w.linvel() * h, time + h),
            };
            let (n, cos) = match normal {
                None => level,
                Some(n) if n.dot(up) >= MIN_NORMAL_UP => {
                    let n = n.normalize();
                    (n, n.dot(up))
                }
                Some(_) => (up, up.dot(up)),
            };
            let fz = f_up / cos;
            let heading = c.steer * chassis_forward;
            let forward = (heading - n * heading.dot(n)).normalize_or_zero();
            let lateral = n.cross(forward);
            let v = w.linvel();
            let inputs = WheelInputs {
                v_x: v.dot(forward),
                v_y: v.dot(lateral),
                fz,
                radius: c.radius,
                inertia: c.inertia,
                drive_torque: c.engine_force * c.radius,
                brake_torque: c.brake_torque,
            };
            let (slip, [f_x, f_y]) = c.slip.advance(grip, &inputs, h);
            // The torque the spin received from drive and brake, reacted by the wheel body (and
            // through the strut by the chassis): I·Δω/h = T − R·F_x.
            let torque = c.inertia * (slip.omega - c.slip.omega) / h + c.radius * f_x;
            let contact_arm = -n * c.radius;
            let tilt = (n / cos - up) * f_up;
            w.add_force(forward * f_x + lateral * f_y + tilt, true);
            w.add_torque(
                contact_arm.cross(lateral * f_y + tilt) - lateral * torque,
                true,
            );
            c.slip = slip;
            c.outputs = CornerOutputs {
                f_x,
                f_y,
                f_z: fz,
                slip,
                ground,
            };
        }
        Ok(())
    }

    /// [`Vehicle::update`] on a [`PhysicsWorld`], with its integration parameters and the
    /// default query filter; then call `world.step()`.
    /// The world's gravity is kept for m3's weight (see [`Vehicle::set_gravity`]) only if the
    /// update is not refused.
    pub fn update_world(&mut self, world: &mut PhysicsWorld) -> Result<(), PluginError> {
        let queries = world.broad_phase.as_query_pipeline_mut(
            world.narrow_phase.query_dispatcher(),
            &mut world.bodies,
            &mut world.colliders,
            QueryFilter::default(),
        );
        self.update_with(
            &world.integration_parameters,
            &mut world.impulse_joints,
            queries,
            world.gravity,
        )
    }

    /// Takes back what a refused update did after completing the last step: the new c1s
    /// taken (in reverse order) and every controller called. A c1 that cannot be taken back
    /// (its backend failing again) leaves that backend failed; the refusal is reported.
    fn take_back(&mut self, trial: &[Trial]) {
        for t in trial.iter().rev() {
            let c = &mut self.corners[t.corner];
            if let Some(saved) = t.saved {
                let strut = self.set.strut_mut(c.strut).expect("the corner's strut");
                let _ = strut.revert_c1(saved);
            }
            if let Some(control) = &mut c.controller {
                control.rollback();
            }
        }
    }

    /// Completes the step taken since the last [`Vehicle::update`] (optional: the next update
    /// does it), so that the shocks' and tyres' outputs are those of that step.
    pub fn sync(
        &mut self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
    ) -> Result<(), PluginError> {
        self.set.sync(bodies, joints)
    }
}

/// Refuses a gravity that is not finite with |g| ≤ [`Vehicle::MAX_GRAVITY`].
fn check_gravity(gravity: Vector) -> Result<(), PluginError> {
    if gravity.is_finite() && gravity.length() <= Vehicle::MAX_GRAVITY {
        Ok(())
    } else {
        Err(PluginError::InvalidParameter {
            field: "gravity",
            reason: format!(
                "must be finite with |g| ≤ {} m/s², got {gravity:?}",
                Vehicle::MAX_GRAVITY
            ),
        })
    }
}

fn finite(field: &'static str, v: f64) -> Result<(), PluginError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(PluginError::InvalidParameter {
            field,
            reason: format!("must be finite, got {}", short(v)),
        })
    }
}
