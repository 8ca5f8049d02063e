//! Many shocks and tyres stepped together, with forces reset once per body per step.

use crate::backend::ShockBackend;
use crate::strut::{Strut, StrutPlan};
use crate::terrain::Terrain;
use crate::tyre::{Tyre, TyreParams};
use crate::PluginError;
use rapier3d_f64::prelude::*;
use std::sync::Arc;

/// Index of a shock in a [`SuspensionSet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StrutHandle(pub usize);

/// Index of a tyre in a [`SuspensionSet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct TyreHandle(pub usize);

/// Every element's coming step ([`SuspensionSet::plan`]).
pub(crate) struct SetPlan {
    h: f64,
    struts: Vec<StrutPlan>,
}

/// Refuses a step that is not positive and finite, or with substeps.
pub(crate) fn check_integration(params: &IntegrationParameters) -> Result<(), PluginError> {
    let h = params.dt;
    if !(h.is_finite() && h > 0.0) {
        return Err(PluginError::UnsupportedIntegration(format!(
            "dt must be positive and finite, got {h}"
        )));
    }
    if params.num_solver_iterations != 1 {
        return Err(PluginError::UnsupportedIntegration(format!(
            "num_solver_iterations (substeps) must be 1, got {}",
            params.num_solver_iterations
        )));
    }
    Ok(())
}

/// The set of suspension elements of a scene.
///
/// Call [`SuspensionSet::step`] once before every `PhysicsPipeline::step`, with the same
/// integration parameters. It first completes the previous step (advances every shock over the
/// motion the bodies made), then resets the user forces and torques of every body it drives
/// (once per body, however many elements share it) and sets the forces and motors of the next
/// step. Add your own forces to those bodies after calling it. Call [`SuspensionSet::sync`]
/// after the pipeline step to read outputs of that step before the next `step`.
#[derive(Default)]
pub struct SuspensionSet {
    struts: Vec<Strut>,
    tyres: Vec<Tyre>,
    time: f64,
    /// Time at the start of the current run of equal steps, its step and their count: time is
    /// `t0 + n·h`, not a sum of steps (which drifts by ulps: a controller switching at t = 1 s
    /// then switched a step early or late depending on dt).
    clock: (f64, f64, u64),
    pending: Option<Pending>,
    /// Every body the elements drive, once each (struts' chassis and wheels, then the tyres'
    /// wheels, in that order): their forces are reset once per step.
    driven: Vec<RigidBodyHandle>,
    /// The last plan's buffer, kept to plan the next step without allocating.
    plans: Vec<StrutPlan>,
}

/// A step the pipeline is taking or took, not yet completed: its length and how many shocks
/// and tyres [`SuspensionSet::sync`] has completed (a failed completion resumes there).
#[derive(Debug, Clone, Copy)]
struct Pending {
    h: f64,
    struts: usize,
    tyres: usize,
}

impl SuspensionSet {
    /// An empty set at time 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a shock on the prismatic strut `joint` (body1 chassis, body2 wheel) with its
    /// computation in `backend`. The joint's current coordinate is the design position.
    pub fn insert_strut(
        &mut self,
        bodies: &RigidBodySet,
        joints: &mut ImpulseJointSet,
        joint: ImpulseJointHandle,
        backend: Box<dyn ShockBackend>,
    ) -> Result<StrutHandle, PluginError> {
        let strut = Strut::new(bodies, joints, joint, backend)?;
        self.drive([strut.chassis(), strut.wheel()]);
        self.struts.push(strut);
        Ok(StrutHandle(self.struts.len() - 1))
    }

    /// Adds a tyre under `wheel` along `up`, against the fixed body `ground`, on `terrain`
    /// (see [`Tyre::attach`]).
    #[allow(clippy::too_many_arguments)]
    pub fn insert_tyre(
        &mut self,
        bodies: &RigidBodySet,
        joints: &mut ImpulseJointSet,
        ground: RigidBodyHandle,
        wheel: RigidBodyHandle,
        up: Vector,
        params: TyreParams,
        terrain: Arc<dyn Terrain>,
    ) -> Result<TyreHandle, PluginError> {
        self.tyres.push(Tyre::attach(
            bodies, joints, ground, wheel, up, params, terrain, self.time,
        )?);
        self.drive([wheel]);
        Ok(TyreHandle(self.tyres.len() - 1))
    }

    /// Adds `bodies` to the driven bodies (each once, in order of first appearance).
    fn drive<const N: usize>(&mut self, bodies: [RigidBodyHandle; N]) {
        for handle in bodies {
            if !self.driven.contains(&handle) {
                self.driven.push(handle);
            }
        }
    }

    /// A shock.
    pub fn strut(&self, h: StrutHandle) -> Option<&Strut> {
        self.struts.get(h.0)
    }

    /// A shock, mutably (e.g. to change its damper).
    pub fn strut_mut(&mut self, h: StrutHandle) -> Option<&mut Strut> {
        self.struts.get_mut(h.0)
    }

    /// A tyre.
    pub fn tyre(&self, h: TyreHandle) -> Option<&Tyre> {
        self.tyres.get(h.0)
    }

    /// A tyre, mutably.
    pub fn tyre_mut(&mut self, h: TyreHandle) -> Option<&mut Tyre> {
        self.tyres.get_mut(h.0)
    }

    /// Every shock.
    pub fn struts(&self) -> impl Iterator<Item = (StrutHandle, &Strut)> {
        self.struts
            .iter()
            .enumerate()
            .map(|(i, s)| (StrutHandle(i), s))
    }

    /// Every tyre.
    pub fn tyres(&self) -> impl Iterator<Item = (TyreHandle, &Tyre)> {
        self.tyres
            .iter()
            .enumerate()
            .map(|(i, t)| (TyreHandle(i), t))
    }

    /// Sets the damper coefficient of every shock from the next step on, all or none.
    ///
    /// A c1 outside the damping domain is refused before any shock is touched; a backend that
    /// fails to take it (an FMU's fmi2SetReal, see [`Strut::set_c1`]) has the shocks changed
    /// before it taken back, so a refused call leaves every shock's c1 as it was (unless a
    /// backend also fails to take its old c1 back: an FMU then reports
    /// [`crate::FmuError::Terminated`] until reset).
    pub fn set_c1_all(&mut self, c1: f64) -> Result<(), PluginError> {
        suspension::solver::check_damper(c1)?;
        let mut saved = Vec::with_capacity(self.struts.len());
        for i in 0..self.struts.len() {
            let before = self.struts[i].damper_state();
            if let Err(e) = self.struts[i].set_c1(c1) {
                for (strut, before) in self.struts[..i].iter_mut().zip(saved).rev() {
                    // The error is the call's; a failing revert leaves that backend failed.
                    let _ = strut.revert_c1(before);
                }
                return Err(e);
            }
            saved.push(before);
        }
        Ok(())
    }

    /// Simulated time of the last completed step \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Completes the previous step (if any) and prepares the next one of `params.dt`.
    /// `params.num_solver_iterations` must be 1: user forces are held over all substeps,
    /// which would make the explicit parts gain energy.
    ///
    /// Preparing is atomic: every check and every backend probe is made before any force,
    /// motor or element changes, so a refusal there leaves the bodies, joints and elements as
    /// completing the last step left them. Completing it ([`SuspensionSet::sync`]) is not
    /// undone by a later refusal.
    pub fn step(
        &mut self,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
        params: &IntegrationParameters,
    ) -> Result<(), PluginError> {
        check_integration(params)?;
        self.sync(bodies, joints)?;
        let plan = self.plan(bodies, joints, params)?;
        self.apply(plan, bodies, joints);
        Ok(())
    }

    /// Checks every element's bodies and joints and computes every shock's coming step
    /// ([`Strut::plan`]: its backend's probes), changing nothing that [`SuspensionSet::apply`]
    /// does not overwrite. The last step must have been completed ([`SuspensionSet::sync`]).
    pub(crate) fn plan(
        &mut self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
        params: &IntegrationParameters,
    ) -> Result<SetPlan, PluginError> {
        check_integration(params)?;
        if self.pending.is_some() {
            return Err(PluginError::UnsupportedIntegration(
                "the last step is not completed (sync first)".into(),
            ));
        }
        for t in &self.tyres {
            t.check(bodies, joints)?;
        }
        let h = params.dt;
        let mut struts = std::mem::take(&mut self.plans);
        struts.clear();
        for s in &mut self.struts {
            struts.push(s.plan(bodies, joints, h)?);
        }
        Ok(SetPlan { h, struts })
    }

    /// Applies a [`SuspensionSet::plan`] made on the same sets just before: resets the user
    /// forces and torques of every body the elements drive (once per body) and sets the
    /// forces and motors of the step. Cannot fail (the plan found every body and joint).
    pub(crate) fn apply(
        &mut self,
        plan: SetPlan,
        bodies: &mut RigidBodySet,
        joints: &mut ImpulseJointSet,
    ) {
        let SetPlan { h, mut struts } = plan;
        for &handle in &self.driven {
            if let Some(b) = bodies.get_mut(handle) {
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        for (s, p) in self.struts.iter_mut().zip(struts.drain(..)) {
            s.apply(p, bodies, joints);
        }
        self.plans = struts;
        for t in &mut self.tyres {
            t.prepare(bodies, joints, self.time, h);
        }
        self.pending = Some(Pending {
            h,
            struts: 0,
            tyres: 0,
        });
    }

    /// Completes the step prepared by the last [`SuspensionSet::step`], once the pipeline has
    /// taken it: advances every shock over the motion the bodies made. Does nothing if no step
    /// is pending.
    ///
    /// Each element's completion is atomic (a shock's is its backend's advance, which the core
    /// checks before it changes anything). If one fails, those before it stay completed, it
    /// and those after it do not, and the step stays pending: the next `sync` (or
    /// [`SuspensionSet::step`], which refuses to prepare a step before) resumes at the element
    /// that failed, so no element is advanced twice. A backend that changed its state before
    /// failing (an FMU's fmi2Error) refuses every call until restored or reset, so a set with
    /// one stays refused.
    pub fn sync(
        &mut self,
        bodies: &RigidBodySet,
        joints: &ImpulseJointSet,
    ) -> Result<(), PluginError> {
        // What the elements measured when they completed a step is reused by the next plan
        // of the same call only (`step`, `Vehicle::update`): the caller may move bodies
        // between calls.
        for s in &mut self.struts {
            s.forget_measurement();
        }
        for t in &mut self.tyres {
            t.forget_measurement();
        }
        let Some(mut p) = self.pending else {
            return Ok(());
        };
        while let Some(s) = self.struts.get_mut(p.struts) {
            let done = s.finish(bodies, p.h);
            if done.is_ok() {
                p.struts += 1;
            }
            self.pending = Some(p);
            done?;
        }
        while let Some(t) = self.tyres.get_mut(p.tyres) {
            let done = t.finish(bodies, joints, p.h);
            if done.is_ok() {
                p.tyres += 1;
            }
            self.pending = Some(p);
            done?;
        }
        self.pending = None;
        let h = p.h;
        let (t0, step, n) = &mut self.clock;
        if *step != h {
            (*t0, *step, *n) = (self.time, h, 0);
        }
        *n += 1;
        self.time = *t0 + *n as f64 * h;
        Ok(())
    }
}
