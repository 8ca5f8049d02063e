//! Road profiles (`src/road.rs`) against their closed forms typed again here, written to kill
//! the mutants `cargo mutants --file src/road.rs` leaves (docs/mutants-core.md): every
//! comparison, every branch of the grid-step snapping, every error message, the ISO 8608
//! synthesis rebuilt from its definition.

use std::f64::consts::PI;
use std::io::Write;
use suspension::road::{
    Bump, Chirp, GridStep, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step, ISO_N0, MAX_CSV_BYTES,
};

/// A road with breakpoints at fixed times, reported whatever interval is asked (it ignores the
/// trait's "open interval (t0, t1)"), to reach every branch of [`GridStep::new`]; it uses the
/// trait's default `x_left`, `x_dot_left`, `x_and_x_dot`.
struct Kinks(Vec<f64>);

impl Road for Kinks {
    fn x(&self, t: f64) -> f64 {
        3.0 * t + 1.0
    }
    fn x_dot(&self, t: f64) -> f64 {
        t * t - 2.0
    }
    fn breakpoints(&self, _t0: f64, _t1: f64) -> Vec<f64> {
        self.0.clone()
    }
    fn describe(&self) -> String {
        "kinks".into()
    }
}

/// A road with no breakpoints of its own: the trait's default `breakpoints`.
struct Ramp;

impl Road for Ramp {
    fn x(&self, t: f64) -> f64 {
        t
    }
    fn x_dot(&self, _t: f64) -> f64 {
        1.0
    }
    fn describe(&self) -> String {
        "ramp".into()
    }
}

fn grid(
    start: f64,
    end: f64,
    cuts: Vec<f64>,
    end_is_breakpoint: bool,
    end_sample: f64,
) -> GridStep {
    GridStep {
        start,
        end,
        cuts,
        end_is_breakpoint,
        end_sample,
    }
}

#[test]
fn trait_defaults_read_x_and_x_dot() {
    let k = Kinks(vec![]);
    for t in [-1.5, 0.0, 0.25, 2.0] {
        assert_eq!(k.x_left(t), 3.0 * t + 1.0);
        assert_eq!(k.x_dot_left(t), t * t - 2.0);
        assert_eq!(k.x_and_x_dot(t), (3.0 * t + 1.0, t * t - 2.0));
    }
    assert!(Ramp.breakpoints(-10.0, 10.0).is_empty());
    assert_eq!(Ramp.describe(), "ramp");
}

#[test]
fn grid_step_without_breakpoints_is_the_plain_step() {
    assert_eq!(
        GridStep::new(&Ramp, 0.2, 0.3),
        grid(0.2, 0.3, vec![], false, 0.3)
    );
    let far = Kinks(vec![]);
    assert_eq!(
        GridStep::new(&far, 1.0, 1.5),
        grid(1.0, 1.5, vec![], false, 1.5)
    );
}

#[test]
fn grid_step_snaps_breakpoints_within_snap_times_the_step() {
    // Step [0.5, 0.501]: tol = 1e-6 · 1e-3 = 1e-9 (neither 1e-6 / 1e-3 nor 1e-6 + 1e-3).
    let (t0, t1) = (0.5, 0.501);
    let tol = GridStep::SNAP * (t1 - t0);
    assert!((tol - 1e-9).abs() < 1e-20);
    // Just after t0 (inside the tolerance): the start moves onto it, nothing is cut.
    let b = t0 + 0.4 * tol;
    assert_eq!(
        GridStep::new(&Kinks(vec![b]), t0, t1),
        grid(b, t1, vec![], false, t1)
    );
    // Just before t0: the same, the step starts there.
    let b = t0 - 0.4 * tol;
    assert_eq!(
        GridStep::new(&Kinks(vec![b]), t0, t1),
        grid(b, t1, vec![], false, t1)
    );
    // Just before t1: the end is read at the breakpoint, the end sample at t1.
    let b = t1 - 0.4 * tol;
    assert_eq!(
        GridStep::new(&Kinks(vec![b]), t0, t1),
        grid(t0, b, vec![], true, t1)
    );
    // Just after t1: the end stays t1, the end sample is read at the breakpoint.
    let b = t1 + 0.4 * tol;
    assert_eq!(
        GridStep::new(&Kinks(vec![b]), t0, t1),
        grid(t0, t1, vec![], true, b)
    );
    // Outside the tolerance but inside the step: a cut, in order.
    let (c1, c2) = (t0 + 3.0 * tol, t0 + 0.5e-3);
    assert_eq!(
        GridStep::new(&Kinks(vec![c1, c2]), t0, t1),
        grid(t0, t1, vec![c1, c2], false, t1)
    );
    // Outside the step and the tolerance: ignored (a road that reports too much).
    let out = Kinks(vec![t0 - 3.0 * tol, t1 + 3.0 * tol, 7.0]);
    assert_eq!(GridStep::new(&out, t0, t1), grid(t0, t1, vec![], false, t1));
}

#[test]
fn grid_step_tolerance_is_inclusive() {
    // Step [0, 1]: tol = 1e-6 exactly, and |b − t| = 1e-6 exactly for b = ±1e-6 around 0.
    let b = 1e-6;
    assert_eq!(
        GridStep::new(&Kinks(vec![b]), 0.0, 1.0),
        grid(b, 1.0, vec![], false, 1.0)
    );
    let b = -1e-6;
    assert_eq!(
        GridStep::new(&Kinks(vec![b]), -1.0, 0.0),
        grid(-1.0, b, vec![], true, 0.0)
    );
}

#[test]
fn grid_step_asks_the_road_over_the_widened_interval() {
    // A real road (Step: breakpoints only in the open interval asked) just outside the node:
    // only found if GridStep asks over (t0 − tol, t1 + tol).
    let (t0, t1) = (0.499, 0.5);
    let tol = 1e-9;
    let s = Step {
        amplitude: 0.01,
        time: t0 - 0.5 * tol,
    };
    assert_eq!(
        GridStep::new(&s, t0, t1),
        grid(s.time, t1, vec![], false, t1)
    );
    let s = Step {
        amplitude: 0.01,
        time: t1 + 0.5 * tol,
    };
    assert_eq!(
        GridStep::new(&s, t0, t1),
        grid(t0, t1, vec![], true, s.time)
    );
    // A sampled road's sample at the node itself (asked over the widened interval).
    let r = SampledRoad::new(vec![0.0, 0.5, 1.0], vec![0.0, 1.0, 0.0], "r").unwrap();
    assert_eq!(GridStep::new(&r, t0, t1), grid(t0, 0.5, vec![], true, 0.5));
    assert_eq!(
        GridStep::new(&r, 0.5, 0.501),
        grid(0.5, 0.501, vec![], false, 0.501)
    );
    assert_eq!(
        GridStep::new(&r, 0.2, 0.7),
        grid(0.2, 0.7, vec![0.5], false, 0.7)
    );
}

#[test]
fn step_is_right_continuous_with_a_left_limit() {
    let s = Step {
        amplitude: -0.03,
        time: 0.5,
    };
    assert_eq!(
        Step::default(),
        Step {
            amplitude: 0.01,
            time: 0.0
        }
    );
    assert_eq!((s.x(0.4), s.x(0.5), s.x(0.6)), (0.0, -0.03, -0.03));
    assert_eq!(
        (s.x_left(0.4), s.x_left(0.5), s.x_left(0.6)),
        (0.0, 0.0, -0.03)
    );
    assert_eq!(
        (s.x_dot(0.5), s.x_dot_left(0.5), s.x_dot(3.0)),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(s.x_and_x_dot(0.7), (-0.03, 0.0));
    assert_eq!(s.breakpoints(0.0, 1.0), vec![0.5]);
    for (t0, t1) in [(0.5, 1.0), (0.0, 0.5), (0.6, 1.0), (0.0, 0.4), (0.5, 0.5)] {
        assert!(s.breakpoints(t0, t1).is_empty(), "({t0}, {t1})");
    }
    assert_eq!(s.describe(), "step -0.03 m at t = 0.5 s");
}

#[test]
fn sine_starts_at_zero_with_a_kink_in_velocity() {
    let s = Sine {
        amplitude: 0.02,
        frequency: 1.5,
    };
    let w = 2.0 * PI * 1.5;
    for t in [0.01, 0.1, 0.37, 2.0] {
        assert!((s.x(t) - 0.02 * (w * t).sin()).abs() < 1e-17);
        assert!((s.x_dot(t) - 0.02 * w * (w * t).cos()).abs() < 1e-15);
        assert_eq!(s.x_dot_left(t), s.x_dot(t));
    }
    // Before the start: at rest (the formula would give −A·sin, A·ω·cos there).
    assert_eq!(
        (s.x(-0.1), s.x_dot(-0.1), s.x_dot_left(-0.1)),
        (0.0, 0.0, 0.0)
    );
    // At t = 0: ẋ jumps from 0 (left) to A·ω (right).
    assert_eq!(s.x_dot_left(0.0), 0.0);
    assert!((s.x_dot(0.0) - 0.02 * w).abs() < 1e-15);
    assert_eq!(s.breakpoints(-1.0, 1.0), vec![0.0]);
    for (t0, t1) in [(0.0, 1.0), (-1.0, 0.0), (0.1, 1.0), (-1.0, -0.1)] {
        assert!(s.breakpoints(t0, t1).is_empty(), "({t0}, {t1})");
    }
    assert_eq!(s.describe(), "sine 0.02 m at 1.5 Hz");
}

#[test]
fn chirp_sweeps_then_holds() {
    // T = 2.5 s (2T ≠ 2 + T) and a phase at the end, 2π·6.625, whose cosine is not ±1.
    let c = Chirp {
        amplitude: 0.01,
        f0: 1.0,
        f1: 4.3,
        duration: 2.5,
    };
    // Phase 2π(f0 t + (f1 − f0) t²/(2T)), instantaneous frequency f0 + (f1 − f0) t/T.
    let phase = |t: f64| 2.0 * PI * (t + 3.3 * t * t / 5.0);
    let freq = |t: f64| 1.0 + 1.32 * t;
    for t in [0.1, 0.7, 1.3, 1.9, 2.4] {
        assert!((c.x(t) - 0.01 * phase(t).sin()).abs() < 1e-15, "{t}");
        let v = 0.01 * 2.0 * PI * freq(t) * phase(t).cos();
        assert!((c.x_dot(t) - v).abs() < 1e-14, "{t}");
        assert_eq!(c.x_dot_left(t), c.x_dot(t));
    }
    // Held at the ends: x at the end of the sweep, 0 before the start.
    assert_eq!(c.x(-0.5), 0.0);
    assert!((c.x(3.0) - 0.01 * phase(2.5).sin()).abs() < 1e-15);
    assert_eq!(c.x(3.0), c.x(2.5));
    // ẋ: right limits 0 at the end (the road is flat after it), A·2π·f0 at the start.
    assert_eq!((c.x_dot(-0.1), c.x_dot(2.5), c.x_dot(3.5)), (0.0, 0.0, 0.0));
    assert!((c.x_dot(0.0) - 0.01 * 2.0 * PI).abs() < 1e-15);
    // Left limits: 0 at the start and after the end, A·2π·f1·cos(phase(T)) at the end.
    assert_eq!((c.x_dot_left(0.0), c.x_dot_left(2.6)), (0.0, 0.0));
    let at_end = 0.01 * 2.0 * PI * 4.3 * phase(2.5).cos();
    assert!((c.x_dot_left(2.5) - at_end).abs() < 1e-15);
    assert!((at_end + 0.01 * 2.0 * PI * 4.3 * 0.5f64.sqrt()).abs() < 1e-12);
    assert_eq!(c.breakpoints(-1.0, 3.0), vec![0.0, 2.5]);
    assert_eq!(c.breakpoints(0.0, 2.5), Vec::<f64>::new());
    assert_eq!(c.breakpoints(1.0, 3.0), vec![2.5]);
    assert_eq!(c.describe(), "chirp 0.01 m, 1→4.3 Hz over 2.5 s");
}

#[test]
fn bump_is_a_raised_cosine_over_its_length() {
    assert_eq!(
        Bump::default(),
        Bump {
            height: 0.05,
            length: 0.5,
            speed: 10.0,
            start: 0.1
        }
    );
    let b = Bump {
        height: 0.04,
        length: 2.0,
        speed: 5.0,
        start: 0.3,
    };
    // Duration L/v = 0.4 s, ω = 2π/0.4.
    let w = 2.0 * PI / 0.4;
    for t in [0.31, 0.4, 0.5, 0.55, 0.69] {
        let tau = t - 0.3;
        assert!(
            (b.x(t) - 0.02 * (1.0 - (w * tau).cos())).abs() < 1e-16,
            "{t}"
        );
        assert!(
            (b.x_dot(t) - 0.02 * w * (w * tau).sin()).abs() < 1e-15,
            "{t}"
        );
        assert_eq!(b.x_and_x_dot(t), (b.x(t), b.x_dot(t)));
        assert_eq!(b.x_left(t), b.x(t));
    }
    for t in [0.0, 0.29, 0.71, 5.0] {
        assert_eq!((b.x(t), b.x_dot(t)), (0.0, 0.0), "{t}");
    }
    assert_eq!(b.describe(), "bump 0.04 m high, 2 m long at 5 m/s");
    // At its exact end (τ = L/v = 0.5 s here): flat, though sin(2π) rounds to −2.4e-16.
    let b = Bump {
        height: 0.04,
        length: 2.0,
        speed: 4.0,
        start: 0.5,
    };
    assert_eq!((b.x(1.0), b.x_dot(1.0)), (0.0, 0.0));
    assert!(b.x_dot(1.0 - 1e-9) != 0.0);
}

#[test]
fn iso_classes_are_the_standards_table() {
    // ISO 8608 Table 1: Gd(n0) geometric means, ×10⁻⁶ m³.
    let table = [
        ("A", IsoClass::A, 16.0),
        ("B", IsoClass::B, 64.0),
        ("C", IsoClass::C, 256.0),
        ("D", IsoClass::D, 1024.0),
        ("E", IsoClass::E, 4096.0),
        ("F", IsoClass::F, 16384.0),
        ("G", IsoClass::G, 65536.0),
        ("H", IsoClass::H, 262144.0),
    ];
    for (letter, class, gd) in table {
        assert_eq!(IsoClass::from_letter(letter), Some(class));
        assert_eq!(IsoClass::from_letter(&letter.to_lowercase()), Some(class));
        assert!(
            (class.gd_n0() - gd * 1e-6).abs() < 1e-12 * gd * 1e-6,
            "{letter}"
        );
    }
    for bad in ["", "I", "AB", "z", " A"] {
        assert_eq!(IsoClass::from_letter(bad), None, "{bad:?}");
    }
    assert_eq!(ISO_N0, 0.1);
}

/// SplitMix64 (Steele, Lea & Flood 2014; Vigna's reference `splitmix64.c`), typed again.
struct Sm(u64);

impl Sm {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e3779b97f4a7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58476d1ce4e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d049bb133111eb);
        z ^ (z >> 31)
    }
    /// The top 53 bits as a double in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 * 2f64.powi(-53)
    }
}

/// The ISO 8608 synthesis from its definition: 2000 log-spaced sub-bands of [lo, hi], each a
/// cosine at the sub-band's geometric centre with amplitude √(2∫Gd dn) over the sub-band and a
/// phase 2π·U drawn from SplitMix64(seed).
fn iso_reference(class_gd: f64, speed: f64, seed: u64, band: (f64, f64)) -> Vec<(f64, f64, f64)> {
    let n = 2000;
    let mut rng = Sm(seed);
    (0..n)
        .map(|i| {
            let na = band.0 * (band.1 / band.0).powf(i as f64 / n as f64);
            let nb = band.0 * (band.1 / band.0).powf((i + 1) as f64 / n as f64);
            // ∫ Gd(n0)(n/n0)⁻² dn from na to nb.
            let var = class_gd * 0.01 * (1.0 / na - 1.0 / nb);
            let nc = (na * nb).sqrt();
            (
                (2.0 * var).sqrt(),
                2.0 * PI * speed * nc,
                2.0 * PI * rng.uniform(),
            )
        })
        .collect()
}

#[test]
fn splitmix64_reference_matches_its_published_vector() {
    // The sequence from seed 1234567 given with the reference implementation.
    let mut r = Sm(1234567);
    let got: Vec<u64> = (0..5).map(|_| r.next()).collect();
    assert_eq!(
        got,
        [
            6457827717110365317,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821
        ]
    );
}

#[test]
fn iso_road_is_the_sum_of_sinusoids_of_its_definition() {
    for (class, gd, speed, seed, band) in [
        (IsoClass::C, 256e-6, 20.0, 7, IsoRoad::DEFAULT_BAND),
        (IsoClass::F, 16384e-6, 3.5, 0xDEAD_BEEF, (0.05, 1.0)),
    ] {
        let road = IsoRoad::with_band(class, speed, seed, band).unwrap();
        assert_eq!(
            (road.class, road.speed, road.seed, road.band),
            (class, speed, seed, band)
        );
        let comps = iso_reference(gd, speed, seed, band);
        let scale: f64 = comps.iter().map(|c| c.0).sum();
        let scale_v: f64 = comps.iter().map(|c| c.0 * c.1).sum();
        for t in [0.0, 0.013, 1.7, 42.0] {
            let x: f64 = comps.iter().map(|(a, w, p)| a * (w * t + p).cos()).sum();
            let v: f64 = comps
                .iter()
                .map(|(a, w, p)| -a * w * (w * t + p).sin())
                .sum();
            // Two sums of 2000 terms (the bands by powf here, exp there): measured differences
            // ≤ 2.6e-15 of Σ|aᵢ| (x) and ≤ 3.3e-14 of Σ|aᵢωᵢ| (ẋ, at t = 42 s).
            assert!((road.x(t) - x).abs() < 1e-12 * scale, "{class:?} x({t})");
            assert!(
                (road.x_dot(t) - v).abs() < 1e-12 * scale_v,
                "{class:?} ẋ({t})"
            );
            let (xb, vb) = road.x_and_x_dot(t);
            assert!((xb - x).abs() < 1e-12 * scale, "{class:?} x_and_x_dot({t})");
            assert!(
                (vb - v).abs() < 1e-12 * scale_v,
                "{class:?} x_and_x_dot({t})"
            );
        }
        // The variance the road must have: ∫ Gd dn over the band, in closed form; the
        // components' Σ aᵢ²/2 telescopes to it.
        let want = gd * 0.01 * (1.0 / band.0 - 1.0 / band.1);
        assert!((road.expected_variance() - want).abs() < 1e-13 * want);
        let sum: f64 = comps.iter().map(|c| c.0 * c.0 / 2.0).sum();
        assert!((sum - want).abs() < 1e-10 * want);
        assert_eq!(
            road.describe(),
            format!("ISO 8608 class {class:?} at {speed} m/s")
        );
        assert!(road.breakpoints(-1.0, 1.0).is_empty());
    }
    assert_eq!(
        IsoRoad::new(IsoClass::B, 9.0, 1).unwrap(),
        IsoRoad::with_band(IsoClass::B, 9.0, 1, (0.011, 2.83)).unwrap()
    );
    assert_eq!(IsoRoad::COMPONENTS, 2000);
}

fn err_reason(r: Result<SampledRoad, suspension::road::RoadError>) -> String {
    r.unwrap_err().reason
}

#[test]
fn sampled_road_refuses_bad_samples_with_the_reason() {
    let e = SampledRoad::new(vec![0.0, 1.0], vec![0.0], "a.csv").unwrap_err();
    assert_eq!(e.source_name, "a.csv");
    assert_eq!(e.reason, "times and values differ in length");
    assert_eq!(
        e.to_string(),
        "road profile a.csv: times and values differ in length"
    );
    assert_eq!(
        err_reason(SampledRoad::new(vec![0.0], vec![0.0], "a")),
        "needs at least two samples"
    );
    assert_eq!(
        err_reason(SampledRoad::new(vec![], vec![], "a")),
        "needs at least two samples"
    );
    assert_eq!(
        err_reason(SampledRoad::new(vec![0.0, f64::NAN], vec![0.0, 1.0], "a")),
        "sample 2 is not finite"
    );
    assert_eq!(
        err_reason(SampledRoad::new(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 1.0, f64::INFINITY],
            "a"
        )),
        "sample 3 is not finite"
    );
    assert_eq!(
        err_reason(SampledRoad::new(vec![0.0, 2e9], vec![0.0, 1.0], "a")),
        "sample 2 (t = 2000000000, x = 1) is outside t ∈ [-1e9, 1e9] s, x ∈ [-1e4, 1e4] m"
    );
    assert_eq!(
        err_reason(SampledRoad::new(vec![0.0, 1.0], vec![-2e4, 1.0], "a")),
        "sample 1 (t = 0, x = -20000) is outside t ∈ [-1e9, 1e9] s, x ∈ [-1e4, 1e4] m"
    );
    assert_eq!(
        err_reason(SampledRoad::new(vec![0.0, 1.0, 1.0], vec![0.0; 3], "a")),
        "time must increase strictly: sample 3 has t = 1 after 1"
    );
    assert_eq!(
        err_reason(SampledRoad::new(
            vec![0.0, 2.0, 1.5, 3.0],
            vec![0.0; 4],
            "a"
        )),
        "time must increase strictly: sample 3 has t = 1.5 after 2"
    );
    // Edges of the domain are accepted.
    assert!(SampledRoad::new(vec![-1e9, 1e9], vec![-1e4, 1e4], "a").is_ok());
}

#[test]
fn sampled_road_interpolates_and_holds() {
    let (ts, xs) = (
        vec![-1.0, 0.5, 2.0, 2.5, 4.0],
        vec![0.3, -0.2, 0.1, 0.6, 0.4],
    );
    let r = SampledRoad::new(ts.clone(), xs.clone(), "p").unwrap();
    assert_eq!(r.describe(), "profile p");
    // Linear interpolation typed again: the segment [tᵢ, tᵢ₊₁] holding t.
    let lin = |t: f64| -> (f64, f64) {
        let i = (0..4).find(|&i| t >= ts[i] && t < ts[i + 1]).unwrap();
        let s = (xs[i + 1] - xs[i]) / (ts[i + 1] - ts[i]);
        (xs[i] + s * (t - ts[i]), s)
    };
    for t in [-0.9, -0.2, 0.5, 0.7, 1.99, 2.0, 2.2, 2.5, 3.0, 3.99] {
        let (x, v) = lin(t);
        assert!((r.x(t) - x).abs() < 1e-15, "x({t})");
        assert!((r.x_dot(t) - v).abs() < 1e-15, "ẋ({t})");
    }
    // At a sample: x is the sample, ẋ the slope after it, the left ẋ the slope before it.
    for (i, &t) in ts.iter().enumerate() {
        assert_eq!(r.x(t), xs[i], "x at sample {i}");
    }
    let slope = |i: usize| (xs[i + 1] - xs[i]) / (ts[i + 1] - ts[i]);
    for (i, &t) in ts.iter().enumerate().take(4).skip(1) {
        assert_eq!(r.x_dot(t), slope(i), "ẋ at sample {i}");
        assert_eq!(r.x_dot_left(t), slope(i - 1), "left ẋ at sample {i}");
    }
    for t in [-0.5, 1.0, 2.2, 3.0] {
        assert_eq!(r.x_dot_left(t), r.x_dot(t), "left ẋ inside at {t}");
    }
    // Ends: held values, ẋ = 0 outside (right of the last sample, left of the first).
    assert_eq!((r.x(-5.0), r.x(9.0)), (0.3, 0.4));
    assert_eq!(r.x_dot(-1.0), slope(0));
    assert_eq!((r.x_dot(-1.5), r.x_dot(4.0), r.x_dot(5.0)), (0.0, 0.0, 0.0));
    assert_eq!(
        (r.x_dot_left(-1.0), r.x_dot_left(-3.0), r.x_dot_left(5.0)),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(r.x_dot_left(4.0), slope(3));
    // Breakpoints: samples in the open interval.
    assert_eq!(r.breakpoints(-1.0, 4.0), vec![0.5, 2.0, 2.5]);
    assert_eq!(r.breakpoints(-2.0, 5.0), ts);
    assert_eq!(r.breakpoints(0.5, 2.5), vec![2.0]);
    assert_eq!(r.breakpoints(0.6, 1.9), Vec::<f64>::new());
    // Two samples only: one segment.
    let two = SampledRoad::new(vec![1.0, 3.0], vec![0.0, 1.0], "two").unwrap();
    assert_eq!(
        (two.x(2.0), two.x_dot(2.0), two.x_dot_left(3.0)),
        (0.5, 0.5, 0.5)
    );
    assert_eq!((two.x_dot(1.0), two.x_dot_left(1.0)), (0.5, 0.0));
}

fn csv_file(text: &str) -> tempfile::NamedTempFile {
    let mut f = tempfile::NamedTempFile::new().unwrap();
    f.write_all(text.as_bytes()).unwrap();
    f.flush().unwrap();
    f
}

#[test]
fn sampled_road_reads_a_csv() {
    let f = csv_file("speed, time ,x,extra\n9,0.0,0.0,a\n9,0.5,0.01,b\n9, 1.0 ,0.03,c\n");
    let r = SampledRoad::from_csv(f.path()).unwrap();
    let name = f.path().display().to_string();
    assert_eq!(
        r,
        SampledRoad::new(vec![0.0, 0.5, 1.0], vec![0.0, 0.01, 0.03], &name).unwrap()
    );
    assert_eq!(r.describe(), format!("profile {name}"));

    let reason = |text: &str| {
        SampledRoad::from_csv(csv_file(text).path())
            .unwrap_err()
            .reason
    };
    assert_eq!(reason("t,x\n0,0\n"), "no `time` column (header: `t,x`)");
    assert_eq!(reason("time,y\n0,0\n"), "no `x` column (header: `time,y`)");
    assert_eq!(
        reason("time,x\n0,0\n1,q\n"),
        "line 3: `x` = `q` is not a number"
    );
    assert_eq!(
        reason("time,x\n0,0\n1,0\nz,1\n"),
        "line 4: `time` = `z` is not a number"
    );
    assert_eq!(reason("time,x\n0,0\n"), "needs at least two samples");
    let ragged = reason("time,x\n0,0\n1,2,3\n");
    assert!(ragged.starts_with("line 3: "), "{ragged}");
}

#[test]
fn sampled_road_csv_refuses_what_it_cannot_read() {
    let dir = tempfile::tempdir().unwrap();
    let e = SampledRoad::from_csv(dir.path()).unwrap_err();
    assert_eq!(e.reason, "not a regular file");
    assert_eq!(e.source_name, dir.path().display().to_string());
    let missing = dir.path().join("missing.csv");
    assert!(SampledRoad::from_csv(&missing).is_err());
    // Sparse files of exactly the limit (read, and refused only for its bad row 2) and one
    // byte over it (refused before reading).
    let path = dir.path().join("big.csv");
    let mut f = std::fs::File::create(&path).unwrap();
    f.write_all(b"time,x\nbad,0\n").unwrap();
    f.set_len(MAX_CSV_BYTES).unwrap();
    drop(f);
    assert_eq!(
        SampledRoad::from_csv(&path).unwrap_err().reason,
        "line 2: `time` = `bad` is not a number"
    );
    std::fs::OpenOptions::new()
        .write(true)
        .open(&path)
        .unwrap()
        .set_len(MAX_CSV_BYTES + 1)
        .unwrap();
    assert_eq!(
        SampledRoad::from_csv(&path).unwrap_err().reason,
        "1073741825 bytes is more than the 1073741824 a road file may have"
    );
}

/// The solvers' fast path (`GridStep::is_plain`: a step is taken whole, the road read at its end
/// only) must not take a step with a jump inside or snapped onto its start. A quarter car
/// (Table 1 CS model, exact solver) over a 0.01 m jump at 10.5 ms on a 1 ms grid matches the
/// same run on a 0.5 ms grid (where the jump is a node) at every common sample, and a jump
/// 5e-10 s after node 11 (snapped onto it: the next step starts at the breakpoint) matches the
/// jump on the node: every output within 1.7e-13 of its peak on the two grids (rounding of other
/// step lengths; measured 1.1e-13) and exactly for the snapped jump (the same instant; measured
/// 0). Smeared over the step, the jump misses by ≈ 1e-2 of the wheel's peak.
#[test]
fn jumps_inside_or_snapped_onto_a_step_are_not_taken_by_the_fast_path() {
    use suspension::{simulate, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind};
    let model = ChangingStiffnessModel::default();
    let run = |time: f64, dt: f64| {
        let road = Step {
            amplitude: 0.01,
            time,
        };
        let opts = RunOptions {
            t_end: 0.05,
            dt,
            solver: SolverKind::Exact,
        };
        simulate(&model, &road, &opts, DamperControl::Fixed, None).unwrap()
    };
    let mut worst = [0.0_f64; 2];
    let bound = [1.7e-13, 0.0];
    let cases = [
        (run(0.0105, 1e-3), run(0.0105, 0.5e-3), 2),
        (run(0.011 + 5e-10, 1e-3), run(0.011, 1e-3), 1),
    ];
    for (n, (a, b, every)) in cases.iter().enumerate() {
        assert_eq!(a.time.len(), 51);
        for name in ["z", "z_dot", "y", "y_dot", "z1", "tire_force"] {
            let (sa, sb) = (a.series(name), b.series(name));
            let peak = sb.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            assert!(peak > 0.0, "{name}");
            for (k, v) in sa.iter().enumerate() {
                let err = (v - sb[k * every]).abs() / peak;
                worst[n] = worst[n].max(err);
                assert!(
                    err <= bound[n],
                    "case {n} {name} sample {k}: {v} vs {}",
                    sb[k * every]
                );
            }
        }
    }
    eprintln!(
        "worst of peak: mid-step {:e}, snapped {:e}",
        worst[0], worst[1]
    );
}

/// Breakpoints at fixed times, reported only inside the open interval asked (the trait's
/// contract), with a flat road.
struct OpenKinks(Vec<f64>);

impl Road for OpenKinks {
    fn x(&self, _t: f64) -> f64 {
        0.0
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.0
            .iter()
            .copied()
            .filter(|b| *b > t0 && *b < t1)
            .collect()
    }
    fn describe(&self) -> String {
        "open kinks".into()
    }
}

/// `GridSteps` fetches breakpoints a block of 1024 steps at a time; at the block ends its steps
/// must still be the documented ones. Breakpoints 0.5 and 1.5 tolerances (tol = SNAP·(t1 − t0))
/// either side of nodes 1024 and 2048 and mid-step, at h = 1 ms and h = 4 s (the step domain
/// reaches 10 s, where SNAP·h exceeds SNAP/h), and two exactly on the ends of a step's window
/// (t0 − tol, t1 + tol): every step's start, end, cuts and end flags equal the rule of
/// `GridStep`'s doc typed here over the breakpoints in that open window (within tol of t0 the
/// start, within tol of t1 the end, strictly inside a cut), and t0, t1 are n·h, (n + 1)·h.
#[test]
fn grid_steps_at_block_ends_are_the_documented_steps() {
    use suspension::road::GridSteps;
    for h in [1e-3, 4.0] {
        let tol0 = GridStep::SNAP * h;
        let mut bps = Vec::new();
        for node in [1024.0, 2048.0] {
            for d in [-1.5, -0.5, 0.5, 1.5] {
                bps.push(node * h + d * tol0);
            }
            bps.push((node - 0.5) * h);
            bps.push((node + 0.5) * h);
        }
        // Exactly on the ends of step 100's open window (t0 − tol, t1 + tol), as the code
        // computes them: outside it.
        let (a0, a1) = (100.0 * h, 101.0 * h);
        bps.push(a1 + GridStep::SNAP * (a1 - a0));
        let (c0, c1) = (300.0 * h, 301.0 * h);
        bps.push(c0 - GridStep::SNAP * (c1 - c0));
        bps.sort_by(f64::total_cmp);
        let road = OpenKinks(bps.clone());
        let steps = 2100;
        let mut grid = GridSteps::new(&road, h, steps);
        let mut n = 0usize;
        let mut snapped = 0;
        while let Some((t0, t1, step)) = grid.next() {
            assert_eq!(t0, n as f64 * h);
            assert_eq!(t1, (n + 1) as f64 * h);
            let tol = GridStep::SNAP * (t1 - t0);
            let (mut start, mut end, mut cuts, mut at_end, mut sample) =
                (t0, t1, Vec::new(), false, t1);
            for &b in bps.iter().filter(|b| **b > t0 - tol && **b < t1 + tol) {
                if (b - t0).abs() <= tol {
                    start = b;
                } else if (b - t1).abs() <= tol {
                    end = end.min(b);
                    at_end = true;
                    sample = sample.max(b);
                } else if b > t0 && b < t1 {
                    cuts.push(b);
                }
            }
            snapped += usize::from(start != t0) + usize::from(at_end);
            assert_eq!(step.start, start, "h {h} step {n}");
            assert_eq!(step.end, end, "h {h} step {n}");
            assert_eq!(step.cuts, cuts, "h {h} step {n}");
            assert_eq!(step.end_is_breakpoint, at_end, "h {h} step {n}");
            assert_eq!(step.end_sample, sample, "h {h} step {n}");
            n += 1;
        }
        assert_eq!(n, steps);
        // At each of the two nodes the pair within tol ends the step before and starts the
        // step after (and the window-edge breakpoints snap in the neighbouring steps).
        assert!(snapped >= 4, "h {h}: {snapped}");
    }
}

/// `GridSampled` holds the last node beyond it and the first before t = 0, and returns the
/// road's own values on the nodes (its doc): a smooth sine tabulated on 5 nodes of 0.1 s.
#[test]
fn grid_sampled_holds_its_ends() {
    use suspension::road::GridSampled;
    /// x = 0.02·sin(2t + 0.3), smooth everywhere.
    struct Smooth;
    impl Road for Smooth {
        fn x(&self, t: f64) -> f64 {
            0.02 * (2.0 * t + 0.3).sin()
        }
        fn x_dot(&self, t: f64) -> f64 {
            0.04 * (2.0 * t + 0.3).cos()
        }
        fn describe(&self) -> String {
            "smooth".into()
        }
    }
    let sine = Smooth;
    let h = 0.1;
    let tab = GridSampled::new(&sine, h, 5).expect("tabulated");
    let last = (sine.x(4.0 * h), sine.x_dot(4.0 * h));
    for t in [4.0 * h, 4.5 * h, 5.0 * h, 6.0 * h, 100.0] {
        assert_eq!(tab.x_and_x_dot(t), last, "t = {t}");
        assert_eq!((tab.x(t), tab.x_dot(t)), last, "t = {t}");
    }
    let first = (sine.x(0.0), sine.x_dot(0.0));
    for t in [0.0, -0.05, -3.0] {
        assert_eq!(tab.x_and_x_dot(t), first, "t = {t}");
    }
    for k in 0..5 {
        let t = k as f64 * h;
        assert_eq!(tab.x_and_x_dot(t), (sine.x(t), sine.x_dot(t)), "node {k}");
    }
    // A NaN time is no time: NaN values (which a solver's road check refuses), as the sine
    // itself gives, not the first node's.
    let (x, x_dot) = tab.x_and_x_dot(f64::NAN);
    assert!(x.is_nan() && x_dot.is_nan(), "{x}, {x_dot}");
    assert!(tab.x(f64::NAN).is_nan() && tab.x_dot(f64::NAN).is_nan());
}

/// A solver that has not read the road where a step starts (fresh, or its road set by hand)
/// must read it there: fresh at height 0 over a road already at 0.01 m, the first grid step
/// meets the height as a jump at t = 0 (the tyre-damping impulse), exactly as a solver whose
/// road was set to those values first (`set_road`'s jump, the documented rule), bit for bit;
/// taken whole from the held height instead (the fast path), the road would ramp over the step.
#[test]
fn a_step_reads_the_road_at_its_start_unless_it_was_read_there() {
    use suspension::solver::QuarterCarSolver;
    use suspension::{ChangingStiffnessModel, SolverKind};
    let road = Step {
        amplitude: 0.01,
        time: -1.0,
    };
    let model = ChangingStiffnessModel::default();
    let mut a = QuarterCarSolver::new(model, SolverKind::Exact).unwrap();
    let mut b = a.clone();
    b.set_road(road.x(0.0), road.x_dot(0.0)).unwrap();
    let h = 1e-3;
    for k in 0..5 {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        a.advance_grid(&road, t0, t1, h).unwrap();
        b.advance_grid(&road, t0, t1, h).unwrap();
        assert_eq!(a.state(), b.state(), "step {k}");
    }
    assert!(a.state().iter().any(|v| *v != 0.0));
}
