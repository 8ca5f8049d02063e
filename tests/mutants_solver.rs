//! Mutation-testing kills for `src/batch.rs`, `src/discretization.rs` and `src/solver.rs`
//! (see `docs/mutants-solver.md`): each test compares against a reference typed again from the
//! equations (closed forms of a scalar or diagonal system), never against the code it checks.

use nalgebra::{SMatrix, SVector};
use suspension::batch::LaneKernel;
use suspension::discretization::CubicDiscretization;
use suspension::domain::MAX_EXPONENT_NORM;
use suspension::{DiscretizationCache, ExactDiscretization, SolverError};
#[path = "common/unchecked.rs"]
mod unchecked;
use unchecked::Unchecked;

fn close(got: f64, want: f64, tol: f64, what: &str) {
    let err = (got - want).abs() / want.abs().max(1e-300);
    assert!(
        err <= tol,
        "{what}: {got} vs {want} (relative {err:e} > {tol:e})"
    );
}

/// Φ, Γ0, Γ1 of q̇ = a·q + b·u (scalar) with a first-order hold, typed again:
/// e^{ah}, b(e^{ah} − 1)/a, b(e^{ah} − 1 − ah)/(a²h).
fn foh(a: f64, b: f64, h: f64) -> (f64, f64, f64) {
    let e = (a * h).exp();
    (e, b * (e - 1.0) / a, b * (e - 1.0 - a * h) / (a * a * h))
}

#[test]
fn first_order_hold_of_a_diagonal_two_input_system_is_its_closed_form() {
    let h = 0.02;
    let a = [-40.0, 15.0];
    let b = SMatrix::<f64, 2, 2>::new(3.0, -1.5, 0.7, 2.5);
    let am = SMatrix::<f64, 2, 2>::new(a[0], 0.0, 0.0, a[1]);
    let d = ExactDiscretization::<2, 2>::new(&am, &b, h).expect("discretisation");
    assert_eq!(d.h, h);
    let q = SVector::<f64, 2>::new(0.3, -0.8);
    let ua = SVector::<f64, 2>::new(0.05, -0.02);
    let ub = SVector::<f64, 2>::new(-0.07, 0.11);
    let got = d.step_inputs(&q, &ua, &ub);
    for i in 0..2 {
        let mut want = (a[i] * h).exp() * q[i];
        for j in 0..2 {
            let (_, g0, g1) = foh(a[i], b[(i, j)], h);
            want += g0 * ua[j] + g1 * (ub[j] - ua[j]);
        }
        // Measured: ≤ 2.2e-15.
        close(got[i], want, 1e-12, &format!("step_inputs row {i}"));
    }
    // The single-input step of the same form, on the first input column.
    let b1 = SMatrix::<f64, 2, 1>::new(3.0, 0.7);
    let d1 = ExactDiscretization::<2>::new(&am, &b1, h).expect("discretisation");
    let got = d1.step(&q, 0.05, -0.07);
    for i in 0..2 {
        let (phi, g0, g1) = foh(a[i], b1[i], h);
        let want = phi * q[i] + g0 * 0.05 + g1 * (-0.07 - 0.05);
        // Measured: ≤ 2.2e-15.
        close(got[i], want, 1e-12, &format!("step row {i}"));
    }
}

#[test]
fn exponent_check_refuses_bad_steps_and_norms_beyond_the_limit() {
    let a = SMatrix::<f64, 1, 1>::new(-1.0);
    let b = SMatrix::<f64, 1, 1>::new(1.0);
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        match ExactDiscretization::new(&a, &b, h) {
            Err(SolverError::InvalidStep(g)) => assert_eq!(g.to_bits(), h.to_bits()),
            r => panic!("h = {h}: {r:?}"),
        }
        assert!(matches!(
            CubicDiscretization::new(&a, &SVector::<f64, 1>::new(1.0), h),
            Err(SolverError::InvalidStep(_))
        ));
    }
    assert!(ExactDiscretization::new(&a, &b, 1e-3).is_ok());
    // ‖aug‖₁ = max column sum of |[A h, B h, 0; 0, 0, 1; 0, 0, 0]|: |a|h exactly at the limit is
    // taken, a hair above and twice it are refused with that norm.
    let h = 1.0;
    let at = SMatrix::<f64, 1, 1>::new(-MAX_EXPONENT_NORM);
    let d = ExactDiscretization::new(&at, &b, h).expect("at the limit");
    assert_eq!(d.phi[(0, 0)], 0.0);
    for over in [MAX_EXPONENT_NORM * (1.0 + 1e-12), 2.0 * MAX_EXPONENT_NORM] {
        let a = SMatrix::<f64, 1, 1>::new(-over);
        match ExactDiscretization::new(&a, &b, h) {
            Err(SolverError::TooStiff { h: g, norm }) => {
                assert_eq!(g, h);
                assert_eq!(norm, over);
            }
            r => panic!("|a| = {over}: {r:?}"),
        }
    }
    // An infinite entry: the norm is infinite, refused.
    let inf = SMatrix::<f64, 1, 1>::new(f64::INFINITY);
    assert!(matches!(
        ExactDiscretization::new(&inf, &b, h),
        Err(SolverError::TooStiff { .. })
    ));
}

/// A distinct discretisation per key (its h tells which one was returned).
fn disc(h: f64) -> Result<ExactDiscretization<1>, SolverError> {
    ExactDiscretization::new(
        &SMatrix::<f64, 1, 1>::new(-2.0),
        &SMatrix::<f64, 1, 1>::new(1.0),
        h,
    )
}

#[test]
fn cache_returns_the_entry_of_its_key_and_evicts_the_least_recently_used() {
    let mut c: DiscretizationCache<1, 1, u32> = DiscretizationCache::with_capacity(2);
    assert!(c.is_empty());
    assert_eq!(c.len(), 0);
    let mut made = Vec::new();
    let get = |c: &mut DiscretizationCache<1, 1, u32>, key: u32, made: &mut Vec<u32>| {
        let h = 1e-3 * key as f64;
        let d = c
            .get_or_insert_with(key, || {
                made.push(key);
                disc(h)
            })
            .expect("cached");
        assert_eq!(d.h, h, "key {key}");
    };
    get(&mut c, 1, &mut made);
    assert!(!c.is_empty());
    assert_eq!(c.len(), 1);
    get(&mut c, 2, &mut made); // not the last entry's key
    assert_eq!(c.len(), 2);
    get(&mut c, 1, &mut made); // the first entry, found by search
    get(&mut c, 1, &mut made); // the last entry
    assert_eq!(made, [1, 2], "hits compute nothing");
    // Full: key 3 replaces key 2, the least recently used.
    get(&mut c, 3, &mut made);
    assert_eq!(c.len(), 2);
    get(&mut c, 1, &mut made);
    get(&mut c, 3, &mut made);
    assert_eq!(made, [1, 2, 3]);
    get(&mut c, 2, &mut made); // evicted: made again, replacing key 1 (used before key 3)
    get(&mut c, 3, &mut made);
    assert_eq!(made, [1, 2, 3, 2]);
    assert_eq!(c.len(), 2);
    // An error is returned and nothing cached.
    let r = c.get_or_insert_with(9, || disc(-1.0));
    assert!(matches!(r, Err(SolverError::InvalidStep(_))));
    assert_eq!(c.len(), 2);
    get(&mut c, 3, &mut made);
    get(&mut c, 2, &mut made);
    assert_eq!(made, [1, 2, 3, 2]);
    // The default capacity holds 256 entries.
    let mut c: DiscretizationCache<1, 1, u32> = DiscretizationCache::new();
    for key in 1..=300 {
        get(&mut c, key, &mut made);
    }
    assert_eq!(c.len(), DiscretizationCache::<1>::CAPACITY);
    // Capacity 0 is taken as 1.
    let mut c: DiscretizationCache<1, 1, u32> = DiscretizationCache::with_capacity(0);
    get(&mut c, 1, &mut made);
    get(&mut c, 2, &mut made);
    assert_eq!(c.len(), 1);
}

#[test]
fn keyed_cache_get_or_insert_is_the_discretisation_of_its_step() {
    let mut c: DiscretizationCache<1> = DiscretizationCache::new();
    let a = SMatrix::<f64, 1, 1>::new(-3.0);
    let b = SMatrix::<f64, 1, 1>::new(2.0);
    for h in [1e-3, 5e-3, 1e-3] {
        let d = *c.get_or_insert(h, 100.0, &a, &b).expect("ok");
        let (phi, g0, g1) = foh(-3.0, 2.0, h);
        assert_eq!(d.h, h);
        // Measured: ≤ 1e-15.
        close(d.phi[(0, 0)], phi, 1e-12, "phi");
        close(d.gamma0[(0, 0)], g0, 1e-12, "gamma0");
        close(d.gamma1[(0, 0)], g1, 1e-10, "gamma1");
    }
    assert_eq!(c.len(), 2);
}

/// ∫₀ʰ e^{a(h−τ)} u(τ) dτ for a cubic u given by its value and derivatives at 0 and h, by
/// parts: Σₖ (e^{ah}·u⁽ᵏ⁾(0) − u⁽ᵏ⁾(h)) / a^{k+1}.
fn conv_cubic(a: f64, h: f64, at0: [f64; 4], ath: [f64; 4]) -> f64 {
    let e = (a * h).exp();
    (0..4)
        .map(|k| (e * at0[k] - ath[k]) / a.powi(k as i32 + 1))
        .sum()
}

#[test]
fn cubic_hold_is_the_exact_response_to_the_hermite_cubic() {
    let (a, b, h) = (-45.0, 1.7, 0.02);
    let d = CubicDiscretization::new(&SMatrix::<f64, 1, 1>::new(a), &SVector::<f64, 1>::new(b), h)
        .expect("discretisation");
    assert_eq!(d.h, h);
    let q0 = SVector::<f64, 1>::new(0.013);
    let (ua, dua, ub, dub) = (0.004, 0.9, -0.006, -1.3);
    let got = d.step_hermite(&q0, (ua, dua), (ub, dub))[0];
    // The Hermite cubic u(τ) = p0 + p1 τ + p2 τ² + p3 τ³ through (ua, dua) at 0, (ub, dub) at h,
    // solved by hand.
    let p0 = ua;
    let p1 = dua;
    let p2 = (3.0 * (ub - ua) / h - 2.0 * dua - dub) / h;
    let p3 = (2.0 * (ua - ub) / h + dua + dub) / (h * h);
    let u = |t: f64| p0 + t * (p1 + t * (p2 + t * p3));
    assert!((u(h) - ub).abs() < 1e-15);
    let at0 = [p0, p1, 2.0 * p2, 6.0 * p3];
    let ath = [
        u(h),
        p1 + 2.0 * p2 * h + 3.0 * p3 * h * h,
        2.0 * p2 + 6.0 * p3 * h,
        6.0 * p3,
    ];
    let want = (a * h).exp() * q0[0] + b * conv_cubic(a, h, at0, ath);
    // Measured: 1.4e-15 relative.
    close(got, want, 1e-11, "step_hermite");
}

#[test]
fn lane_kernel_reports_the_avx2_build_exactly_when_the_processor_has_it() {
    let d = disc(1e-3).expect("ok");
    let k = LaneKernel::<1>::new(&[d]);
    #[cfg(target_arch = "x86_64")]
    assert_eq!(k.uses_avx2(), std::arch::is_x86_feature_detected!("avx2"));
    #[cfg(not(target_arch = "x86_64"))]
    assert!(!k.uses_avx2());
    assert!(!k.portable().uses_avx2());
}

// ---------------------------------------------------------------------------------------------
// src/solver.rs

use nalgebra::Complex;
use suspension::road::{Road, Sine};
use suspension::solver::rk4_spectral_radius;
use suspension::{PassiveModel, QuarterCarModel, QuarterCarSolver, SolverKind};

/// |R(z)| of classic RK4, R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, term by term.
fn rk4_gain(z: Complex<f64>) -> f64 {
    let z2 = z * z;
    (Complex::new(1.0, 0.0) + z + z2 / 2.0 + z2 * z / 6.0 + z2 * z2 / 24.0).norm()
}

#[test]
fn rk4_spectral_radius_is_the_largest_gain_over_the_eigenvalues() {
    // Eigenvalues −3 ± 40i (a rotation block) and −700 (real): the largest |R(λh)|.
    let a = SMatrix::<f64, 3, 3>::new(-3.0, 40.0, 0.0, -40.0, -3.0, 0.0, 0.0, 0.0, -700.0);
    for h in [1e-3, 3e-3, 4.1e-3, 1e-2] {
        let want = [
            Complex::new(-3.0, 40.0),
            Complex::new(-3.0, -40.0),
            Complex::new(-700.0, 0.0),
        ]
        .iter()
        .map(|l| rk4_gain(*l * h))
        .fold(0.0, f64::max);
        // Measured: ≤ 4e-16 relative.
        close(rk4_spectral_radius(&a, h), want, 1e-12, &format!("h = {h}"));
    }
}

fn passive() -> PassiveModel {
    PassiveModel::default()
}

#[test]
fn rk4_accepts_an_undamped_mode_and_refuses_an_unstable_step() {
    // No damper, no tyre damping: purely imaginary eigenvalues, |R(iωh)| = 1 − O((ωh)⁶),
    // within 1e-9 of 1 but below it.
    let mut s = QuarterCarSolver::new(passive().with_damper(0.0), SolverKind::Rk4).expect("solver");
    let r = rk4_spectral_radius(&passive().linear_model(0.0).a, 1e-4);
    assert!((r - 1.0).abs() < 1e-9, "radius {r}");
    s.advance(1e-4, 0.01, 0.0)
        .expect("an undamped mode is not growth");
    s.advance(1e-4, 0.01, 0.0)
        .expect("second step (checked once)");
    // The nominal damper at 50 ms: unstable, refused with the radius, nothing changed.
    let mut s = QuarterCarSolver::new(passive(), SolverKind::Rk4).expect("solver");
    let h = 5e-2;
    let want = rk4_spectral_radius(&passive().linear_model(passive().nominal_damper()).a, h);
    assert!(want > 1.0 + 1e-9);
    for _ in 0..2 {
        match s.advance(h, 0.01, 0.0) {
            Err(SolverError::Unstable { h: g, radius }) => {
                assert_eq!(g, h);
                assert_eq!(radius, want);
            }
            r => panic!("{r:?}"),
        }
    }
    assert_eq!(s.time(), 0.0);
}

/// The stability bound is inclusive: a radius of exactly 1 + 1e-9 is accepted, the next one
/// above it refused. The (c, h) with a radius of exactly 1 + 1e-9 is searched for here (for
/// the passive car with c from 0 to 100 N·s/m: the radius crosses the bound near h = 33 ms in
/// steps of about 2e-15 per ulp of h, and 15 of the 200 dampers tried hit it to the bit).
#[test]
fn rk4_bound_is_inclusive_at_exactly_one_plus_1e_9() {
    let bound = 1.0 + 1e-9;
    let edge = (0..200).find_map(|i| {
        let c = i as f64 * 0.5;
        let a = passive().linear_model(c).a;
        let r = |h: f64| rk4_spectral_radius(&a, h);
        let (mut lo, mut hi) = (1e-3, 0.2);
        if r(hi) <= bound {
            return None;
        }
        while 0.5 * (lo + hi) > lo && 0.5 * (lo + hi) < hi {
            let mid = 0.5 * (lo + hi);
            if r(mid) > bound {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let start = lo.to_bits() - 30;
        (0..60)
            .map(|k| f64::from_bits(start + k))
            .find(|&h| r(h) == bound)
            .map(|h| (c, h))
    });
    let (c, h) = edge.expect("a damper and step whose RK4 radius is 1 + 1e-9 to the bit");
    let mut s = QuarterCarSolver::new(passive().with_damper(c), SolverKind::Rk4).expect("solver");
    s.advance(h, 0.0, 0.0)
        .expect("a radius of exactly 1 + 1e-9 is within the bound");
    // The first step above it whose radius exceeds the bound is refused.
    let a = passive().linear_model(c).a;
    let above = (1..100)
        .map(|k| f64::from_bits(h.to_bits() + k))
        .find(|&g| rk4_spectral_radius(&a, g) > bound)
        .expect("a larger radius a few ulps of h above");
    let mut s = QuarterCarSolver::new(passive().with_damper(c), SolverKind::Rk4).expect("solver");
    assert!(matches!(
        s.advance(above, 0.0, 0.0),
        Err(SolverError::Unstable { .. })
    ));
}

/// One classic RK4 step of q̇ = A·q + b̃·x(τ), typed again.
fn rk4_step<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
    q: &SVector<f64, N>,
    h: f64,
    x: impl Fn(f64) -> f64,
) -> SVector<f64, N> {
    let f = |q: SVector<f64, N>, t: f64| a * q + b * x(t);
    let k1 = f(*q, 0.0);
    let k2 = f(q + k1 * (0.5 * h), 0.5 * h);
    let k3 = f(q + k2 * (0.5 * h), 0.5 * h);
    let k4 = f(q + k3 * h, h);
    q + (k1 + 2.0 * k2 + 2.0 * k3 + k4) * (h / 6.0)
}

fn assert_close_vec<const N: usize>(got: &SVector<f64, N>, want: &SVector<f64, N>, tol: f64) {
    let scale = want.amax();
    let err = (got - want).amax() / scale;
    assert!(err <= tol, "{got:?} vs {want:?}: {err:e}");
}

#[test]
fn rk4_steps_are_classic_rk4_on_the_ramp_and_on_the_road() {
    let m = passive();
    let c = m.nominal_damper();
    let lin = m.linear_model(c);
    let bt = lin.shifted_input();
    let s0 = SVector::<f64, 4>::new(0.02, -0.3, -0.01, 0.5);
    // `advance`: the road a ramp from its value (0.004) to 0.012 over the step.
    let mut s = QuarterCarSolver::new(m.with_damper(c), SolverKind::Rk4).expect("solver");
    s.set_road(0.004, 0.0).expect("road");
    s.set_state(&s0);
    let q0 = lin.shifted_state(&s0, 0.004);
    let h = 1e-3;
    s.advance(h, 0.012, 0.3).expect("step");
    let want = rk4_step(&lin.a, &bt, &q0, h, |t| 0.004 + (0.012 - 0.004) * t / h);
    let got = lin.shifted_state(&s.state(), 0.012);
    // Measured: ≤ 3e-16 of the largest entry.
    assert_close_vec(&got, &want, 1e-12);
    assert_eq!(s.time(), h);
    assert_eq!(s.road(), 0.012);
    // `advance_grid`: the road sampled exactly at t0, t0 + h/2, t1.
    let road = Sine {
        amplitude: 0.02,
        frequency: 7.0,
    };
    let (t0, t1) = (0.013, 0.014);
    let mut s = QuarterCarSolver::new(m.with_damper(c), SolverKind::Rk4).expect("solver");
    s.set_road(road.x(t0), road.x_dot(t0)).expect("road");
    s.set_state(&s0);
    let q0 = lin.shifted_state(&s0, road.x(t0));
    s.advance_grid(&road, t0, t1, t1 - t0).expect("step");
    let want = rk4_step(&lin.a, &bt, &q0, t1 - t0, |t| road.x(t0 + t));
    let got = lin.shifted_state(&s.state(), road.x(t1));
    // Measured: ≤ 3e-16 of the largest entry.
    assert_close_vec(&got, &want, 1e-12);
    assert_eq!(s.time(), t1);
}

#[test]
fn state_beyond_the_bound_is_refused_at_the_step_end_time() {
    let m = passive();
    let c = m.nominal_damper();
    let h = 1e-3;
    for kind in [SolverKind::Exact, SolverKind::ExactCubic, SolverKind::Rk4] {
        // 1e5 m everywhere: far beyond any suspension, but inside 1e3 × the domain (1e7).
        let mut s = QuarterCarSolver::new(m.with_damper(c), kind).expect("solver");
        s.set_state(&SVector::<f64, 4>::repeat(1e5));
        s.advance(h, 0.0, 0.0).expect("inside 1e7");
        assert_eq!(s.time(), h, "{kind:?}");
        // Every entry beyond 1e7 (an even count of bad entries), or one NaN.
        for bad in [
            SVector::<f64, 4>::repeat(3e7),
            SVector::<f64, 4>::new(0.0, f64::NAN, 0.0, 0.0),
        ] {
            let mut s = QuarterCarSolver::new(m.with_damper(c), kind).expect("solver");
            s.advance(h, 0.0, 0.0).expect("first step");
            s.set_state(&bad);
            match s.advance(h, 0.0, 0.0) {
                Err(SolverError::NonFinite(t)) => assert_eq!(t, 2.0 * h, "{kind:?}"),
                r => panic!("{kind:?}: {r:?}"),
            }
            assert_eq!(s.time(), h);
        }
    }
    // The grid paths: the fast one (second step of a smooth road) and the split one.
    let road = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    for kind in [SolverKind::Exact, SolverKind::Rk4] {
        let mut s = QuarterCarSolver::new(m.with_damper(c), kind).expect("solver");
        s.advance_on(&road, h).expect("first step");
        s.set_state(&SVector::<f64, 4>::repeat(3e7));
        match s.advance_on(&road, h) {
            Err(SolverError::NonFinite(t)) => assert_eq!(t, 2.0 * h, "{kind:?}"),
            r => panic!("{kind:?}: {r:?}"),
        }
        assert_eq!(s.time(), h);
    }
}

#[test]
fn step_and_interval_checks_name_what_they_refuse() {
    let m = passive();
    let c = m.nominal_damper();
    let road = Sine {
        amplitude: 0.01,
        frequency: 2.0,
    };
    // Every stepper: RK4 would take a zero or negative step without the check.
    for kind in [SolverKind::Exact, SolverKind::ExactCubic, SolverKind::Rk4] {
        let mut s = QuarterCarSolver::new(m.with_damper(c), kind).expect("solver");
        for h in [0.0, -1e-3, -1e-5, 10.5, f64::INFINITY, f64::NAN] {
            match s.advance(h, 0.0, 0.0) {
                Err(SolverError::InvalidStep(g)) => assert_eq!(g.to_bits(), h.to_bits()),
                r => panic!("{kind:?}, h = {h}: {r:?}"),
            }
        }
        assert_eq!(s.time(), 0.0);
    }
    let mut s = QuarterCarSolver::new(m.with_damper(c), SolverKind::Exact).expect("solver");
    s.advance(10.0, 0.0, 0.0).expect("the largest step");
    s.advance(1e-9, 0.0, 0.0).expect("a sub-step piece");
    for (t0, t1) in [
        (0.1, 0.1),
        (0.2, 0.1),
        (f64::NAN, 0.1),
        (0.0, f64::INFINITY),
    ] {
        match s.advance_grid(&road, t0, t1, 1e-3) {
            Err(SolverError::InvalidStep(g)) => {
                assert_eq!(g.to_bits(), (t1 - t0).to_bits(), "[{t0}, {t1}]")
            }
            r => panic!("[{t0}, {t1}]: {r:?}"),
        }
    }
}

#[test]
fn accessors_and_discretisation_counts() {
    let m = passive();
    let c = m.nominal_damper();
    for kind in [SolverKind::Exact, SolverKind::ExactCubic] {
        let mut s = QuarterCarSolver::new(m.with_damper(c), kind).expect("solver");
        assert_eq!(s.kind(), kind);
        assert_eq!(s.model().params, m.params);
        assert_eq!(s.cached_discretizations(), 0);
        s.advance(1e-3, 0.01, 0.2).expect("step");
        assert_eq!(s.cached_discretizations(), 1, "{kind:?}");
        s.advance(1e-3, 0.01, 0.2).expect("step");
        assert_eq!(s.cached_discretizations(), 1, "{kind:?}");
        s.advance(2e-3, 0.01, 0.2).expect("step");
        assert_eq!(s.cached_discretizations(), 2, "{kind:?}");
        s.set_damper(2.5 * c).expect("damper");
        assert_eq!(s.damper(), 2.5 * c);
        s.advance(2e-3, -0.02, 0.2).expect("step");
        assert_eq!(s.cached_discretizations(), 3, "{kind:?}");
        assert_eq!(s.time(), 1e-3 + 1e-3 + 2e-3 + 2e-3);
        assert_eq!(s.road(), -0.02);
    }
    assert_eq!(
        QuarterCarSolver::new(m.with_damper(c), SolverKind::Rk4)
            .expect("solver")
            .kind(),
        SolverKind::Rk4
    );
}

// ---------------------------------------------------------------------------------------------
// src/batch.rs

use suspension::road::Step;
use suspension::{simulate, simulate_batch, BatchCase, DamperControl, RunOptions};

#[test]
fn batch_keeps_a_huge_but_bounded_state_as_simulate_does() {
    // The passive car without tyre damping (shifted state = physical state) over steps of
    // 100 m and 9999 m: the wheel overshoots to ≈ 1.4 × the step, beyond 1.1e4 m for the larger
    // one, but far inside the solver's bound of 1e3 × the displacement domain (1e7 m).
    let m = passive();
    let roads = [
        Step {
            amplitude: 100.0,
            time: 0.05,
        },
        // A jump 1e-10 s after t = 0, inside SNAP·h of the first node: the first step starts
        // on the road's right limit there, not on x(0).
        Step {
            amplitude: 0.05,
            time: 1e-10,
        },
        Step {
            amplitude: 9999.0,
            time: 0.05,
        },
    ];
    let cases: Vec<_> = roads
        .iter()
        .map(|r| BatchCase {
            model: m.with_damper(m.nominal_damper()),
            road: r as &dyn Road,
        })
        .collect();
    let opts = RunOptions {
        t_end: 0.5,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let batch = simulate_batch(&cases, &opts);
    for (case, got) in cases.iter().zip(&batch) {
        let want = simulate(&case.model, case.road, &opts, DamperControl::Fixed, None)
            .expect("inside the bound");
        let got = got.as_ref().expect("the batch accepts it too");
        assert_eq!(got.time.len(), want.time.len());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&got.energy), bits(&want.energy));
        for (a, b) in got.outputs.iter().zip(&want.outputs) {
            assert_eq!(bits(&a.values()), bits(&b.values()));
        }
    }
    // The larger step does leave 1.1e4 m: the wheel's travel, tyre deflection and road.
    let want = simulate(&m, &roads[2], &opts, DamperControl::Fixed, None).expect("run");
    let peak = want
        .outputs
        .iter()
        .zip(&want.road)
        .map(|(o, x)| {
            o.values()
                .iter()
                .fold(0.0f64, |a, v| a.max(v.abs()))
                .max(*x)
        })
        .fold(0.0, f64::max);
    assert!(peak > 1.1e4, "peak {peak}");
}

/// `simulate_batch` against `simulate`, case by case: the same samples bit for bit, or the same
/// error.
fn batch_is_simulate<M: QuarterCarModel<N> + Clone, const N: usize>(
    cases: &[BatchCase<'_, M>],
    opts: &RunOptions,
) -> usize {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let mut errors = 0;
    for (k, (case, got)) in cases.iter().zip(simulate_batch(cases, opts)).enumerate() {
        let want = simulate(&case.model, case.road, opts, DamperControl::Fixed, None);
        match (got, want) {
            (Ok(a), Ok(b)) => {
                assert_eq!(bits(&a.time), bits(&b.time), "case {k}");
                assert_eq!(bits(&a.road), bits(&b.road), "case {k}");
                assert_eq!(bits(&a.energy), bits(&b.energy), "case {k}");
                for (x, y) in a.outputs.iter().zip(&b.outputs) {
                    assert_eq!(bits(&x.values()), bits(&y.values()), "case {k}");
                }
            }
            (Err(a), Err(b)) => {
                assert_eq!(format!("{a:?}"), format!("{b:?}"), "case {k}");
                errors += 1;
            }
            (a, b) => panic!("case {k}: batch {:?}, simulate {:?}", a.err(), b.err()),
        }
    }
    errors
}

#[test]
fn batch_reads_jumps_on_and_just_after_a_node_like_simulate() {
    let m = passive();
    let h = 1e-3;
    // On the node t = 50·h (written as the grid writes it) and 1e-10 s after it (inside
    // SNAP·h): the jump is reported at the node, the step ending there reads its left limit.
    let roads = [
        Step {
            amplitude: 0.05,
            time: 50.0 * h,
        },
        Step {
            amplitude: 0.05,
            time: 50.0 * h + 1e-10,
        },
    ];
    let cases: Vec<_> = roads
        .iter()
        .map(|r| BatchCase {
            model: m.with_damper(m.nominal_damper()),
            road: r as &dyn Road,
        })
        .collect();
    let opts = RunOptions {
        t_end: 0.2,
        dt: h,
        solver: SolverKind::Exact,
    };
    assert_eq!(batch_is_simulate(&cases, &opts), 0);
}

#[test]
fn batch_refuses_a_diverging_case_at_the_step_simulate_does() {
    // A negative suspension spring: an unstable mode growing by e^{≈70} per 1 ms step, so all
    // four states leave the bound of 1e7 in the same step after the road's jump (taken in the
    // lane kernel); and a milder one (e^{≈0.16} per step) crossing it entry by entry.
    let h = 1e-3;
    let road = Step {
        amplitude: 0.05,
        time: 50.0 * h,
    };
    let mut cases = Vec::new();
    for ks in [-1e12, -5e5] {
        let m = PassiveModel::new(suspension::PassiveParams {
            ks,
            ..suspension::PassiveParams::default()
        });
        cases.push(BatchCase {
            model: Unchecked(m.with_damper(1697.0)),
            road: &road as &dyn Road,
        });
    }
    let opts = RunOptions {
        t_end: 2.0,
        dt: h,
        solver: SolverKind::Exact,
    };
    assert_eq!(batch_is_simulate(&cases, &opts), 2, "both diverge");
}

#[test]
fn first_grid_step_starts_on_a_jump_snapped_onto_its_start() {
    // A step of 0.05 m at 1e-10 s, inside SNAP·h of t = 0: the first step reads the road's right
    // limit there (0.05) and holds it, q₁ = Φ·q₀ + Γ0·0.05, not the ramp from x(0) = 0.
    let m = passive();
    let c = m.nominal_damper();
    let h = 1e-3;
    let road = Step {
        amplitude: 0.05,
        time: 1e-10,
    };
    let mut s = QuarterCarSolver::new(m.with_damper(c), SolverKind::Exact).expect("solver");
    s.settle_on(road.x_left(0.0)).expect("rest");
    s.set_road(road.x(0.0), road.x_dot(0.0)).expect("road");
    assert_eq!(s.road(), 0.0);
    s.advance_on(&road, h).expect("step");
    let lin = m.linear_model(c);
    // Without tyre damping e = 0: the shifted state is the physical one, q₀ = 0.
    assert_eq!(lin.e, SVector::<f64, 4>::zeros());
    let (a, bt) = (lin.a, lin.shifted_input());
    let d = ExactDiscretization::<4>::new(
        &a,
        &SMatrix::<f64, 4, 1>::from_column_slice(bt.as_slice()),
        h,
    )
    .expect("discretisation");
    let want = d.gamma0.column(0) * 0.05;
    // Measured: 0 (the same discretisation); the ramp from 0 differs by ≈ 50 %.
    assert_close_vec(&s.state(), &want, 1e-12);
    assert_eq!(s.road(), 0.05);
    assert_eq!(s.time(), h);
}
