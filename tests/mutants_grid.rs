//! `src/grid.rs` against its documentation, for the mutants `cargo mutants --file src/grid.rs`
//! leaves (docs/mutants-core.md): the expected cuts are typed here from the rule of
//! [`GridStep`] and [`GridCuts`], not computed by them.

use suspension::grid::{Cut, GridCuts};
use suspension::road::{GridStep, Step};

/// A breakpoint snaps onto a node when within SNAP·h of it, at every step length the domain
/// allows (up to 10 s): over a 4 s step (SNAP·h = 4e-6 s, while SNAP/h = 2.5e-7 s) a jump 3e-6 s
/// before t0 or after t1 is the node, read as the node's right (left) limit; one 5e-6 s off is
/// outside the step and cuts nothing.
#[test]
fn grid_cuts_snap_within_snap_times_a_long_step() {
    let (t0, t1) = (8.0, 12.0);
    let tol = GridStep::SNAP * (t1 - t0);
    let mut gc = GridCuts::<1>::new();
    let end = Cut {
        car: t1,
        at: [None],
    };
    // 3e-6 s before t0: the step starts there (one cut at t0 setting the input).
    let b = t0 - 0.75 * tol;
    let road = Step {
        amplitude: 0.01,
        time: b,
    };
    assert_eq!(
        gc.fill([&road], [0.0], t0, t1),
        &[
            Cut {
                car: t0,
                at: [Some((b, b))]
            },
            end
        ]
    );
    // 3e-6 s after t1: the step ends there, its left limit read at t1, the sample after it.
    let b = t1 + 0.75 * tol;
    let road = Step {
        amplitude: 0.01,
        time: b,
    };
    assert_eq!(
        gc.fill([&road], [0.0], t0, t1),
        &[Cut {
            car: t1,
            at: [Some((t1, b))]
        }]
    );
    // 5e-6 s before t0 or after t1: outside, nothing to cut.
    for b in [t0 - 1.25 * tol, t1 + 1.25 * tol] {
        let road = Step {
            amplitude: 0.01,
            time: b,
        };
        assert_eq!(gc.fill([&road], [0.0], t0, t1), &[end]);
    }
}

/// An input read a lag later sees the road over [t0 − lag, t1 − lag]: a jump at road time b
/// inside the undelayed step but within the lag of its end cuts the undelayed input's step at b
/// and the delayed input's next step, at its solver time b + lag, not this one.
#[test]
fn a_delayed_input_cuts_the_step_its_solver_time_falls_in() {
    let (h, lag) = (1e-3, 0.5e-4);
    let b = 0.975e-3;
    let road = Step {
        amplitude: 0.01,
        time: b,
    };
    let mut gc = GridCuts::<2>::new();
    assert_eq!(
        gc.fill([&road, &road], [0.0, lag], 0.0, h),
        &[
            Cut {
                car: b,
                at: [Some((b, b)), None]
            },
            Cut {
                car: h,
                at: [None, None]
            }
        ]
    );
    assert_eq!(
        gc.fill([&road, &road], [0.0, lag], h, 2.0 * h),
        &[
            Cut {
                car: b + lag,
                at: [None, Some((b, b))]
            },
            Cut {
                car: 2.0 * h,
                at: [None, None]
            }
        ]
    );
}

/// Before a delayed input's road time 0 (the rear of a car in its first lag seconds) the step is
/// [t0 − lag, t1 − lag] with both ends negative; the snap is still SNAP·h of the step: a jump
/// half that after the road-time end of the step is that end, read after it at the sample.
#[test]
fn a_delayed_input_snaps_before_its_road_time_zero() {
    let (h, lag) = (1e-3, 0.1);
    let (t0, t1) = (50.0 * h, 51.0 * h);
    let r1 = t1 - lag;
    assert!(r1 < 0.0);
    let b = r1 + 0.5 * GridStep::SNAP * h;
    let road = Step {
        amplitude: 0.01,
        time: b,
    };
    let mut gc = GridCuts::<1>::new();
    assert_eq!(
        gc.fill([&road], [lag], t0, t1),
        &[Cut {
            car: t1,
            at: [Some((r1, b))]
        }]
    );
}
