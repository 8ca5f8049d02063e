//! The full car's tipping height and the validation that refuses a car that falls over
//! (`src/full_car.rs`: `FullCarParams::tip_over_height`, `lever_arms`, `tilt_moment`,
//! `validate`), written to kill the mutants `cargo mutants --in-diff` leaves in the code changed
//! since `9292b53` (docs/mutants-core.md, `mutC-work`).
//!
//! The reference is the static stability condition derived here from the geometry, computed
//! by another route than the library's (its closed-form eigenvalue of a Schur complement):
//!
//! The body rests on four corners at (xᵢ, yᵢ) from its centre of mass (x forward, y right; the
//! centre of mass a behind the front axle, b = L − a ahead of the rear one and e right of the
//! centre line, so FL (a, −t_f/2 − e), FR (a, t_f/2 − e), RL (−b, −t_r/2 − e),
//! RR (−b, t_r/2 − e)). Statically each corner is the main spring k1 in series with the tyre k3,
//! kᵢ = k1·k3/(k1 + k3): the k2 branch reaches the wheel only through m3 and the damper c1, which
//! carries no force at rest. A small heave w, pitch θ and roll φ compress corner i by
//! w + xᵢ·θ + yᵢ·φ (to first order, up to the signs of θ and φ, which square away), so the
//! springs store ½·Σ kᵢ·(w + xᵢθ + yᵢφ)² = ½·qᵀKq, K = Σ kᵢ·aᵢaᵢᵀ with aᵢ = (1, xᵢ, yᵢ). The
//! weight W = (m + Σm3)·g (the struts carry the body and the m3s) at height h above the
//! struts' support drops by h·(1 − cos α) ≈ ½·h·α² when tilted by α in pitch or roll: the
//! potential −½·W·h·(θ² + φ²). The car is statically stable (the rest state a minimum of the
//! potential energy) while K − W·h·diag(0, 1, 1) is positive definite; it falls over from the
//! smallest h where that fails. The reference finds that h by bisection on a Cholesky
//! factorisation of the 3 × 3 matrix typed here.

use suspension::full_car::{FullCarCorner, FullCarModel, FullCarParams};
use suspension::params::GRAVITY;

/// The corners' positions (x forward, y right) from the centre of mass, typed from the
/// geometry (the module's comment), FL, FR, RL, RR.
fn positions(p: &FullCarParams) -> [[f64; 2]; 4] {
    let (a, e) = (p.cg_to_front_axle, p.cg_lateral_offset);
    let b = p.wheelbase - a;
    let (tf, tr) = (p.front_track, p.rear_track);
    [
        [a, -tf / 2.0 - e],
        [a, tf / 2.0 - e],
        [-b, -tr / 2.0 - e],
        [-b, tr / 2.0 - e],
    ]
}

/// The static stiffness K in (heave, pitch, roll) (the module's comment).
fn stiffness(p: &FullCarParams) -> [[f64; 3]; 3] {
    let mut k = [[0.0; 3]; 3];
    for (c, [x, y]) in p.corners.iter().zip(positions(p)) {
        let (k1, k3) = (c.shock.k1, c.tyre.k);
        // Springs in series: 1/kᵢ = 1/k1 + 1/k3; a corner with either spring 0 holds nothing.
        let ki = if k1 == 0.0 || k3 == 0.0 {
            0.0
        } else {
            1.0 / (1.0 / k1 + 1.0 / k3)
        };
        let arm = [1.0, x, y];
        for i in 0..3 {
            for j in 0..3 {
                k[i][j] += ki * arm[i] * arm[j];
            }
        }
    }
    k
}

/// The weight the struts carry, W = (m + Σm3)·g \[N\].
fn weight(p: &FullCarParams) -> f64 {
    (p.sprung_mass + p.corners.iter().map(|c| c.shock.m3).sum::<f64>()) * GRAVITY
}

/// Whether the symmetric 3 × 3 matrix `m` is positive definite (Cholesky: every pivot > 0).
fn positive_definite(m: [[f64; 3]; 3]) -> bool {
    let mut l = [[0.0; 3]; 3];
    for j in 0..3 {
        let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..3 {
            l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
        }
    }
    true
}

/// The reference tipping height: the smallest h where K − W·h·diag(0, 1, 1) stops being
/// positive definite, bisected to 1e-14 relative (∞ if K's heave stiffness is 0: then there is
/// nothing to tip against, as the library defines it).
fn reference_tip(p: &FullCarParams) -> f64 {
    let k = stiffness(p);
    if k[0][0] == 0.0 {
        return f64::INFINITY;
    }
    let w = weight(p);
    let stable = |h: f64| {
        let mut m = k;
        m[1][1] -= w * h;
        m[2][2] -= w * h;
        positive_definite(m)
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    while stable(hi) {
        (lo, hi) = (hi, 2.0 * hi);
    }
    while hi - lo > 1e-14 * hi {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A corner of Table 1 with main spring `k1` and tyre `k3`, m3 `m3`.
fn corner(k1: f64, k3: f64, m3: f64) -> FullCarCorner {
    let mut c = FullCarCorner::default();
    c.shock.k1 = k1;
    c.tyre.k = k3;
    c.shock.m3 = m3;
    c
}

/// Cars where every term of K matters: the default (symmetric, roll softer), one whose pitch
/// is softer (short and wide), and asymmetric ones: the centre of mass off the middle in both
/// directions, unequal tracks, corners of different stiffness and m3, a corner whose main spring
/// is 0 (it holds nothing), one whose tyre is 0, one with neither.
fn cars() -> Vec<(&'static str, FullCarParams)> {
    let d = FullCarParams::default();
    vec![
        ("default", d),
        (
            "short and wide",
            FullCarParams {
                wheelbase: 1.2,
                cg_to_front_axle: 0.6,
                front_track: 2.4,
                rear_track: 2.4,
                ..d
            },
        ),
        (
            "off centre, unequal tracks",
            FullCarParams {
                cg_to_front_axle: 0.9,
                cg_lateral_offset: 0.12,
                front_track: 1.6,
                rear_track: 1.4,
                corners: [
                    corner(5190.0, 365_600.0, 1.0),
                    corner(6000.0, 300_000.0, 1.5),
                    corner(4000.0, 365_600.0, 0.5),
                    corner(7000.0, 250_000.0, 2.0),
                ],
                ..d
            },
        ),
        (
            "a corner without a main spring",
            FullCarParams {
                cg_to_front_axle: 1.7,
                cg_lateral_offset: -0.2,
                front_track: 1.5,
                rear_track: 1.7,
                corners: [
                    corner(0.0, 365_600.0, 1.0),
                    corner(8000.0, 365_600.0, 1.0),
                    corner(5190.0, 300_000.0, 1.0),
                    corner(30_000.0, 200_000.0, 3.0),
                ],
                ..d
            },
        ),
        (
            "a corner without a tyre",
            FullCarParams {
                cg_to_front_axle: 0.8,
                cg_lateral_offset: 0.25,
                corners: [
                    corner(6000.0, 365_600.0, 1.0),
                    corner(8000.0, 365_600.0, 1.0),
                    corner(5190.0, 0.0, 1.0),
                    corner(9000.0, 200_000.0, 3.0),
                ],
                ..d
            },
        ),
        (
            "a corner with neither spring",
            FullCarParams {
                cg_to_front_axle: 1.1,
                corners: [
                    corner(5190.0, 365_600.0, 1.0),
                    corner(5190.0, 365_600.0, 1.0),
                    corner(5190.0, 365_600.0, 1.0),
                    corner(0.0, 0.0, 1.0),
                ],
                ..d
            },
        ),
        (
            "pitch and roll close, coupled",
            FullCarParams {
                wheelbase: 1.6,
                cg_to_front_axle: 0.5,
                cg_lateral_offset: 0.3,
                front_track: 1.5,
                rear_track: 1.8,
                corners: [
                    corner(9000.0, 365_600.0, 1.0),
                    corner(3000.0, 365_600.0, 1.0),
                    corner(3000.0, 365_600.0, 1.0),
                    corner(9000.0, 365_600.0, 1.0),
                ],
                ..d
            },
        ),
    ]
}

/// The tipping height against the reference for every car: within 1e-14 relative (the
/// reference's bisection brackets it to 1e-14 and returns the middle; the library's closed form
/// rounds in a few ulps; measured 2.7e-15 at worst). For the default car also
/// against the closed form of a symmetric car: pitch k·L², roll k·(t_f² + t_r²)/2 (equal corners
/// k, centred: heave couples to neither), their smaller over W.
#[test]
fn the_tipping_height_is_where_the_static_stiffness_stops_holding_the_weight() {
    let mut worst = 0.0f64;
    for (name, p) in cars() {
        // Each test car is valid at its own height, 0.
        assert_eq!(p.cg_height, 0.0, "{name}");
        p.validate()
            .unwrap_or_else(|e| panic!("{name} at height 0: {e}"));
        let (got, want) = (p.tip_over_height(), reference_tip(&p));
        let e = (got - want).abs() / want;
        println!("{name}: tip {got} m, reference {want} m, relative {e:e}");
        worst = worst.max(e);
        assert!(e < 1e-14, "{name}: {got} vs {want}");
    }
    println!("worst {worst:e}");
    let p = FullCarParams::default();
    let c = &p.corners[0];
    let k = c.shock.k1 * c.tyre.k / (c.shock.k1 + c.tyre.k);
    let pitch = k * p.wheelbase * p.wheelbase;
    let roll = k * (p.front_track.powi(2) + p.rear_track.powi(2)) / 2.0;
    let closed = pitch.min(roll) / weight(&p);
    assert!((p.tip_over_height() - closed).abs() < 1e-12 * closed);
    let wide = &cars()[1].1;
    let c = &wide.corners[0];
    let k = c.shock.k1 * c.tyre.k / (c.shock.k1 + c.tyre.k);
    let pitch = k * wide.wheelbase * wide.wheelbase;
    let roll = k * (wide.front_track.powi(2) + wide.rear_track.powi(2)) / 2.0;
    assert!(pitch < roll, "the short, wide car is softer in pitch");
    let closed = pitch / weight(wide);
    assert!((wide.tip_over_height() - closed).abs() < 1e-12 * closed);
}

/// A car with no static stiffness in heave (k1 = 0 at every corner: nothing holds the body up
/// statically) has no tipping height: ∞, and any height is accepted.
#[test]
fn a_car_without_main_springs_never_tips() {
    let d = FullCarParams::default();
    let p = FullCarParams {
        corners: [corner(0.0, 365_600.0, 1.0); 4],
        ..d
    };
    assert_eq!(p.tip_over_height(), f64::INFINITY);
    assert_eq!(reference_tip(&p), f64::INFINITY);
    for h in [0.0, 1.0, 1e4] {
        FullCarParams { cg_height: h, ..p }
            .validate()
            .unwrap_or_else(|e| panic!("{h}: {e}"));
    }
}

/// The validation refuses a car from its tipping height up, exactly: the f64 below it is
/// accepted, the height itself and the one above are refused (naming `cg_height` and the
/// tipping height), for every test car, through `validate` and `FullCarModel::new`.
#[test]
fn a_car_is_refused_from_its_tipping_height_up() {
    for (name, p) in cars() {
        let tip = p.tip_over_height();
        assert!(
            (tip - reference_tip(&p)).abs() < 1e-14 * tip,
            "{name}: the tipping height is the reference's (the test above)"
        );
        let below = f64::from_bits(tip.to_bits() - 1);
        let above = f64::from_bits(tip.to_bits() + 1);
        FullCarParams {
            cg_height: below,
            ..p
        }
        .validate()
        .unwrap_or_else(|e| panic!("{name} just below {tip}: {e}"));
        for h in [tip, above, 2.0 * tip] {
            let e = FullCarParams { cg_height: h, ..p }
                .validate()
                .expect_err(&format!("{name}: {h} m accepted, tip {tip}"))
                .to_string();
            assert!(
                e.contains("cg_height")
                    && e.contains("falls over")
                    && e.contains(&format!("{tip:.4}")),
                "{name}: {e}"
            );
            assert!(FullCarModel::new(FullCarParams { cg_height: h, ..p }).is_err());
        }
    }
}

/// `lever_arms` of the parameters (now the model's too) are the corners' positions typed from
/// the geometry, exactly (the same two operations each), for every test car.
#[test]
fn the_lever_arms_are_the_corners_positions_from_the_centre_of_mass() {
    for (name, p) in cars() {
        let want = positions(&p);
        assert_eq!(p.lever_arms(), want, "{name}");
        let model = FullCarModel::new(p).unwrap();
        assert_eq!(model.lever_arms(), want, "{name}");
    }
}
