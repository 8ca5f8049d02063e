//! Linear full-car ride model: a rigid chassis in heave, pitch and roll on four changing-stiffness
//! corners (issue 8).
//!
//! Each corner is the quarter car's suspension: the shock element of [`crate::shock`] (main spring
//! k1 in parallel with spring k2 – mass m3 – damper c1) between the chassis mount and the wheel,
//! and a [`Tyre`] between the wheel and the road. The equations of every corner come from
//! [`ShockParams::forms`] and [`Tyre::form_on_wheel`], assembled as in [`crate::models`]; this
//! module only adds the rigid-body kinematics of the chassis.
//!
//! # Coordinates and sign convention
//!
//! Corners are numbered FL, FR, RL, RR ([`Corner::ALL`]). The chassis moves by heave h (vertical
//! displacement of the centre of mass, up positive), pitch θ (**nose up positive**) and roll φ
//! (**right side up positive**), small angles. A corner at `x` forward of and `y` to the right of
//! the centre of mass ([`FullCarModel::lever_arms`]) has its chassis mount at
//!
//! ```text
//! z = h + x·θ + y·φ        (front x = a, rear x = −b; right y = t/2 − e, left y = −t/2 − e)
//! ```
//!
//! with a the distance from the front axle back to the centre of mass, b = L − a, t the axle's
//! track and e the lateral offset of the centre of mass (right positive). The generalized forces
//! are the transpose of that map: a force f up on mount i adds (f, x·f, y·f) to (heave force,
//! nose-up pitch moment, right-side-up roll moment), and
//!
//! ```text
//! m·ḧ = Σ fᵢ,    I_pitch·θ̈ = Σ xᵢ·fᵢ,    I_roll·φ̈ = Σ yᵢ·fᵢ.
//! ```
//!
//! The inertias are about the centre of mass, principal axes along the car (no product of
//! inertia). The strut axes are vertical.
//!
//! # State
//!
//! 22 states ([`state`]): `[h, ḣ, θ, θ̇, φ, φ̇]`, then per corner `[z1, ż1, y, ẏ]` (m3 and the
//! wheel), all deviations from the static equilibrium over a flat road at height 0. Inputs are
//! the four road heights under the tyres, in corner order; the rear wheels see their track a
//! wheelbase later than the front (delay L / speed).
//!
//! # Solver
//!
//! The model is ṡ = A·s + B·u + E·u̇ ([`FullCarLinearModel`]); as for the quarter car
//! ([`crate::state_space`]) the solver integrates the shifted state q = s − E·u, whose equation
//! q̇ = A·q + (A·E + B)·u has no u̇ term, so a road step gives the wheel the exact impulse
//! c2·Δx. Each step is the exact first-order-hold discretisation
//! ([`ExactDiscretization<22, 4>`](ExactDiscretization)); a step is split at the roads'
//! breakpoints (jumps and kinks of either track, at the front and, delayed, at the rear) by
//! [`GridCuts`], the quarter car's [`GridStep`] applied to each corner's road.

use crate::discretization::{DiscretizationCache, ExactDiscretization};
use crate::domain::Quantity;
use crate::grid::{GridCuts, GridStep};
use crate::outputs::{Outputs, OUTPUT_NAMES};
use crate::params::{ParamError, GRAVITY, TABLE_1_CS};
use crate::road::Road;
use crate::shock::corner::{Y, Y_DOT, Z, Z1, Z1_DOT, Z_DOT};
use crate::shock::{ShockParams, Tyre, DAMPER, SPRING1, SPRING2, TABLE_1_SHOCK};
use crate::simulate::RunOptions;
use crate::solver::{check_damper, check_road, check_step, SolverError, SolverKind};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::io::Write;

/// Number of states of the full car.
pub const STATES: usize = 22;
/// Number of road inputs (one per corner).
pub const INPUTS: usize = 4;

/// The full car's state vector.
pub type FullCarState = SVector<f64, STATES>;

/// Indices into the full car's state vector.
pub mod state {
    /// Heave h of the centre of mass, up positive \[m\].
    pub const HEAVE: usize = 0;
    /// Heave velocity ḣ [m/s].
    pub const HEAVE_DOT: usize = 1;
    /// Pitch θ, nose up positive \[rad\].
    pub const PITCH: usize = 2;
    /// Pitch rate θ̇ [rad/s].
    pub const PITCH_DOT: usize = 3;
    /// Roll φ, right side up positive \[rad\].
    pub const ROLL: usize = 4;
    /// Roll rate φ̇ [rad/s].
    pub const ROLL_DOT: usize = 5;

    /// m3 displacement z1 of corner `i` (0..4, FL, FR, RL, RR).
    pub const fn z1(i: usize) -> usize {
        6 + 4 * i
    }
    /// m3 velocity ż1 of corner `i`.
    pub const fn z1_dot(i: usize) -> usize {
        7 + 4 * i
    }
    /// Wheel displacement y of corner `i`.
    pub const fn y(i: usize) -> usize {
        8 + 4 * i
    }
    /// Wheel velocity ẏ of corner `i`.
    pub const fn y_dot(i: usize) -> usize {
        9 + 4 * i
    }
}

/// One of the four corners, in the model's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Corner {
    /// Front left.
    FrontLeft,
    /// Front right.
    FrontRight,
    /// Rear left.
    RearLeft,
    /// Rear right.
    RearRight,
}

impl Corner {
    /// All four, in state, input and output order.
    pub const ALL: [Corner; 4] = [
        Corner::FrontLeft,
        Corner::FrontRight,
        Corner::RearLeft,
        Corner::RearRight,
    ];

    /// Short name, the prefix of the corner's CSV columns: `fl`, `fr`, `rl`, `rr`.
    pub fn name(self) -> &'static str {
        match self {
            Corner::FrontLeft => "fl",
            Corner::FrontRight => "fr",
            Corner::RearLeft => "rl",
            Corner::RearRight => "rr",
        }
    }

    /// Index in [`Corner::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether the corner is on the front axle.
    pub fn is_front(self) -> bool {
        matches!(self, Corner::FrontLeft | Corner::FrontRight)
    }

    /// Whether the corner is on the left track.
    pub fn is_left(self) -> bool {
        matches!(self, Corner::FrontLeft | Corner::RearLeft)
    }

    /// The corner on the other side of the same axle.
    pub fn mirrored(self) -> Corner {
        match self {
            Corner::FrontLeft => Corner::FrontRight,
            Corner::FrontRight => Corner::FrontLeft,
            Corner::RearLeft => Corner::RearRight,
            Corner::RearRight => Corner::RearLeft,
        }
    }
}

/// One corner's suspension, wheel and tyre (Table 1 defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FullCarCorner {
    /// The shock element (m3, k1, k2; its preload is not used: states are deviations from
    /// static equilibrium).
    pub shock: ShockParams,
    /// Nominal damper c1 [N·s/m].
    pub c1: f64,
    /// Unsprung (wheel) mass m2 \[kg\].
    pub wheel_mass: f64,
    /// The tyre (k3, c2).
    pub tyre: Tyre,
}

/// Table 1's corner: the CS shock, c1 at 2 openings, m2 = 12 kg, k3 = 365 600 N/m, c2 = 100 N·s/m.
pub const TABLE_1_CORNER: FullCarCorner = FullCarCorner {
    shock: TABLE_1_SHOCK,
    c1: TABLE_1_CS.c1,
    wheel_mass: TABLE_1_CS.m2,
    tyre: Tyre {
        k: TABLE_1_CS.k3,
        c: TABLE_1_CS.c2,
    },
};

impl Default for FullCarCorner {
    fn default() -> Self {
        TABLE_1_CORNER
    }
}

impl FullCarCorner {
    /// Validates every field; the error names the first bad one, prefixed by `prefix`.
    pub fn validate_as(&self, prefix: &str) -> Result<(), ParamError> {
        let f = |name: &str| format!("{prefix}{name}");
        self.shock.validate().map_err(|e| match e {
            ParamError::Invalid { field, reason } => ParamError::Invalid {
                field: f(&format!("shock.{field}")),
                reason,
            },
            other => other,
        })?;
        Quantity::Damping.check(&f("c1"), self.c1)?;
        Quantity::Mass.check(&f("wheel_mass"), self.wheel_mass)?;
        Quantity::Stiffness.check(&f("tyre.k"), self.tyre.k)?;
        Quantity::Damping.check(&f("tyre.c"), self.tyre.c)?;
        Ok(())
    }
}

/// Parameters of the full car.
///
/// The default is the **decoupled** car: four Table 1 corners, sprung mass 4 × 200 kg, wheelbase
/// 2.6 m, track 1.5 m front and rear, centre of mass mid-wheelbase on the centre line, and
/// dynamic index 1 in pitch and roll (I_pitch = m·a·b, I_roll = m·(t/2)²): each corner then
/// carries 200 kg and, for inputs without warp (e.g. the same road under both tracks), behaves
/// exactly as the paper's quarter car.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FullCarParams {
    /// Sprung (chassis) mass m \[kg\].
    pub sprung_mass: f64,
    /// Pitch inertia about the centre of mass [kg·m²].
    pub pitch_inertia: f64,
    /// Roll inertia about the centre of mass [kg·m²].
    pub roll_inertia: f64,
    /// Wheelbase L \[m\].
    pub wheelbase: f64,
    /// Front track \[m\].
    pub front_track: f64,
    /// Rear track \[m\].
    pub rear_track: f64,
    /// Distance a from the front axle back to the centre of mass \[m\] (0 ≤ a ≤ L).
    pub cg_to_front_axle: f64,
    /// Lateral offset e of the centre of mass from the centre line, right positive \[m\].
    pub cg_lateral_offset: f64,
    /// Height h of the centre of mass above the wheel centres, where the struts carry the body
    /// \[m\] (0, the default: the classic ride model). Tilted by a small pitch or roll angle φ,
    /// the body's weight on the struts, W = (m + Σm3)·g, acts h·φ off their support line and
    /// adds W·h·φ to the moment (an inverted pendulum: the car falls over once W·h exceeds the
    /// suspension's angular stiffness).
    pub cg_height: f64,
    /// The corners, in the order FL, FR, RL, RR.
    pub corners: [FullCarCorner; 4],
}

impl Default for FullCarParams {
    fn default() -> Self {
        let m = 4.0 * TABLE_1_CS.m1;
        let (wheelbase, track) = (2.6, 1.5);
        let a = 0.5 * wheelbase;
        Self {
            sprung_mass: m,
            pitch_inertia: m * a * (wheelbase - a),
            roll_inertia: m * (0.5 * track) * (0.5 * track),
            wheelbase,
            front_track: track,
            rear_track: track,
            cg_to_front_axle: a,
            cg_lateral_offset: 0.0,
            cg_height: 0.0,
            corners: [TABLE_1_CORNER; 4],
        }
    }
}

fn invalid(field: &str, reason: String) -> ParamError {
    ParamError::Invalid {
        field: field.to_string(),
        reason,
    }
}

impl FullCarParams {
    /// The same car with dampers `c1` (FL, FR, RL, RR) [N·s/m]: each corner's `c1` is their
    /// one home.
    pub fn with_c1(&self, c1: [f64; 4]) -> Self {
        let mut p = *self;
        for (corner, c) in p.corners.iter_mut().zip(c1) {
            corner.c1 = c;
        }
        p
    }

    /// Validates every field against the input domain ([`crate::domain`]); the error names the
    /// first bad one (corners as `corners[i].…`, i in FL, FR, RL, RR order).
    pub fn validate(&self) -> Result<(), ParamError> {
        Quantity::Mass.check("sprung_mass", self.sprung_mass)?;
        Quantity::Inertia.check("pitch_inertia", self.pitch_inertia)?;
        Quantity::Inertia.check("roll_inertia", self.roll_inertia)?;
        Quantity::Length.check("wheelbase", self.wheelbase)?;
        Quantity::Length.check("front_track", self.front_track)?;
        Quantity::Length.check("rear_track", self.rear_track)?;
        let a = self.cg_to_front_axle;
        if !(a.is_finite() && (0.0..=self.wheelbase).contains(&a)) {
            return Err(invalid(
                "cg_to_front_axle",
                format!(
                    "must lie between 0 and the wheelbase {}, got {a}",
                    self.wheelbase
                ),
            ));
        }
        let e = self.cg_lateral_offset;
        let half = 0.5 * self.front_track.min(self.rear_track);
        if !(e.is_finite() && e.abs() <= half) {
            return Err(invalid(
                "cg_lateral_offset",
                format!("must lie within half the narrower track (±{half}), got {e}"),
            ));
        }
        Quantity::Displacement.check("cg_height", self.cg_height)?;
        for (i, c) in self.corners.iter().enumerate() {
            c.validate_as(&format!("corners[{i}]."))?;
        }
        // A car that falls over ran on, its roll angle growing to 7e4 rad with exit 0.
        let tip = self.tip_over_height();
        if self.cg_height >= tip {
            return Err(invalid(
                "cg_height",
                format!(
                    "{} m: the car falls over (its weight's moment beats the springs in pitch or \
                     roll from {tip:.4} m up)",
                    self.cg_height
                ),
            ));
        }
        Ok(())
    }

    /// Position (x forward, y right) of each corner's mount relative to the centre of mass \[m\]:
    /// the lever arms of pitch and roll ([`FullCarModel::lever_arms`]).
    pub fn lever_arms(&self) -> [[f64; 2]; 4] {
        let (a, b, e) = (
            self.cg_to_front_axle,
            self.cg_to_rear_axle(),
            self.cg_lateral_offset,
        );
        let (tf, tr) = (0.5 * self.front_track, 0.5 * self.rear_track);
        [[a, -tf - e], [a, tf - e], [-b, -tr - e], [-b, tr - e]]
    }

    /// The pendulum moment per radian of pitch or roll at centre-of-mass height `h`, W·h
    /// [N·m/rad] with W = (m + Σm3)·g (see [`FullCarParams::cg_height`]).
    fn tilt_moment(&self, h: f64) -> f64 {
        let m3: f64 = self.corners.iter().map(|c| c.shock.m3).sum();
        (self.sprung_mass + m3) * GRAVITY * h
    }

    /// The centre-of-mass height \[m\] at which the car falls over: where the pendulum moment
    /// W·h reaches what the springs hold statically in the softer of pitch and roll. Statically
    /// each corner holds the chassis through k1 and the tyre's k3 in series (the k2 branch
    /// holds nothing: its damper carries no force at rest). With K = Σ k_i·aᵢaᵢᵀ over the
    /// corners' arms aᵢ = (1, xᵢ, yᵢ) in (heave, pitch, roll), the car is statically stable while
    /// K − W·h·diag(0, 1, 1) is positive definite, i.e. while W·h stays below the smaller
    /// eigenvalue of K's pitch–roll block less what heave takes of it (its Schur complement).
    /// Beyond it the linear model has a growing mode (a stiffness with a negative direction
    /// cannot be damped stable), and the small-angle model its outputs come from no longer
    /// holds. Infinite for a car with no static stiffness in heave (k1 = 0 at every corner).
    pub fn tip_over_height(&self) -> f64 {
        let mut k = nalgebra::Matrix3::<f64>::zeros();
        for (c, [x, y]) in self.corners.iter().zip(self.lever_arms()) {
            let (k1, k3) = (c.shock.k1, c.tyre.k);
            let series = if k1 + k3 > 0.0 {
                k1 * k3 / (k1 + k3)
            } else {
                0.0
            };
            let arm = nalgebra::Vector3::new(1.0, x, y);
            k += arm * arm.transpose() * series;
        }
        if k[(0, 0)] <= 0.0 {
            return f64::INFINITY;
        }
        // The pitch–roll block with heave eliminated.
        let s = |i: usize, j: usize| k[(i, j)] - k[(i, 0)] * k[(0, j)] / k[(0, 0)];
        let (p, r, pr) = (s(1, 1), s(2, 2), s(1, 2));
        let softer = 0.5 * (p + r) - (0.25 * (p - r) * (p - r) + pr * pr).sqrt();
        softer / self.tilt_moment(1.0)
    }

    /// Distance b from the centre of mass back to the rear axle \[m\].
    pub fn cg_to_rear_axle(&self) -> f64 {
        self.wheelbase - self.cg_to_front_axle
    }

    /// Dynamic index in pitch, I_pitch / (m·a·b) (1: front and rear decouple).
    pub fn pitch_dynamic_index(&self) -> f64 {
        self.pitch_inertia / (self.sprung_mass * self.cg_to_front_axle * self.cg_to_rear_axle())
    }

    /// Dynamic index in roll, I_roll / (m·(t/2)²) with t the mean of the two tracks.
    pub fn roll_dynamic_index(&self) -> f64 {
        let half = 0.25 * (self.front_track + self.rear_track);
        self.roll_inertia / (self.sprung_mass * half * half)
    }

    /// Time the rear wheels lag the front ones at `speed` [m/s]: L / speed \[s\].
    pub fn rear_delay(&self, speed: f64) -> f64 {
        self.wheelbase / speed
    }
}

/// ṡ = A·s + B·u + E·u̇: the full car's linear dynamics, u the four road heights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCarLinearModel {
    /// System matrix A.
    pub a: SMatrix<f64, STATES, STATES>,
    /// Input matrix of the road heights (tyre stiffness over wheel mass).
    pub b: SMatrix<f64, STATES, INPUTS>,
    /// Input matrix of the road velocities (tyre damping over wheel mass: the e-vector per wheel).
    pub e: SMatrix<f64, STATES, INPUTS>,
}

impl FullCarLinearModel {
    /// Input matrix of the shifted system q̇ = A·q + (A·E + B)·u.
    pub fn shifted_input(&self) -> SMatrix<f64, STATES, INPUTS> {
        self.a * self.e + self.b
    }

    /// The physical state s = q + E·u from the shifted state q.
    pub fn physical_state(&self, q: &FullCarState, u: &SVector<f64, INPUTS>) -> FullCarState {
        q + self.e * u
    }

    /// The shifted state q = s − E·u from the physical state s.
    pub fn shifted_state(&self, s: &FullCarState, u: &SVector<f64, INPUTS>) -> FullCarState {
        s - self.e * u
    }

    /// ṡ for the physical state.
    pub fn derivative(
        &self,
        s: &FullCarState,
        u: &SVector<f64, INPUTS>,
        u_dot: &SVector<f64, INPUTS>,
    ) -> FullCarState {
        self.a * s + self.b * u + self.e * u_dot
    }
}

/// One sample of the full car's outputs, all relative to static equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FullCarOutputs {
    /// Heave of the centre of mass \[m\].
    pub heave: f64,
    /// Heave velocity [m/s].
    pub heave_dot: f64,
    /// Heave acceleration [m/s²].
    pub heave_ddot: f64,
    /// Pitch, nose up positive \[rad\].
    pub pitch: f64,
    /// Pitch rate [rad/s].
    pub pitch_dot: f64,
    /// Pitch acceleration [rad/s²].
    pub pitch_ddot: f64,
    /// Roll, right side up positive \[rad\].
    pub roll: f64,
    /// Roll rate [rad/s].
    pub roll_dot: f64,
    /// Roll acceleration [rad/s²].
    pub roll_ddot: f64,
    /// Each corner's quarter-car outputs (FL, FR, RL, RR): z, ż, z̈ are the chassis mount's.
    pub corners: [Outputs; 4],
}

/// The full car: validated parameters, with its equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCarModel {
    params: FullCarParams,
}

impl FullCarModel {
    /// The model for `params`, which are validated.
    pub fn new(params: FullCarParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self { params })
    }

    /// Its parameters.
    pub fn params(&self) -> &FullCarParams {
        &self.params
    }

    /// The nominal dampers (each corner's `c1`) [N·s/m].
    pub fn nominal_c1(&self) -> [f64; 4] {
        std::array::from_fn(|i| self.params.corners[i].c1)
    }

    /// Position (x forward, y right) of each corner's mount relative to the centre of mass \[m\]:
    /// the lever arms of pitch and roll.
    pub fn lever_arms(&self) -> [[f64; 2]; 4] {
        self.params.lever_arms()
    }

    /// Kinematic map of corner `i`: its local coordinates ([`crate::shock::corner`]) are
    /// `corner_map(i) · s`. Its transpose maps a corner's forces to generalized forces.
    pub fn corner_map(&self, i: usize) -> SMatrix<f64, 6, STATES> {
        let [x, y] = self.lever_arms()[i];
        let mut t = SMatrix::<f64, 6, STATES>::zeros();
        t[(Z, state::HEAVE)] = 1.0;
        t[(Z, state::PITCH)] = x;
        t[(Z, state::ROLL)] = y;
        t[(Z_DOT, state::HEAVE_DOT)] = 1.0;
        t[(Z_DOT, state::PITCH_DOT)] = x;
        t[(Z_DOT, state::ROLL_DOT)] = y;
        t[(Z1, state::z1(i))] = 1.0;
        t[(Z1_DOT, state::z1_dot(i))] = 1.0;
        t[(Y, state::y(i))] = 1.0;
        t[(Y_DOT, state::y_dot(i))] = 1.0;
        t
    }

    /// Local coordinates [z, ż, z1, ż1, y, ẏ] of corner `i` at state `s`.
    pub fn corner_local(&self, s: &FullCarState, i: usize) -> [f64; 6] {
        (self.corner_map(i) * s).into()
    }

    fn inertias(&self) -> [f64; 3] {
        let p = &self.params;
        [p.sprung_mass, p.pitch_inertia, p.roll_inertia]
    }

    /// The pendulum moment per radian of pitch or roll, W·h [N·m/rad] (see
    /// [`FullCarParams::cg_height`]).
    fn tilt_moment(&self) -> f64 {
        self.params.tilt_moment(self.params.cg_height)
    }

    /// Its linear dynamics with dampers `c1` (FL, FR, RL, RR) [N·s/m], assembled from each
    /// corner's shock forms and tyre form through [`Self::corner_map`].
    pub fn linear_model(&self, c1: &[f64; 4]) -> FullCarLinearModel {
        let p = &self.params;
        let mut a = SMatrix::<f64, STATES, STATES>::zeros();
        let mut b = SMatrix::<f64, STATES, INPUTS>::zeros();
        let mut e = SMatrix::<f64, STATES, INPUTS>::zeros();
        a[(state::HEAVE, state::HEAVE_DOT)] = 1.0;
        a[(state::PITCH, state::PITCH_DOT)] = 1.0;
        a[(state::ROLL, state::ROLL_DOT)] = 1.0;
        // Generalized chassis forces (heave, pitch, roll) as linear forms over the state.
        let mut generalized = SMatrix::<f64, 3, STATES>::zeros();
        for (i, corner) in p.corners.iter().enumerate() {
            let [x, y] = self.lever_arms()[i];
            let map = self.corner_map(i);
            let forms = corner.shock.forms(c1[i]);
            let tyre = corner.tyre.form_on_wheel();
            let row = |f: [f64; 6]| nalgebra::RowSVector::<f64, 6>::from_row_slice(&f) * map;
            let chassis = row(forms.chassis_form());
            let m3 = row(forms.m3_form());
            let mut on_wheel = forms.wheel_form();
            for (w, t) in on_wheel.iter_mut().zip(tyre) {
                *w += t;
            }
            let wheel = row(on_wheel);
            for (k, arm) in [1.0, x, y].into_iter().enumerate() {
                generalized.set_row(k, &(generalized.row(k) + chassis * arm));
            }
            a[(state::z1(i), state::z1_dot(i))] = 1.0;
            a[(state::y(i), state::y_dot(i))] = 1.0;
            a.set_row(state::z1_dot(i), &(m3 / corner.shock.m3));
            a.set_row(state::y_dot(i), &(wheel / corner.wheel_mass));
            b[(state::y_dot(i), i)] = corner.tyre.k / corner.wheel_mass;
            e[(state::y_dot(i), i)] = corner.tyre.c / corner.wheel_mass;
        }
        let tilt = self.tilt_moment();
        generalized[(1, state::PITCH)] += tilt;
        generalized[(2, state::ROLL)] += tilt;
        let rows = [state::HEAVE_DOT, state::PITCH_DOT, state::ROLL_DOT];
        for ((k, r), inertia) in rows.into_iter().enumerate().zip(self.inertias()) {
            a.set_row(r, &(generalized.row(k) / inertia));
        }
        FullCarLinearModel { a, b, e }
    }

    /// The outputs for physical state `s`, dampers `c1`, road heights `x` and velocities
    /// `x_dot` under the four tyres.
    pub fn outputs(
        &self,
        c1: &[f64; 4],
        s: &FullCarState,
        x: &[f64; 4],
        x_dot: &[f64; 4],
    ) -> FullCarOutputs {
        let p = &self.params;
        let arms = self.lever_arms();
        let locals: [[f64; 6]; 4] = std::array::from_fn(|i| self.corner_local(s, i));
        let forms: [_; 4] = std::array::from_fn(|i| p.corners[i].shock.forms(c1[i]));
        let mut generalized = [0.0; 3];
        for i in 0..4 {
            let f = forms[i].chassis_force(&locals[i]);
            let [x, y] = arms[i];
            generalized[0] += f;
            generalized[1] += x * f;
            generalized[2] += y * f;
        }
        let tilt = self.tilt_moment();
        generalized[1] += tilt * s[state::PITCH];
        generalized[2] += tilt * s[state::ROLL];
        let [m, i_pitch, i_roll] = self.inertias();
        let acc = [
            generalized[0] / m,
            generalized[1] / i_pitch,
            generalized[2] / i_roll,
        ];
        let corners = std::array::from_fn(|i| {
            let l = &locals[i];
            let [ax, ay] = arms[i];
            let tyre = &p.corners[i].tyre;
            Outputs {
                z: l[Z],
                z_dot: l[Z_DOT],
                z_ddot: acc[0] + ax * acc[1] + ay * acc[2],
                y: l[Y],
                y_dot: l[Y_DOT],
                z1: l[Z1],
                z1_dot: l[Z1_DOT],
                travel: l[Z] - l[Y],
                damper_force: forms[i].links[DAMPER].force(l),
                spring1_force: forms[i].links[SPRING1].force(l),
                spring2_force: forms[i].links[SPRING2].force(l),
                tire_force: tyre.reported_force(l[Y], l[Y_DOT], x[i], x_dot[i]),
            }
        });
        FullCarOutputs {
            heave: s[state::HEAVE],
            heave_dot: s[state::HEAVE_DOT],
            heave_ddot: acc[0],
            pitch: s[state::PITCH],
            pitch_dot: s[state::PITCH_DOT],
            pitch_ddot: acc[1],
            roll: s[state::ROLL],
            roll_dot: s[state::ROLL_DOT],
            roll_ddot: acc[2],
            corners,
        }
    }

    /// The state at rest over constant road heights `x` (solving A·s + B·x = 0), or `None` if
    /// the car has no static equilibrium (a corner without springs or tyre stiffness).
    pub fn equilibrium(&self, x: &[f64; 4]) -> Option<FullCarState> {
        let lin = self.linear_model(&self.nominal_c1());
        let rhs = -(lin.b * SVector::<f64, INPUTS>::from_column_slice(x));
        solve_static(&lin.a, &rhs)
    }

    /// The load each tyre carries at rest on a flat road (compression positive) \[N\], FL, FR,
    /// RL, RR: the weights of the chassis, the wheels and the m3 masses shared by the suspension
    /// stiffnesses (the support is statically indeterminate). They sum to the car's weight; for
    /// the default car each is the quarter car's (m1 + m2 + m3)·g. `NaN` if the car has no
    /// static equilibrium.
    pub fn static_tire_loads(&self) -> [f64; 4] {
        let p = &self.params;
        let lin = self.linear_model(&self.nominal_c1());
        // Gravity as accelerations: −g on the heave, m3 and wheel velocity rows.
        let mut g = FullCarState::zeros();
        g[state::HEAVE_DOT] = -GRAVITY;
        for i in 0..4 {
            g[state::z1_dot(i)] = -GRAVITY;
            g[state::y_dot(i)] = -GRAVITY;
        }
        match solve_static(&lin.a, &(-g)) {
            Some(s) => std::array::from_fn(|i| {
                let l = self.corner_local(&s, i);
                -p.corners[i].tyre.reported_force(l[Y], 0.0, 0.0, 0.0)
            }),
            None => [f64::NAN; 4],
        }
    }
}

/// Solves A·s = rhs for a static state; `None` if singular.
fn solve_static(a: &SMatrix<f64, STATES, STATES>, rhs: &FullCarState) -> Option<FullCarState> {
    a.lu()
        .solve(rhs)
        .filter(|s| s.iter().all(|v| v.is_finite()))
        // `+ 0.0` turns −0 into +0 (clean CSVs).
        .map(|s| s.map(|v| v + 0.0))
}

/// The two road tracks in time at the front axle; the rear wheels see them `delay` later.
#[derive(Clone, Copy)]
pub struct FullCarRoads<'a> {
    /// Road under the left wheels.
    pub left: &'a dyn Road,
    /// Road under the right wheels.
    pub right: &'a dyn Road,
    /// Rear-wheel delay, wheelbase / speed \[s\].
    pub delay: f64,
}

impl<'a> FullCarRoads<'a> {
    /// The two tracks for `params` driven at `speed` [m/s] (positive and finite, else a
    /// [`ParamError`] naming `speed`).
    pub fn new(
        params: &FullCarParams,
        left: &'a dyn Road,
        right: &'a dyn Road,
        speed: f64,
    ) -> Result<Self, ParamError> {
        Quantity::Speed.check("speed", speed)?;
        Ok(Self {
            left,
            right,
            delay: params.rear_delay(speed),
        })
    }

    /// The road under corner `i` (FL, FR, RL, RR).
    pub fn road(&self, i: usize) -> &'a dyn Road {
        if i % 2 == 0 {
            self.left
        } else {
            self.right
        }
    }

    /// How much later than the car time corner `i` sees its road: 0 at the front, the delay
    /// at the rear.
    pub fn lag(&self, i: usize) -> f64 {
        if i < 2 {
            0.0
        } else {
            self.delay
        }
    }

    /// Road heights under the four tyres at car time `t` (right limits).
    pub fn x(&self, t: f64) -> [f64; 4] {
        std::array::from_fn(|i| self.road(i).x(t - self.lag(i)))
    }

    /// Road heights just before car time `t`.
    pub fn x_left(&self, t: f64) -> [f64; 4] {
        std::array::from_fn(|i| self.road(i).x_left(t - self.lag(i)))
    }

    /// Road velocities at car time `t` (right limits).
    pub fn x_dot(&self, t: f64) -> [f64; 4] {
        std::array::from_fn(|i| self.road(i).x_dot(t - self.lag(i)))
    }
}

/// Road heights and velocities (x, ẋ) under the four corners.
type CornerInputs = ([f64; 4], [f64; 4]);

/// The inputs (x, ẋ) of the four corners at cut `c`: their left limits, which end the piece
/// before it, and their right limits, which start the next. Where `c` is not a breakpoint of
/// an input's road the two limits are one value, read once with [`Road::x_and_x_dot`]
/// (bit for bit `x` and `x_dot`), and corners reading the same road at the same road time
/// (the left and right track of one profile) share the read: an ISO 8608 road is 2,000
/// sinusoids, and reading each limit of each corner apart cost 16 sums a step instead of 2.
fn cut_inputs(roads: &FullCarRoads, c: &Cut) -> (CornerInputs, CornerInputs) {
    let mut left = ([0.0; 4], [0.0; 4]);
    let mut right = ([0.0; 4], [0.0; 4]);
    for i in 0..INPUTS {
        let road = roads.road(i);
        if let Some((l, r)) = c.at[i] {
            left.0[i] = road.x_left(l);
            left.1[i] = road.x_dot_left(l);
            (right.0[i], right.1[i]) = (road.x(r), road.x_dot(r));
            continue;
        }
        let t = c.car - roads.lag(i);
        let same = (0..i).find(|&j| {
            c.at[j].is_none()
                && std::ptr::addr_eq(roads.road(j), road)
                && (c.car - roads.lag(j)).to_bits() == t.to_bits()
        });
        let (x, x_dot) = match same {
            Some(j) => (right.0[j], right.1[j]),
            None => road.x_and_x_dot(t),
        };
        (left.0[i], left.1[i], right.0[i], right.1[i]) = (x, x_dot, x, x_dot);
    }
    (left, right)
}

/// A cut of a grid step over the four corners' inputs.
type Cut = crate::grid::Cut<INPUTS>;

/// Everything needed to resume a full-car solver bit-identically.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullCarSnapshot {
    /// Shifted state q = s − E·u.
    pub q: FullCarState,
    /// Current road heights \[m\].
    pub x: [f64; 4],
    /// Current road velocities [m/s] (outputs only).
    pub x_dot: [f64; 4],
    /// Current dampers [N·s/m].
    pub c1: [f64; 4],
    /// Simulated time \[s\].
    pub time: f64,
}

fn check_c1(c1: &[f64; 4]) -> Result<(), SolverError> {
    c1.iter().try_for_each(|c| check_damper(*c))
}

fn check_inputs(x: &[f64; 4], x_dot: &[f64; 4]) -> Result<(), SolverError> {
    x.iter()
        .zip(x_dot)
        .try_for_each(|(a, b)| check_road(*a, *b))
}

/// The full car advanced in time with the exact first-order-hold discretisation: holds the
/// shifted state, the four road inputs and the dampers. Discretisations are cached per
/// (step, dampers). A refused step (bad value, a step the exponential cannot take, a diverging
/// state) leaves the solver unchanged.
#[derive(Debug, Clone)]
pub struct FullCarSolver {
    model: FullCarModel,
    c1: [f64; 4],
    linear: FullCarLinearModel,
    b_tilde: SMatrix<f64, STATES, INPUTS>,
    q: FullCarState,
    x: SVector<f64, INPUTS>,
    x_dot: [f64; 4],
    time: f64,
    /// Keyed by the step and the four dampers' bits; a few entries (a 22-state exponential
    /// is large, and a run uses few damper combinations).
    cache: DiscretizationCache<STATES, INPUTS, [u64; 5]>,
    /// The grid step's cuts (storage reused).
    cuts: GridCuts<INPUTS>,
}

impl FullCarSolver {
    /// The car at rest in static equilibrium over a flat road at height 0, at time 0, with
    /// each corner's own damper ([`FullCarModel::nominal_c1`]: c1's one home;
    /// [`Self::set_c1`] changes them later).
    pub fn new(model: FullCarModel) -> Result<Self, SolverError> {
        let c1 = model.nominal_c1();
        check_c1(&c1)?;
        let linear = model.linear_model(&c1);
        Ok(Self {
            b_tilde: linear.shifted_input(),
            linear,
            model,
            c1,
            q: FullCarState::zeros(),
            x: SVector::zeros(),
            x_dot: [0.0; 4],
            time: 0.0,
            cache: DiscretizationCache::with_capacity(8),
            cuts: GridCuts::new(),
        })
    }

    /// The model being solved.
    pub fn model(&self) -> &FullCarModel {
        &self.model
    }

    /// Its linear dynamics with the current dampers.
    pub fn linear(&self) -> &FullCarLinearModel {
        &self.linear
    }

    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Current dampers [N·s/m].
    pub fn c1(&self) -> [f64; 4] {
        self.c1
    }

    /// Current road heights under the four tyres \[m\].
    pub fn roads(&self) -> [f64; 4] {
        self.x.into()
    }

    /// Changes the dampers from now on; the physical state is continuous.
    pub fn set_c1(&mut self, c1: [f64; 4]) -> Result<(), SolverError> {
        check_c1(&c1)?;
        if c1
            .iter()
            .zip(&self.c1)
            .all(|(a, b)| a.to_bits() == b.to_bits())
        {
            return Ok(());
        }
        let s = self.state();
        self.c1 = c1;
        self.linear = self.model.linear_model(&c1);
        self.b_tilde = self.linear.shifted_input();
        self.q = self.linear.shifted_state(&s, &self.x);
        Ok(())
    }

    /// Sets the four road inputs now. A change of height is a jump: through the tyre damping
    /// it changes the wheel velocity at once (impulse c2·Δx), as a step road does.
    pub fn set_roads(&mut self, x: [f64; 4], x_dot: [f64; 4]) -> Result<(), SolverError> {
        check_inputs(&x, &x_dot)?;
        self.x = SVector::from(x);
        self.x_dot = x_dot;
        Ok(())
    }

    /// Puts the car at rest in static equilibrium over constant road heights `x0`, keeping
    /// time and dampers (at the zero state if the car has no equilibrium).
    pub fn settle_on(&mut self, x0: [f64; 4]) -> Result<(), SolverError> {
        self.set_roads(x0, [0.0; 4])?;
        let rhs = -(self.linear.b * self.x);
        let s = solve_static(&self.linear.a, &rhs).unwrap_or_else(FullCarState::zeros);
        self.set_state(&s);
        Ok(())
    }

    /// Advances by `h` with the four road heights going linearly from the current ones to
    /// `x_end` (exact for that input at any step); `x_dot_end` is the road velocity reported
    /// afterwards.
    pub fn advance(
        &mut self,
        h: f64,
        x_end: [f64; 4],
        x_dot_end: [f64; 4],
    ) -> Result<(), SolverError> {
        check_step(h)?;
        check_inputs(&x_end, &x_dot_end)?;
        let key = [
            h.to_bits(),
            self.c1[0].to_bits(),
            self.c1[1].to_bits(),
            self.c1[2].to_bits(),
            self.c1[3].to_bits(),
        ];
        let (a, b) = (&self.linear.a, &self.b_tilde);
        let d = self
            .cache
            .get_or_insert_with(key, || ExactDiscretization::new(a, b, h))?;
        let x_end_v = SVector::from(x_end);
        let q = d.step_inputs(&self.q, &self.x, &x_end_v);
        // The quarter car's state bound, once.
        crate::solver::check_state(&q, self.time + h)?;
        self.q = q;
        self.x = x_end_v;
        self.x_dot = x_dot_end;
        self.time += h;
        Ok(())
    }

    /// Advances by `h` along `roads` from the current time (see [`Self::advance_grid`]).
    pub fn advance_on(&mut self, roads: &FullCarRoads, h: f64) -> Result<(), SolverError> {
        let t0 = self.time;
        self.advance_grid(roads, t0, t0 + h, h)
    }

    /// Advances over the grid step [`t0`, `t1`] of nominal length `h` along `roads` (a run's
    /// n-th step is t0 = n·h, t1 = (n + 1)·h: time is never accumulated). The four inputs are
    /// linear between the breakpoints of either track (at the front, and delayed at the rear),
    /// which split the step so that jumps and kinks are honoured exactly; a breakpoint within
    /// [`GridStep::SNAP`]·h of another or of a node is taken at that instant, and the road is
    /// read at its exact breakpoint time there, so that a rear jump is never moved across by
    /// rounding t − delay. An unsplit step uses `h` itself (one matrix exponential per run).
    /// Lands exactly on `t1` with the roads' right limits there. On error the solver is left
    /// as it was.
    pub fn advance_grid(
        &mut self,
        roads: &FullCarRoads,
        t0: f64,
        t1: f64,
        h: f64,
    ) -> Result<(), SolverError> {
        check_step(h)?;
        crate::solver::check_grid_step(t0, t1, h)?;
        let before = self.snapshot();
        let mut grid = std::mem::take(&mut self.cuts);
        let corners = std::array::from_fn(|i| roads.road(i));
        let lags = std::array::from_fn(|i| roads.lag(i));
        let r = self.advance_cuts(roads, grid.fill(corners, lags, t0, t1), t0, t1, h);
        self.cuts = grid;
        if r.is_err() {
            // Pieces already taken are undone: a refused step changes nothing.
            self.restore(&before)?;
        }
        r
    }

    fn advance_cuts(
        &mut self,
        roads: &FullCarRoads,
        cuts: &[Cut],
        t0: f64,
        t1: f64,
        h: f64,
    ) -> Result<(), SolverError> {
        let tol = GridStep::SNAP * h;
        // Pieces that are advanced: an unsplit step has exactly the nominal length.
        let mut last = t0;
        let pieces = cuts
            .iter()
            .filter(|c| {
                let long = c.car - last > tol;
                last = c.car;
                long
            })
            .count();
        let mut now = t0;
        for c in cuts {
            let (left, right) = cut_inputs(roads, c);
            if c.car - now > tol {
                let hh = if pieces == 1 { h } else { c.car - now };
                self.advance(hh, left.0, left.1)?;
            }
            self.set_roads(right.0, right.1)?;
            now = c.car;
        }
        self.time = t1;
        Ok(())
    }

    /// Physical state s (deviations from static equilibrium).
    pub fn state(&self) -> FullCarState {
        self.linear.physical_state(&self.q, &self.x)
    }

    /// Replaces the physical state, keeping time, roads and dampers.
    pub fn set_state(&mut self, s: &FullCarState) {
        self.q = self.linear.shifted_state(s, &self.x);
    }

    /// The outputs now.
    pub fn outputs(&self) -> FullCarOutputs {
        self.model
            .outputs(&self.c1, &self.state(), &self.x.into(), &self.x_dot)
    }

    /// Everything needed to resume from here.
    pub fn snapshot(&self) -> FullCarSnapshot {
        FullCarSnapshot {
            q: self.q,
            x: self.x.into(),
            x_dot: self.x_dot,
            c1: self.c1,
            time: self.time,
        }
    }

    /// Resumes from a snapshot taken from a solver of the same model.
    pub fn restore(&mut self, snap: &FullCarSnapshot) -> Result<(), SolverError> {
        check_c1(&snap.c1)?;
        check_inputs(&snap.x, &snap.x_dot)?;
        if !(snap.time.is_finite() && snap.q.iter().all(|v| v.is_finite())) {
            return Err(SolverError::InvalidRoad(snap.time, f64::NAN));
        }
        self.c1 = snap.c1;
        self.linear = self.model.linear_model(&snap.c1);
        self.b_tilde = self.linear.shifted_input();
        self.q = snap.q;
        self.x = SVector::from(snap.x);
        self.x_dot = snap.x_dot;
        self.time = snap.time;
        Ok(())
    }
}

/// A semi-active controller of the four dampers: (time \[s\], outputs now) → c1 per corner.
pub type FullCarController = Box<dyn FnMut(f64, &FullCarOutputs) -> [f64; 4]>;

/// How the four dampers change during a run.
///
/// Their one home is the parameters (each corner's `c1`, [`FullCarModel::nominal_c1`]); a run
/// starts with them. To run with other fixed values, set the corners' `c1`.
pub enum FullCarDamper {
    /// Each corner's own c1 for the whole run.
    Fixed,
    /// A controller called at the start of every step with the time and the outputs then.
    Callback(FullCarController),
}

impl FullCarDamper {
    /// The dampers to use from time `t`, given the outputs then and the corners' own c1. A
    /// controller's value outside the damping domain ([`check_damper`]) is an error naming the
    /// corner, the value and the time.
    pub fn value_at(
        &mut self,
        own: [f64; 4],
        t: f64,
        out: &FullCarOutputs,
    ) -> Result<[f64; 4], SolverError> {
        let c1 = match self {
            Self::Fixed => own,
            Self::Callback(f) => f(t, out),
        };
        for (corner, c) in Corner::ALL.iter().zip(c1) {
            check_damper(c).map_err(|e| ParamError::Invalid {
                field: format!("damper.{}", corner.name()),
                reason: format!("{e} (controller at t = {t} s)"),
            })?;
        }
        Ok(c1)
    }
}

/// A full-car run's samples.
#[derive(Debug, Clone, Default)]
pub struct FullCarTrajectory {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Outputs at each sample.
    pub outputs: Vec<FullCarOutputs>,
    /// Road heights under the four tyres at each sample \[m\].
    pub roads: Vec<[f64; 4]>,
    /// Dampers used over the step ending at each sample (the first: the initial setting)
    /// [N·s/m].
    pub dampers: Vec<[f64; 4]>,
}

impl FullCarTrajectory {
    /// Reserves room for `samples` more samples in every series (aborts if the memory cannot
    /// be had, as `Vec::reserve` does; see [`FullCarTrajectory::try_reserve`]).
    pub fn reserve(&mut self, samples: usize) {
        self.time.reserve(samples);
        self.outputs.reserve(samples);
        self.roads.reserve(samples);
        self.dampers.reserve(samples);
    }

    /// Reserves room for `samples` more samples in every series, or refuses with
    /// [`SolverError::OutOfMemory`] when the allocator cannot give it.
    pub fn try_reserve(&mut self, samples: usize) -> Result<(), SolverError> {
        let oom = |_| SolverError::OutOfMemory(samples);
        self.time.try_reserve(samples).map_err(oom)?;
        self.outputs.try_reserve(samples).map_err(oom)?;
        self.roads.try_reserve(samples).map_err(oom)?;
        self.dampers.try_reserve(samples).map_err(oom)
    }

    /// Heave of the centre of mass at each sample \[m\].
    pub fn heave(&self) -> Vec<f64> {
        self.outputs.iter().map(|o| o.heave).collect()
    }

    /// Pitch (nose up positive) at each sample \[rad\].
    pub fn pitch(&self) -> Vec<f64> {
        self.outputs.iter().map(|o| o.pitch).collect()
    }

    /// Roll (right side up positive) at each sample \[rad\].
    pub fn roll(&self) -> Vec<f64> {
        self.outputs.iter().map(|o| o.roll).collect()
    }

    /// The time series of output `name` (see [`OUTPUT_NAMES`]) of `corner`.
    pub fn series(&self, corner: Corner, name: &str) -> Vec<f64> {
        let k = OUTPUT_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("no output named {name}"));
        self.outputs
            .iter()
            .map(|o| o.corners[corner.index()].values()[k])
            .collect()
    }

    /// The CSV column names: `time, heave, pitch, roll`, then per corner (FL, FR, RL, RR) its
    /// prefix, `_` and each of [`OUTPUT_NAMES`] (`fl_z, fl_z_dot, …, rr_tire_force`).
    pub fn csv_header() -> Vec<String> {
        let mut h: Vec<String> = ["time", "heave", "pitch", "roll"]
            .into_iter()
            .map(String::from)
            .collect();
        for c in Corner::ALL {
            h.extend(OUTPUT_NAMES.iter().map(|n| format!("{}_{n}", c.name())));
        }
        h
    }

    /// Writes [`Self::csv_header`] then one row per sample (time to 1 ns, values in shortest
    /// round-trip exponent form).
    pub fn write_csv<W: Write>(&self, w: W) -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(w);
        writeln!(w, "{}", Self::csv_header().join(","))?;
        for (t, o) in self.time.iter().zip(&self.outputs) {
            // `+ 0.0` prints −0 as 0.
            write!(w, "{t:.9}")?;
            for v in [o.heave, o.pitch, o.roll] {
                write!(w, ",{:e}", v + 0.0)?;
            }
            for c in &o.corners {
                for v in c.values() {
                    write!(w, ",{:e}", v + 0.0)?;
                }
            }
            writeln!(w)?;
        }
        w.flush()
    }
}

/// Simulates the full car over the `left` and `right` tracks (in time at the front axle; the
/// rear wheels see them a wheelbase later at `speed` [m/s]) on the output grid of `opts`
/// (sample n at n·dt), from static equilibrium over the roads' heights at t = 0⁻ (the front
/// over `x_left(0)`, the rear over `x_left(−delay)`).
///
/// The dampers are each corner's `c1`, changed over time by `damper` if it is a controller
/// (called at the start of every step). Parameters (and the speed) are validated first
/// and refused as [`SolverError::Param`] naming the field; `opts.solver` must be
/// [`SolverKind::Exact`] (the full car has only the exact first-order-hold stepper).
pub fn simulate_full_car(
    params: &FullCarParams,
    left: &dyn Road,
    right: &dyn Road,
    speed: f64,
    opts: &RunOptions,
    mut damper: FullCarDamper,
) -> Result<FullCarTrajectory, SolverError> {
    let model = FullCarModel::new(*params)?;
    let roads = FullCarRoads::new(params, left, right, speed)?;
    if opts.solver != SolverKind::Exact {
        return Err(ParamError::Invalid {
            field: "solver".into(),
            reason: format!(
                "the full car has only the exact first-order-hold solver, got {:?}",
                opts.solver
            ),
        }
        .into());
    }
    let steps = opts.check_for(roads.left)?;
    opts.check_for(roads.right)?;
    let own = model.nominal_c1();
    let mut solver = FullCarSolver::new(model)?;
    solver.set_c1(damper.value_at(own, 0.0, &FullCarOutputs::default())?)?;
    solver.settle_on(roads.x_left(0.0))?;
    // The roads at t = 0⁺ (a step at 0 acts here, through the tyre damping).
    solver.set_roads(roads.x(0.0), roads.x_dot(0.0))?;
    let mut traj = FullCarTrajectory::default();
    traj.try_reserve(steps + 1)?;
    let record = |traj: &mut FullCarTrajectory, s: &FullCarSolver, t: f64| {
        traj.time.push(t);
        traj.outputs.push(s.outputs());
        traj.roads.push(s.roads());
        traj.dampers.push(s.c1());
    };
    record(&mut traj, &solver, 0.0);
    for k in 0..steps {
        // Exactly on the grid: time is n·dt, never a running sum.
        let t = k as f64 * opts.dt;
        let out = *traj.outputs.last().expect("recorded");
        if !matches!(damper, FullCarDamper::Fixed) {
            solver.set_c1(damper.value_at(own, t, &out)?)?;
        }
        let t1 = (k + 1) as f64 * opts.dt;
        solver.advance_grid(&roads, t, t1, opts.dt)?;
        record(&mut traj, &solver, t1);
    }
    Ok(traj)
}
