//! Random call sequences on the controller FMU (`SemiActiveController`) through the C ABI of
//! the built library, with an oracle per call. (The big engine of `fuzz.rs` covers the
//! controller too — its Integer parameter, its Co-Simulation-only refusals — with the generic
//! oracle; this engine knows its cross-checked values, such as c1_min ≤ c1_max and
//! |z1_dot − y_dot| ≤ 1e4, and c1 within its bounds.)
//!
//! Calls: fmi2SetupExperiment, Enter/ExitInitializationMode, Terminate, Reset, Set/GetReal and
//! Set/GetInteger on any value reference (in range, range ends and one ulp beyond, NaN, ±inf,
//! ±1e308, −0, negative, whole and fractional), fmi2SetRealInputDerivatives, fmi2DoStep (good,
//! off-time, zero, negative, huge, NaN steps), FMU states (genuine ones taken earlier,
//! bit-flipped, truncated), directional derivatives and Model-Exchange functions (refused: a
//! Co-Simulation instance of a Co-Simulation-only model).
//!
//! Oracle: every status is fmi2OK or fmi2Error; a refused call leaves the serialized state
//! byte for byte as it was; fmi2OK never for a value outside its declared [min, max], a
//! parameter after initialisation, a law outside 0..=4 or a step the state machine or the
//! domain forbids; every value read with fmi2OK is finite and c1 lies in [c1_min, c1_max];
//! a genuine state restores bit for bit. A third of the calls drive the instance on, so that
//! every mode is reached (the test requires steps, restores and sets while stepping). Seeds are
//! deterministic (xorshift64*); 96 seeds × 600 calls run in about a second.

mod common;

use common::{Fmi2, Fmu, ERR, OK};
use suspension_fmu::controller::{VARIABLES, VR_C1, VR_LAW};
use suspension_fmu::fmi2::Fmi2Status;
use suspension_fmu::variables::Causality;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A value for variable `vr`: in its range mostly, else one of the values that must be refused
/// or sit on an edge.
fn value_for(rng: &mut Rng, vr: usize) -> f64 {
    let (lo, hi) = VARIABLES
        .get(vr)
        .and_then(|v| v.bounds())
        .unwrap_or((-1e4, 1e4));
    let (lo_f, hi_f) = (lo.max(-1e6), hi.min(1e6));
    match rng.below(14) {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 1e308,
        4 => -1e308,
        5 => -0.0,
        6 => lo,
        7 => hi,
        8 => next_down(lo),
        9 => next_up(hi),
        10 => -1.0,
        11 => (lo_f + (hi_f - lo_f) * rng.unit()).round(),
        _ => lo_f + (hi_f - lo_f) * rng.unit(),
    }
}

fn next_up(x: f64) -> f64 {
    if x.is_finite() {
        f64::from_bits(if x >= 0.0 {
            x.to_bits() + 1
        } else {
            x.to_bits() - 1
        })
    } else {
        x
    }
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The shadow of the state machine: what the oracle expects.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Mode {
    Instantiated,
    Init,
    Step,
    Terminated,
}

fn in_declared_range(vr: usize, v: f64) -> bool {
    VARIABLES
        .get(vr)
        .and_then(|var| var.bounds())
        .is_some_and(|(lo, hi)| v.is_finite() && v >= lo && v <= hi)
}

/// How many calls of each kind succeeded (the run must reach every mode and restore states).
#[derive(Default, Debug)]
struct Reached {
    steps: usize,
    restores: usize,
    sets_in_step: usize,
}

fn run_seed(api: &Fmi2, seed: u64, calls: usize, reached: &mut Reached) {
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let f = Fmu::new(api, &suspension_fmu::guids().3, "fuzz");
    let n_vars = VARIABLES.len();
    let mut mode = Mode::Instantiated;
    let mut time = 0.0f64;
    let mut saved: Vec<Vec<u8>> = Vec::new();
    for call in 0..calls {
        let before = f.serialize();
        // A third of the calls drive the instance on (the next sensible call for its mode), so
        // that every mode is reached and stepped in.
        let what = if rng.below(3) == 0 {
            match mode {
                Mode::Instantiated => 1,
                Mode::Init => [2, 5][rng.below(2) as usize],
                Mode::Step => [5, 9, 9, 9][rng.below(4) as usize],
                Mode::Terminated => 4,
            }
        } else {
            rng.below(16)
        };
        let ctx = format!("seed {seed} call {call} kind {what} mode {mode:?}");
        let status: Fmi2Status = match what {
            0 => {
                let s = f.setup(0.0, None);
                if s == OK {
                    assert_eq!(mode, Mode::Instantiated, "{ctx}: setup accepted");
                }
                s
            }
            1 => {
                let s = f.enter();
                if s == OK {
                    assert_eq!(mode, Mode::Instantiated, "{ctx}");
                    mode = Mode::Init;
                }
                s
            }
            2 => {
                let s = f.exit();
                if s == OK {
                    assert_eq!(mode, Mode::Init, "{ctx}");
                    mode = Mode::Step;
                }
                s
            }
            3 => {
                let s = unsafe { (api.fmi2Terminate)(f.c) };
                if s == OK {
                    assert_eq!(mode, Mode::Step, "{ctx}");
                    mode = Mode::Terminated;
                }
                s
            }
            4 if mode == Mode::Terminated || rng.below(4) == 0 => {
                let s = unsafe { (api.fmi2Reset)(f.c) };
                assert_eq!(s, OK, "{ctx}: reset");
                mode = Mode::Instantiated;
                time = 0.0;
                continue;
            }
            4..=6 => {
                // fmi2SetReal of one to three variables (any value reference, even unknown).
                let n = 1 + rng.below(3) as usize;
                let vrs: Vec<u32> = (0..n)
                    .map(|_| rng.below(n_vars as u64 + 2) as u32)
                    .collect();
                let vals: Vec<f64> = vrs
                    .iter()
                    .map(|&vr| value_for(&mut rng, vr as usize))
                    .collect();
                let s = f.set(&vrs, &vals);
                if s == OK {
                    assert_ne!(mode, Mode::Terminated, "{ctx}");
                    for (&vr, &v) in vrs.iter().zip(&vals) {
                        let var = &VARIABLES[vr as usize];
                        assert!(
                            !var.integer && !var.causality.is_computed(),
                            "{ctx}: set {}",
                            var.name
                        );
                        assert!(
                            in_declared_range(vr as usize, v),
                            "{ctx}: {} = {v} accepted",
                            var.name
                        );
                        if mode == Mode::Step {
                            reached.sets_in_step += 1;
                        }
                        if var.causality == Causality::Parameter {
                            assert!(
                                matches!(mode, Mode::Instantiated | Mode::Init),
                                "{ctx}: {} after init",
                                var.name
                            );
                        }
                    }
                }
                s
            }
            7 => {
                let law = match rng.below(4) {
                    0 => rng.below(5) as i32,
                    1 => -1,
                    2 => 5,
                    _ => rng.next() as i32,
                };
                let vr = if rng.below(5) == 0 {
                    rng.below(n_vars as u64) as u32
                } else {
                    VR_LAW
                };
                let s = unsafe { (api.fmi2SetInteger)(f.c, &vr, 1, &law) };
                if s == OK {
                    assert_eq!(vr, VR_LAW, "{ctx}");
                    assert!((0..=4).contains(&law), "{ctx}: law {law}");
                    assert!(matches!(mode, Mode::Instantiated | Mode::Init), "{ctx}");
                }
                s
            }
            8 => {
                let vrs: Vec<u32> = (0..n_vars as u32).filter(|&vr| vr != VR_LAW).collect();
                let (s, v) = f.get(&vrs);
                if s == OK {
                    assert_ne!(mode, Mode::Instantiated, "{ctx}");
                    assert!(v.iter().all(|x| x.is_finite()), "{ctx}: {v:?}");
                    let at = |vr: u32| v[vrs.iter().position(|&x| x == vr).unwrap()];
                    let (c1, lo, hi) = (at(VR_C1), at(10), at(11));
                    assert!(lo <= c1 && c1 <= hi, "{ctx}: c1 {c1} outside [{lo}, {hi}]");
                }
                let mut law = -1;
                let s2 = unsafe { (api.fmi2GetInteger)(f.c, &VR_LAW, 1, &mut law) };
                if s2 == OK {
                    assert!((0..=4).contains(&law), "{ctx}: law {law}");
                }
                s
            }
            9..=11 => {
                let h = match rng.below(8) {
                    0 => 0.0,
                    1 => -1e-3,
                    2 => f64::NAN,
                    3 => 1e308,
                    4 => 11.0,
                    _ => [1e-3, 5e-4, 1e-7, 2e-2][rng.below(4) as usize],
                };
                let t = if rng.below(8) == 0 { time + 1e-3 } else { time };
                let s = f.step(t, h);
                if s == OK {
                    assert_eq!(mode, Mode::Step, "{ctx}");
                    assert!(
                        (1e-7..=10.0).contains(&h) && t == time,
                        "{ctx}: step {t} {h}"
                    );
                    time = t + h;
                    reached.steps += 1;
                }
                s
            }
            12 => {
                // Take a state, or restore one taken earlier (genuine, or damaged).
                if saved.is_empty() || rng.below(3) == 0 {
                    saved.push(before.clone());
                    continue;
                }
                let mut b = saved[rng.below(saved.len() as u64) as usize].clone();
                let damaged = match rng.below(4) {
                    0 => {
                        let i = rng.below(b.len() as u64) as usize;
                        b[i] ^= 1 << rng.below(8);
                        true
                    }
                    1 => {
                        b.truncate(b.len() - 1 - rng.below(8) as usize);
                        true
                    }
                    _ => false,
                };
                let s = f.restore(&b);
                if damaged {
                    assert_eq!(s, ERR, "{ctx}: a damaged state was accepted");
                } else {
                    assert_eq!(s, OK, "{ctx}: a genuine state was refused {:?}", f.errors());
                    assert_eq!(f.serialize(), b, "{ctx}: not restored bit for bit");
                    mode = restored_mode(&f);
                    time = restored_time(&b);
                    reached.restores += 1;
                    continue;
                }
                s
            }
            13 => {
                let vr = rng.below(n_vars as u64) as u32;
                let (s, _) = f.directional(&[VR_C1], &[vr], &[1.0]);
                assert_eq!(s, ERR, "{ctx}: directional derivative");
                s
            }
            14 => {
                let s = match rng.below(3) {
                    0 => f.set_time(0.5),
                    1 => f.states(0).0,
                    _ => f.derivatives(0).0,
                };
                assert_eq!(s, ERR, "{ctx}: a Model-Exchange function");
                s
            }
            _ => {
                let vr = rng.below(5) as u32;
                let d = value_for(&mut rng, vr as usize);
                f.der(&[vr], &[d])
            }
        };
        assert!(status == OK || status == ERR, "{ctx}: status {status:?}");
        if status == ERR {
            let _ = f.errors();
            assert_eq!(
                f.serialize(),
                before,
                "{ctx}: a refused call changed the instance"
            );
        }
    }
}

/// The mode of a freshly restored instance, read back by probing (GetReal is refused only in
/// Instantiated; DoStep of 0 is refused everywhere but tells nothing, so Terminate decides).
fn restored_mode(f: &Fmu) -> Mode {
    let before = f.serialize();
    let mode = if f.get(&[VR_C1]).0 != OK {
        Mode::Instantiated
    } else if f.exit() == OK {
        Mode::Init
    } else if unsafe { (f.api.fmi2Terminate)(f.c) } == OK {
        Mode::Step
    } else {
        Mode::Terminated
    };
    let _ = f.errors();
    assert_eq!(f.restore(&before), OK);
    mode
}

/// The time in a serialized state (the header's 32 bytes, then mode, time, …).
fn restored_time(b: &[u8]) -> f64 {
    f64::from_le_bytes(b[40..48].try_into().unwrap())
}

#[test]
fn controller_call_sequences_never_crash_or_lie() {
    let api = Fmi2::load();
    let start = std::time::Instant::now();
    let mut reached = Reached::default();
    for seed in 0..96 {
        run_seed(&api, seed, 600, &mut reached);
    }
    eprintln!("96 seeds x 600 calls in {:?}: {reached:?}", start.elapsed());
    // Measured: 4341 steps, 743 restores, 463 sets while stepping (deterministic seeds); the
    // floors are half of that: a run that stops reaching a mode fails.
    assert!(
        reached.steps > 2000 && reached.restores > 350 && reached.sets_in_step > 230,
        "{reached:?}"
    );
}
