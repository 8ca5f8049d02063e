//! ISO 2631-1 frequency weighting Wk (vertical whole-body vibration), as a continuous filter
//! applied exactly (matrix-exponential discretisation, first-order hold on the signal).
//!
//! Wk = Hh·Hl·Ht·Hs: band limits f1 = 0.4 Hz and f2 = 100 Hz (Q = 1/√2), acceleration–velocity
//! transition f3 = f4 = 12.5 Hz with Q4 = 0.63, upward step f5 = 2.37 Hz, Q5 = 0.91,
//! f6 = 3.35 Hz, Q6 = 0.91.

use crate::discretization::ExactDiscretization;
use crate::solver::SolverError;
use nalgebra::{Complex, SMatrix, SVector};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// H(s) = (n2·s² + n1·s + n0) / (s² + a1·s + a0).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    n2: f64,
    n1: f64,
    n0: f64,
    a1: f64,
    a0: f64,
}

impl Biquad {
    fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        (s * s * self.n2 + s * self.n1 + self.n0) / (s * s + s * self.a1 + self.a0)
    }
}

fn w(f: f64) -> f64 {
    2.0 * PI * f
}

/// The four sections of Wk.
fn wk_sections() -> [Biquad; 4] {
    let (w1, w2, w3, w4, w5, w6) = (w(0.4), w(100.0), w(12.5), w(12.5), w(2.37), w(3.35));
    let (q1, q4, q5, q6) = (FRAC_1_SQRT_2, 0.63, 0.91, 0.91);
    [
        // high-pass band limit
        Biquad {
            n2: 1.0,
            n1: 0.0,
            n0: 0.0,
            a1: w1 / q1,
            a0: w1 * w1,
        },
        // low-pass band limit
        Biquad {
            n2: 0.0,
            n1: 0.0,
            n0: w2 * w2,
            a1: w2 / q1,
            a0: w2 * w2,
        },
        // a–v transition: (1 + s/ω3) / (1 + s/(Q4ω4) + s²/ω4²)
        Biquad {
            n2: 0.0,
            n1: w4 * w4 / w3,
            n0: w4 * w4,
            a1: w4 / q4,
            a0: w4 * w4,
        },
        // upward step: (1 + s/(Q5ω5) + s²/ω5²)/(1 + s/(Q6ω6) + s²/ω6²)·(ω5/ω6)², which is
        // the ratio of the two monic polynomials (gain (ω5/ω6)² ≈ 0.5 at DC, 1 at high f).
        Biquad {
            n2: 1.0,
            n1: w5 / q5,
            n0: w5 * w5,
            a1: w6 / q6,
            a0: w6 * w6,
        },
    ]
}

/// |Wk(j2πf)|, the weighting's gain at `f` Hz.
pub fn wk_gain(f: f64) -> f64 {
    let s = Complex::new(0.0, w(f));
    wk_sections()
        .iter()
        .fold(Complex::new(1.0, 0.0), |acc, b| acc * b.eval(s))
        .norm()
}

/// Wk as one 8-state system (the four sections in series): ξ̇ = Aξ + b·u, y = c·ξ + d·u.
fn wk_state_space() -> (SMatrix<f64, 8, 8>, SVector<f64, 8>, SVector<f64, 8>, f64) {
    let mut a = SMatrix::<f64, 8, 8>::zeros();
    let mut b = SVector::<f64, 8>::zeros();
    // c_prev/d_prev: output map of the chain built so far (its output feeds the next section).
    let mut c_prev = SVector::<f64, 8>::zeros();
    let mut d_prev = 1.0;
    for (k, s) in wk_sections().iter().enumerate() {
        let (i, j) = (2 * k, 2 * k + 1);
        // Controllable canonical form of the section: ξi' = ξj, ξj' = −a0ξi − a1ξj + u_k.
        a[(i, j)] = 1.0;
        a[(j, i)] = -s.a0;
        a[(j, j)] = -s.a1;
        // u_k = c_prev·ξ + d_prev·u
        for m in 0..8 {
            a[(j, m)] += c_prev[m];
        }
        b[j] += d_prev;
        // y_k = (n0 − n2 a0) ξi + (n1 − n2 a1) ξj + n2 u_k
        let mut c = c_prev * s.n2;
        c[i] += s.n0 - s.n2 * s.a0;
        c[j] += s.n1 - s.n2 * s.a1;
        c_prev = c;
        d_prev *= s.n2;
    }
    (a, b, c_prev, d_prev)
}

/// Applies Wk to `signal` sampled every `dt` seconds, starting from rest; refuses a `dt` the
/// exact discretisation refuses.
pub fn wk_filter(signal: &[f64], dt: f64) -> Result<Vec<f64>, SolverError> {
    let (a, b, c, d) = wk_state_space();
    let disc = ExactDiscretization::new(&a, &b, dt)?;
    let mut xi = SVector::<f64, 8>::zeros();
    let mut out = Vec::with_capacity(signal.len());
    for (k, u) in signal.iter().enumerate() {
        out.push(c.dot(&xi) + d * u);
        if let Some(next) = signal.get(k + 1) {
            xi = disc.step(&xi, *u, *next);
        }
    }
    Ok(out)
}
