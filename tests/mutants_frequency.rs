//! The analytic frequency response (`src/frequency.rs`) against the CS car's steady-state
//! equations solved here by Cramer's rule, written to kill the mutants `cargo mutants --file
//! src/frequency.rs` leaves (docs/mutants-core.md).

use nalgebra::Complex;
use suspension::frequency::{eigenvalues, frequency_response};
use suspension::{ChangingStiffnessModel, OUTPUT_NAMES};

type C = Complex<f64>;

// Table 1, typed again; the damper is not Table 2's (the response must use the one passed).
const M1: f64 = 200.0;
const M2: f64 = 12.0;
const M3: f64 = 1.0;
const K1: f64 = 5190.0;
const K2: f64 = 49050.0;
const K3: f64 = 365_600.0;
const C2: f64 = 100.0;
const DAMPER: f64 = 1000.0;

fn det3(m: &[[C; 3]; 3]) -> C {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Dynamic stiffness of (z, z1, y) at s = λ: M·λ² + C·λ + K from equations (1)–(3).
fn dynamic_stiffness(l: C, c1: f64) -> [[C; 3]; 3] {
    let r = |v: f64| C::new(v, 0.0);
    [
        [r(M1) * l * l + r(K1 + K2), r(-K2), r(-K1)],
        [r(-K2), r(M3) * l * l + l * c1 + r(K2), -l * c1],
        [r(-K1), -l * c1, r(M2) * l * l + l * (c1 + C2) + r(K1 + K3)],
    ]
}

/// The 12 outputs' gains to a road x = e^{jωt}.
fn reference(f: f64, c1: f64) -> [C; 12] {
    let w = 2.0 * std::f64::consts::PI * f;
    let jw = C::new(0.0, w);
    let k = dynamic_stiffness(jw, c1);
    // The road acts on the wheel only: k3·x + c2·ẋ.
    let rhs = [
        C::new(0.0, 0.0),
        C::new(0.0, 0.0),
        C::new(K3, 0.0) + jw * C2,
    ];
    let d = det3(&k);
    let solve = |col: usize| {
        let mut m = k;
        for (row, v) in m.iter_mut().zip(rhs) {
            row[col] = v;
        }
        det3(&m) / d
    };
    let (z, z1, y) = (solve(0), solve(1), solve(2));
    let one = C::new(1.0, 0.0);
    [
        z,
        jw * z,
        (-(z - y) * K1 - (z - z1) * K2) / M1,
        y,
        jw * y,
        z1,
        jw * z1,
        z - y,
        jw * (z1 - y) * c1,
        (z - y) * K1,
        (z - z1) * K2,
        (y - one) * K3 + jw * (y - one) * C2,
    ]
}

#[test]
fn every_output_gain_is_the_steady_state_solution() {
    let model = ChangingStiffnessModel::default();
    let p = model.params;
    assert_eq!(
        (p.m1, p.m2, p.m3, p.k1, p.k2, p.k3, p.c2),
        (M1, M2, M3, K1, K2, K3, C2)
    );
    for f in [0.3, 1.3, 4.0, 9.0, 25.0, 80.0] {
        let h = frequency_response(&model.with_damper(DAMPER), f).unwrap();
        assert_eq!(h.frequency, f);
        let want = reference(f, DAMPER);
        for (k, name) in OUTPUT_NAMES.iter().enumerate() {
            let g = h.gain(name);
            assert_eq!(g, h.gains[k]);
            assert_eq!(h.magnitude(name), g.norm());
            assert_eq!(h.phase(name), g.arg());
            // Two solutions of one 3×3 system (LU on the 6-state form there, Cramer here):
            // measured ≤ 3e-13 of the gain's size.
            let err = (g - want[k]).norm();
            assert!(
                err <= 1e-10 * want[k].norm().max(1e-12),
                "{f} Hz {name}: {g} vs {}",
                want[k]
            );
        }
    }
}

#[test]
#[should_panic(expected = "no output named speed")]
fn an_unknown_output_is_refused() {
    let h =
        frequency_response(&ChangingStiffnessModel::default().with_damper(DAMPER), 1.0).unwrap();
    h.gain("speed");
}

#[test]
fn eigenvalues_are_the_roots_of_the_characteristic_determinant() {
    let model = ChangingStiffnessModel::default();
    let ev = eigenvalues(&model.with_damper(DAMPER)).expect("eigenvalues");
    assert_eq!(ev.len(), 6);
    // Their sum is the trace of A: −c1/m3 − (c1 + c2)/m2 (the velocity terms on the diagonal).
    let sum: C = ev.iter().sum();
    let trace = -DAMPER / M3 - (DAMPER + C2) / M2;
    assert!(
        (sum - C::new(trace, 0.0)).norm() < 1e-9 * trace.abs(),
        "{sum} vs {trace}"
    );
    for l in &ev {
        // det(M·λ² + C·λ + K) = 0, relative to the size of its terms (measured ≤ 1e-13).
        let k = dynamic_stiffness(*l, DAMPER);
        let scale = k
            .iter()
            .flatten()
            .map(|v| v.norm())
            .fold(0.0f64, f64::max)
            .powi(3);
        assert!(
            det3(&k).norm() < 1e-9 * scale,
            "{l}: {}",
            det3(&k).norm() / scale
        );
        assert!(l.re < 0.0, "stable: {l}");
    }
    // Other damper, other roots.
    let other = eigenvalues(&model.with_damper(2.0 * DAMPER)).expect("eigenvalues");
    let sum2: C = other.iter().sum();
    assert!((sum2.re - (-2.0 * DAMPER / M3 - (2.0 * DAMPER + C2) / M2)).abs() < 1e-6);
}
