//! The input domain (`src/domain.rs`), the state-space helpers (`src/state_space.rs`) and Table 2
//! (`src/orifice.rs`) against their documented values and equations typed again here, written
//! to kill the mutants `cargo mutants` leaves in those files (docs/mutants-core.md).

use nalgebra::{SMatrix, SVector};
use suspension::domain::{check_run, short, Quantity, MAX_STEPS};
use suspension::orifice::{UnknownOpenings, TABLE_2};
use suspension::state_space::LinearModel;
use suspension::{c1_for_openings, ParamError};

const ALL: [(Quantity, f64, f64, &str); 12] = [
    (Quantity::Mass, 1e-3, 1e5, "kg"),
    (Quantity::Stiffness, 0.0, 1e8, "N/m"),
    (Quantity::Damping, 0.0, 1e6, "N.s/m"),
    (Quantity::Inertia, 1e-3, 1e6, "kg.m2"),
    (Quantity::Length, 1e-3, 100.0, "m"),
    (Quantity::Displacement, -1e4, 1e4, "m"),
    (Quantity::Velocity, -1e4, 1e4, "m/s"),
    (Quantity::Force, -1e9, 1e9, "N"),
    (Quantity::Time, -1e9, 1e9, "s"),
    (Quantity::Step, 1e-7, 10.0, "s"),
    (Quantity::Speed, 1e-3, 200.0, "m/s"),
    (Quantity::Frequency, 1e-6, 1e4, "Hz"),
];

fn reason(r: Result<(), ParamError>) -> String {
    match r.unwrap_err() {
        ParamError::Invalid { field, reason } => {
            assert_eq!(field, "f");
            reason
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bounds_units_and_inclusive_limits() {
    for (q, lo, hi, unit) in ALL {
        assert_eq!(q.bounds(), (lo, hi), "{q:?}");
        assert_eq!(q.unit(), unit, "{q:?}");
        assert!(
            q.contains(lo) && q.contains(hi),
            "{q:?}: limits are inclusive"
        );
        assert!(q.contains(0.5 * (lo + hi)), "{q:?}");
        let below = lo - lo.abs().max(1e-3) * 1e-6;
        let above = hi + hi.abs() * 1e-6;
        assert!(!q.contains(below) && !q.contains(above), "{q:?}");
        assert!(!q.contains(f64::NAN) && !q.contains(f64::INFINITY), "{q:?}");
        assert!(!q.contains(f64::NEG_INFINITY), "{q:?}");
        assert_eq!(q.check("f", lo), Ok(()));
        assert_eq!(q.check("f", hi), Ok(()));
    }
}

#[test]
fn check_says_why() {
    let m = Quantity::Mass;
    assert_eq!(
        reason(m.check("f", f64::NAN)),
        "must be a finite number, got NaN"
    );
    assert_eq!(
        reason(m.check("f", f64::NEG_INFINITY)),
        "must be a finite number, got -inf"
    );
    assert_eq!(reason(m.check("f", 0.0)), "must be positive, got 0");
    assert_eq!(reason(m.check("f", -2.5)), "must be positive, got -2.5");
    assert_eq!(
        reason(m.check("f", 5e-4)),
        "0.0005 is outside [0.001, 100000] kg"
    );
    assert_eq!(
        reason(m.check("f", 2e5)),
        "200000 is outside [0.001, 100000] kg"
    );
    let k = Quantity::Stiffness;
    assert_eq!(reason(k.check("f", -1.0)), "must not be negative, got -1");
    assert_eq!(
        reason(k.check("f", -3e-7)),
        "must not be negative, got -3e-7"
    );
    assert_eq!(reason(k.check("f", 2e8)), "2e8 is outside [0, 1e8] N/m");
    let x = Quantity::Displacement;
    assert_eq!(
        reason(x.check("f", -2e4)),
        "-20000 is outside [-10000, 10000] m"
    );
    assert_eq!(
        reason(x.check("f", 2e4)),
        "20000 is outside [-10000, 10000] m"
    );
    assert_eq!(
        reason(Quantity::Step.check("f", 1e-8)),
        "1e-8 is outside [1e-7, 10] s"
    );
    assert_eq!(
        reason(Quantity::Step.check("f", -1e-3)),
        "must be positive, got -0.001"
    );
    assert_eq!(
        Quantity::Force.check("a.b", 2e9).unwrap_err().to_string(),
        "parameter `a.b`: 2e9 is outside [-1e9, 1e9] N"
    );
}

#[test]
fn short_is_plain_between_1e_minus_4_and_1e6() {
    for (v, s) in [
        (0.0, "0"),
        (1e-4, "0.0001"),
        (-1e-4, "-0.0001"),
        (9.99e-5, "9.99e-5"),
        (2.5, "2.5"),
        (999_999.0, "999999"),
        (1e6, "1e6"),
        (-1e6, "-1e6"),
        (-3e-7, "-3e-7"),
        (1.5e10, "1.5e10"),
    ] {
        assert_eq!(short(v), s, "{v}");
    }
}

fn run_reason(t_end: f64, dt: f64) -> (String, String) {
    match check_run(t_end, dt).unwrap_err() {
        ParamError::Invalid { field, reason } => (field, reason),
        other => panic!("{other:?}"),
    }
}

#[test]
fn runs_and_their_limits() {
    assert_eq!(check_run(5.0, 1e-3), Ok(5000));
    assert_eq!(check_run(1.0, 3e-4), Ok(3333));
    assert_eq!(check_run(1.0, 1.0), Ok(1));
    assert_eq!(check_run(0.5, 0.3), Ok(2));
    // dt may exceed t_end by a relative 1e-12 (rounding), not more.
    assert_eq!(check_run(1.0, 1.0 + 1e-12), Ok(1));
    assert_eq!(
        run_reason(1.0, 2.0),
        ("dt".into(), "step 2 s is longer than the run (1 s)".into())
    );
    assert_eq!(
        run_reason(1e-6, 2e-6),
        (
            "dt".into(),
            "step 2e-6 s is longer than the run (1e-6 s)".into()
        )
    );
    // t_end must be positive (Time's interval allows negative times).
    assert_eq!(
        run_reason(0.0, 1e-3),
        ("t_end".into(), "must be positive, got 0".into())
    );
    assert_eq!(
        run_reason(-1.0, 1e-3),
        ("t_end".into(), "must be positive, got -1".into())
    );
    // At most MAX_STEPS steps: exactly 10⁷ is allowed.
    assert_eq!(MAX_STEPS, 10_000_000);
    assert_eq!(check_run(10.0, 1e-6), Ok(10_000_000));
    assert_eq!(
        run_reason(20.0, 1e-6),
        (
            "t_end".into(),
            "20 s at dt = 1e-6 s is 2.000e7 steps, more than the 1e7 a run may take".into()
        )
    );
    // The step and the end time are checked first, in that order.
    assert_eq!(run_reason(2e9, 1e-9).0, "dt");
    assert_eq!(run_reason(2e9, 1e-3).0, "t_end");
}

#[test]
fn state_space_helpers_are_their_equations() {
    let a =
        SMatrix::<f64, 3, 3>::from_row_slice(&[1.0, -2.0, 0.5, 3.0, 0.25, -1.0, 0.0, 4.0, -3.0]);
    let b = SVector::<f64, 3>::new(0.5, -1.5, 2.0);
    let e = SVector::<f64, 3>::new(-0.75, 0.0, 3.0);
    let lin = LinearModel { a, b, e };
    let s = SVector::<f64, 3>::new(0.3, -0.2, 1.1);
    let (x, xd) = (0.4, -2.0);
    // Row by row.
    let row = |m: &SMatrix<f64, 3, 3>, v: &SVector<f64, 3>, i: usize| {
        m[(i, 0)] * v[0] + m[(i, 1)] * v[1] + m[(i, 2)] * v[2]
    };
    let shifted = lin.shifted_input();
    let phys = lin.physical_state(&s, x);
    let shift = lin.shifted_state(&s, x);
    let der = lin.derivative(&s, x, xd);
    for i in 0..3 {
        assert!(
            (shifted[i] - (row(&a, &e, i) + b[i])).abs() < 1e-15,
            "A·e + b [{i}]"
        );
        assert!((phys[i] - (s[i] + e[i] * x)).abs() < 1e-15, "q + e·x [{i}]");
        assert!(
            (shift[i] - (s[i] - e[i] * x)).abs() < 1e-15,
            "s − e·x [{i}]"
        );
        let want = row(&a, &s, i) + b[i] * x + e[i] * xd;
        assert!((der[i] - want).abs() < 1e-14, "A·s + b·x + e·ẋ [{i}]");
    }
    assert!(shifted.norm() > 1.0 && der.norm() > 1.0);
}

#[test]
fn table_2_openings() {
    // The paper's Table 2.
    let want = [
        (2, 2239.2128),
        (4, 1700.0),
        (6, 1000.0),
        (8, 550.0),
        (10, 330.0),
    ];
    assert_eq!(TABLE_2, want);
    for (n, c1) in want {
        assert_eq!(c1_for_openings(n), Ok(c1));
    }
    for n in [0, 1, 3, 5, 12] {
        assert_eq!(c1_for_openings(n), Err(UnknownOpenings(n)));
    }
    assert_eq!(
        UnknownOpenings(3).to_string(),
        "3 orifice openings is not in Table 2: use one of 2, 4, 6, 8, 10, or give c1 directly"
    );
}
