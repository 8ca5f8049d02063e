//! The slack tyre's piece stepping at its edges (`src/lift_off.rs`,
//! `SlackTire::advance_piece`), written to kill the two mutants of `advance_piece_reading` that
//! mut9a left (docs/mutants-core.md, `mutC-work`): the piece loop's `while a < b` (`:401:17`,
//! `<` → `<=`: a piece of length zero, and a switch bracketed exactly at the piece's end) and
//! the switch-at-once rule's `margin_rate(…) < 0.0` (`:428:87`, `<` → `<=`: a piece starting at
//! a margin of exactly 0 whose rate is exactly 0). The references are the CS car's equations
//! (1)–(3) typed again and integrated by RK4, the clipped contact's margins typed again, and the
//! definition of a piece (advancing over nothing changes nothing).

use nalgebra::SVector;
use suspension::lift_off::SlackTire;
use suspension::road::Road;
use suspension::{ChangingStiffnessModel, ChangingStiffnessParams};

// Table 1, typed again (c2 is each test's).
const M1: f64 = 200.0;
const M2: f64 = 12.0;
const M3: f64 = 1.0;
const K1: f64 = 5190.0;
const K2: f64 = 49050.0;
const K3: f64 = 365_600.0;
const C1: f64 = 2239.2128;
const W: f64 = (M1 + M2 + M3) * 9.80665;

/// ṡ of the state [z, ż, z1, ż1, y, ẏ] (deviations from the static equilibrium) by Newton's
/// law on each mass, on a flat road at 0, tyre damping `c2`: on the road the tyre pushes
/// −k3·y − c2·ẏ from its static load; in the air it carries nothing, so the wheel loses the
/// static load W it held.
fn newton(c2: f64, air: bool, s: &[f64; 6]) -> [f64; 6] {
    let [z, zd, z1, z1d, y, yd] = *s;
    let spring1 = K1 * (z - y);
    let spring2 = K2 * (z - z1);
    let damper = C1 * (z1d - yd);
    let tyre = if air { W } else { K3 * y + c2 * yd };
    [
        zd,
        (-spring1 - spring2) / M1,
        z1d,
        (spring2 - damper) / M3,
        yd,
        (spring1 + damper - tyre) / M2,
    ]
}

/// One RK4 step of `newton` over `dt`.
fn rk4(c2: f64, air: bool, s: &[f64; 6], dt: f64) -> [f64; 6] {
    let add = |a: &[f64; 6], b: &[f64; 6], k: f64| -> [f64; 6] {
        std::array::from_fn(|i| a[i] + k * b[i])
    };
    let k1 = newton(c2, air, s);
    let k2 = newton(c2, air, &add(s, &k1, dt / 2.0));
    let k3 = newton(c2, air, &add(s, &k2, dt / 2.0));
    let k4 = newton(c2, air, &add(s, &k3, dt));
    std::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// The contact margin typed again: the tyre's compressive force W − k3·y − c2·ẏ (flat road).
fn contact_margin(c2: f64, s: &[f64; 6]) -> f64 {
    W - (K3 * s[4] + c2 * s[5])
}

/// The air margin typed again: max(−k3·δ, −(k3·δ + c2·δ̇)) from the static load, δ the tyre's
/// compression W/k3 − y.
fn air_margin(c2: f64, s: &[f64; 6]) -> f64 {
    let spring = K3 * s[4];
    (spring - W).max(spring + c2 * s[5] - W)
}

/// The reference piece from `start` in contact over [0, h]: RK4 at `n` steps, the lift-off
/// (the contact margin falling through 0 after it has been positive) bisected to 1e-15 s, then
/// the air. Returns the state at h and the lift-off instant (NaN if none); panics if the
/// wheel lands again.
fn reference(c2: f64, start: [f64; 6], h: f64, n: usize) -> ([f64; 6], f64) {
    let dt = h / n as f64;
    let (mut r, mut flying, mut armed, mut lift) = (start, false, false, f64::NAN);
    for i in 0..n {
        let t = i as f64 * dt;
        let next = rk4(c2, flying, &r, dt);
        if !flying && armed && contact_margin(c2, &next) < 0.0 {
            let (mut lo, mut hi) = (0.0, dt);
            while hi - lo > 1e-15 {
                let mid = 0.5 * (lo + hi);
                if contact_margin(c2, &rk4(c2, false, &r, mid)) >= 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at = rk4(c2, false, &r, hi);
            r = rk4(c2, true, &at, dt - hi);
            (flying, lift) = (true, t + hi);
        } else {
            r = next;
        }
        armed |= contact_margin(c2, &r) > 0.0;
        if flying {
            assert!(air_margin(c2, &r) > 0.0, "the reference wheel lands at {t}");
        }
    }
    (r, lift)
}

/// The largest difference of `s` from `r`, relative to each component (at least 1 mm, 1 mm/s).
fn error(s: &SVector<f64, 6>, r: &[f64; 6]) -> f64 {
    (0..6)
        .map(|i| (s[i] - r[i]).abs() / r[i].abs().max(1e-3))
        .fold(0.0, f64::max)
}

/// A flat road at height 0.
struct Flat;

impl Road for Flat {
    fn x(&self, _t: f64) -> f64 {
        0.0
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn describe(&self) -> String {
        "flat".into()
    }
}

/// The CS car of Table 1 with tyre damping `c2`.
fn car(c2: f64) -> ChangingStiffnessModel {
    ChangingStiffnessModel::new(ChangingStiffnessParams {
        c2,
        ..Default::default()
    })
}

/// A piece of length zero (a = b) is no motion: the state and the contact mode come back bit
/// for bit, whatever the state, even one whose margin is negative in its mode (the tyre pulling
/// on the road, a wheel in the road in the air), where a step of any length would switch, and
/// whether or not the piece is flagged as a whole step (`full`). (`:401:17`, `a < b` → `<=`,
/// runs one pass over [a, a]: with `full` = None its exponential of length 0 is refused,
/// `InvalidStep(0)`; with Some(dt) it advances a whole step.)
#[test]
fn a_piece_of_length_zero_changes_nothing() {
    let states = [
        // At rest, in static equilibrium.
        [0.0; 6],
        // Moving, the tyre compressed.
        [0.01, 0.2, -0.003, 0.5, -0.002, 0.3],
        // The wheel 2 cm up, flying up: the tyre would pull (contact margin < 0).
        [0.01, 0.2, -0.003, 0.5, 0.02, 0.7],
        // The wheel 1 cm into the road: in the air it would land (air margin < 0).
        [0.003, -0.05, 0.012, 0.9, -0.01, -0.25],
    ];
    let mut st = SlackTire::new(car(100.0));
    let mut saw_negative = [false; 2];
    for s0 in states {
        for airborne0 in [false, true] {
            let sv = SVector::<f64, 6>::from(s0);
            let m = st.contact_margin(airborne0, C1, &sv, 0.0, 0.0);
            saw_negative[airborne0 as usize] |= m < 0.0;
            for t in [0.0, 0.25, 1234.5] {
                for full in [None, Some(1e-3)] {
                    let (mut s, mut airborne) = (sv, airborne0);
                    st.advance_piece(&Flat, &mut airborne, C1, &mut s, t, t, full)
                        .unwrap_or_else(|e| panic!("{s0:?} air {airborne0} at {t}: {e}"));
                    // Exact: nothing is computed on the state.
                    assert_eq!(s, sv, "{s0:?} air {airborne0} at {t}, {full:?}");
                    assert_eq!(airborne, airborne0, "{s0:?} at {t}, {full:?}");
                }
            }
        }
    }
    assert_eq!(
        saw_negative,
        [true, true],
        "a state failing its mode in each mode"
    );
}

/// A piece that ends exactly at its lift-off: the car of Table 1 at rest in static equilibrium
/// on a flat road but for the body rising at 2 m/s; the body drags m3 up through k2, and the
/// damper drags the wheel off the road 21.9 ms in. The piece [0, b] for the smallest b (found
/// here by bisection on f64s) whose end is in the air has its lift-off bracketed within its
/// last 1e-12·b, so the switch search returns the piece's end itself: the piece ends there, in
/// the air, the whole piece having been in contact (one f64 earlier it ends on the road).
/// Reference: RK4 of Newton's law at 0.2 µs, the lift-off bisected to 1e-15 s: b within
/// 2e-14 s of it (measured 2.1e-16 s; the reference's state is good to ~1e-13 relative, a
/// margin error of ~1e-9 N over a rate of ~1e5 N/s) and the state within 3e-13 relative
/// (measured 4.1e-14). (`:401:17`,
/// `a < b` → `<=`, runs one more pass there, over [b, b]: `InvalidStep(0)`.)
#[test]
fn a_piece_ending_exactly_at_its_lift_off_ends_there_in_the_air() {
    let c2 = 100.0;
    let start = [0.0, 2.0, 0.0, 0.0, 0.0, 0.0];
    let mut st = SlackTire::new(car(c2));
    let ends_in_air = |st: &mut SlackTire<ChangingStiffnessModel, 6>, b: f64| {
        let (mut s, mut airborne) = (SVector::<f64, 6>::from(start), false);
        st.advance_piece(&Flat, &mut airborne, C1, &mut s, 0.0, b, None)
            .unwrap_or_else(|e| panic!("piece [0, {b:e}]: {e}"));
        (airborne, s)
    };
    let (mut lo, mut hi) = (1e-3, 0.03);
    assert!(!ends_in_air(&mut st, lo).0 && ends_in_air(&mut st, hi).0);
    // Bisection on the f64s between lo and hi (their bits are ordered as the values).
    while hi.to_bits() - lo.to_bits() > 1 {
        let mid = f64::from_bits(lo.to_bits() + (hi.to_bits() - lo.to_bits()) / 2);
        if ends_in_air(&mut st, mid).0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let (air, s) = ends_in_air(&mut st, hi);
    assert!(air && !ends_in_air(&mut st, lo).0);
    // The reference: in contact over [0, hi] (RK4 to hi; its lift-off from a longer run).
    let n = (hi / 0.2e-6).round() as usize;
    let (r_end, _) = reference(c2, start, hi, n);
    let (_, lift) = reference(c2, start, 0.023, 115_000);
    let e = error(&s, &r_end);
    println!(
        "piece end {hi:e} s, reference lift-off {lift:e} s (difference {:e}), error {e:e}, \
         contact margin at the end {:e}",
        hi - lift,
        contact_margin(c2, &r_end)
    );
    assert!((hi - lift).abs() < 2e-14, "{hi:e} vs {lift:e}");
    assert!(e < 3e-13, "{e:e}");
}

/// A piece that starts with the tyre exactly unloaded and not unloading: c2 = 0 (Table 1 but
/// for the tyre damping; a range the parameters allow), the wheel raised by the static tyre
/// deflection y0 (k3·y0 = W to the bit, so the contact margin W − k3·y0 is exactly 0) and at
/// rest on a flat road (so the margin's rate −k3·ẏ is exactly 0), the rest of the car at the
/// wheel's height, the body rising at 4 m/s. The wheel first falls onto the tyre (ÿ = −W/m2:
/// the margin rises as k3·W/m2·τ²/2), so contact holds, until the damper, dragged up by m3 and
/// the body, pulls it off the road 19.6 ms in; it then flies to the piece's end (22 ms).
/// Reference: RK4 of Newton's law at 0.5 µs, the lift-off bisected to 1e-15 s, no landing after
/// it (checked): the state within 1e-13 relative (measured 3.4e-14; a wheel flying the whole
/// piece is centimetres off). Only a margin that is
/// falling fails at once: switching there (`:428:87`, `<` → `<=`, rate 0 counted as falling)
/// flies the wheel from 0 and, the air margin's rate being 0 too, chatters to the loop's guard
/// and flies the whole piece.
#[test]
fn a_piece_starting_at_zero_margin_and_zero_rate_holds_while_the_margin_rises() {
    let model = car(0.0);
    let mut st = SlackTire::new(model);
    let w = st.static_load();
    assert_eq!(w, W, "the static load typed again");
    // The y0 nearest W/k3 with k3·y0 = W exactly (k3·ulp(y0) < ulp(W): one exists).
    let mut y0 = W / K3;
    for _ in 0..8 {
        if K3 * y0 == W {
            break;
        }
        y0 = if K3 * y0 < W {
            f64::from_bits(y0.to_bits() + 1)
        } else {
            f64::from_bits(y0.to_bits() - 1)
        };
    }
    assert_eq!(K3 * y0, W);
    let start = [y0, 4.0, y0, 0.0, y0, 0.0];
    let sv = SVector::<f64, 6>::from(start);
    assert_eq!(st.contact_margin(false, C1, &sv, 0.0, 0.0), 0.0);
    let h = 22e-3;
    let (mut s, mut airborne) = (sv, false);
    st.advance_piece(&Flat, &mut airborne, C1, &mut s, 0.0, h, None)
        .unwrap();
    let (r, lift) = reference(0.0, start, h, 44_000);
    let e = error(&s, &r);
    println!("lift-off at {lift:e} s, airborne {airborne}, error {e:e}");
    assert!(airborne && lift > 0.5 * h && lift < h, "{lift:e}");
    assert!(e < 1e-13, "{e:e}");
}
