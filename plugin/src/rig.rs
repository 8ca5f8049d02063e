//! The paper's quarter car built in rapier from the plugin's parts: a sprung body on vertical
//! translation, a wheel on a prismatic strut below it, one shock, one tyre, gravity.

use crate::backend::ShockBackend;
use crate::set::{StrutHandle, SuspensionSet, TyreHandle};
use crate::terrain::Terrain;
use crate::tyre::TyreParams;
use crate::PluginError;
use rapier3d_f64::prelude::*;
use std::sync::Arc;
use suspension::shock::ShockParams;
use suspension::ChangingStiffnessParams;

/// Settings of a rig.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigOptions {
    /// Rigid-body step \[s\].
    pub dt: f64,
    /// Gravity [m/s²] (down is −y).
    pub gravity: f64,
    /// Gauss–Seidel sweeps per step (`num_internal_pgs_iterations`): the tyre and shock motors
    /// both act on the wheel, so a few sweeps make their joint solve converge.
    pub pgs_iterations: usize,
    /// Design height of the chassis above the road \[m\].
    pub chassis_height: f64,
    /// Design height of the wheel centre above the road \[m\].
    pub wheel_height: f64,
}

impl Default for RigOptions {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            gravity: 9.81,
            pgs_iterations: 8,
            chassis_height: 0.6,
            wheel_height: 0.3,
        }
    }
}

/// One sample of a rig run, displacements from the design position.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RigSample {
    /// Time \[s\].
    pub t: f64,
    /// Sprung displacement z \[m\].
    pub z: f64,
    /// Sprung velocity [m/s].
    pub z_dot: f64,
    /// Wheel displacement y \[m\].
    pub y: f64,
    /// Wheel velocity [m/s].
    pub y_dot: f64,
    /// m3 displacement z1 \[m\].
    pub z1: f64,
    /// Suspension travel z − y \[m\].
    pub travel: f64,
    /// Road force on the wheel, up positive \[N\].
    pub tyre_force: f64,
    /// Total mechanical energy from the design rest state \[J\] (kinetic, springs, m3; gravity and
    /// the static loads cancel to first order and are included exactly).
    pub energy: f64,
}

/// The quarter-car rig.
pub struct QuarterCarRig {
    params: ChangingStiffnessParams,
    options: RigOptions,
    /// The rigid bodies (public so that a scene can be inspected or extended).
    pub bodies: RigidBodySet,
    /// The colliders (none are needed; kept for the pipeline).
    pub colliders: ColliderSet,
    /// The impulse joints: the strut and the tyre.
    pub joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    ccd: CCDSolver,
    pipeline: PhysicsPipeline,
    integration: IntegrationParameters,
    /// The suspension elements.
    pub set: SuspensionSet,
    chassis: RigidBodyHandle,
    wheel: RigidBodyHandle,
    strut: StrutHandle,
    tyre: TyreHandle,
}

impl QuarterCarRig {
    /// The shock parameters of the rig's shock for `params` and gravity `g`: the preload is the
    /// sprung weight.
    pub fn shock_params(params: &ChangingStiffnessParams, g: f64) -> ShockParams {
        ShockParams {
            m3: params.m3,
            k1: params.k1,
            k2: params.k2,
            preload: params.m1 * g,
        }
    }

    /// Builds the rig at its design position at rest, the shock computed by `backend` (made
    /// with [`QuarterCarRig::shock_params`]), the tyre on `terrain`.
    pub fn new(
        params: &ChangingStiffnessParams,
        backend: Box<dyn ShockBackend>,
        terrain: Arc<dyn Terrain>,
        options: RigOptions,
    ) -> Result<Self, PluginError> {
        let mut bodies = RigidBodySet::new();
        let mut joints = ImpulseJointSet::new();
        let vertical = |b: RigidBodyBuilder| {
            b.enabled_translations(false, true, false)
                .lock_rotations()
                .can_sleep(false)
        };
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        let chassis = bodies.insert(
            vertical(RigidBodyBuilder::dynamic())
                .translation(Vector::new(0.0, options.chassis_height, 0.0))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    params.m1,
                    Vector::splat(params.m1),
                )),
        );
        let wheel = bodies.insert(
            vertical(RigidBodyBuilder::dynamic())
                .translation(Vector::new(0.0, options.wheel_height, 0.0))
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    params.m2,
                    Vector::splat(params.m2),
                )),
        );
        let strut = PrismaticJointBuilder::new(Vector::Y)
            .local_anchor1(Vector::new(
                0.0,
                options.wheel_height - options.chassis_height,
                0.0,
            ))
            .local_anchor2(Vector::ZERO)
            .contacts_enabled(false);
        let strut_joint = joints.insert(chassis, wheel, strut, true);
        let mut set = SuspensionSet::new();
        let strut = set.insert_strut(&bodies, &mut joints, strut_joint, backend)?;
        let tyre = set.insert_tyre(
            &bodies,
            &mut joints,
            ground,
            wheel,
            Vector::Y,
            TyreParams {
                stiffness: params.k3,
                damping: params.c2,
                static_load: (params.m1 + params.m2) * options.gravity,
            },
            terrain,
        )?;
        let integration = IntegrationParameters {
            dt: options.dt,
            num_solver_iterations: 1,
            num_internal_pgs_iterations: options.pgs_iterations,
            ..IntegrationParameters::default()
        };
        Ok(Self {
            params: *params,
            options,
            bodies,
            colliders: ColliderSet::new(),
            joints,
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            ccd: CCDSolver::new(),
            pipeline: PhysicsPipeline::new(),
            integration,
            set,
            chassis,
            wheel,
            strut,
            tyre,
        })
    }

    /// The chassis body.
    pub fn chassis(&self) -> RigidBodyHandle {
        self.chassis
    }

    /// The wheel body.
    pub fn wheel(&self) -> RigidBodyHandle {
        self.wheel
    }

    /// The shock.
    pub fn strut(&self) -> StrutHandle {
        self.strut
    }

    /// The tyre.
    pub fn tyre(&self) -> TyreHandle {
        self.tyre
    }

    /// The integration parameters used.
    pub fn integration_parameters(&self) -> &IntegrationParameters {
        &self.integration
    }

    /// Changes the damper from the next step on.
    pub fn set_c1(&mut self, c1: f64) -> Result<(), PluginError> {
        self.set
            .strut_mut(self.strut)
            .expect("the rig's strut")
            .set_c1(c1)
    }

    /// One step of `dt`: the plugin, then rapier, then the plugin's completion.
    pub fn step(&mut self) -> Result<(), PluginError> {
        self.set
            .step(&mut self.bodies, &mut self.joints, &self.integration)?;
        self.pipeline.step(
            Vector::new(0.0, -self.options.gravity, 0.0),
            &self.integration,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        self.set.sync(&self.bodies, &self.joints)
    }

    /// The state now.
    pub fn sample(&self) -> RigSample {
        let c = &self.bodies[self.chassis];
        let w = &self.bodies[self.wheel];
        let strut = self.set.strut(self.strut).expect("the rig's strut");
        let tyre = self.set.tyre(self.tyre).expect("the rig's tyre");
        let out = strut.outputs();
        let (z, z_dot) = (
            c.translation().y - self.options.chassis_height,
            c.linvel().y,
        );
        let (y, y_dot) = (w.translation().y - self.options.wheel_height, w.linvel().y);
        let t_out = tyre.outputs();
        let p = &self.params;
        // The tyre's strain energy about the static load: ½k3·δ² in contact; in flight the
        // static load's work −L·δ is all that is left (δ < −L/k3 there).
        let (k3, load) = (p.k3, tyre.params().static_load);
        let d = t_out.deflection;
        let tyre_energy = if load + k3 * d > 0.0 {
            0.5 * k3 * d * d
        } else {
            -load * d - 0.5 * load * load / k3
        };
        let kinetic = 0.5 * (p.m1 * z_dot * z_dot + p.m2 * y_dot * y_dot);
        RigSample {
            t: self.set.time(),
            z,
            z_dot,
            y,
            y_dot,
            z1: out.z1,
            travel: out.travel,
            tyre_force: t_out.force,
            energy: kinetic + strut.stored_energy() + tyre_energy,
        }
    }

    /// Runs until `t_end`, sampling after every step (the first sample is the start).
    pub fn run(&mut self, t_end: f64) -> Result<Vec<RigSample>, PluginError> {
        let steps = (t_end / self.options.dt).round() as usize;
        let mut out = Vec::with_capacity(steps + 1);
        out.push(self.sample());
        for _ in 0..steps {
            self.step()?;
            out.push(self.sample());
        }
        Ok(out)
    }
}
