//! The two quarter-car models: the paper's changing-stiffness (CS) 3-DOF car and the passive
//! 2-DOF car it is compared with. This is the one place their equations of motion live.

use crate::outputs::Outputs;
use crate::params::{ChangingStiffnessParams, PassiveParams};
use crate::shock::corner::{Y, Y_DOT, Z, Z1, Z1_DOT, Z_DOT};
use crate::shock::{
    PassiveStrut, ShockParams, StrutForms, Tyre, DAMPER, SPRING1, SPRING2, STRUT_DAMPER,
};
use crate::state_space::LinearModel;

/// The passive car's states [z, ż, y, ẏ] as corner coordinates.
const PASSIVE_COORDS: [usize; 4] = [Z, Z_DOT, Y, Y_DOT];
use nalgebra::{SMatrix, SVector};

/// A linear quarter car with `N` states and one variable damper.
pub trait QuarterCarModel<const N: usize> {
    /// Short name used in tables and file names.
    fn name(&self) -> &'static str;
    /// Checks every parameter, the damper included, against its documented domain
    /// ([`crate::domain::Quantity`]); the error names the first bad one. Every solver and run checks
    /// its model with it before any work ([`crate::QuarterCarSolver::new`]).
    fn validate(&self) -> Result<(), crate::ParamError>;
    /// Its linear dynamics for damper coefficient `damper` [N·s/m].
    fn linear_model(&self, damper: f64) -> LinearModel<N>;
    /// The outputs for physical state `s`, road displacement `x` and road velocity `x_dot`.
    fn outputs(&self, damper: f64, s: &SVector<f64, N>, x: f64, x_dot: f64) -> Outputs;
    /// The load the tyre carries at rest \[N\].
    fn static_tire_load(&self) -> f64;
    /// The damper coefficient the parameters give [N·s/m]: the one home of c1 (c4 for the
    /// passive car). A solver starts with it; only a [`crate::DamperControl`] changes it in a run.
    fn nominal_damper(&self) -> f64;
    /// The same model with damper coefficient `damper` [N·s/m] (checked with the rest by
    /// [`Self::validate`]).
    fn with_damper(&self, damper: f64) -> Self
    where
        Self: Sized;
    /// Total mechanical energy (kinetic + spring) of physical state `s` over road `x` \[J\].
    fn energy(&self, s: &SVector<f64, N>, x: f64) -> f64;
    /// The dynamics with the wheel off the road: no tyre terms, and input u is a force on the
    /// wheel \[N\] (the solver applies u = −static load: the tyre no longer carries it).
    fn airborne_model(&self, damper: f64) -> LinearModel<N>;
    /// The tyre spring's dynamic force k·(y − x) \[N\]; the wheel touches the road again when it
    /// falls to the static load.
    fn tire_spring_force(&self, s: &SVector<f64, N>, x: f64) -> f64;
}

/// The linear model with the tyre (stiffness `k_tire`, damping `c_tire` on the wheel at
/// position index `y` and velocity index `y + 1`, wheel mass `m_wheel`) removed, and a unit
/// force input on the wheel.
fn without_tire<const N: usize>(
    mut lin: LinearModel<N>,
    y: usize,
    m_wheel: f64,
    k_tire: f64,
    c_tire: f64,
) -> LinearModel<N> {
    lin.a[(y + 1, y)] += k_tire / m_wheel;
    lin.a[(y + 1, y + 1)] += c_tire / m_wheel;
    lin.b = SVector::zeros();
    lin.b[y + 1] = 1.0 / m_wheel;
    lin.e = SVector::zeros();
    lin
}

/// The changing-stiffness quarter car, equations (1)–(3) with the typo in (3) fixed
/// (its left side is m2·ÿ):
///
/// ```text
/// m1·z̈  = −k1(z − y) − k2(z − z1)
/// m3·z̈1 = −c1(ż1 − ẏ) + k2(z − z1)
/// m2·ÿ  =  k1(z − y) − k3(y − x) − c2(ẏ − ẋ) + c1(ż1 − ẏ)
/// ```
///
/// State order: `[z, ż, z1, ż1, y, ẏ]`, deviations from static equilibrium. The damper is c1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChangingStiffnessModel {
    /// Table 1 parameters (c1 is the nominal damper).
    pub params: ChangingStiffnessParams,
}

/// Indices into the CS state vector: the shock's [`corner`](crate::shock::corner) coordinates.
pub mod cs_state {
    pub use crate::shock::corner::*;
}

impl ChangingStiffnessModel {
    /// The model with parameters `params` (checked by [`QuarterCarModel::validate`] wherever
    /// it is used).
    pub fn new(params: ChangingStiffnessParams) -> Self {
        Self { params }
    }

    /// The same car with damper c1 = `c1` [N·s/m] (its one home is `params.c1`).
    pub fn with_damper(&self, c1: f64) -> Self {
        let mut params = self.params;
        params.c1 = c1;
        Self { params }
    }

    /// The shock element of this quarter car (Table 1's m3, k1, k2; no preload: states are
    /// deviations from static equilibrium).
    #[inline]
    pub fn shock(&self) -> ShockParams {
        let p = &self.params;
        ShockParams {
            m3: p.m3,
            k1: p.k1,
            k2: p.k2,
            preload: 0.0,
        }
    }

    /// The tyre (k3, c2).
    #[inline]
    pub fn tyre(&self) -> Tyre {
        Tyre {
            k: self.params.k3,
            c: self.params.c2,
        }
    }
}

impl QuarterCarModel<6> for ChangingStiffnessModel {
    fn name(&self) -> &'static str {
        "cs"
    }

    fn validate(&self) -> Result<(), crate::ParamError> {
        self.params.validate()
    }

    fn linear_model(&self, c1: f64) -> LinearModel<6> {
        // Assembled from the shock element's forms and the tyre: z and y are the mounts.
        let p = &self.params;
        let forms = self.shock().forms(c1);
        let tyre = self.tyre();
        let mut a = SMatrix::<f64, 6, 6>::zeros();
        a[(Z, Z_DOT)] = 1.0;
        a[(Z1, Z1_DOT)] = 1.0;
        a[(Y, Y_DOT)] = 1.0;
        let on_wheel = tyre.form_on_wheel();
        let (chassis, m3, wheel) = (forms.chassis_form(), forms.m3_form(), forms.wheel_form());
        for j in 0..6 {
            a[(Z_DOT, j)] = chassis[j] / p.m1;
            a[(Z1_DOT, j)] = m3[j] / p.m3;
            // Forces summed before dividing: the same bits as the paper's row of (3).
            a[(Y_DOT, j)] = (wheel[j] + on_wheel[j]) / p.m2;
        }
        let mut b = SVector::<f64, 6>::zeros();
        b[Y_DOT] = tyre.k / p.m2;
        let mut e = SVector::<f64, 6>::zeros();
        e[Y_DOT] = tyre.c / p.m2;
        LinearModel { a, b, e }
    }

    #[inline]
    fn outputs(&self, c1: f64, s: &SVector<f64, 6>, x: f64, x_dot: f64) -> Outputs {
        let local: [f64; 6] = std::array::from_fn(|i| s[i]);
        let forms = self.shock().forms(c1);
        Outputs {
            z: s[Z],
            z_dot: s[Z_DOT],
            z_ddot: forms.chassis_force(&local) / self.params.m1,
            y: s[Y],
            y_dot: s[Y_DOT],
            z1: s[Z1],
            z1_dot: s[Z1_DOT],
            travel: s[Z] - s[Y],
            damper_force: forms.links[DAMPER].force(&local),
            spring1_force: forms.links[SPRING1].force(&local),
            spring2_force: forms.links[SPRING2].force(&local),
            tire_force: self.tyre().reported_force(s[Y], s[Y_DOT], x, x_dot),
        }
    }

    fn static_tire_load(&self) -> f64 {
        self.params.static_tire_load()
    }

    fn nominal_damper(&self) -> f64 {
        self.params.c1
    }

    fn with_damper(&self, c1: f64) -> Self {
        ChangingStiffnessModel::with_damper(self, c1)
    }

    #[inline]
    fn energy(&self, s: &SVector<f64, 6>, x: f64) -> f64 {
        use cs_state::*;
        let p = &self.params;
        let local: [f64; 6] = std::array::from_fn(|i| s[i]);
        let forms = self.shock().forms(p.c1);
        let kinetic = |m: f64, v: f64| 0.5 * m * (v * v);
        let tyre = s[Y] - x;
        kinetic(p.m1, s[Z_DOT])
            + kinetic(p.m3, s[Z1_DOT])
            + kinetic(p.m2, s[Y_DOT])
            + forms.links[SPRING1].spring_energy(&local)
            + forms.links[SPRING2].spring_energy(&local)
            + 0.5 * p.k3 * (tyre * tyre)
    }

    fn airborne_model(&self, c1: f64) -> LinearModel<6> {
        let p = &self.params;
        without_tire(self.linear_model(c1), cs_state::Y, p.m2, p.k3, p.c2)
    }

    fn tire_spring_force(&self, s: &SVector<f64, 6>, x: f64) -> f64 {
        self.params.k3 * (s[cs_state::Y] - x)
    }
}

/// The passive 2-DOF quarter car of the paper's Fig. 3:
///
/// ```text
/// m1·z̈ = −ks(z − y) − c4(ż − ẏ)
/// m4·ÿ =  ks(z − y) + c4(ż − ẏ) − k5(y − x) − c_tire(ẏ − ẋ)
/// ```
///
/// State order: `[z, ż, y, ẏ]`. The damper is c4. It has no m3 point: `z1`, `z1_dot` and
/// `spring2_force` are `NaN` in its outputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PassiveModel {
    /// Passive parameters (ks is an assumption: see [`PassiveParams`]).
    pub params: PassiveParams,
}

impl PassiveModel {
    /// The model with parameters `params` (checked by [`QuarterCarModel::validate`] wherever
    /// it is used).
    pub fn new(params: PassiveParams) -> Self {
        Self { params }
    }

    /// The same car with damper c4 = `c4` [N·s/m] (its one home is `params.c4`).
    pub fn with_damper(&self, c4: f64) -> Self {
        let mut params = self.params;
        params.c4 = c4;
        Self { params }
    }

    /// The passive strut (spring ks, damper `c4`).
    #[inline]
    pub fn strut(&self, c4: f64) -> StrutForms {
        PassiveStrut {
            k: self.params.ks,
            c: c4,
        }
        .forms()
    }

    /// The tyre (k5, c_tire).
    #[inline]
    pub fn tyre(&self) -> Tyre {
        Tyre {
            k: self.params.k5,
            c: self.params.c_tire,
        }
    }

    /// Ride-rate natural frequency of the body \[Hz\] (Gillespie): the suspension and tyre springs
    /// in series carrying the sprung mass, √(K_ride/m1)/2π with K_ride = ks·k5/(ks + k5).
    pub fn ride_frequency_hz(&self) -> f64 {
        let p = &self.params;
        let ride_rate = p.ks * p.k5 / (p.ks + p.k5);
        (ride_rate / p.m1).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

impl QuarterCarModel<4> for PassiveModel {
    fn name(&self) -> &'static str {
        "passive"
    }

    fn validate(&self) -> Result<(), crate::ParamError> {
        self.params.validate()
    }

    fn linear_model(&self, c4: f64) -> LinearModel<4> {
        // Assembled from the strut's forms and the tyre, over [z, ż, y, ẏ].
        let p = &self.params;
        let strut = self.strut(c4);
        let tyre = self.tyre();
        let mut a = SMatrix::<f64, 4, 4>::zeros();
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        let on_wheel = tyre.form_on_wheel();
        let (chassis, wheel) = (strut.chassis_form(), strut.wheel_form());
        for (j, &c) in PASSIVE_COORDS.iter().enumerate() {
            a[(1, j)] = chassis[c] / p.m1;
            a[(3, j)] = (wheel[c] + on_wheel[c]) / p.m4;
        }
        let b = SVector::<f64, 4>::new(0.0, 0.0, 0.0, tyre.k / p.m4);
        let e = SVector::<f64, 4>::new(0.0, 0.0, 0.0, tyre.c / p.m4);
        LinearModel { a, b, e }
    }

    #[inline]
    fn outputs(&self, c4: f64, s: &SVector<f64, 4>, x: f64, x_dot: f64) -> Outputs {
        let (z, z_dot, y, y_dot) = (s[0], s[1], s[2], s[3]);
        let local = [z, z_dot, 0.0, 0.0, y, y_dot];
        let strut = self.strut(c4);
        Outputs {
            z,
            z_dot,
            z_ddot: strut.chassis_force(&local) / self.params.m1,
            y,
            y_dot,
            z1: f64::NAN,
            z1_dot: f64::NAN,
            travel: z - y,
            damper_force: strut.links[STRUT_DAMPER].force(&local),
            spring1_force: strut.links[SPRING1].force(&local),
            spring2_force: f64::NAN,
            tire_force: self.tyre().reported_force(y, y_dot, x, x_dot),
        }
    }

    fn static_tire_load(&self) -> f64 {
        self.params.static_tire_load()
    }

    fn nominal_damper(&self) -> f64 {
        self.params.c4
    }

    fn with_damper(&self, c4: f64) -> Self {
        PassiveModel::with_damper(self, c4)
    }

    #[inline]
    fn energy(&self, s: &SVector<f64, 4>, x: f64) -> f64 {
        let p = &self.params;
        let local = [s[0], s[1], 0.0, 0.0, s[2], s[3]];
        let kinetic = |m: f64, v: f64| 0.5 * m * (v * v);
        let tyre = s[2] - x;
        kinetic(p.m1, s[1])
            + kinetic(p.m4, s[3])
            + self.strut(p.c4).links[SPRING1].spring_energy(&local)
            + 0.5 * p.k5 * (tyre * tyre)
    }

    fn airborne_model(&self, c4: f64) -> LinearModel<4> {
        let p = &self.params;
        without_tire(self.linear_model(c4), 2, p.m4, p.k5, p.c_tire)
    }

    fn tire_spring_force(&self, s: &SVector<f64, 4>, x: f64) -> f64 {
        self.params.k5 * (s[2] - x)
    }
}
