//! Tyre forces in the road plane: Pacejka's Magic Formula for pure slip, limited by a friction
//! ellipse under combined slip, with first-order slip relaxation and the wheel's spin.
//!
//! **Pure slip** (Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., 2012, §4.3, the "Magic
//! Formula" without shifts): a force per unit normal load
//!
//! ```text
//! μ(x) = D·sin(C·atan(B·x − E·(B·x − atan(B·x))))
//! ```
//!
//! of the longitudinal slip ratio κ = (ω·R − V_x)/|V_x| (driving positive) and of the lateral slip
//! tan α = −V_y/|V_x| (positive pushes the wheel towards +lateral, against its sliding). The
//! default coefficients are the "dry tarmac" set B = 10, C = 1.9, D = 1, E = 0.97 tabulated in
//! MathWorks' Simscape Driveline documentation of the *Tire-Road Interaction (Magic Formula)*
//! block (after Pacejka), used here for both directions: slip stiffness B·C·D = 19 per unit slip
//! (per radian) and per newton of load, the peak μ = 1 at κ = 0.180, μ = 0.915 at κ = −1 (locked).
//!
//! **Combined slip** (friction ellipse): the pure-slip forces F_x0 = F_z·μ_x(κ),
//! F_y0 = F_z·μ_y(α) are scaled down together by r = √((F_x0/(D_x·F_z))² + (F_y0/(D_y·F_z))²)
//! where r > 1, so the force stays inside the ellipse of semi-axes D_x·F_z and D_y·F_z. This
//! is the simplest combined-slip limit; it keeps more side force at moderate braking than
//! Pacejka's combined-slip formulas would.
//!
//! **Relaxation** (Pacejka 2012, §7.2, the first-order model): the slips that make the force lag
//! the wheel's motion over relaxation lengths σ_κ and σ_α,
//!
//! ```text
//! σ_κ·dκ/dt + |V_x|·κ = ω·R − V_x,     σ_α·dα/dt + |V_x|·α = −V_y,
//! ```
//!
//! which also removes the 1/|V_x| of the steady slips at standstill (there the slips integrate
//! the sliding displacement: a parked car holds on its brakes). The spin obeys
//! `I_w·dω/dt = T_drive + T_brake − R·F_x`. Over a step the wheel's centre velocity is held
//! and κ, α, ω are advanced by backward Euler, κ and ω together with F_x linearised in κ
//! (the spin of a 1 kg·m² wheel on a 19·F_z slip stiffness is far too stiff for an explicit
//! step at 1/60 s); the brake is a friction torque that locks the wheel when it can hold it.

use crate::PluginError;
use suspension::domain::short;

/// Pacejka's Magic Formula μ(x) = D·sin(C·atan(B·x − E·(B·x − atan(B·x)))) (no shifts).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagicFormula {
    /// Stiffness factor B.
    pub b: f64,
    /// Shape factor C.
    pub c: f64,
    /// Peak factor D: the peak friction coefficient.
    pub d: f64,
    /// Curvature factor E.
    pub e: f64,
}

impl MagicFormula {
    /// The "dry tarmac" set B = 10, C = 1.9, D = 1, E = 0.97 (see the module docs).
    pub const DRY_TARMAC: Self = Self {
        b: 10.0,
        c: 1.9,
        d: 1.0,
        e: 0.97,
    };
    /// The "wet tarmac" set B = 12, C = 2.3, D = 0.82, E = 1 of the same table.
    pub const WET_TARMAC: Self = Self {
        b: 12.0,
        c: 2.3,
        d: 0.82,
        e: 1.0,
    };

    /// The force per unit normal load at slip `x`.
    pub fn eval(&self, x: f64) -> f64 {
        self.at(x).eval()
    }

    /// dμ/dx at slip `x`.
    pub fn slope(&self, x: f64) -> f64 {
        self.at(x).slope()
    }

    /// The formula's two arctangents at slip `x`, shared by μ and dμ/dx there.
    fn at(&self, x: f64) -> MagicPoint<'_> {
        let bx = self.b * x;
        let phi = bx - self.e * (bx - bx.atan());
        MagicPoint {
            f: self,
            bx,
            phi,
            angle: self.c * phi.atan(),
        }
    }
}

/// [`MagicFormula`] at one slip: B·x, φ = B·x − E·(B·x − atan(B·x)) and C·atan(φ).
struct MagicPoint<'a> {
    f: &'a MagicFormula,
    bx: f64,
    phi: f64,
    angle: f64,
}

impl MagicPoint<'_> {
    /// μ = D·sin(C·atan(φ)).
    fn eval(&self) -> f64 {
        self.f.d * self.angle.sin()
    }

    /// dμ/dx = D·cos(C·atan(φ))·C·(dφ/dx)/(1 + φ²).
    fn slope(&self) -> f64 {
        let (f, bx, phi) = (self.f, self.bx, self.phi);
        // dφ/dx = B·(1 − E + E/(1 + (Bx)²))
        let dphi = f.b * (1.0 - f.e + f.e / (1.0 + bx * bx));
        f.d * self.angle.cos() * f.c * dphi / (1.0 + phi * phi)
    }
}

impl MagicFormula {
    /// Checks that the factors are finite, B, C and D positive.
    pub fn validate(&self, field: &'static str) -> Result<(), PluginError> {
        let ok = [self.b, self.c, self.d, self.e]
            .iter()
            .all(|v| v.is_finite())
            && self.b > 0.0
            && self.c > 0.0
            && self.d > 0.0;
        if ok {
            Ok(())
        } else {
            Err(PluginError::InvalidParameter {
                field,
                reason: format!("B, C, D must be positive and E finite, got {self:?}"),
            })
        }
    }
}

/// A tyre's behaviour in the road plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripParams {
    /// μ_x(κ), longitudinal.
    pub longitudinal: MagicFormula,
    /// μ_y(tan α), lateral.
    pub lateral: MagicFormula,
    /// Longitudinal relaxation length σ_κ \[m\].
    pub longitudinal_relaxation: f64,
    /// Lateral relaxation length σ_α \[m\].
    pub lateral_relaxation: f64,
}

impl Default for GripParams {
    /// Dry tarmac both ways; relaxation lengths 0.1 m and 0.3 m (of the order Pacejka gives for
    /// a passenger-car tyre: about half the contact length to a wheel radius).
    fn default() -> Self {
        Self {
            longitudinal: MagicFormula::DRY_TARMAC,
            lateral: MagicFormula::DRY_TARMAC,
            longitudinal_relaxation: 0.1,
            lateral_relaxation: 0.3,
        }
    }
}

impl GripParams {
    /// Checks the formulas and that the relaxation lengths are positive and finite.
    pub fn validate(&self) -> Result<(), PluginError> {
        self.longitudinal.validate("longitudinal magic formula")?;
        self.lateral.validate("lateral magic formula")?;
        for (field, v) in [
            ("longitudinal relaxation", self.longitudinal_relaxation),
            ("lateral relaxation", self.lateral_relaxation),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(PluginError::InvalidParameter {
                    field,
                    reason: format!("must be positive and finite, got {}", short(v)),
                });
            }
        }
        Ok(())
    }

    /// The road-plane force [F_x, F_y] at slips κ and tan α under normal load `fz` ≥ 0: pure
    /// slip from the Magic Formulas, scaled into the friction ellipse (module docs).
    pub fn force(&self, kappa: f64, alpha: f64, fz: f64) -> [f64; 2] {
        self.combine(self.longitudinal.eval(kappa), self.lateral.eval(alpha), fz)
    }

    /// [`GripParams::force`] from the pure-slip μ_x and μ_y (the friction ellipse).
    fn combine(&self, mx: f64, my: f64, fz: f64) -> [f64; 2] {
        let fz = fz.max(0.0);
        let r = ((mx / self.longitudinal.d).powi(2) + (my / self.lateral.d).powi(2)).sqrt();
        let scale = if r > 1.0 { 1.0 / r } else { 1.0 };
        [fz * mx * scale, fz * my * scale]
    }
}

/// The wheel's spin and relaxed slips.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlipState {
    /// Spin ω \[rad/s\] (forward rolling positive).
    pub omega: f64,
    /// Relaxed slip ratio κ.
    pub kappa: f64,
    /// Relaxed lateral slip tan α.
    pub alpha: f64,
}

/// What drives one wheel over a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelInputs {
    /// Wheel centre velocity along the wheel's heading in the road plane [m/s].
    pub v_x: f64,
    /// Wheel centre velocity along the wheel's lateral axis [m/s].
    pub v_y: f64,
    /// Normal load \[N\].
    pub fz: f64,
    /// Rolling radius R \[m\].
    pub radius: f64,
    /// Spin inertia I_w [kg·m²].
    pub inertia: f64,
    /// Drive torque on the spin [N·m].
    pub drive_torque: f64,
    /// Brake torque capacity ≥ 0 [N·m].
    pub brake_torque: f64,
}

impl SlipState {
    /// Advances the state over a step `h` (module docs) and returns the new state with the
    /// road-plane force [F_x, F_y] it gives.
    pub fn advance(&self, grip: &GripParams, w: &WheelInputs, h: f64) -> (SlipState, [f64; 2]) {
        let vx_abs = w.v_x.abs();
        let (sk, sa) = (grip.longitudinal_relaxation, grip.lateral_relaxation);
        let alpha = (self.alpha * sa / h - w.v_y) / (sa / h + vx_abs);
        // Backward Euler in (κ, ω) with F_x ≈ F0 + G·(κ' − κ):
        //   a·κ' = κ·σ_κ/h + ω'·R − V_x,                a = σ_κ/h + |V_x|
        //   ω' = ω + (h/I)·(T − R·(F0 + G·(κ' − κ)))
        let a = sk / h + vx_abs;
        let fz = w.fz.max(0.0);
        // μ_y(α) is the same for every force of the step, μ_x(κ) and its slope share their
        // arctangents: each evaluated once.
        let my = grip.lateral.eval(alpha);
        let start = grip.longitudinal.at(self.kappa);
        let f0 = grip.combine(start.eval(), my, fz)[0];
        // The post-peak slope is negative; the implicit solve uses no less than 0 (the force is
        // then evaluated at the new slip anyway).
        let g = (fz * start.slope()).max(0.0);
        let (r, i) = (w.radius, w.inertia);
        let solve = |torque: f64| -> f64 {
            let rhs = self.omega + h / i * (torque - r * f0 + r * g * self.kappa)
                - h * r * g / (i * a) * (self.kappa * sk / h - w.v_x);
            rhs / (1.0 + h * r * r * g / (i * a))
        };
        let kappa_of = |omega: f64| (self.kappa * sk / h + omega * r - w.v_x) / a;
        let tb = w.brake_torque.max(0.0);
        let mut omega = solve(w.drive_torque - tb * self.omega.signum());
        if tb > 0.0 && (self.omega == 0.0 || omega.signum() != self.omega.signum()) {
            // The brake would reverse the spin: locked if it can hold the wheel at ω' = 0.
            let kappa = kappa_of(0.0);
            let fx = grip.combine(grip.longitudinal.eval(kappa), my, fz)[0];
            let needed = -i * self.omega / h - w.drive_torque + r * fx;
            omega = if needed.abs() <= tb {
                0.0
            } else {
                solve(w.drive_torque + tb * needed.signum())
            };
        }
        let kappa = kappa_of(omega);
        let state = SlipState {
            omega,
            kappa,
            alpha,
        };
        (state, grip.combine(grip.longitudinal.eval(kappa), my, fz))
    }
}
