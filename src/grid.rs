//! The one mechanism that cuts a fixed grid's steps at road breakpoints (jumps and kinks),
//! shared by every exact solver: the quarter car ([`GridStep`], [`GridSteps`]), the slack tyre
//! and the full car ([`GridCuts`], several inputs each seeing its road a lag later).
//!
//! A breakpoint within [`GridStep::SNAP`]·h of a grid node is that node written with other
//! rounding: it moves onto the node instead of splitting the step into an ulp-long piece.

use crate::road::Road;

/// One step [t0, t1] of a fixed time grid, as the solvers take it over a road.
///
/// Breakpoints within [`GridStep::SNAP`]·(t1 − t0) of an end are the same instant as that grid
/// node written with other rounding (a CSV sampled at 1 ms, an ISO road, a step at 0.5 s): they
/// move onto the node instead of splitting the step into an ulp-long piece, and the road is read
/// at the breakpoint there (its right limit at the start, its left limit at the end), so a jump
/// still acts exactly once. Only breakpoints truly inside split the step.
#[derive(Debug, Clone, PartialEq)]
pub struct GridStep {
    /// Where the road is read (right limit) at the start of the step.
    pub start: f64,
    /// Where the road is read (left limit) at the end of the step.
    pub end: f64,
    /// Breakpoints strictly inside, increasing (empty, without allocating, for most steps).
    pub cuts: Vec<f64>,
    /// Whether a breakpoint sits at the end (then the left and right limits there differ).
    pub end_is_breakpoint: bool,
    /// Where the road is read (right limit) for the sample at the end node: the breakpoint
    /// snapped onto it, or t1. A jump just after the node is reported at the node, like one
    /// just before it.
    pub end_sample: f64,
}

impl GridStep {
    /// Relative distance from a node under which a breakpoint is taken to be on it.
    pub const SNAP: f64 = 1e-6;

    /// The step [t0, t1] over `road`.
    pub fn new(road: &dyn Road, t0: f64, t1: f64) -> Self {
        let tol = Self::SNAP * (t1 - t0);
        Self::from_near(road.breakpoints(t0 - tol, t1 + tol), t0, t1)
    }

    /// The step [t0, t1] given the road's breakpoints in (t0 − tol, t1 + tol), tol =
    /// [`Self::SNAP`]·(t1 − t0), in increasing order.
    fn from_near(near: impl IntoIterator<Item = f64>, t0: f64, t1: f64) -> Self {
        let mut step = Self {
            start: t0,
            end: t1,
            cuts: Vec::new(),
            end_is_breakpoint: false,
            end_sample: t1,
        };
        step.fill(near, t0, t1);
        step
    }

    /// Whether a stepper that last read the road at `road_read_at` can take this step whole,
    /// reading the road only at `t1`: no breakpoint inside or at the end, and starting where
    /// the road was last read (the solvers' fast path).
    #[inline]
    pub fn is_plain(&self, road_read_at: Option<f64>, t1: f64) -> bool {
        self.cuts.is_empty()
            && road_read_at == Some(self.start)
            && self.end == t1
            && !self.end_is_breakpoint
    }

    /// Makes this the step [t0, t1] over `road` (as [`Self::new`]), reusing its storage.
    pub fn refill(&mut self, road: &dyn Road, t0: f64, t1: f64) {
        let tol = Self::SNAP * (t1 - t0);
        self.fill(road.breakpoints(t0 - tol, t1 + tol), t0, t1);
    }

    /// Makes this the step [t0, t1] (see [`Self::from_near`]), reusing its storage.
    fn fill(&mut self, near: impl IntoIterator<Item = f64>, t0: f64, t1: f64) {
        let tol = Self::SNAP * (t1 - t0);
        self.start = t0;
        self.end = t1;
        self.cuts.clear();
        self.end_is_breakpoint = false;
        self.end_sample = t1;
        let step = self;
        for b in near {
            if (b - t0).abs() <= tol {
                step.start = b;
            } else if (b - t1).abs() <= tol {
                step.end = step.end.min(b);
                step.end_is_breakpoint = true;
                step.end_sample = step.end_sample.max(b);
            } else if b > t0 && b < t1 {
                step.cuts.push(b);
            }
        }
    }
}

/// The steps [n·h, (n + 1)·h], n = 0, 1, …, of a run's grid over a road, as [`GridStep`]s.
///
/// The same steps as [`GridStep::new`] gives one by one, but the road's breakpoints are fetched
/// for [`Self::BLOCK`] steps at a time, so a step without a breakpoint near it costs a comparison
/// instead of a (virtual, possibly allocating) call, and the step is built in place.
pub struct GridSteps<'a> {
    road: &'a dyn Road,
    h: f64,
    steps: usize,
    next: usize,
    /// `next` as a float.
    k_f64: f64,
    /// Breakpoints of the current block, increasing; `cursor` is the first not yet passed.
    block: Vec<f64>,
    cursor: usize,
    /// First step after the current block.
    block_end: usize,
    current: GridStep,
}

impl<'a> GridSteps<'a> {
    /// Steps fetched together.
    pub const BLOCK: usize = 1024;

    /// The first `steps` steps of length `h` from t = 0 over `road`.
    pub fn new(road: &'a dyn Road, h: f64, steps: usize) -> Self {
        Self {
            road,
            h,
            steps,
            next: 0,
            k_f64: 0.0,
            block: Vec::new(),
            cursor: 0,
            block_end: 0,
            current: GridStep::from_near([], 0.0, h),
        }
    }

    /// The next step: (t0, t1, the step), or `None` after the last.
    #[allow(clippy::should_implement_trait)] // lends the step: not an `Iterator`
    #[inline]
    pub fn next(&mut self) -> Option<(f64, f64, &GridStep)> {
        if self.next >= self.steps {
            return None;
        }
        let (t0, t1, tol) = self.peek();
        self.k_f64 += 1.0;
        self.next += 1;
        let near = self.block[self.cursor..]
            .iter()
            .copied()
            .take_while(|b| *b < t1 + tol);
        self.current.fill(near, t0, t1);
        Some((t0, t1, &self.current))
    }

    /// The next steps if they are plain for a stepper that last read the road at
    /// `road_read_at` — no breakpoint within their tolerance, the first starting there (each
    /// next one starts where the last ended), so that their [`GridStep`]s would pass
    /// [`GridStep::is_plain`] —: `(k, count)`, the first step's index k as a float (its
    /// t0 = k·h, t1 = (k + 1)·h, as [`Self::next`] computes them) and how many, 1 to `max`,
    /// consumed. `None` (consuming nothing) if the next step is not plain, after the last or
    /// for `max` = 0: [`Self::next`] then gives that step. The same steps and breakpoint tests
    /// as [`Self::next`], without building them: a run ends at the end of a block or before
    /// the next breakpoint's step.
    #[inline]
    pub fn next_plain_run(
        &mut self,
        road_read_at: Option<f64>,
        max: usize,
    ) -> Option<(f64, usize)> {
        let count = self.plain_run_len(road_read_at, max);
        if count == 0 {
            return None;
        }
        let first = self.k_f64;
        self.skip_plain(count);
        Some((first, count))
    }

    /// How many of the next steps [`Self::next_plain_run`] would give for `road_read_at` and
    /// `max` (0 for none), consuming nothing: several runs advanced together (a batch's lanes,
    /// one grid each) take the fewest any of them can, then [`Self::skip_plain`] that many.
    #[inline]
    pub fn plain_run_len(&mut self, road_read_at: Option<f64>, max: usize) -> usize {
        if self.next >= self.steps || max == 0 {
            return 0;
        }
        let (t0, t1, tol) = self.peek();
        if road_read_at != Some(t0) || self.block.get(self.cursor).is_some_and(|b| *b < t1 + tol) {
            return 0;
        }
        let most = (self.block_end - self.next).min(max);
        let Some(&b) = self.block.get(self.cursor) else {
            // No breakpoint left in the block.
            return most;
        };
        // The steps before the next breakpoint `b` comes within a step's tolerance of an end:
        // each starts where the last ended (b lies beyond it, so the cursor stays), with `peek`'s
        // t0, t1 and tolerance, and is plain while b ≥ t1 + tol, as `next` would find.
        let mut count = 1;
        let mut k = self.k_f64 + 1.0;
        while count < most {
            let (t0, t1) = (k * self.h, (k + 1.0) * self.h);
            if b < t1 + GridStep::SNAP * (t1 - t0) {
                break;
            }
            count += 1;
            k += 1.0;
        }
        count
    }

    /// Consumes `count` steps that [`Self::plain_run_len`] just found plain (at most what it
    /// returned; the steps are not built).
    #[inline]
    pub fn skip_plain(&mut self, count: usize) {
        debug_assert!(count <= self.block_end - self.next);
        self.next += count;
        // Exact: an integer below 2⁵³ plus one.
        self.k_f64 += count as f64;
    }

    /// The index of the next step as a float (its t0 = k·h, t1 = (k + 1)·h, as
    /// [`Self::next`] computes them).
    #[inline]
    pub fn next_index(&self) -> f64 {
        self.k_f64
    }

    /// The next step's (t0, t1, snap tolerance), its block's breakpoints fetched and the
    /// cursor moved past those before it (neither changes which step comes next). Call only
    /// while `next < steps`.
    #[inline]
    fn peek(&mut self) -> (f64, f64, f64) {
        let k = self.next;
        // k and k + 1 as floats, kept rather than converted (an unsigned conversion is a dozen
        // instructions): exact integers below 2⁵³, so t0 = k·h and t1 = (k + 1)·h bit for bit.
        let (t0, t1) = (self.k_f64 * self.h, (self.k_f64 + 1.0) * self.h);
        if k >= self.block_end {
            self.fetch_block(k, t0);
        }
        let tol = GridStep::SNAP * (t1 - t0);
        while self.cursor < self.block.len() && self.block[self.cursor] <= t0 - tol {
            self.cursor += 1;
        }
        (t0, t1, tol)
    }

    /// Fetches the breakpoints of the block of steps starting with step `k` (at `t0`).
    #[cold]
    fn fetch_block(&mut self, k: usize, t0: f64) {
        self.block_end = (k + Self::BLOCK).min(self.steps);
        // Twice a step's tolerance: the steps' own lengths differ from h by rounding.
        let margin = 2.0 * GridStep::SNAP * self.h;
        let end = self.block_end as f64 * self.h;
        self.block = self.road.breakpoints(t0 - margin, end + margin);
        self.block.sort_by(f64::total_cmp);
        self.cursor = 0;
    }
}

/// A cut of a grid step over `K` road inputs (see [`GridCuts`]): the solver time of the cut and,
/// for each input whose road has a breakpoint there, the road times at which its left limit
/// (ending the piece before) and its right limit (starting the next) are read, as [`GridStep`]
/// gives them (`end` and `end_sample` at a node, the breakpoint itself inside), so that a jump
/// is never moved across by rounding t − lag. `None`: the input is smooth there, read once at
/// `car − lag`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cut<const K: usize> {
    /// Solver (car) time of the cut.
    pub car: f64,
    /// Per input: (left-limit road time, right-limit road time) where it has a breakpoint.
    pub at: [Option<(f64, f64)>; K],
}

/// The cuts of a grid step over `K` road inputs, input `i` reading road `i` at t − lag`i`
/// (the full car: four corners, the rear a wheelbase later). Each input's step is its
/// [`GridStep`] in road time; their breakpoints, in solver time, are merged when closer than
/// [`GridStep::SNAP`] of the step (keeping the later time) and the end `t1` comes last, so an
/// unsplit step is one cut at `t1`. Storage is reused: no allocation once it has grown.
#[derive(Debug, Clone, Default)]
pub struct GridCuts<const K: usize> {
    cuts: Vec<Cut<K>>,
    scratch: Option<GridStep>,
}

impl<const K: usize> GridCuts<K> {
    /// No cuts yet.
    pub fn new() -> Self {
        Self {
            cuts: Vec::new(),
            scratch: None,
        }
    }

    /// The cuts of [`t0`, `t1`] over `roads` (input `i` reads `roads[i]` at t − `lags[i]`):
    /// increasing solver times, the last exactly `t1`. A cut at or within the tolerance of
    /// `t0` starts no piece; it only sets the inputs there.
    pub fn fill(&mut self, roads: [&dyn Road; K], lags: [f64; K], t0: f64, t1: f64) -> &[Cut<K>] {
        let cuts = &mut self.cuts;
        cuts.clear();
        let step = self
            .scratch
            .get_or_insert_with(|| GridStep::from_near([], t0, t1));
        let one = |i: usize, l: f64, r: f64| {
            let mut at = [None; K];
            at[i] = Some((l, r));
            at
        };
        for i in 0..K {
            let lag = lags[i];
            let (r0, r1) = (t0 - lag, t1 - lag);
            step.refill(roads[i], r0, r1);
            if step.start != r0 {
                cuts.push(Cut {
                    car: t0,
                    at: one(i, step.start, step.start),
                });
            }
            for &b in &step.cuts {
                cuts.push(Cut {
                    car: (b + lag).clamp(t0, t1),
                    at: one(i, b, b),
                });
            }
            if step.end_is_breakpoint {
                cuts.push(Cut {
                    car: t1,
                    at: one(i, step.end, step.end_sample),
                });
            }
        }
        cuts.sort_by(|a, b| a.car.total_cmp(&b.car));
        cuts.push(Cut {
            car: t1,
            at: [None; K],
        });
        let tol = GridStep::SNAP * (t1 - t0);
        let mut n = 0;
        for k in 0..cuts.len() {
            let c = cuts[k];
            if n > 0 && c.car - cuts[n - 1].car <= tol {
                let prev = &mut cuts[n - 1];
                prev.car = c.car;
                for (p, a) in prev.at.iter_mut().zip(c.at) {
                    if a.is_some() {
                        *p = a;
                    }
                }
            } else {
                cuts[n] = c;
                n += 1;
            }
        }
        cuts.truncate(n);
        cuts
    }
}
