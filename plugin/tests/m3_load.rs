//! m3's weight and its inertia across the strut at the chassis mount (`suspension_rapier::m3_load`),
//! against forces worked out by hand.

use rapier3d_f64::prelude::*;
use suspension_rapier::{apply_m3_loads, M3Load};

fn chassis(rotation: Rotation, linvel: Vector) -> RigidBody {
    let mut body = RigidBodyBuilder::dynamic()
        .pose(Pose::from_parts(Vector::new(1.0, 2.0, 3.0), rotation))
        .additional_mass(800.0)
        .build();
    body.set_linvel(linvel, true);
    body
}

/// Weight only on the first call; then m3·g − m3·a⊥, a⊥ the mount's acceleration across the
/// strut axis over the last step; the part along the axis is the element's, not added.
/// Tolerance 1e-12 N: a handful of roundings of values up to 1e2.
#[test]
fn weight_then_inertia_across_the_axis_only() {
    let (m3, h) = (1.5, 0.01);
    let g = Vector::new(0.0, -9.81, 0.0);
    let upright = Rotation::IDENTITY;
    let mut load = M3Load::new(Vector::new(1.2, 0.3, -0.7), m3).unwrap();
    // The accessor gives the mount back as given (exactly: it is stored, not computed).
    assert_eq!(load.hard_point(), Vector::new(1.2, 0.3, -0.7));
    let c0 = chassis(upright, Vector::ZERO);
    let (mount, w) = load
        .force(c0.position(), |p| c0.velocity_at_point(p), g, h)
        .unwrap();
    assert!(
        (mount - Vector::new(2.2, 2.3, 2.3)).length() < 1e-12,
        "{mount:?}"
    );
    assert_eq!(w, g * m3);
    // Δv = (0.5, 0.2, −0.1) m/s over 10 ms: a = (50, 20, −10) m/s², Y is the strut axis.
    let c1 = chassis(upright, Vector::new(0.5, 0.2, -0.1));
    let (_, w) = load
        .force(c1.position(), |p| c1.velocity_at_point(p), g, h)
        .unwrap();
    let want = Vector::new(-m3 * 50.0, -m3 * 9.81, m3 * 10.0);
    assert!((w - want).length() < 1e-12, "{w:?} vs {want:?}");
}

/// A chassis rolled by 90° about X has its strut axis along Z: then the Y acceleration is
/// across it and the Z acceleration along it.
#[test]
fn the_axis_turns_with_the_chassis() {
    let (m3, h) = (2.0, 0.002);
    let g = Vector::new(0.0, -9.81, 0.0);
    let rolled = Rotation::from_axis_angle(Vector::X, std::f64::consts::FRAC_PI_2);
    let mut load = M3Load::new(Vector::ZERO, m3).unwrap();
    let c0 = chassis(rolled, Vector::ZERO);
    load.force(c0.position(), |p| c0.velocity_at_point(p), g, h)
        .unwrap();
    let c1 = chassis(rolled, Vector::new(0.0, 0.01, 0.03));
    let (_, w) = load
        .force(c1.position(), |p| c1.velocity_at_point(p), g, h)
        .unwrap();
    // a = (0, 5, 15): across the Z axis only (0, 5, 0).
    let want = Vector::new(0.0, -m3 * 9.81 - m3 * 5.0, 0.0);
    assert!((w - want).length() < 1e-9, "{w:?} vs {want:?}");
}

/// Two mounts either side of the centre of mass: the weights sum at the centre of mass and
/// their moments cancel; one mount alone gives r × F (r from the centre of mass).
#[test]
fn apply_sums_at_the_centre_of_mass_with_the_moment() {
    let g = Vector::new(0.0, -9.81, 0.0);
    let mut body = chassis(Rotation::IDENTITY, Vector::ZERO);
    let mut pair = [
        M3Load::new(Vector::new(1.0, 0.2, 0.5), 1.0).unwrap(),
        M3Load::new(Vector::new(-1.0, 0.2, -0.5), 1.0).unwrap(),
    ];
    apply_m3_loads(&mut body, &mut pair, g, 1e-3).unwrap();
    assert_eq!(body.user_force(), 2.0 * g);
    assert!(body.user_torque().length() < 1e-12);
    let mut body = chassis(Rotation::IDENTITY, Vector::ZERO);
    let mut one = [M3Load::new(Vector::new(1.0, 0.2, 0.5), 1.0).unwrap()];
    apply_m3_loads(&mut body, &mut one, g, 1e-3).unwrap();
    // r × F with r = (1, 0.2, 0.5), F = (0, −9.81, 0): (0.5·9.81, 0, −9.81).
    let want = Vector::new(0.5 * 9.81, 0.0, -9.81);
    assert!((body.user_torque() - want).length() < 1e-12);
    // No m3: nothing added.
    let mut body = chassis(Rotation::IDENTITY, Vector::ZERO);
    apply_m3_loads(
        &mut body,
        &mut [M3Load::new(Vector::X, 0.0).unwrap()],
        g,
        1e-3,
    )
    .unwrap();
    assert_eq!(body.user_force(), Vector::ZERO);
}

/// Absurd inputs are refused with an error before anything changes: m3 or the mount not
/// finite or m3 negative; a step of 0, NaN or beyond the core's domain; gravity not finite.
#[test]
fn absurd_inputs_are_refused_and_change_nothing() {
    for (m3, p) in [
        (f64::NAN, Vector::ZERO),
        (-1.0, Vector::ZERO),
        (f64::INFINITY, Vector::ZERO),
        (1.0, Vector::new(f64::NAN, 0.0, 0.0)),
    ] {
        assert!(M3Load::new(p, m3).is_err(), "{m3} {p:?}");
    }
    let g = Vector::new(0.0, -9.81, 0.0);
    let mut body = chassis(Rotation::IDENTITY, Vector::new(1.0, 0.0, 0.0));
    let mut loads = [M3Load::new(Vector::X, 1.0).unwrap()];
    let kept = loads;
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY, 1e308] {
        assert!(
            apply_m3_loads(&mut body, &mut loads, g, h).is_err(),
            "h = {h}"
        );
    }
    assert!(apply_m3_loads(&mut body, &mut loads, Vector::new(0.0, f64::NAN, 0.0), 1e-3).is_err());
    assert_eq!(loads, kept);
    assert_eq!(body.user_force(), Vector::ZERO);
}
