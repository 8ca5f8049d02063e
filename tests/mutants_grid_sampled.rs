//! Mutation-testing kills for `GridSampled`'s evaluation in `src/road.rs` (`locate` and the
//! cubic Hermite of `x_and_x_dot`; see `docs/mutants-core.md`). The reference is a cubic
//! polynomial road typed here: the cubic Hermite through (x, ẋ) at both ends of a step is
//! exact for a cubic, so between nodes the table must give the polynomial and its derivative
//! to rounding, at every fraction of every step.

use suspension::road::{GridSampled, Road};

/// x = a + b·t + c·t² + d·t³ (smooth, no breakpoints), and its derivative.
struct Cubic;

const A: f64 = 0.011;
const B: f64 = 0.023;
const C: f64 = -0.037;
const D: f64 = 0.053;

impl Road for Cubic {
    fn x(&self, t: f64) -> f64 {
        A + B * t + C * t * t + D * t * t * t
    }
    fn x_dot(&self, t: f64) -> f64 {
        B + 2.0 * C * t + 3.0 * D * t * t
    }
    fn describe(&self) -> String {
        "cubic".into()
    }
}

/// Between the nodes of a 0.3 s grid (h ≠ 1, so that h·ẋ and ẋ/h differ from ẋ) the table is
/// the cubic and its derivative. Bounds 2e-16 m and 1e-15 m/s: measured worst 1.4e-16 m and
/// 6.7e-16 m/s (rounding of values up to 0.23 m; ×≈1.5); a wrong coefficient or fraction is
/// off by far more.
#[test]
fn between_nodes_the_table_is_the_cubic_through_them() {
    let h = 0.3;
    let nodes = 8;
    let tab = GridSampled::new(&Cubic, h, nodes).expect("tabulated");
    let (mut worst_x, mut worst_v) = (0.0_f64, 0.0_f64);
    for k in 0..nodes - 1 {
        for s in [1e-9, 0.013, 0.25, 0.5, 0.61, 0.875, 0.999_999] {
            let t = (k as f64 + s) * h;
            let (x, v) = tab.x_and_x_dot(t);
            assert_eq!((tab.x(t), tab.x_dot(t)), (x, v), "t = {t}");
            worst_x = worst_x.max((x - Cubic.x(t)).abs());
            worst_v = worst_v.max((v - Cubic.x_dot(t)).abs());
            assert!(
                (x - Cubic.x(t)).abs() <= 2e-16,
                "x at t = {t}: {x} vs {}",
                Cubic.x(t)
            );
            assert!(
                (v - Cubic.x_dot(t)).abs() <= 1e-15,
                "ẋ at t = {t}: {v} vs {}",
                Cubic.x_dot(t)
            );
        }
    }
    eprintln!("worst: x {worst_x:e} m, ẋ {worst_v:e} m/s");
    // On a node (written k·h) the road's own values, bit for bit; beyond the last node held.
    for k in 0..nodes {
        let t = k as f64 * h;
        assert_eq!(tab.x_and_x_dot(t), (Cubic.x(t), Cubic.x_dot(t)), "node {k}");
    }
    let end = (nodes - 1) as f64 * h;
    let held = (Cubic.x(end), Cubic.x_dot(end));
    for t in [end + 1e-9, end + 0.5 * h, end + 7.3 * h] {
        assert_eq!(tab.x_and_x_dot(t), held, "t = {t}");
    }
}

/// On a node written k·h the table gives the road's own values bit for bit, also where
/// (k·h)/h rounds below k (at h = 0.7 s: k = 3, 6, 12, 24, 29, 48, …, so that the floor is
/// the node before and only the node test finds the node). Exact: no tolerance.
#[test]
fn on_every_node_the_table_is_the_road_bit_for_bit() {
    let h = 0.7;
    let nodes = 100;
    let tab = GridSampled::new(&Cubic, h, nodes).expect("tabulated");
    let below = (1..nodes)
        .filter(|&k| ((k as f64 * h) / h).floor() < k as f64)
        .count();
    assert!(below >= 5, "{below} nodes whose quotient rounds below");
    for k in 0..nodes {
        let t = k as f64 * h;
        assert_eq!(tab.x_and_x_dot(t), (Cubic.x(t), Cubic.x_dot(t)), "node {k}");
    }
}
