//! The two quarter-car models: the paper's changing-stiffness (CS) 3-DOF car and the passive
//! 2-DOF car it is compared with. This is the one place their equations of motion live.

use crate::outputs::Outputs;
use crate::params::{ChangingStiffnessParams, PassiveParams};
use crate::state_space::LinearModel;
use nalgebra::{SMatrix, SVector};

/// A linear quarter car with `N` states and one variable damper.
pub trait QuarterCarModel<const N: usize> {
    /// Short name used in tables and file names.
    fn name(&self) -> &'static str;
    /// Its linear dynamics for damper coefficient `damper` [N·s/m].
    fn linear_model(&self, damper: f64) -> LinearModel<N>;
    /// The outputs for physical state `s`, road displacement `x` and road velocity `x_dot`.
    fn outputs(&self, damper: f64, s: &SVector<f64, N>, x: f64, x_dot: f64) -> Outputs;
    /// The load the tyre carries at rest [N].
    fn static_tire_load(&self) -> f64;
    /// The damper coefficient the parameters give [N·s/m].
    fn nominal_damper(&self) -> f64;
    /// Total mechanical energy (kinetic + spring) of physical state `s` over road `x` [J].
    fn energy(&self, s: &SVector<f64, N>, x: f64) -> f64;
    /// The dynamics with the wheel off the road: no tyre terms, and input u is a force on the
    /// wheel [N] (the solver applies u = −static load: the tyre no longer carries it).
    fn airborne_model(&self, damper: f64) -> LinearModel<N>;
    /// The tyre spring's dynamic force k·(y − x) [N]; the wheel touches the road again when it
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

/// Indices into the CS state vector.
pub mod cs_state {
    /// z
    pub const Z: usize = 0;
    /// ż
    pub const Z_DOT: usize = 1;
    /// z1
    pub const Z1: usize = 2;
    /// ż1
    pub const Z1_DOT: usize = 3;
    /// y
    pub const Y: usize = 4;
    /// ẏ
    pub const Y_DOT: usize = 5;
}

impl ChangingStiffnessModel {
    /// The model with parameters `params` (validate them first).
    pub fn new(params: ChangingStiffnessParams) -> Self {
        Self { params }
    }

    /// z̈ from equation (1).
    fn sprung_acceleration(&self, z: f64, z1: f64, y: f64) -> f64 {
        let p = &self.params;
        (-p.k1 * (z - y) - p.k2 * (z - z1)) / p.m1
    }
}

impl QuarterCarModel<6> for ChangingStiffnessModel {
    fn name(&self) -> &'static str {
        "cs"
    }

    fn linear_model(&self, c1: f64) -> LinearModel<6> {
        let p = &self.params;
        let (m1, m2, m3) = (p.m1, p.m2, p.m3);
        let (k1, k2, k3, c2) = (p.k1, p.k2, p.k3, p.c2);
        #[rustfmt::skip]
        let a = SMatrix::<f64, 6, 6>::from_row_slice(&[
            // z            ż     z1        ż1        y                     ẏ
            0.0,            1.0,  0.0,      0.0,      0.0,                  0.0,
            -(k1 + k2) / m1, 0.0, k2 / m1,  0.0,      k1 / m1,              0.0,
            0.0,            0.0,  0.0,      1.0,      0.0,                  0.0,
            k2 / m3,        0.0,  -k2 / m3, -c1 / m3, 0.0,                  c1 / m3,
            0.0,            0.0,  0.0,      0.0,      0.0,                  1.0,
            k1 / m2,        0.0,  0.0,      c1 / m2,  -(k1 + k3) / m2,      -(c1 + c2) / m2,
        ]);
        let b = SVector::<f64, 6>::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, k3 / m2]);
        let e = SVector::<f64, 6>::from_column_slice(&[0.0, 0.0, 0.0, 0.0, 0.0, c2 / m2]);
        LinearModel { a, b, e }
    }

    fn outputs(&self, c1: f64, s: &SVector<f64, 6>, x: f64, x_dot: f64) -> Outputs {
        use cs_state::*;
        let p = &self.params;
        let (z, z1, y) = (s[Z], s[Z1], s[Y]);
        let (z_dot, z1_dot, y_dot) = (s[Z_DOT], s[Z1_DOT], s[Y_DOT]);
        Outputs {
            z,
            z_dot,
            z_ddot: self.sprung_acceleration(z, z1, y),
            y,
            y_dot,
            z1,
            z1_dot,
            travel: z - y,
            damper_force: c1 * (z1_dot - y_dot),
            spring1_force: p.k1 * (z - y),
            spring2_force: p.k2 * (z - z1),
            tire_force: p.k3 * (y - x) + p.c2 * (y_dot - x_dot),
        }
    }

    fn static_tire_load(&self) -> f64 {
        self.params.static_tire_load()
    }

    fn nominal_damper(&self) -> f64 {
        self.params.c1
    }

    fn energy(&self, s: &SVector<f64, 6>, x: f64) -> f64 {
        use cs_state::*;
        let p = &self.params;
        0.5 * (p.m1 * s[Z_DOT].powi(2) + p.m3 * s[Z1_DOT].powi(2) + p.m2 * s[Y_DOT].powi(2))
            + 0.5 * p.k1 * (s[Z] - s[Y]).powi(2)
            + 0.5 * p.k2 * (s[Z] - s[Z1]).powi(2)
            + 0.5 * p.k3 * (s[Y] - x).powi(2)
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
    /// The model with parameters `params` (validate them first).
    pub fn new(params: PassiveParams) -> Self {
        Self { params }
    }

    /// Ride-rate natural frequency of the body [Hz] (Gillespie): the suspension and tyre springs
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

    fn linear_model(&self, c4: f64) -> LinearModel<4> {
        let p = &self.params;
        let (m1, m4, ks, k5, ct) = (p.m1, p.m4, p.ks, p.k5, p.c_tire);
        #[rustfmt::skip]
        let a = SMatrix::<f64, 4, 4>::from_row_slice(&[
            0.0,      1.0,      0.0,              0.0,
            -ks / m1, -c4 / m1, ks / m1,          c4 / m1,
            0.0,      0.0,      0.0,              1.0,
            ks / m4,  c4 / m4,  -(ks + k5) / m4,  -(c4 + ct) / m4,
        ]);
        let b = SVector::<f64, 4>::from_column_slice(&[0.0, 0.0, 0.0, k5 / m4]);
        let e = SVector::<f64, 4>::from_column_slice(&[0.0, 0.0, 0.0, ct / m4]);
        LinearModel { a, b, e }
    }

    fn outputs(&self, c4: f64, s: &SVector<f64, 4>, x: f64, x_dot: f64) -> Outputs {
        let p = &self.params;
        let (z, z_dot, y, y_dot) = (s[0], s[1], s[2], s[3]);
        Outputs {
            z,
            z_dot,
            z_ddot: (-p.ks * (z - y) - c4 * (z_dot - y_dot)) / p.m1,
            y,
            y_dot,
            z1: f64::NAN,
            z1_dot: f64::NAN,
            travel: z - y,
            damper_force: c4 * (z_dot - y_dot),
            spring1_force: p.ks * (z - y),
            spring2_force: f64::NAN,
            tire_force: p.k5 * (y - x) + p.c_tire * (y_dot - x_dot),
        }
    }

    fn static_tire_load(&self) -> f64 {
        self.params.static_tire_load()
    }

    fn nominal_damper(&self) -> f64 {
        self.params.c4
    }

    fn energy(&self, s: &SVector<f64, 4>, x: f64) -> f64 {
        let p = &self.params;
        0.5 * (p.m1 * s[1].powi(2) + p.m4 * s[3].powi(2))
            + 0.5 * p.ks * (s[0] - s[2]).powi(2)
            + 0.5 * p.k5 * (s[2] - x).powi(2)
    }

    fn airborne_model(&self, c4: f64) -> LinearModel<4> {
        let p = &self.params;
        without_tire(self.linear_model(c4), 2, p.m4, p.k5, p.c_tire)
    }

    fn tire_spring_force(&self, s: &SVector<f64, 4>, x: f64) -> f64 {
        self.params.k5 * (s[2] - x)
    }
}
