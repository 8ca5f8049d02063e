//! Exact discretisation of a linear system with a first-order hold on its input.
//!
//! For q̇ = A·q + B·u (N states, M inputs) with u linear over a step of length h
//! (u(t_k + τ) = u_a + (u_b − u_a)·τ/h), the exact solution is
//! q_{k+1} = Φ·q_k + Γ0·u_a + Γ1·(u_b − u_a), with Φ = e^{Ah}, Γ0 = ∫₀ʰ e^{A(h−τ)} dτ·B and
//! Γ1 = ∫₀ʰ e^{A(h−τ)}·τ/h dτ·B. All three come out of one matrix exponential of the augmented
//! matrix [[A h, B h, 0], [0, 0, I], [0, 0, 0]] (nalgebra's Padé scaling-and-squaring `exp`). The result is exact for piecewise-linear inputs at any step,
//! however stiff A is.

use crate::domain::MAX_EXPONENT_NORM;
use crate::solver::SolverError;
use nalgebra::{DMatrix, SMatrix, SVector};

/// Refuses an augmented matrix the exponential cannot take: a non-finite entry or a 1-norm
/// beyond [`MAX_EXPONENT_NORM`] (nalgebra's `exp` does not return there).
fn check_exponent(aug: &DMatrix<f64>, h: f64) -> Result<(), SolverError> {
    if !(h.is_finite() && h > 0.0) {
        return Err(SolverError::InvalidStep(h));
    }
    let norm = aug
        .column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if norm.is_finite() && norm <= MAX_EXPONENT_NORM {
        Ok(())
    } else {
        Err(SolverError::TooStiff { h, norm })
    }
}

/// Φ, Γ0, Γ1 of one step size for one system with `N` states and `M` inputs (default 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactDiscretization<const N: usize, const M: usize = 1> {
    /// Step size h \[s\].
    pub h: f64,
    /// State transition e^{Ah}.
    pub phi: SMatrix<f64, N, N>,
    /// Response to constant inputs over the step.
    pub gamma0: SMatrix<f64, N, M>,
    /// Response to input ramps from 0 to 1 over the step.
    pub gamma1: SMatrix<f64, N, M>,
}

impl<const N: usize, const M: usize> ExactDiscretization<N, M> {
    /// Discretises q̇ = A·q + B·u over a step `h`; refuses a step that is not positive and
    /// finite, and a system the exponential cannot take (‖[A B]·h‖₁ > [`MAX_EXPONENT_NORM`] or
    /// not finite).
    pub fn new(
        a: &SMatrix<f64, N, N>,
        b: &SMatrix<f64, N, M>,
        h: f64,
    ) -> Result<Self, SolverError> {
        let size = N + 2 * M;
        let mut aug = DMatrix::<f64>::zeros(size, size);
        for i in 0..N {
            for j in 0..N {
                aug[(i, j)] = a[(i, j)] * h;
            }
            for j in 0..M {
                aug[(i, N + j)] = b[(i, j)] * h;
            }
        }
        for j in 0..M {
            aug[(N + j, N + M + j)] = 1.0;
        }
        check_exponent(&aug, h)?;
        let ex = aug.exp();
        Ok(Self {
            h,
            phi: SMatrix::<f64, N, N>::from_fn(|i, j| ex[(i, j)]),
            gamma0: SMatrix::<f64, N, M>::from_fn(|i, j| ex[(i, N + j)]),
            gamma1: SMatrix::<f64, N, M>::from_fn(|i, j| ex[(i, N + M + j)]),
        })
    }

    /// One exact step: the inputs go linearly from `u_a` to `u_b` over the step.
    #[inline]
    pub fn step_inputs(
        &self,
        q: &SVector<f64, N>,
        u_a: &SVector<f64, M>,
        u_b: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.phi * q + self.gamma0 * u_a + self.gamma1 * (u_b - u_a)
    }
}

impl<const N: usize> ExactDiscretization<N, 1> {
    /// One exact step of a single-input system: the input goes linearly from `u_a` to `u_b`.
    /// Always inlined: a run's plain-step loop compiled for AVX2 inlines it and so computes it
    /// with AVX2 (a call would run it with the instruction set it was compiled for).
    #[inline(always)]
    pub fn step(&self, q: &SVector<f64, N>, u_a: f64, u_b: f64) -> SVector<f64, N> {
        self.phi * q + self.gamma0.column(0) * u_a + self.gamma1.column(0) * (u_b - u_a)
    }
}

/// Discretisations keyed by (step size, damper coefficient) — or any other key `K` that names a
/// system and a step, such as the full car's step and four dampers — so that a run with a fixed
/// step and a handful of damper settings computes each matrix exponential once. The last entry
/// used is checked first (a fixed-step run hits it every step, without hashing); others are
/// found by a linear search; when full, the least recently used entry is replaced.
#[derive(Debug, Clone)]
pub struct DiscretizationCache<const N: usize, const M: usize = 1, K = (u64, u64)> {
    /// (key, last use, discretisation).
    entries: Vec<(K, u64, ExactDiscretization<N, M>)>,
    last: usize,
    clock: u64,
    capacity: usize,
}

impl<const N: usize, const M: usize, K> Default for DiscretizationCache<N, M, K> {
    fn default() -> Self {
        Self::with_capacity(Self::CAPACITY)
    }
}

impl<const N: usize, const M: usize, K> DiscretizationCache<N, M, K> {
    /// Most entries kept by [`Self::new`]; a continuously varying damper would otherwise grow
    /// the cache without end.
    pub const CAPACITY: usize = 256;

    /// An empty cache of [`Self::CAPACITY`] entries.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty cache of at most `capacity` (≥ 1) entries.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            entries: Vec::new(),
            last: 0,
            clock: 0,
            capacity: capacity.max(1),
        }
    }

    /// Number of cached discretisations.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

impl<const N: usize, const M: usize, K: PartialEq + Copy> DiscretizationCache<N, M, K> {
    /// The discretisation cached under `key`, made by `make` on first use (its error
    /// otherwise; nothing is cached then).
    #[inline]
    pub fn get_or_insert_with(
        &mut self,
        key: K,
        make: impl FnOnce() -> Result<ExactDiscretization<N, M>, SolverError>,
    ) -> Result<&ExactDiscretization<N, M>, SolverError> {
        // The hot path (the last entry again) inline and without a write: the entry in use
        // keeps the stamp it got when it was taken (`switch_to`); nothing else is used until
        // it is left, so the stamps still order the entries by their last use.
        let hit = matches!(self.entries.get(self.last), Some(e) if e.0 == key);
        if !hit {
            self.last = self.switch_to(key, make)?;
        }
        Ok(&self.entries[self.last].2)
    }

    /// Takes the entry under `key`, found or made by [`Self::find_or_make`], in place of the
    /// one in use, and stamps it with the next clock value; its index.
    #[cold]
    #[inline(never)]
    fn switch_to(
        &mut self,
        key: K,
        make: impl FnOnce() -> Result<ExactDiscretization<N, M>, SolverError>,
    ) -> Result<usize, SolverError> {
        let i = self.find_or_make(key, make)?;
        self.clock += 1;
        self.entries[i].1 = self.clock;
        Ok(i)
    }

    /// The entry under `key`, made and inserted (evicting the least recently used when full)
    /// if there is none.
    fn find_or_make(
        &mut self,
        key: K,
        make: impl FnOnce() -> Result<ExactDiscretization<N, M>, SolverError>,
    ) -> Result<usize, SolverError> {
        if let Some(i) = self.entries.iter().position(|e| e.0 == key) {
            return Ok(i);
        }
        let d = make()?;
        if self.entries.len() < self.capacity {
            self.entries.push((key, 0, d));
            Ok(self.entries.len() - 1)
        } else {
            let (lru, _) = self
                .entries
                .iter()
                .enumerate()
                .min_by_key(|(_, e)| e.1)
                .expect("a full cache has entries");
            self.entries[lru] = (key, 0, d);
            Ok(lru)
        }
    }
}

impl<const N: usize, const M: usize> DiscretizationCache<N, M> {
    /// The discretisation for step `h` of the system with damper `damper`, computed on first use
    /// (the error of [`ExactDiscretization::new`] otherwise; nothing is cached then).
    #[inline]
    pub fn get_or_insert(
        &mut self,
        h: f64,
        damper: f64,
        a: &SMatrix<f64, N, N>,
        b: &SMatrix<f64, N, M>,
    ) -> Result<&ExactDiscretization<N, M>, SolverError> {
        self.get_or_insert_with((h.to_bits(), damper.to_bits()), || {
            ExactDiscretization::new(a, b, h)
        })
    }
}

/// Exact discretisation with a cubic (Hermite) hold on a single input: the input over the step
/// is u(s) = c0 + c1·s + c2·s² + c3·s³ with s = τ/h, so q_{k+1} = Φ·q_k + Σ Γk·ck.
///
/// With the Hermite coefficients of (u_a, u̇_a, u_b, u̇_b) it is exact for cubic inputs and
/// O(h⁴) for smooth ones (where the first-order hold is O(h²)); for a linear input it equals the
/// first-order hold. The Γk come from one exponential of [[hA, hb, 0, 0, 0], [0, 0, 1, 0, 0],
/// [0, 0, 0, 2, 0], [0, 0, 0, 0, 3], [0, 0, 0, 0, 0]]: the chain μ0' = μ1, μ1' = 2μ2, μ2' = 3μ3
/// generates μ0(s) = u(s) from μ(0) = (c0, c1, c2, c3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicDiscretization<const N: usize> {
    /// Step size h \[s\].
    pub h: f64,
    /// State transition e^{Ah}.
    pub phi: SMatrix<f64, N, N>,
    /// Responses to the monomials 1, s, s², s³ of the input over the step.
    pub gamma: [SVector<f64, N>; 4],
}

impl<const N: usize> CubicDiscretization<N> {
    /// Discretises q̇ = A·q + b·u over a step `h`; refuses what [`ExactDiscretization::new`]
    /// refuses.
    pub fn new(a: &SMatrix<f64, N, N>, b: &SVector<f64, N>, h: f64) -> Result<Self, SolverError> {
        let size = N + 4;
        let mut aug = DMatrix::<f64>::zeros(size, size);
        for i in 0..N {
            for j in 0..N {
                aug[(i, j)] = a[(i, j)] * h;
            }
            aug[(i, N)] = b[i] * h;
        }
        for k in 1..4 {
            aug[(N + k - 1, N + k)] = k as f64;
        }
        check_exponent(&aug, h)?;
        let ex = aug.exp();
        Ok(Self {
            h,
            phi: SMatrix::<f64, N, N>::from_fn(|i, j| ex[(i, j)]),
            gamma: std::array::from_fn(|k| SVector::<f64, N>::from_fn(|i, _| ex[(i, N + k)])),
        })
    }

    /// One step with the cubic Hermite input through (u_a, u̇_a) at the start and (u_b, u̇_b)
    /// at the end.
    #[inline]
    pub fn step_hermite(
        &self,
        q: &SVector<f64, N>,
        (u_a, du_a): (f64, f64),
        (u_b, du_b): (f64, f64),
    ) -> SVector<f64, N> {
        let (ma, mb) = (self.h * du_a, self.h * du_b);
        let c = [
            u_a,
            ma,
            3.0 * (u_b - u_a) - 2.0 * ma - mb,
            2.0 * (u_a - u_b) + ma + mb,
        ];
        self.phi * q
            + self.gamma[0] * c[0]
            + self.gamma[1] * c[1]
            + self.gamma[2] * c[2]
            + self.gamma[3] * c[3]
    }
}
