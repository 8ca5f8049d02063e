//! The shock's computation behind one trait: the core's element ([`NativeShock`]) or an FMU
//! ([`crate::FmuShock`]).

use crate::linearize::StepResponse;
use crate::PluginError;
use suspension::shock::{
    ChangingStiffnessShock, MountMotion, ShockOutputs, ShockParams, ShockSnapshot,
};

/// What a shock element needs from its computation: the m3 state advanced over a step with the
/// mount motion going linearly from the current one to the given end, the outputs at the end,
/// a damper that can change at run time, and one saved state to probe a step and come back.
///
/// Every call either succeeds or returns an error. After an error:
/// - [`NativeShock`] is unchanged (the core checks every value before it changes anything);
/// - [`crate::FmuShock`] still reports the mounts, outputs, c1 and time it had before the failed
///   call, but its FMU may have changed part of its own state (an fmi2Error in the middle of a
///   step) and FMI 2.0 then forbids further calls: the backend is marked failed and every call
///   returns [`crate::FmuError::Terminated`] until [`ShockBackend::restore`] brings back the
///   saved state (`fmi2SetFMUstate`) or [`crate::FmuShock::reset`] starts it again
///   (`fmi2Reset`). After fmi2Fatal only dropping it is allowed.
pub trait ShockBackend: Send {
    /// The shock's parameters.
    fn params(&self) -> ShockParams;
    /// The damper coefficient in force [N·s/m].
    fn c1(&self) -> f64;
    /// Changes the damper coefficient from the next step on (semi-active control).
    fn set_c1(&mut self, c1: f64) -> Result<(), PluginError>;
    /// The current mount motion.
    fn mounts(&self) -> MountMotion;
    /// Sets the mount motion now (m3's state is continuous across a jump in it).
    fn set_mounts(&mut self, mounts: MountMotion) -> Result<(), PluginError>;
    /// Advances by `h` with the mount motion linear from the current one to `end`.
    fn advance(&mut self, h: f64, end: MountMotion) -> Result<(), PluginError>;
    /// The forces and state now (after the last [`ShockBackend::advance`] or set).
    fn outputs(&self) -> ShockOutputs;
    /// Simulated time \[s\].
    fn time(&self) -> f64;
    /// Saves the whole state in the backend's one save slot (overwriting it).
    fn save(&mut self) -> Result<(), PluginError>;
    /// Goes back to the state saved last by [`ShockBackend::save`].
    fn restore(&mut self) -> Result<(), PluginError>;
    /// The end-of-step response over a step `h` from now around the predicted end velocities
    /// of the mounts, computed without stepping (e.g. from an FMU's directional derivatives),
    /// or `None` (the default) for [`crate::linearize`] to probe steps between
    /// [`ShockBackend::save`] and [`ShockBackend::restore`]. Leaves the backend as it was.
    fn end_response(
        &mut self,
        _h: f64,
        _predicted: [f64; 2],
    ) -> Result<Option<StepResponse>, PluginError> {
        Ok(None)
    }
}

/// The core's [`ChangingStiffnessShock`] (its exact matrix-exponential step) as a backend.
#[derive(Debug, Clone)]
pub struct NativeShock {
    shock: ChangingStiffnessShock,
    saved: Option<ShockSnapshot>,
}

impl NativeShock {
    /// A shock at its design position, at rest, with damper `c1` [N·s/m].
    pub fn new(params: ShockParams, c1: f64) -> Result<Self, PluginError> {
        params
            .validate()
            .map_err(|e| PluginError::InvalidParameter {
                field: "shock params",
                reason: e.to_string(),
            })?;
        Ok(Self {
            shock: ChangingStiffnessShock::new(params, c1)?,
            saved: None,
        })
    }

    /// The core element inside.
    pub fn shock(&self) -> &ChangingStiffnessShock {
        &self.shock
    }
}

impl ShockBackend for NativeShock {
    fn params(&self) -> ShockParams {
        *self.shock.params()
    }
    fn c1(&self) -> f64 {
        self.shock.c1()
    }
    fn set_c1(&mut self, c1: f64) -> Result<(), PluginError> {
        Ok(self.shock.set_c1(c1)?)
    }
    fn mounts(&self) -> MountMotion {
        self.shock.mounts()
    }
    fn set_mounts(&mut self, mounts: MountMotion) -> Result<(), PluginError> {
        Ok(self.shock.set_mounts(mounts)?)
    }
    fn advance(&mut self, h: f64, end: MountMotion) -> Result<(), PluginError> {
        Ok(self.shock.advance(h, end)?)
    }
    fn outputs(&self) -> ShockOutputs {
        self.shock.outputs()
    }
    fn time(&self) -> f64 {
        self.shock.time()
    }
    fn save(&mut self) -> Result<(), PluginError> {
        self.saved = Some(self.shock.snapshot());
        Ok(())
    }
    fn restore(&mut self) -> Result<(), PluginError> {
        let snap = self.saved.ok_or(PluginError::InvalidParameter {
            field: "restore",
            reason: "no state saved".into(),
        })?;
        Ok(self.shock.restore(&snap)?)
    }
}
