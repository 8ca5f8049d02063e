//! Damper laws and travel stops (`src/damper.rs`) against the piecewise-linear law and the
//! stops' force typed again here, written to kill the mutants `cargo mutants --file
//! src/damper.rs` leaves (docs/mutants-core.md): every validation rule with its message and its
//! boundary, interpolation and slopes on and between the table's points and beyond its ends.

use suspension::damper::{DamperLaw, TravelStops};
use suspension::params::TABLE_1_CS;
use suspension::ParamError;

fn invalid(r: Result<(), ParamError>) -> (String, String) {
    match r.unwrap_err() {
        ParamError::Invalid { field, reason } => (field, reason),
        other => panic!("not Invalid: {other:?}"),
    }
}

fn table(velocity: Vec<f64>, force: Vec<f64>) -> DamperLaw {
    DamperLaw::Table(suspension::damper::DamperTable { velocity, force })
}

fn pair(field: &str, reason: &str) -> (String, String) {
    (field.to_string(), reason.to_string())
}

#[test]
fn linear_law() {
    assert_eq!(
        DamperLaw::default(),
        DamperLaw::Linear { c1: TABLE_1_CS.c1 }
    );
    let l = DamperLaw::linear(1234.5);
    assert_eq!(l, DamperLaw::Linear { c1: 1234.5 });
    assert!(l.is_linear());
    assert_eq!(l.linear_coefficient(), Some(1234.5));
    for v in [-2.0, -0.1, 0.0, 0.3, 5.0] {
        assert_eq!(l.force(v), 1234.5 * v);
        assert_eq!(l.slope(v), 1234.5);
    }
    assert_eq!(l.validate(), Ok(()));
    assert_eq!(
        invalid(DamperLaw::linear(-1.0).validate()),
        pair(
            "changing_stiffness.damper.c1",
            "must not be negative, got -1"
        )
    );
    assert_eq!(
        invalid(DamperLaw::linear(2e6).validate_as("x.")),
        pair("x.c1", "2e6 is outside [0, 1e6] N.s/m")
    );
}

#[test]
fn table_law_interpolates_and_extends_its_end_slopes() {
    let (vs, fs) = (
        vec![-1.5, -0.3, 0.0, 0.3, 1.5],
        vec![-1900.0, -700.0, 50.0, 300.0, 1100.0],
    );
    let law = table(vs.clone(), fs.clone());
    assert_eq!(law.validate(), Ok(()));
    assert!(!law.is_linear());
    assert_eq!(law.linear_coefficient(), None);
    // The segment's slope (the end segments continued beyond the table).
    let seg_slope = |i: usize| (fs[i + 1] - fs[i]) / (vs[i + 1] - vs[i]);
    let reference = |v: f64| -> (f64, f64) {
        let i = if v < vs[1] {
            0
        } else if v >= vs[3] {
            3
        } else {
            (1..3).find(|&i| v >= vs[i] && v < vs[i + 1]).unwrap()
        };
        (fs[i] + seg_slope(i) * (v - vs[i]), seg_slope(i))
    };
    for v in [-4.0, -1.5, -1.0, -0.3, -0.1, 0.0, 0.2, 0.3, 1.0, 1.5, 3.0] {
        let (f, s) = reference(v);
        // The same two-point formula, evaluated in the same order: equal to the bit.
        assert_eq!(law.force(v), f, "force({v})");
        assert_eq!(law.slope(v), s, "slope({v})");
    }
    // At a table point the force is the point's, the slope the segment to its right.
    for i in 0..5 {
        assert!((law.force(vs[i]) - fs[i]).abs() < 1e-12, "point {i}");
    }
    assert_eq!(law.slope(0.0), seg_slope(2));
    assert_eq!(law.slope(-0.3), seg_slope(1));
    // Two points: one straight line, everywhere.
    let two = table(vec![-1.0, 1.0], vec![-300.0, 500.0]);
    assert_eq!(two.validate(), Ok(()));
    for v in [-3.0, -1.0, 0.0, 1.0, 2.5] {
        assert_eq!(two.force(v), 100.0 + 400.0 * v);
        assert_eq!(two.slope(v), 400.0);
    }
}

#[test]
fn table_validation_messages_and_boundaries() {
    let p = "changing_stiffness.damper.";
    assert_eq!(DamperLaw::SECTION, p);
    let f = |n: &str| format!("{p}{n}");
    assert_eq!(
        invalid(table(vec![0.0], vec![0.0]).validate()),
        pair(&f("velocity"), "needs at least 2 points, got 1")
    );
    assert_eq!(
        invalid(table(vec![], vec![]).validate()),
        pair(&f("velocity"), "needs at least 2 points, got 0")
    );
    assert_eq!(
        invalid(table(vec![0.0, 1.0, 2.0], vec![0.0, 1.0]).validate()),
        pair(
            &f("force"),
            "has 2 values but velocity has 3: one force per velocity"
        )
    );
    assert_eq!(
        invalid(table(vec![0.0, 2e4], vec![0.0, 1.0]).validate()),
        pair(
            &f("velocity"),
            "point 2: 20000 is outside [-10000, 10000] m/s"
        )
    );
    assert_eq!(
        invalid(table(vec![0.0, 1.0], vec![f64::NAN, 1.0]).validate()),
        pair(&f("force"), "point 1: must be a finite number, got NaN")
    );
    assert_eq!(
        invalid(table(vec![0.0, 1.0, 1.0], vec![0.0; 3]).validate()),
        pair(
            &f("velocity"),
            "must increase strictly: point 3 is 1 after 1"
        )
    );
    assert_eq!(
        invalid(table(vec![0.0, 2.0, 1.0], vec![0.0; 3]).validate_as("q.")),
        pair("q.velocity", "must increase strictly: point 3 is 1 after 2")
    );
    // Slopes: exactly 10⁶ N·s/m is accepted (both signs), beyond is refused, whichever way
    // the mutated slope formula would have rounded it.
    assert_eq!(table(vec![0.0, 1.0], vec![0.0, 1e6]).validate(), Ok(()));
    assert_eq!(table(vec![0.0, 1.0], vec![1e6, 0.0]).validate(), Ok(()));
    assert_eq!(
        invalid(table(vec![1.0, 1.0009765625], vec![1000.0, 3048.0]).validate()),
        pair(
            &f("force"),
            "segment 1–2 has slope 2.097152e6 N.s/m, steeper than ±1e6"
        )
    );
    assert_eq!(
        invalid(table(vec![-1.0, 0.0, 0.0009765625], vec![0.0, 0.0, -2048.0]).validate()),
        pair(
            &f("force"),
            "segment 2–3 has slope -2.097152e6 N.s/m, steeper than ±1e6"
        )
    );
    // A flat segment at a large force (slope 0; a sum instead of a difference would be 1.2e6).
    assert_eq!(table(vec![0.0, 1.0], vec![6e5, 6e5]).validate(), Ok(()));
    // Velocities 1 ulp apart: the slope overflows to ∞ (refused though not "> 1e6" finite).
    let (f_e, reason) = invalid(table(vec![0.0, 5e-324], vec![0.0, 1.0]).validate());
    assert_eq!(f_e, f("force"));
    assert_eq!(reason, "segment 1–2 has slope inf N.s/m, steeper than ±1e6");
}

#[test]
fn travel_stops_force_slope_and_energy() {
    let s = TravelStops {
        compression: 0.05,
        rebound: 0.04,
        stiffness: 2e5,
    };
    assert_eq!(s.validate(), Ok(()));
    // Penetration beyond the clearances typed again: min(0, travel + c) + max(0, travel − r).
    for travel in [-0.2, -0.07, -0.05, -0.03, 0.0, 0.02, 0.04, 0.045, 0.3] {
        let p = (travel + 0.05f64).min(0.0) + (travel - 0.04f64).max(0.0);
        assert!((s.penetration(travel) - p).abs() < 1e-17, "{travel}");
        assert!((s.force(travel) - 2e5 * p).abs() < 1e-11, "{travel}");
        assert!((s.energy(travel) - 1e5 * p * p).abs() < 1e-12, "{travel}");
    }
    assert!((s.penetration(-0.07) + 0.02).abs() < 1e-16);
    assert!((s.penetration(0.045) - 0.005).abs() < 1e-16);
    assert!((s.force(0.3) - 2e5 * 0.26).abs() < 1e-9);
    assert!((s.energy(-0.2) - 0.5 * 2e5 * 0.15 * 0.15).abs() < 1e-10);
    // Slope: the stiffness strictly beyond a clearance, 0 at and inside it.
    for (travel, want) in [
        (-0.2, 2e5),
        (-0.0500001, 2e5),
        (-0.05, 0.0),
        (0.0, 0.0),
        (0.04, 0.0),
        (0.0400001, 2e5),
        (1.0, 2e5),
    ] {
        assert_eq!(s.slope(travel), want, "slope({travel})");
    }
    // Asymmetric clearances tell compression from rebound.
    assert_eq!(s.penetration(-0.045), 0.0);
    assert_eq!(s.slope(-0.045), 0.0);
}

#[test]
fn travel_stops_validation() {
    let ok = TravelStops {
        compression: 0.05,
        rebound: 0.04,
        stiffness: 0.0,
    };
    assert_eq!(ok.validate(), Ok(()));
    assert_eq!(TravelStops::SECTION, "changing_stiffness.stops.");
    let bad = |c: f64, r: f64, k: f64| {
        invalid(
            TravelStops {
                compression: c,
                rebound: r,
                stiffness: k,
            }
            .validate(),
        )
    };
    assert_eq!(
        bad(0.0, 0.04, 1.0),
        pair(
            "changing_stiffness.stops.compression",
            "must be positive, got 0"
        )
    );
    assert_eq!(
        bad(0.05, -0.01, 1.0),
        pair(
            "changing_stiffness.stops.rebound",
            "must be positive, got -0.01"
        )
    );
    assert_eq!(
        bad(2e4, 0.04, 1.0),
        pair(
            "changing_stiffness.stops.compression",
            "20000 is outside [-10000, 10000] m"
        )
    );
    assert_eq!(
        bad(0.05, 0.04, -5.0),
        pair(
            "changing_stiffness.stops.stiffness",
            "must not be negative, got -5"
        )
    );
    assert_eq!(
        invalid(
            TravelStops {
                compression: 0.05,
                rebound: 0.04,
                stiffness: 1e9,
            }
            .validate_as("p.")
        ),
        pair("p.stiffness", "1e9 is outside [0, 1e8] N/m")
    );
}
