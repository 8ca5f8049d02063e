//! Analytic frequency response of a model: H(jω) of every output to the road, from the
//! state-space matrices (no simulation).

use crate::domain::Quantity;
use crate::models::QuarterCarModel;
use crate::outputs::OUTPUT_NAMES;
use crate::params::ParamError;
use crate::solver::SolverError;
use nalgebra::{Complex, DMatrix, DVector, SVector};

/// Complex gain of every output (in [`OUTPUT_NAMES`] order) to a road x = X·e^{jωt}.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    /// Frequency \[Hz\].
    pub frequency: f64,
    /// Output / road gains.
    pub gains: [Complex<f64>; 12],
}

impl FrequencyResponse {
    /// |H| of output `name`.
    ///
    /// # Panics
    /// If `name` is not one of [`crate::OUTPUT_NAMES`] (a fixed list, like an index out of range).
    pub fn magnitude(&self, name: &str) -> f64 {
        self.gain(name).norm()
    }

    /// Phase of output `name` relative to the road \[rad\].
    ///
    /// # Panics
    /// If `name` is not one of [`crate::OUTPUT_NAMES`] (a fixed list, like an index out of range).
    pub fn phase(&self, name: &str) -> f64 {
        self.gain(name).arg()
    }

    /// H of output `name`.
    ///
    /// # Panics
    /// If `name` is not one of [`crate::OUTPUT_NAMES`] (a fixed list, like an index out of range).
    pub fn gain(&self, name: &str) -> Complex<f64> {
        let i = OUTPUT_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("no output named {name}"));
        self.gains[i]
    }
}

/// H(j2πf) for every output, with the model's own damper
/// ([`QuarterCarModel::nominal_damper`]; for another, [`QuarterCarModel::with_damper`]).
/// Outputs are linear in (s, x, ẋ), so their matrices are read off the model's own output
/// function: the equations stay in one place.
///
/// The model is checked first ([`crate::solver::check_model`]). `frequency_hz` must be finite,
/// 0 (the static gain) or positive, and at most
/// [`Quantity::Frequency`]'s 10⁴ Hz (a [`ParamError`] naming `frequency` otherwise; below that
/// quantity's 10⁻⁶ Hz too, for the static limit); a
/// frequency where jωI − A is singular (an undamped mode exactly there) or whose state response
/// is not finite is [`SolverError::NonFinite`] with the frequency, never a panic or a NaN gain
/// (the passive car's outputs it has no state for, z1 and the second spring, stay NaN).
pub fn frequency_response<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    frequency_hz: f64,
) -> Result<FrequencyResponse, SolverError> {
    let hi = Quantity::Frequency.bounds().1;
    // False for NaN too.
    if !(frequency_hz >= 0.0 && frequency_hz <= hi) {
        return Err(ParamError::Invalid {
            field: "frequency".into(),
            reason: format!(
                "must be a finite number in [0, {}] Hz, got {}",
                crate::domain::short(hi),
                crate::domain::short(frequency_hz)
            ),
        }
        .into());
    }
    crate::solver::check_model(model)?;
    let damper = model.nominal_damper();
    let lin = model.linear_model(damper);
    let w = 2.0 * std::f64::consts::PI * frequency_hz;
    let jw = Complex::new(0.0, w);
    // (jωI − A) S = b + jω e
    let m = DMatrix::<Complex<f64>>::from_fn(N, N, |i, j| {
        let d = if i == j { jw } else { Complex::new(0.0, 0.0) };
        d - Complex::new(lin.a[(i, j)], 0.0)
    });
    let rhs =
        DVector::<Complex<f64>>::from_fn(N, |i, _| Complex::new(lin.b[i], 0.0) + jw * lin.e[i]);
    let s = m
        .lu()
        .solve(&rhs)
        .filter(|s| s.iter().all(|v| v.re.is_finite() && v.im.is_finite()))
        .ok_or(SolverError::NonFinite(frequency_hz))?;
    let zero = SVector::<f64, N>::zeros();
    let d_x = model.outputs(damper, &zero, 1.0, 0.0).values();
    let d_xd = model.outputs(damper, &zero, 0.0, 1.0).values();
    let mut gains = [Complex::new(0.0, 0.0); 12];
    for (j, sj) in s.iter().enumerate() {
        let mut unit = zero;
        unit[j] = 1.0;
        let col = model.outputs(damper, &unit, 0.0, 0.0).values();
        for k in 0..12 {
            gains[k] += *sj * col[k];
        }
    }
    for k in 0..12 {
        gains[k] += Complex::new(d_x[k], 0.0) + jw * d_xd[k];
    }
    Ok(FrequencyResponse {
        frequency: frequency_hz,
        gains,
    })
}

/// Eigenvalues of the model's A matrix with its own damper [rad/s]. The model is checked
/// first ([`crate::solver::check_model`]); an iteration that does not converge (never seen
/// in the domain) is a [`ParamError`] naming `model`, never a hang.
pub fn eigenvalues<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
) -> Result<Vec<Complex<f64>>, SolverError> {
    crate::solver::check_model(model)?;
    let lin = model.linear_model(model.nominal_damper());
    crate::state_space::eigenvalues_of(&lin.a).ok_or_else(|| {
        ParamError::Invalid {
            field: "model".into(),
            reason: "its eigenvalues did not converge".into(),
        }
        .into()
    })
}
