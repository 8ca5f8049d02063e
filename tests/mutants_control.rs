//! `src/control.rs` pinned where `tests/control.rs` leaves it loose (found by cargo-mutants, see
//! docs/mutants-rest.md): Table 2's ends typed from the paper, the accessors and names, the
//! edges of every range check, each law's closed form away from its clip, and `update_at`'s
//! time step. Every reading is dyadic (exact in binary), so each closed form typed here is
//! exact and equality is the tolerance, unless a line says otherwise.

use suspension::control::{Law, SemiActive, C1_MAX, C1_MIN, MAX_RATE_LIMIT};
use suspension::Outputs;

mod common;
use common::{once, sensors};

fn err<T: std::fmt::Debug>(r: Result<T, suspension::ParamError>) -> String {
    r.expect_err("refused").to_string()
}

#[test]
fn the_default_bounds_are_table_2s_smallest_and_largest_c1() {
    // Table 2 of the paper: 10 openings 330 N·s/m … 2 openings 2239.2128 N·s/m.
    assert_eq!(C1_MIN, 330.0);
    assert_eq!(C1_MAX, 2239.2128);
    assert_eq!(MAX_RATE_LIMIT, 1e9);
    assert_eq!(SemiActive::add().bounds(), (330.0, 2239.2128));
}

#[test]
fn accessors_return_what_the_controller_was_built_with() {
    let c = SemiActive::skyhook(2500.0).unwrap();
    assert_eq!(c.law(), Law::Skyhook { c_sky: 2500.0 });
    assert_eq!(c.rate_limit(), None);
    assert_eq!(c.last(), None);
    let c = c.with_bounds(400.0, 1200.0).unwrap();
    assert_eq!(c.bounds(), (400.0, 1200.0));
    let mut c = c.with_rate_limit(12345.0).unwrap();
    assert_eq!(c.rate_limit(), Some(12345.0));
    assert_eq!(c.law(), Law::Skyhook { c_sky: 2500.0 });
    // 2500 · 0.125 / 0.5 = 625, inside [400, 1200].
    assert_eq!(
        c.update(1e-3, &sensors(0.125, 0.0, 0.5, 0.0)).unwrap(),
        625.0
    );
    assert_eq!(c.last(), Some(625.0));
    c.reset();
    assert_eq!(c.last(), None);
    assert_eq!(
        SemiActive::groundhook(7.0).unwrap().law(),
        Law::Groundhook { c_gnd: 7.0 }
    );
    assert_eq!(
        SemiActive::hybrid(8.0, 0.25).unwrap().law(),
        Law::Hybrid {
            gain: 8.0,
            alpha: 0.25
        }
    );
    assert_eq!(SemiActive::skyhook_on_off().law(), Law::SkyhookOnOff);
    assert_eq!(SemiActive::add().law(), Law::Add);
    // Each constructor gives Table 2's bounds and no rate limit.
    for c in [
        SemiActive::skyhook_on_off(),
        SemiActive::add(),
        SemiActive::skyhook(1.0).unwrap(),
        SemiActive::groundhook(1.0).unwrap(),
        SemiActive::hybrid(1.0, 0.5).unwrap(),
    ] {
        assert_eq!(c.bounds(), (330.0, 2239.2128), "{:?}", c.law());
        assert_eq!(c.rate_limit(), None);
    }
}

#[test]
fn laws_are_named_as_the_cli_spells_them() {
    let names = [
        (Law::SkyhookOnOff, "skyhook-on-off"),
        (Law::Skyhook { c_sky: 1.0 }, "skyhook"),
        (Law::Groundhook { c_gnd: 1.0 }, "groundhook"),
        (
            Law::Hybrid {
                gain: 1.0,
                alpha: 0.5,
            },
            "hybrid",
        ),
        (Law::Add, "add"),
    ];
    for (law, name) in names {
        assert_eq!(law.name(), name);
    }
}

#[test]
fn range_checks_accept_their_edges_and_refuse_just_beyond() {
    // Law::check: the gains in [0, 1e6] N·s/m, α in [0, 1].
    assert!(Law::Skyhook { c_sky: 1e6 }.check().is_ok());
    assert!(err(Law::Skyhook { c_sky: -1.0 }.check()).contains("control.c_sky"));
    assert!(err(Law::Groundhook { c_gnd: 2e6 }.check()).contains("control.c_gnd"));
    for (gain, alpha, field) in [
        (-1.0, 0.5, "control.gain"),
        (1.0, -0.25, "control.alpha"),
        (1.0, 1.0 + f64::EPSILON, "control.alpha"),
        (1.0, f64::NAN, "control.alpha"),
    ] {
        let e = err(Law::Hybrid { gain, alpha }.check());
        assert!(e.contains(field), "{gain} {alpha}: {e}");
        assert!(SemiActive::new(Law::Hybrid { gain, alpha }).is_err());
    }
    assert!(Law::Hybrid {
        gain: 0.0,
        alpha: 0.0
    }
    .check()
    .is_ok());
    assert!(Law::SkyhookOnOff.check().is_ok() && Law::Add.check().is_ok());
    // with_bounds: equal bounds accepted (a fixed damper), c_min above c_max refused.
    let fixed = SemiActive::skyhook_on_off()
        .with_bounds(500.0, 500.0)
        .unwrap();
    assert_eq!(fixed.bounds(), (500.0, 500.0));
    assert_eq!(once(&fixed, sensors(0.5, 0.0, 0.5, 0.0)), 500.0);
    let e = err(SemiActive::add().with_bounds(500.0, 500.0 - 1e-10));
    assert!(e.contains("control.c1_min") && e.contains("above"), "{e}");
    // with_bounds forgets the last coefficient: the next update is not rate-limited.
    let mut c = SemiActive::add().with_rate_limit(1.0).unwrap();
    c.update(1e-3, &sensors(0.0, 0.0, 0.5, 1.0)).unwrap();
    assert_eq!(c.last(), Some(C1_MAX));
    let mut c = c.with_bounds(100.0, 200.0).unwrap();
    assert_eq!(c.last(), None);
    assert_eq!(
        c.update(1e-3, &sensors(0.0, 0.0, 0.5, -1.0)).unwrap(),
        100.0
    );
    // with_rate_limit: (0, 1e9]; the smallest positive number and the top accepted.
    for rate in [f64::MIN_POSITIVE, 1e-300, 1.0, MAX_RATE_LIMIT] {
        let c = SemiActive::add().with_rate_limit(rate).unwrap();
        assert_eq!(c.rate_limit(), Some(rate));
    }
    for rate in [
        0.0,
        -0.0,
        -1.0,
        -1e300,
        MAX_RATE_LIMIT * (1.0 + f64::EPSILON),
        f64::NAN,
        f64::INFINITY,
        -f64::INFINITY,
    ] {
        let e = err(SemiActive::add().with_rate_limit(rate));
        assert!(e.contains("control.rate_limit"), "{rate}: {e}");
    }
    // Sensors::check: velocities in [-1e4, 1e4] m/s, the acceleration finite.
    assert!(sensors(1e4, -1e4, 1e4, 1e300).check().is_ok());
    assert!(sensors(0.0, 0.0, 0.0, -1e300).check().is_ok());
    for (s, field) in [
        (sensors(1e4 + 0.01, 0.0, 0.0, 0.0), "sensors.z_dot"),
        (sensors(0.0, -1e4 - 0.01, 0.0, 0.0), "sensors.y_dot"),
        (sensors(0.0, 0.0, f64::NAN, 0.0), "sensors.damper_velocity"),
        (sensors(0.0, 0.0, 0.0, f64::INFINITY), "sensors.z_ddot"),
        (sensors(0.0, 0.0, 0.0, -f64::INFINITY), "sensors.z_ddot"),
    ] {
        let e = err(s.check());
        assert!(e.contains(field), "{s:?}: {e}");
        let mut c = SemiActive::add();
        assert!(err(c.update(1e-3, &s)).contains(field));
        assert_eq!(c.last(), None, "a refused update changes nothing");
    }
    // update's dt: [0, 10] s, both ends accepted.
    let mut c = SemiActive::add().with_rate_limit(1.0).unwrap();
    let s = sensors(0.0, 0.0, 0.5, 1.0);
    assert_eq!(c.update(0.0, &s).unwrap(), C1_MAX);
    assert_eq!(c.update(10.0, &s).unwrap(), C1_MAX);
    for dt in [10.0 + 1e-9, -5e-324, f64::NAN] {
        assert!(err(c.update(dt, &s)).contains("control.dt"), "{dt}");
    }
}

#[test]
fn each_law_is_its_closed_form_inside_the_bounds() {
    // Wide bounds [0, 1e6] so that nothing clips: the closed forms of the laws' docs.
    let wide = |c: SemiActive| c.with_bounds(0.0, 1e6).unwrap();
    // Skyhook: c = c_sky·ż/v when ż·v > 0: 3000 · 0.375 / 0.75 = 1500 and 3000 · 0.25 / 0.125 = 6000.
    let sky = wide(SemiActive::skyhook(3000.0).unwrap());
    assert_eq!(sky.demand(&sensors(0.375, 0.0, 0.75, 0.0)), 1500.0);
    assert_eq!(sky.demand(&sensors(-0.25, 0.5, -0.125, 0.0)), 6000.0);
    // ż·v ≤ 0: c_min = 0 here; with the default bounds C1_MIN.
    assert_eq!(sky.demand(&sensors(0.25, 0.0, -0.125, 0.0)), 0.0);
    let sky_default = SemiActive::skyhook(3000.0).unwrap();
    // A body moving and the damper at rest (v = +0): the product is 0, not > 0: c_min, not
    // the clip of c_sky·ż/0 = +∞.
    assert_eq!(sky_default.demand(&sensors(0.25, 0.0, 0.0, 0.0)), C1_MIN);
    assert_eq!(
        SemiActive::skyhook_on_off().demand(&sensors(0.25, 0.0, 0.0, 0.0)),
        C1_MIN
    );
    // Groundhook: c = −c_gnd·ẏ/v when −ẏ·v > 0: −3000 · (−0.25) / 0.375 = 2000.
    let gnd = wide(SemiActive::groundhook(3000.0).unwrap());
    assert_eq!(gnd.demand(&sensors(5.0, -0.25, 0.375, 0.0)), 2000.0);
    assert_eq!(gnd.demand(&sensors(-5.0, 0.5, -0.25, 0.0)), 6000.0);
    assert_eq!(gnd.demand(&sensors(5.0, 0.5, 0.25, 0.0)), 0.0);
    // A wheel moving and the damper at rest: c_min.
    let gnd_default = SemiActive::groundhook(3000.0).unwrap();
    assert_eq!(gnd_default.demand(&sensors(0.0, -0.25, 0.0, 0.0)), C1_MIN);
    // Hybrid: c = G·(α·σ_sky + (1 − α)·σ_gnd)/v, with σ_sky = ż if ż·v > 0 and
    // σ_gnd = −ẏ if −ẏ·v > 0. G = 1000, α = 0.75, ż = 0.5, ẏ = −0.25, v = 0.125:
    // 1000 · (0.375 + 0.0625) / 0.125 = 3500.
    let hy = wide(SemiActive::hybrid(1000.0, 0.75).unwrap());
    assert_eq!(hy.demand(&sensors(0.5, -0.25, 0.125, 0.0)), 3500.0);
    // Both signs flipped: σ_sky = −0.5, σ_gnd = 0.25, v = −0.125: the same 3500.
    assert_eq!(hy.demand(&sensors(-0.5, 0.25, -0.125, 0.0)), 3500.0);
    // Sky only (−ẏ·v < 0): 1000 · 0.75 · 0.5 / 0.125 = 3000.
    assert_eq!(hy.demand(&sensors(0.5, 0.25, 0.125, 0.0)), 3000.0);
    // Ground only (ż·v < 0): 1000 · 0.25 · 0.25 / 0.125 = 500.
    assert_eq!(hy.demand(&sensors(-0.5, -0.25, 0.125, 0.0)), 500.0);
    // Neither: c_min (0 here, C1_MIN by default).
    assert_eq!(hy.demand(&sensors(-0.5, 0.25, 0.125, 0.0)), 0.0);
    let hy_default = SemiActive::hybrid(1000.0, 0.75).unwrap();
    assert_eq!(hy_default.demand(&sensors(-0.5, 0.25, 0.125, 0.0)), C1_MIN);
    // Both readings moving and the damper at rest: neither term counts: c_min.
    assert_eq!(hy_default.demand(&sensors(0.5, -0.25, 0.0, 0.0)), C1_MIN);
    // Hybrid at the default bounds, inside them: 1000 · (0.75·0.25 + 0.25·0.5) / 0.25 = 1250.
    assert_eq!(hy_default.demand(&sensors(0.25, -0.5, 0.25, 0.0)), 1250.0);
    // On-off laws: c_max when the product is positive.
    let onoff = SemiActive::skyhook_on_off()
        .with_bounds(100.0, 900.0)
        .unwrap();
    assert_eq!(onoff.demand(&sensors(-0.5, 3.0, -0.25, 0.0)), 900.0);
    assert_eq!(onoff.demand(&sensors(-0.5, 3.0, 0.25, 0.0)), 100.0);
    let add = SemiActive::add().with_bounds(100.0, 900.0).unwrap();
    assert_eq!(add.demand(&sensors(0.0, 0.0, -0.25, -0.5)), 900.0);
    assert_eq!(add.demand(&sensors(0.0, 0.0, 0.25, -0.5)), 100.0);
    // z̈ = 0 or v = 0: c_min.
    assert_eq!(add.demand(&sensors(0.0, 0.0, 0.0, 2.0)), 100.0);
    assert_eq!(add.demand(&sensors(0.0, 0.0, 0.25, 0.0)), 100.0);
    // demand is update's value at the first call.
    assert_eq!(once(&hy, sensors(0.5, -0.25, 0.125, 0.0)), 3500.0);
}

#[test]
fn the_rate_limit_moves_by_rate_dt_in_both_directions() {
    // rate 2^16 N·s/m per s over dt = 2^-10 s: 64 N·s/m per update (exact).
    let rate = 65536.0;
    let dt = 1.0 / 1024.0;
    let up = sensors(0.0, 0.0, 0.5, 1.0);
    let down = sensors(0.0, 0.0, 0.5, -1.0);
    let mut c = SemiActive::add()
        .with_bounds(256.0, 512.0)
        .unwrap()
        .with_rate_limit(rate)
        .unwrap();
    assert_eq!(
        c.update(dt, &up).unwrap(),
        512.0,
        "the first is not limited"
    );
    // Down 512 → 448 → 384 → 320 → 256 (lands), then held.
    for expected in [448.0, 384.0, 320.0, 256.0, 256.0] {
        assert_eq!(c.update(dt, &down).unwrap(), expected);
    }
    // Up: 320, 384, … A change of exactly rate·dt is taken whole.
    for expected in [320.0, 384.0, 448.0, 512.0, 512.0] {
        assert_eq!(c.update(dt, &up).unwrap(), expected);
    }
    // Half a step's worth: 32 N·s/m at dt/2.
    assert_eq!(c.update(dt / 2.0, &down).unwrap(), 480.0);
    // A demand within rate·dt of the last is met exactly: bounds moved so that the demand
    // is 40 N·s/m below.
    let mut c = SemiActive::add()
        .with_bounds(472.0, 512.0)
        .unwrap()
        .with_rate_limit(rate)
        .unwrap();
    assert_eq!(c.update(dt, &up).unwrap(), 512.0);
    assert_eq!(c.update(dt, &down).unwrap(), 472.0);
    // Met exactly, not as last + (want − last), which rounds: bounds [0.2, 0.9] with 1 N·s/m
    // per s over 1 s (0.9 + (0.2 − 0.9) ≠ 0.2 in binary; the change 0.7 is within 1, the sum
    // 1.1 of the two is not, so a test on |want + last| would take the rounded branch).
    assert_ne!(0.9f64 + (0.2 - 0.9), 0.2, "the case must round");
    let mut c = SemiActive::add()
        .with_bounds(0.2, 0.9)
        .unwrap()
        .with_rate_limit(1.0)
        .unwrap();
    assert_eq!(c.update(1.0, &up).unwrap(), 0.9);
    assert_eq!(c.update(1.0, &down).unwrap().to_bits(), 0.2f64.to_bits());
}

/// Outputs under which ADD asks for its upper bound (`up`: z̈ and the damper velocity
/// z1_dot − y_dot = 0.5 m/s of one sign) and for its lower bound (`down`: z̈ reversed).
fn add_outputs() -> (Outputs, Outputs) {
    let up = Outputs {
        z_dot: 0.0,
        y_dot: 0.0,
        z1_dot: 0.5,
        z_ddot: 1.0,
        ..Outputs::default()
    };
    (up, Outputs { z_ddot: -1.0, ..up })
}

#[test]
fn update_at_takes_the_time_since_its_last_call() {
    // Rate 2^16 N·s/m per s; timed updates at 1 s, 1 + 2^-10 s, 1 + 3·2^-10 s: steps of 64
    // and 128 N·s/m (exact). A dt taken as t + t0 or t / t0 (≈ 2 s, ≈ 1) would allow the
    // whole range at once.
    let (up, down) = add_outputs();
    let mut c = SemiActive::add()
        .with_bounds(0.0, 1000.0)
        .unwrap()
        .with_rate_limit(65536.0)
        .unwrap();
    let t0 = 1.0;
    let step = 1.0 / 1024.0;
    assert_eq!(c.update_at(t0, &up).unwrap(), 1000.0);
    assert_eq!(c.update_at(t0 + step, &down).unwrap(), 936.0);
    assert_eq!(c.update_at(t0 + 3.0 * step, &down).unwrap(), 808.0);
    // The same instant again: dt = 0, no change.
    assert_eq!(c.update_at(t0 + 3.0 * step, &up).unwrap(), 808.0);
    // Back in time: refused by name, nothing changed, and the next dt is from the last
    // accepted time.
    let before = c.clone();
    let e = err(c.update_at(t0, &up));
    assert!(e.contains("control.time") && e.contains("went back"), "{e}");
    assert_eq!(c, before);
    assert_eq!(c.update_at(t0 + 4.0 * step, &up).unwrap(), 872.0);
    // The first timed call of a fresh controller at a negative time is accepted (dt = 0).
    let mut c = SemiActive::add();
    assert_eq!(c.update_at(-2.0, &up).unwrap(), C1_MAX);
    assert!(err(c.update_at(f64::NAN, &up)).contains("control.time"));
}

// ---- `LawKind`, `ControllerSpec`, `SemiActive::resumed_from` (new since cb8cd73) ----------
// References typed here from the documentation: the five names, which parameters each law
// takes, the defaults 2000 N·s/m (gains) and 0.5 (α), Table 2's bounds 330 … 2239.2128 N·s/m.

use suspension::control::{ControllerSpec, LawKind};

/// Each kind with its documented name and parameters, in the documented order.
const KINDS: [(LawKind, &str, &[&str]); 5] = [
    (LawKind::SkyhookOnOff, "skyhook-on-off", &[]),
    (LawKind::Skyhook, "skyhook", &["c_sky"]),
    (LawKind::Groundhook, "groundhook", &["c_gnd"]),
    (LawKind::Hybrid, "hybrid", &["gain", "alpha"]),
    (LawKind::Add, "add", &[]),
];

#[test]
fn law_kinds_are_named_listed_and_parsed_as_documented() {
    assert_eq!(LawKind::ALL.len(), KINDS.len());
    for (i, (kind, name, params)) in KINDS.into_iter().enumerate() {
        assert_eq!(LawKind::ALL[i], kind);
        assert_eq!(kind.name(), name);
        assert_eq!(kind.to_string(), name);
        assert_eq!(kind.parameters(), params, "{name}");
        assert_eq!(name.parse::<LawKind>().unwrap(), kind);
    }
    let laws = [
        (Law::SkyhookOnOff, LawKind::SkyhookOnOff),
        (Law::Skyhook { c_sky: 1.0 }, LawKind::Skyhook),
        (Law::Groundhook { c_gnd: 1.0 }, LawKind::Groundhook),
        (
            Law::Hybrid {
                gain: 1.0,
                alpha: 0.5,
            },
            LawKind::Hybrid,
        ),
        (Law::Add, LawKind::Add),
    ];
    for (law, kind) in laws {
        assert_eq!(law.kind(), kind);
    }
    for bad in ["", "Skyhook", "sky", "skyhook ", "none"] {
        let e = err(bad.parse::<LawKind>());
        assert!(
            e.contains("control.law")
                && e.contains(&format!("`{bad}`"))
                && e.contains("skyhook-on-off, skyhook, groundhook, hybrid, add"),
            "{e}"
        );
    }
}

#[test]
fn a_spec_builds_its_law_with_the_values_given_or_the_documented_defaults() {
    let spec = |law| ControllerSpec::new(law);
    let new = spec(LawKind::Hybrid);
    assert_eq!(
        (new.c_sky, new.c_gnd, new.gain, new.alpha),
        (None, None, None, None)
    );
    assert_eq!((new.c1_min, new.c1_max, new.rate_limit), (None, None, None));
    let cases = [
        (spec(LawKind::SkyhookOnOff), Law::SkyhookOnOff),
        (spec(LawKind::Add), Law::Add),
        (spec(LawKind::Skyhook), Law::Skyhook { c_sky: 2000.0 }),
        (spec(LawKind::Groundhook), Law::Groundhook { c_gnd: 2000.0 }),
        (
            spec(LawKind::Hybrid),
            Law::Hybrid {
                gain: 2000.0,
                alpha: 0.5,
            },
        ),
        (
            ControllerSpec {
                c_sky: Some(1234.5),
                ..spec(LawKind::Skyhook)
            },
            Law::Skyhook { c_sky: 1234.5 },
        ),
        (
            ControllerSpec {
                c_gnd: Some(777.0),
                ..spec(LawKind::Groundhook)
            },
            Law::Groundhook { c_gnd: 777.0 },
        ),
        (
            ControllerSpec {
                gain: Some(3000.0),
                alpha: Some(0.25),
                ..spec(LawKind::Hybrid)
            },
            Law::Hybrid {
                gain: 3000.0,
                alpha: 0.25,
            },
        ),
        (
            ControllerSpec {
                gain: Some(3000.0),
                ..spec(LawKind::Hybrid)
            },
            Law::Hybrid {
                gain: 3000.0,
                alpha: 0.5,
            },
        ),
        (
            ControllerSpec {
                alpha: Some(0.75),
                ..spec(LawKind::Hybrid)
            },
            Law::Hybrid {
                gain: 2000.0,
                alpha: 0.75,
            },
        ),
    ];
    for (s, law) in cases {
        let c = s.build().unwrap();
        assert_eq!(c.law(), law);
        assert_eq!(c.bounds(), (330.0, 2239.2128), "{law:?}");
        assert_eq!(c.rate_limit(), None);
        assert_eq!(c.last(), None);
    }
}

#[test]
fn a_spec_refuses_each_parameter_its_law_does_not_take_by_name() {
    for (kind, name, takes) in KINDS {
        for field in ["c_sky", "c_gnd", "gain", "alpha"] {
            // 0.5 is a valid value of every one of them (a gain, a blend).
            let mut s = ControllerSpec::new(kind);
            match field {
                "c_sky" => s.c_sky = Some(0.5),
                "c_gnd" => s.c_gnd = Some(0.5),
                "gain" => s.gain = Some(0.5),
                _ => s.alpha = Some(0.5),
            }
            match s.build() {
                Ok(c) => assert!(takes.contains(&field), "{name} took {field}: {:?}", c.law()),
                Err(e) => {
                    let e = e.to_string();
                    assert!(!takes.contains(&field), "{name} refused {field}: {e}");
                    assert!(
                        e.contains(&format!("control.{field}"))
                            && e.contains(&format!("does not apply to the {name} law")),
                        "{e}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_spec_applies_the_bounds_and_rate_limit_given_and_defaults_the_others() {
    let add = ControllerSpec::new(LawKind::Add);
    let bounds = |c1_min, c1_max| {
        ControllerSpec {
            c1_min,
            c1_max,
            ..add.clone()
        }
        .build()
        .map(|c| c.bounds())
    };
    assert_eq!(bounds(None, None).unwrap(), (330.0, 2239.2128));
    assert_eq!(bounds(Some(1000.0), None).unwrap(), (1000.0, 2239.2128));
    assert_eq!(bounds(None, Some(1000.0)).unwrap(), (330.0, 1000.0));
    assert_eq!(bounds(Some(500.0), Some(600.0)).unwrap(), (500.0, 600.0));
    // Only c1_max given: exactly the default lower bound is an empty-width range, accepted;
    // one ulp below it is refused naming c1_max (not the default c1_min).
    assert_eq!(bounds(None, Some(330.0)).unwrap(), (330.0, 330.0));
    let below = 330.0f64.next_down();
    let e = err(bounds(None, Some(below)));
    assert!(
        e.contains("control.c1_max")
            && e.contains("below the default lower bound 330")
            && !e.contains("control.c1_min"),
        "{e}"
    );
    for bad in [f64::NAN, -1.0, f64::INFINITY, 1e308] {
        let e = err(bounds(None, Some(bad)));
        assert!(e.contains("control.c1_max"), "{bad}: {e}");
    }
    // Both given, crossed: the lower bound is named.
    assert!(err(bounds(Some(900.0), Some(800.0))).contains("control.c1_min"));
    let rate = |rate_limit| {
        ControllerSpec {
            rate_limit,
            ..add.clone()
        }
        .build()
        .map(|c| c.rate_limit())
    };
    assert_eq!(rate(Some(5e4)).unwrap(), Some(5e4));
    assert_eq!(rate(None).unwrap(), None);
    assert!(err(rate(Some(0.0))).contains("control.rate_limit"));
}

#[test]
fn the_spec_of_a_controller_lists_every_value_explicitly() {
    let none = ControllerSpec::new(LawKind::Add);
    let typed = [
        (
            SemiActive::hybrid(3000.0, 0.25).unwrap(),
            ControllerSpec {
                law: LawKind::Hybrid,
                gain: Some(3000.0),
                alpha: Some(0.25),
                ..none.clone()
            },
        ),
        (
            SemiActive::skyhook(1500.0).unwrap(),
            ControllerSpec {
                law: LawKind::Skyhook,
                c_sky: Some(1500.0),
                ..none.clone()
            },
        ),
        (
            SemiActive::groundhook(2500.0).unwrap(),
            ControllerSpec {
                law: LawKind::Groundhook,
                c_gnd: Some(2500.0),
                ..none.clone()
            },
        ),
        (
            SemiActive::skyhook_on_off(),
            ControllerSpec {
                law: LawKind::SkyhookOnOff,
                ..none.clone()
            },
        ),
        (SemiActive::add(), none.clone()),
    ];
    for (c, spec) in typed {
        let full = ControllerSpec {
            c1_min: Some(330.0),
            c1_max: Some(2239.2128),
            ..spec.clone()
        };
        assert_eq!(ControllerSpec::of(&c), full);
        let limited = c
            .with_bounds(400.0, 1500.0)
            .unwrap()
            .with_rate_limit(5e4)
            .unwrap();
        assert_eq!(
            ControllerSpec::of(&limited),
            ControllerSpec {
                c1_min: Some(400.0),
                c1_max: Some(1500.0),
                rate_limit: Some(5e4),
                ..spec
            }
        );
    }
}

#[test]
fn a_resumed_controller_is_rate_limited_from_its_last_coefficient_within_its_bounds() {
    // ADD with bounds [400, 1500] and 2^16 N·s/m per s: 64 N·s/m in 2^-10 s (exact).
    let (up, down) = add_outputs();
    let step = 1.0 / 1024.0;
    let c = SemiActive::add()
        .with_bounds(400.0, 1500.0)
        .unwrap()
        .with_rate_limit(65536.0)
        .unwrap();
    let mut r = c.clone().resumed_from(1000.0).unwrap();
    assert_eq!(r.last(), Some(1000.0));
    assert_eq!(
        r.update(step, &sensors(0.0, 0.0, 0.5, 1.0)).unwrap(),
        1064.0
    );
    let mut r = c.clone().resumed_from(1000.0).unwrap();
    assert_eq!(
        r.update(step, &sensors(0.0, 0.0, 0.5, -1.0)).unwrap(),
        936.0
    );
    // Both ends are inside; one ulp beyond either, and non-finite values, are refused by name.
    for edge in [400.0, 1500.0] {
        assert_eq!(c.clone().resumed_from(edge).unwrap().last(), Some(edge));
    }
    for bad in [
        400.0f64.next_down(),
        1500.0f64.next_up(),
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let e = err(c.clone().resumed_from(bad));
        assert!(
            e.contains("control.last") && e.contains("outside the bounds [400, 1500]"),
            "{bad}: {e}"
        );
    }
    // The time of the last timed update is forgotten: after a timed update at 5 s, a resumed
    // controller accepts 1 s as its first time (dt = 0: it stays at what it resumed from).
    let mut timed = c.clone();
    assert_eq!(timed.update_at(5.0, &up).unwrap(), 1500.0);
    assert!(err(timed.clone().update_at(1.0, &down)).contains("went back"));
    let mut r = timed.resumed_from(1000.0).unwrap();
    assert_eq!(r.update_at(1.0, &down).unwrap(), 1000.0);
    assert_eq!(r.update_at(1.0 + step, &down).unwrap(), 936.0);
}
