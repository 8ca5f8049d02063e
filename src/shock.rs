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
use crate::domain::Quantity;
use crate::params::ParamError;
use crate::solver::{check_damper, check_road, check_state, check_step, SolverError};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// Parameters of the shock element (Table 1 defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShockParams {
    /// Mass between spring 2 and damper 1 \[kg\].
    pub m3: f64,
    /// Main spring [N/m].
    pub k1: f64,
    /// Central spring [N/m].
    pub k2: f64,
    /// Main-spring force at the design position, compression positive \[N\].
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
        Quantity::Mass.check("m3", self.m3)?;
        Quantity::Stiffness.check("k1", self.k1)?;
        Quantity::Stiffness.check("k2", self.k2)?;
        Quantity::Force.check("preload", self.preload)?;
        Ok(())
    }
}

/// Local coordinates of one corner, in this order: chassis mount z, ż; m3 z1, ż1; wheel y, ẏ.
/// The element's and the tyre's equations are written once, as linear forms over them, and every
/// model (quarter car, full car) is assembled from these forms.
pub mod corner {
    /// Chassis mount displacement z.
    pub const Z: usize = 0;
    /// Chassis mount velocity ż.
    pub const Z_DOT: usize = 1;
    /// m3 displacement z1.
    pub const Z1: usize = 2;
    /// m3 velocity ż1.
    pub const Z1_DOT: usize = 3;
    /// Wheel mount displacement y.
    pub const Y: usize = 4;
    /// Wheel mount velocity ẏ.
    pub const Y_DOT: usize = 5;
}

/// A force that is linear in the corner's local coordinates ([`corner`]): f = coeffs · s.
pub type LinearForm = [f64; 6];

/// A spring or damper between two corner coordinates: force gain·(s\[plus\] − s\[minus\]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Stiffness [N/m] or damping [N·s/m].
    pub gain: f64,
    /// Coordinate whose increase stretches the link positively.
    pub plus: usize,
    /// The other end.
    pub minus: usize,
}

impl Link {
    /// Its force at local coordinates `s`.
    #[inline]
    pub fn force(&self, s: &[f64; 6]) -> f64 {
        self.gain * (s[self.plus] - s[self.minus])
    }

    /// Energy stored in it as a spring, ½·gain·(s\[plus\] − s\[minus\])² \[J\].
    #[inline]
    pub fn spring_energy(&self, s: &[f64; 6]) -> f64 {
        let d = s[self.plus] - s[self.minus];
        0.5 * self.gain * (d * d)
    }

    /// Its force as a linear form.
    pub fn form(&self) -> LinearForm {
        let mut f = [0.0; 6];
        f[self.plus] += self.gain;
        f[self.minus] -= self.gain;
        f
    }
}

/// A suspension element as `L` links and the signs with which they act on the chassis mount,
/// the wheel mount and the inner mass m3. Every model's matrix (through [`Self::chassis_form`]
/// and friends) and every reported force (through [`Self::chassis_force`] and friends) come
/// from these same coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkElement<const L: usize> {
    /// The springs and dampers.
    pub links: [Link; L],
    /// Sign of each link's force on the chassis mount.
    pub on_chassis: [f64; L],
    /// Sign of each link's force on the wheel mount.
    pub on_wheel: [f64; L],
    /// Sign of each link's force on m3 (all zero for an element without one).
    pub on_m3: [f64; L],
}

impl<const L: usize> LinkElement<L> {
    fn form(&self, signs: &[f64; L]) -> LinearForm {
        let mut f = [0.0; 6];
        for (link, sign) in self.links.iter().zip(signs) {
            for (fi, li) in f.iter_mut().zip(link.form()) {
                *fi += sign * li;
            }
        }
        f
    }

    #[inline]
    fn force(&self, signs: &[f64; L], s: &[f64; 6]) -> f64 {
        let mut f = 0.0;
        for (link, sign) in self.links.iter().zip(signs) {
            if *sign != 0.0 {
                f += sign * link.force(s);
            }
        }
        f
    }

    /// Force on the chassis mount as a linear form (deviation from the design position).
    pub fn chassis_form(&self) -> LinearForm {
        self.form(&self.on_chassis)
    }

    /// Force on the wheel mount as a linear form.
    pub fn wheel_form(&self) -> LinearForm {
        self.form(&self.on_wheel)
    }

    /// Force on m3 (m3·z̈1) as a linear form.
    pub fn m3_form(&self) -> LinearForm {
        self.form(&self.on_m3)
    }

    /// Force on the chassis mount at `s`.
    #[inline]
    pub fn chassis_force(&self, s: &[f64; 6]) -> f64 {
        self.force(&self.on_chassis, s)
    }

    /// Force on the wheel mount at `s`.
    pub fn wheel_force(&self, s: &[f64; 6]) -> f64 {
        self.force(&self.on_wheel, s)
    }

    /// Force on m3 at `s`.
    pub fn m3_force(&self, s: &[f64; 6]) -> f64 {
        self.force(&self.on_m3, s)
    }
}

/// Index of the main spring k1 in a shock's links (also the passive strut's spring).
pub const SPRING1: usize = 0;
/// Index of the central spring k2 in a shock's links.
pub const SPRING2: usize = 1;
/// Index of the damper c1 in a shock's links.
pub const DAMPER: usize = 2;
/// Index of the damper in a passive strut's links.
pub const STRUT_DAMPER: usize = 1;

/// The changing-stiffness shock as links: equations (1)–(3)'s suspension terms,
///
/// ```text
/// f_chassis = −k1(z − y) − k2(z − z1)
/// m3·z̈1     =  k2(z − z1) − c1(ż1 − ẏ)
/// f_wheel   =  k1(z − y) + c1(ż1 − ẏ)
/// ```
pub type ShockForms = LinkElement<3>;

impl ShockParams {
    /// The element's equations with damper `c1` (preload excluded: deviations from the design
    /// position).
    #[inline]
    pub fn forms(&self, c1: f64) -> ShockForms {
        use corner::*;
        LinkElement {
            links: [
                Link {
                    gain: self.k1,
                    plus: Z,
                    minus: Y,
                },
                Link {
                    gain: self.k2,
                    plus: Z,
                    minus: Z1,
                },
                Link {
                    gain: c1,
                    plus: Z1_DOT,
                    minus: Y_DOT,
                },
            ],
            on_chassis: [-1.0, -1.0, 0.0],
            on_m3: [0.0, 1.0, -1.0],
            on_wheel: [1.0, 0.0, 1.0],
        }
    }
}

/// A plain strut: spring k and damper c in parallel between chassis and wheel mount (the
/// passive comparison car's suspension).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassiveStrut {
    /// Spring rate [N/m].
    pub k: f64,
    /// Damping [N·s/m].
    pub c: f64,
}

/// A plain strut as links: spring ([`SPRING1`]) and damper ([`STRUT_DAMPER`]), no m3:
/// f_chassis = −k(z − y) − c(ż − ẏ) = −f_wheel.
pub type StrutForms = LinkElement<2>;

impl PassiveStrut {
    /// Its forces as links.
    #[inline]
    pub fn forms(&self) -> StrutForms {
        use corner::*;
        LinkElement {
            links: [
                Link {
                    gain: self.k,
                    plus: Z,
                    minus: Y,
                },
                Link {
                    gain: self.c,
                    plus: Z_DOT,
                    minus: Y_DOT,
                },
            ],
            on_chassis: [-1.0, -1.0],
            on_m3: [0.0, 0.0],
            on_wheel: [1.0, 1.0],
        }
    }
}

/// The tyre: a spring k and a damper c between the wheel and the road (bonded: it can pull).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tyre {
    /// Radial stiffness [N/m].
    pub k: f64,
    /// Radial damping [N·s/m].
    pub c: f64,
}

impl Tyre {
    /// The wheel-state part of the force on the wheel, −k·y − c·ẏ, as a linear form over
    /// [`corner`] coordinates (the road adds k·x + c·ẋ).
    pub fn form_on_wheel(&self) -> LinearForm {
        let mut f = [0.0; 6];
        f[corner::Y] = -self.k;
        f[corner::Y_DOT] = -self.c;
        f
    }

    /// Force of the road on the wheel, up positive: −k(y − x) − c(ẏ − ẋ) \[N\].
    #[inline]
    pub fn force_on_wheel(&self, y: f64, y_dot: f64, x: f64, x_dot: f64) -> f64 {
        -self.k * (y - x) - self.c * (y_dot - x_dot)
    }

    /// The tyre force the outputs report, k(y − x) + c(ẏ − ẋ) (compression of the tyre negative).
    #[inline]
    pub fn reported_force(&self, y: f64, y_dot: f64, x: f64, x_dot: f64) -> f64 {
        -self.force_on_wheel(y, y_dot, x, x_dot)
    }
}

/// Mount motion along the strut axis (up positive), from the design position.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct MountMotion {
    /// Chassis mount displacement z \[m\].
    pub x_chassis: f64,
    /// Chassis mount velocity ż [m/s].
    pub v_chassis: f64,
    /// Wheel mount displacement y \[m\].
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

    /// Checks both mounts' displacement and velocity with the quarter car's road check
    /// ([`check_road`]: [`Quantity::Displacement`] and [`Quantity::Velocity`]), chassis first.
    pub fn check(&self) -> Result<(), SolverError> {
        check_road(self.x_chassis, self.v_chassis)?;
        check_road(self.x_wheel, self.v_wheel)
    }

    /// The two inputs that drive m3: chassis displacement (through k2), wheel velocity (through c1).
    fn drive(&self) -> SVector<f64, 2> {
        SVector::<f64, 2>::new(self.x_chassis, self.v_wheel)
    }
}

/// The names of [`ShockOutputs`]' fields in declaration order: the Shock FMU's output names,
/// which importers look up in its model description.
pub const OUTPUT_NAMES: [&str; 6] = [
    "f_chassis",
    "f_wheel",
    "z1",
    "z1_dot",
    "damper_force",
    "travel",
];

/// What the element reports.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ShockOutputs {
    /// Force on the chassis mount along the axis, up positive \[N\].
    pub f_chassis: f64,
    /// Force on the wheel mount along the axis, up positive \[N\].
    pub f_wheel: f64,
    /// Displacement of m3 \[m\].
    pub z1: f64,
    /// Velocity of m3 [m/s].
    pub z1_dot: f64,
    /// Damper force c1(ż1 − ẏ) \[N\].
    pub damper_force: f64,
    /// Travel z − y \[m\].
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
    /// Simulated time \[s\].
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
    /// A shock at its design position, at rest, with damper `c1` ([`check_damper`]) and
    /// parameters `params` ([`ShockParams::validate`], [`SolverError::Param`]).
    pub fn new(params: ShockParams, c1: f64) -> Result<Self, SolverError> {
        check_damper(c1)?;
        params.validate()?;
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

    /// Simulated time \[s\].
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
        check_damper(c1)?;
        self.c1 = c1;
        Ok(())
    }

    /// Sets the mount motion now (the state of m3 is continuous across a jump in it); refused
    /// unless it passes [`MountMotion::check`].
    pub fn set_mounts(&mut self, mounts: MountMotion) -> Result<(), SolverError> {
        mounts.check()?;
        self.mounts = mounts;
        Ok(())
    }

    /// Places m3 where the branch is relaxed for the current mounts: z1 = z (spring 2 unloaded)
    /// moving with the chassis mount.
    pub fn settle(&mut self) {
        self.state = SVector::<f64, 2>::new(self.mounts.x_chassis, self.mounts.v_chassis);
    }

    /// m3's linear dynamics: d/dt (z1, ż1) = A·(z1, ż1) + B·(z, ẏ), from the forms' m3 rows ([`LinkElement::on_m3`]).
    pub fn linear_dynamics(&self) -> (SMatrix<f64, 2, 2>, SMatrix<f64, 2, 2>) {
        use corner::*;
        let f = self.params.forms(self.c1).m3_form();
        // m3 is driven through k2 by z and through c1 by ẏ only.
        debug_assert!(f[Z_DOT] == 0.0 && f[Y] == 0.0);
        let m3 = self.params.m3;
        let a = SMatrix::<f64, 2, 2>::new(0.0, 1.0, f[Z1] / m3, f[Z1_DOT] / m3);
        let b = SMatrix::<f64, 2, 2>::new(0.0, 0.0, f[Z] / m3, f[Y_DOT] / m3);
        (a, b)
    }

    /// Advances by `h` with the mount motion going linearly from the current one to `end`
    /// (exact for that motion at any step).
    /// `h` must pass [`check_step`] and `end` [`MountMotion::check`]; a refused step, or one
    /// whose state would leave [`check_state`]'s bound, changes nothing.
    pub fn advance(&mut self, h: f64, end: MountMotion) -> Result<(), SolverError> {
        check_step(h)?;
        end.check()?;
        let (a, b) = self.linear_dynamics();
        let d = self.cache.get_or_insert(h, self.c1, &a, &b)?;
        let state = d.step_inputs(&self.state, &self.mounts.drive(), &end.drive());
        check_state(&state, self.time + h)?;
        self.state = state;
        self.mounts = end;
        self.time += h;
        Ok(())
    }

    /// The forces and state now.
    pub fn outputs(&self) -> ShockOutputs {
        let p = &self.params;
        let m = &self.mounts;
        let (z1, z1_dot) = (self.state[0], self.state[1]);
        let local = [m.x_chassis, m.v_chassis, z1, z1_dot, m.x_wheel, m.v_wheel];
        let forms = p.forms(self.c1);
        ShockOutputs {
            f_chassis: forms.chassis_force(&local) + p.preload,
            f_wheel: forms.wheel_force(&local) - p.preload,
            z1,
            z1_dot,
            damper_force: forms.links[DAMPER].force(&local),
            travel: m.x_chassis - m.x_wheel,
        }
    }

    /// Energy stored in the element (springs and m3's kinetic energy) \[J\], preload excluded.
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
        check_damper(snap.c1)?;
        let state_finite = snap.time.is_finite() && snap.state.iter().all(|v| v.is_finite());
        if !(snap.mounts.is_finite() && state_finite) {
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
/// ½k1(z − y)² + ½k2(z − z1)² + ½m3·ż1² \[J\], preload excluded. For callers that only see the
/// element's outputs (an FMU-backed shock).
pub fn stored_energy(p: &ShockParams, mounts: &MountMotion, z1: f64, z1_dot: f64) -> f64 {
    let m = mounts;
    let local = [m.x_chassis, m.v_chassis, z1, z1_dot, m.x_wheel, m.v_wheel];
    // Springs from the element's links; the damper stores nothing.
    let forms = p.forms(0.0);
    forms.links[SPRING1].spring_energy(&local)
        + forms.links[SPRING2].spring_energy(&local)
        + 0.5 * p.m3 * (z1_dot * z1_dot)
}
