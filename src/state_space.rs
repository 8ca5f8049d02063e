//! Linear state-space form shared by the quarter-car models and the solvers.
//!
//! A model is ṡ = A·s + b·x + e·ẋ, with s the state (deviation from static equilibrium), x the
//! road displacement and ẋ its velocity. The ẋ term (tyre damping) turns a road step into an
//! impulse; the solvers therefore integrate the *shifted* state q = s − e·x, for which
//! q̇ = A·q + (A·e + b)·x has no ẋ term. A jump in x then changes s = q + e·x instantly (the
//! exact impulse response) while q stays continuous.

use nalgebra::{Complex, DMatrix, SMatrix, SVector};

/// Most iterations the eigenvalue (Schur) iteration of [`eigenvalues_of`] may take: a 6 × 6
/// or 14 × 14 system converges in a few dozen; nalgebra's unbounded iteration never returns on
/// some inputs (a NaN entry, measured: it spins forever).
pub const MAX_EIGENVALUE_ITERATIONS: usize = 10_000;

/// The eigenvalues of `a`; `None` if an entry is not finite or the iteration does not converge
/// within [`MAX_EIGENVALUE_ITERATIONS`] (never a hang).
pub fn eigenvalues_of<const N: usize>(a: &SMatrix<f64, N, N>) -> Option<Vec<Complex<f64>>> {
    if !a.iter().all(|v| v.is_finite()) {
        return None;
    }
    let dm = DMatrix::from_fn(N, N, |i, j| a[(i, j)]);
    let schur = nalgebra::linalg::Schur::try_new(dm, f64::EPSILON, MAX_EIGENVALUE_ITERATIONS)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

/// ṡ = A·s + b·x + e·ẋ: the linear dynamics of a model with one road input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearModel<const N: usize> {
    /// System matrix A.
    pub a: SMatrix<f64, N, N>,
    /// Input vector for the road displacement x.
    pub b: SVector<f64, N>,
    /// Input vector for the road velocity ẋ.
    pub e: SVector<f64, N>,
}

impl<const N: usize> LinearModel<N> {
    /// Input vector of the shifted system q̇ = A·q + (A·e + b)·x.
    pub fn shifted_input(&self) -> SVector<f64, N> {
        self.a * self.e + self.b
    }

    /// The physical state s = q + e·x from the shifted state q.
    #[inline]
    pub fn physical_state(&self, q: &SVector<f64, N>, x: f64) -> SVector<f64, N> {
        q + self.e * x
    }

    /// The shifted state q = s − e·x from the physical state s.
    #[inline]
    pub fn shifted_state(&self, s: &SVector<f64, N>, x: f64) -> SVector<f64, N> {
        s - self.e * x
    }

    /// ṡ for the physical state.
    pub fn derivative(&self, s: &SVector<f64, N>, x: f64, x_dot: f64) -> SVector<f64, N> {
        self.a * s + self.b * x + self.e * x_dot
    }
}
