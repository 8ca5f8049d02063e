//! Kills mutants of the solver's run of plain steps (`QuarterCarSolver::advance_plain_steps`,
//! which `simulate` calls for a fixed damper): what it leaves behind (the time and where the
//! road was last read) decides whether the next step is plain. The reference is the fast
//! path's own promise, one road read per plain step: every grid node read once, in order,
//! whether the run is cut into pieces by progress reports or not.

use std::sync::Mutex;
use suspension::road::{Road, Sine, Step};
use suspension::{simulate, ChangingStiffnessModel, DamperControl, RunOptions, SolverKind};

/// A road that records every read: (which method, at what time).
struct Recorded<R> {
    road: R,
    reads: Mutex<Vec<(&'static str, f64)>>,
}

impl<R: Road> Recorded<R> {
    fn new(road: R) -> Self {
        Self {
            road,
            reads: Mutex::new(Vec::new()),
        }
    }
    fn log(&self, what: &'static str, t: f64) {
        self.reads.lock().expect("lock").push((what, t));
    }
    fn take(&self) -> Vec<(&'static str, f64)> {
        std::mem::take(&mut *self.reads.lock().expect("lock"))
    }
}

impl<R: Road> Road for Recorded<R> {
    fn x(&self, t: f64) -> f64 {
        self.log("x", t);
        self.road.x(t)
    }
    fn x_left(&self, t: f64) -> f64 {
        self.log("x_left", t);
        self.road.x_left(t)
    }
    fn x_dot(&self, t: f64) -> f64 {
        self.log("x_dot", t);
        self.road.x_dot(t)
    }
    fn x_dot_left(&self, t: f64) -> f64 {
        self.log("x_dot_left", t);
        self.road.x_dot_left(t)
    }
    fn x_and_x_dot(&self, t: f64) -> (f64, f64) {
        self.log("x_and_x_dot", t);
        self.road.x_and_x_dot(t)
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        self.road.breakpoints(t0, t1)
    }
    fn describe(&self) -> String {
        self.road.describe()
    }
}

/// The reads of a 1 s run at 1 ms (1,000 steps) with a fixed damper, with progress reports
/// (every 10 steps: each run of plain steps ends at a report) or without, and the samples'
/// bits.
fn reads_of(road: &Recorded<impl Road>, progress: bool) -> (Vec<(&'static str, f64)>, Vec<u64>) {
    let opts = RunOptions {
        t_end: 1.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::default();
    road.take();
    let mut reports = 0;
    let mut count = |_: f64| reports += 1;
    let run = if progress {
        simulate(&model, road, &opts, DamperControl::Fixed, Some(&mut count))
    } else {
        simulate(&model, road, &opts, DamperControl::Fixed, None)
    }
    .expect("run");
    assert_eq!(reports, if progress { 100 } else { 0 });
    let mut bits: Vec<u64> = run.series("z").iter().map(|v| v.to_bits()).collect();
    bits.extend(run.time.iter().map(|v| v.to_bits()));
    bits.extend(run.energy.iter().map(|v| v.to_bits()));
    (road.take(), bits)
}

/// On a smooth road (a sine, whose only breakpoint is its start at t = 0) every step after
/// the first is plain: after the reads at t = 0 the road is read exactly once at each grid
/// node k·h, k = 1 … 1000 (bit for bit, in order, by `x_and_x_dot`), with or without
/// progress reports cutting the run into 100 pieces; the samples are the same bits.
#[test]
fn a_smooth_road_is_read_once_a_step_however_the_run_is_cut() {
    let h = 1e-3;
    let road = Recorded::new(Sine {
        amplitude: 0.01,
        frequency: 3.0,
    });
    let (plain, plain_bits) = reads_of(&road, false);
    let (cut, cut_bits) = reads_of(&road, true);
    assert_eq!(plain_bits, cut_bits, "the same samples");
    for reads in [&plain, &cut] {
        let after: Vec<_> = reads.iter().filter(|(_, t)| *t > 0.0).copied().collect();
        let want: Vec<_> = (1..=1000).map(|k| ("x_and_x_dot", k as f64 * h)).collect();
        assert_eq!(after.len(), want.len(), "one read a step after t = 0");
        for (k, (got, want)) in after.iter().zip(&want).enumerate() {
            assert_eq!(got.0, want.0, "read {k}");
            assert_eq!(
                got.1.to_bits(),
                want.1.to_bits(),
                "read {k}: {} vs {}",
                got.1,
                want.1
            );
        }
    }
    assert_eq!(plain, cut, "the same reads with and without progress");
}

/// On a road with a jump inside the run (at 0.5 s, on a node, and at 0.5004 s, inside a
/// step), the reads with and without progress reports are the same, and no read repeats the
/// one before it (a step that starts where the last one read the road does not read it
/// again): the run of plain steps before the jump's step leaves the road read at its end.
#[test]
fn a_run_of_plain_steps_leaves_the_road_read_where_it_ended() {
    for time in [0.5, 0.5004] {
        let road = Recorded::new(Step {
            amplitude: 0.01,
            time,
        });
        let (plain, plain_bits) = reads_of(&road, false);
        let (cut, cut_bits) = reads_of(&road, true);
        assert_eq!(plain_bits, cut_bits, "the same samples");
        assert_eq!(
            plain, cut,
            "step at {time}: the same reads with and without progress"
        );
        for w in plain.windows(2) {
            assert!(
                w[0].1 != w[1].1 || w[0].0 != w[1].0,
                "step at {time}: {:?} read twice in a row",
                w[0]
            );
        }
        // Reads strictly after t = 0: one a step, plus the jump's own (its step's left limit
        // at the jump and its right limit after): at most 1000 + 4.
        let after = plain.iter().filter(|(_, t)| *t > 0.0).count();
        assert!(
            (1000..=1004).contains(&after),
            "step at {time}: {after} reads"
        );
    }
}

/// A road at −9,999 m that jumps to +9,999 m at 0.5 s: both heights inside the displacement
/// domain (|x| ≤ 10⁴ m).
struct FarJump;

impl Road for FarJump {
    fn x(&self, t: f64) -> f64 {
        if t < 0.5 {
            -9999.0
        } else {
            9999.0
        }
    }
    fn x_left(&self, t: f64) -> f64 {
        if t <= 0.5 {
            -9999.0
        } else {
            9999.0
        }
    }
    fn x_dot(&self, _t: f64) -> f64 {
        0.0
    }
    fn breakpoints(&self, t0: f64, t1: f64) -> Vec<f64> {
        if t0 < 0.5 && 0.5 < t1 {
            vec![0.5]
        } else {
            Vec::new()
        }
    }
    fn describe(&self) -> String {
        "a 19,998 m jump".into()
    }
}

/// The state bound is 10³ × the displacement domain (10⁷; `check_state`): a car settled on a
/// road at −9,999 m that meets a jump to +9,999 m has, just after it, a shifted state
/// q = s − e·x of about −e·19,998 (the bodies have not moved yet, the road has: ≈ 2·10⁴ m in
/// the displacement entries, and the tyre damping's velocity jump c2·Δx/m2 in ẏ), far inside
/// 10⁷ but above 10⁴ + 10³: the run is accepted, one case at a time and in the batch's lanes
/// (the same bits), and its bodies end up following the road upwards.
#[test]
fn a_state_far_above_the_domain_but_inside_its_thousandfold_is_accepted() {
    use suspension::{simulate_batch, BatchCase};
    let opts = RunOptions {
        t_end: 1.0,
        dt: 1e-3,
        solver: SolverKind::Exact,
    };
    let model = ChangingStiffnessModel::default();
    let one = simulate(&model, &FarJump, &opts, DamperControl::Fixed, None).expect("accepted");
    assert_eq!(one.time.len(), 1001);
    assert_eq!(one.road[1000], 9999.0);
    let z = one.series("z");
    // Before the jump at rest on −9,999 m; after it the body has risen (by tens of metres at
    // least within 0.5 s: the jump is 19,998 m) and stays below the road's new height plus
    // one jump (an overshoot of a damped car is less than the jump itself).
    assert_eq!(z[0], -9999.0);
    assert!(
        z[1000] > -9999.0 + 10.0 && z[1000] < 9999.0 + 19998.0,
        "z = {}",
        z[1000]
    );
    let case = || BatchCase {
        model,
        road: &FarJump,
    };
    let cases = [case(), case()];
    for lane in simulate_batch(&cases, &opts) {
        let lane = lane.expect("accepted in the lanes");
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&lane.series("z")),
            bits(&z),
            "the lanes' run is simulate's"
        );
    }
}
