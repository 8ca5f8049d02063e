//! The changing-stiffness shock absorber alone, as a force element between a chassis mount and a
//! wheel mount: main spring k1 in parallel with the series branch spring k2 – mass m3 – damper c1.
//!
//! This is the suspension part of equations (1)–(3): with the chassis mount at z and the wheel
//! mount at y (displacements along the strut axis from the design position),
//!
//! ```text
//! m3·z̈1      = −c1(ż1 − ẏ) + k2(z − z1)                (2)
//! f_chassis  = −k1(z − y) − k2(z − z1) + preload       (right side of (1))
//! f_wheel    =  k1(z − y) + c1(ż1 − ẏ) − preload       (suspension terms of (3))
//! ```
//!
//! f_chassis + f_wheel = −m3·z̈1: the two mount forces differ by m3's inertia. The preload is the
//! force the main spring carries at the design position (compression positive), so that a car at
//! rest under gravity sits at its design ride height; the series branch carries no static load
//! (a damper cannot), and gravity on m3 itself is neglected (m3 is 1 kg against a 200 kg body).
//!
//! The m3 state is advanced exactly over a step with the mount motion (z, ẏ) linear over it.

use crate::discretization::DiscretizationCache;
use crate::params::{check_non_negative, check_positive, ParamError};
use crate::solver::SolverError;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// Parameters of the shock element (Table 1 defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShockParams {
    /// Mass between spring 2 and damper 1 [kg].
    pub m3: f64,
    /// Main spring [N/m].
    pub k1: f64,
    /// Central spring [N/m].
    pub k2: f64,
    /// Main-spring force at the design position, compression positive [N].
    pub preload: f64,
}

/// Table 1's shock (m3, k1, k2) without preload, usable in `const` tables.
pub const TABLE_1_SHOCK: ShockParams = ShockParams {
    m3: crate::params::TABLE_1_CS.m3,
    k1: crate::params::TABLE_1_CS.k1,
    k2: crate::params::TABLE_1_CS.k2,
    preload: 0.0,
};

impl Default for ShockParams {
    fn default() -> Self {
        TABLE_1_SHOCK
    }
}

impl ShockParams {
    /// Validates every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_positive("m3", self.m3)?;
        check_non_negative("k1", self.k1)?;
        check_non_negative("k2", self.k2)?;
        if !self.preload.is_finite() {
            return Err(ParamError::Invalid {
                field: "preload".into(),
                reason: format!("must be a finite number, got {}", self.preload),
            });
        }
        Ok(())
    }
}

/// Mount motion along the strut axis (up positive), from the design position.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MountMotion {
    /// Chassis mount displacement z [m].
    pub x_chassis: f64,
    /// Chassis mount velocity ż [m/s].
    pub v_chassis: f64,
    /// Wheel mount displacement y [m].
    pub x_wheel: f64,
    /// Wheel mount velocity ẏ [m/s].
    pub v_wheel: f64,
}

impl MountMotion {
    fn is_finite(&self) -> bool {
        self.x_chassis.is_finite()
            && self.v_chassis.is_finite()
            && self.x_wheel.is_finite()
            && self.v_wheel.is_finite()
    }

    /// The two inputs that drive m3: chassis displacement (through k2), wheel velocity (through c1).
    fn drive(&self) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(self.x_chassis, self.v_wheel)
    }
}

/// What the element reports.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ShockOutputs {
    /// Force on the chassis mount along the axis, up positive [N].
    pub f_chassis: f64,
    /// Force on the wheel mount along the axis, up positive [N].
    pub f_wheel: f64,
    /// Displacement of m3 [m].
    pub z1: f64,
    /// Velocity of m3 [m/s].
    pub z1_dot: f64,
    /// Damper force c1(ż1 − ẏ) [N].
    pub damper_force: f64,
    /// Travel z − y [m].
    pub travel: f64,
}

/// Everything needed to resume a shock bit-identically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShockSnapshot {
    /// m3 state (z1, ż1).
    pub state: SVector<f64, 2>,
    /// Current mount motion.
    pub mounts: MountMotion,
    /// Current damper coefficient [N·s/m].
    pub c1: f64,
    /// Simulated time [s].
    pub time: f64,
}

/// The shock element with its m3 state.
#[derive(Debug, Clone)]
pub struct ChangingStiffnessShock {
    params: ShockParams,
    c1: f64,
    state: SVector<f64, 2>,
    mounts: MountMotion,
    time: f64,
    cache: DiscretizationCache<2, 2>,
}

impl ChangingStiffnessShock {
    /// A shock at its design position, at rest, with damper `c1`.
    pub fn new(params: ShockParams, c1: f64) -> Result<Self, SolverError> {
        check_c1(c1)?;
        Ok(Self {
            params,
            c1,
            state: SVector::zeros(),
            mounts: MountMotion::default(),
            time: 0.0,
            cache: DiscretizationCache::new(),
        })
    }

    /// Its parameters.
    pub fn params(&self) -> &ShockParams {
        &self.params
    }

    /// Current damper coefficient [N·s/m].
    pub fn c1(&self) -> f64 {
        self.c1
    }

    /// Simulated time [s].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The current mount motion.
    pub fn mounts(&self) -> MountMotion {
        self.mounts
    }

    /// The m3 state (z1, ż1).
    pub fn state(&self) -> SVector<f64, 2> {
        self.state
    }

    /// Changes the damper coefficient from now on (semi-active control).
    pub fn set_c1(&mut self, c1: f64) -> Result<(), SolverError> {
        check_c1(c1)?;
        self.c1 = c1;
        Ok(())
    }

    /// Sets the mount motion now (the state of m3 is continuous across a jump in it).
    pub fn set_mounts(&mut self, mounts: MountMotion) -> Result<(), SolverError> {
        if !mounts.is_finite() {
            return Err(SolverError::InvalidRoad(mounts.x_chassis, mounts.v_wheel));
        }
        self.mounts = mounts;
        Ok(())
    }

    /// Places m3 where the branch is relaxed for the current mounts: z1 = z (spring 2 unloaded)
    /// moving with the chassis mount.
    pub fn settle(&mut self) {
        self.state = SVector::<f64, 2>::new(self.mounts.x_chassis, self.mounts.v_chassis);
    }

    /// m3's linear dynamics: d/dt (z1, ż1) = A·(z1, ż1) + B·(z, ẏ).
    pub fn linear_dynamics(&self) -> (SMatrix<f64, 2, 2>, SMatrix<f64, 2, 2>) {
        let p = &self.params;
        let a = SMatrix::<f64, 2, 2>::new(0.0, 1.0, -p.k2 / p.m3, -self.c1 / p.m3);
        let b = SMatrix::<f64, 2, 2>::new(0.0, 0.0, p.k2 / p.m3, self.c1 / p.m3);
        (a, b)
    }

    /// Advances by `h` with the mount motion going linearly from the current one to `end`
    /// (exact for that motion at any step).
    pub fn advance(&mut self, h: f64, end: MountMotion) -> Result<(), SolverError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(SolverError::InvalidStep(h));
        }
        if !end.is_finite() {
            return Err(SolverError::InvalidRoad(end.x_chassis, end.v_wheel));
        }
        let (a, b) = self.linear_dynamics();
        let d = self.cache.get_or_insert(h, self.c1, &a, &b);
        self.state = d.step_inputs(&self.state, &self.mounts.drive(), &end.drive());
        self.mounts = end;
        self.time += h;
        Ok(())
    }

    /// The forces and state now.
    pub fn outputs(&self) -> ShockOutputs {
        let p = &self.params;
        let m = &self.mounts;
        let (z1, z1_dot) = (self.state[0], self.state[1]);
        let travel = m.x_chassis - m.x_wheel;
        let damper_force = self.c1 * (z1_dot - m.v_wheel);
        let spring1 = p.k1 * travel;
        let spring2 = p.k2 * (m.x_chassis - z1);
        ShockOutputs {
            f_chassis: -spring1 - spring2 + p.preload,
            f_wheel: spring1 + damper_force - p.preload,
            z1,
            z1_dot,
            damper_force,
            travel,
        }
    }

    /// Energy stored in the element (springs and m3's kinetic energy) [J], preload excluded.
    pub fn energy(&self) -> f64 {
        stored_energy(&self.params, &self.mounts, self.state[0], self.state[1])
    }

    /// Everything needed to resume from here.
    pub fn snapshot(&self) -> ShockSnapshot {
        ShockSnapshot {
            state: self.state,
            mounts: self.mounts,
            c1: self.c1,
            time: self.time,
        }
    }

    /// Resumes from a snapshot.
    pub fn restore(&mut self, snap: &ShockSnapshot) -> Result<(), SolverError> {
        check_c1(snap.c1)?;
        if !(snap.mounts.is_finite() && snap.state.iter().all(|v| v.is_finite())) {
            return Err(SolverError::InvalidRoad(snap.state[0], snap.state[1]));
        }
        self.state = snap.state;
        self.mounts = snap.mounts;
        self.c1 = snap.c1;
        self.time = snap.time;
        Ok(())
    }

    /// Back to the design position at rest, time 0, damper unchanged.
    pub fn reset(&mut self) {
        self.state = SVector::zeros();
        self.mounts = MountMotion::default();
        self.time = 0.0;
    }
}

/// Energy stored in a shock with parameters `p`, mounts at `mounts` and m3 at (`z1`, `z1_dot`):
/// ½k1(z − y)² + ½k2(z − z1)² + ½m3·ż1² [J], preload excluded. For callers that only see the
/// element's outputs (an FMU-backed shock).
pub fn stored_energy(p: &ShockParams, mounts: &MountMotion, z1: f64, z1_dot: f64) -> f64 {
    0.5 * p.k1 * (mounts.x_chassis - mounts.x_wheel).powi(2)
        + 0.5 * p.k2 * (mounts.x_chassis - z1).powi(2)
        + 0.5 * p.m3 * z1_dot.powi(2)
}

fn check_c1(c1: f64) -> Result<(), SolverError> {
    if c1.is_finite() && c1 >= 0.0 {
        Ok(())
    } else {
        Err(SolverError::InvalidDamper(c1))
    }
}
