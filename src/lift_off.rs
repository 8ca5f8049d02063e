//! A tyre that cannot pull: the wheel leaves the road when the tyre's compression would turn
//! negative and lands when the tyre spring is compressed again.
//!
//! The linear models let the tyre pull, which is wrong once the dynamic tyre load exceeds the
//! static load (as it does for the CS car on an ISO class C road at 20 m/s). Here the run
//! switches between the model's bonded dynamics and its airborne dynamics (no tyre terms, the
//! static load no longer supported), each advanced exactly, with the switching instants located
//! by regula falsi (Illinois) to within 1e-12 of the step.

use crate::discretization::{DiscretizationCache, ExactDiscretization};
use crate::grid::GridSteps;
use crate::models::QuarterCarModel;
use crate::outputs::Outputs;
use crate::road::Road;
use crate::simulate::{simulate, DamperControl, RunOptions, Trajectory};
use crate::solver::SolverError;
use crate::state_space::LinearModel;
use nalgebra::SVector;

/// How the tyre meets the road.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TireContact {
    /// Linear tyre, always in contact (it pulls when the wheel would lift): the paper's model.
    #[default]
    Bonded,
    /// The tyre goes slack instead of pulling; the wheel flies until it lands again.
    Slack,
}

impl TireContact {
    /// The contact as a number (an FMU parameter): 0 bonded, 1 slack.
    pub const fn code(self) -> f64 {
        match self {
            TireContact::Bonded => 0.0,
            TireContact::Slack => 1.0,
        }
    }

    /// The contact whose [`TireContact::code`] is `v` (exactly 0 or 1).
    pub fn from_code(v: f64) -> Option<Self> {
        if v == 0.0 {
            Some(TireContact::Bonded)
        } else if v == 1.0 {
            Some(TireContact::Slack)
        } else {
            None
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Mode {
    Contact,
    Air,
}

impl Mode {
    fn of(airborne: bool) -> Self {
        if airborne {
            Mode::Air
        } else {
            Mode::Contact
        }
    }
}

/// The road read once per instant: an ISO road's read is a sum of 2,000 sinusoids, and a slack
/// step reads the road at its two ends several times (jump, piece, switch test, sample). Keeps
/// (x, ẋ) at the last two instants, from one [`Road::x_and_x_dot`] each (the same bits as
/// [`Road::x`] and [`Road::x_dot`]). A left limit is the value itself where the road has no
/// breakpoint within a few ulps (the [`Road`] contract: they differ only at a jump or kink),
/// the road's own left read otherwise.
struct Reads<'a> {
    road: &'a dyn Road,
    last: [Option<(u64, f64, f64)>; 2],
    older: usize,
}

impl<'a> Reads<'a> {
    fn new(road: &'a dyn Road) -> Self {
        Self {
            road,
            last: [None; 2],
            older: 0,
        }
    }

    fn at(&mut self, t: f64) -> (f64, f64) {
        let key = t.to_bits();
        for (i, slot) in self.last.iter().enumerate() {
            if let Some((k, x, x_dot)) = *slot {
                if k == key {
                    self.older = 1 - i;
                    return (x, x_dot);
                }
            }
        }
        let (x, x_dot) = self.road.x_and_x_dot(t);
        self.last[self.older] = Some((key, x, x_dot));
        self.older = 1 - self.older;
        (x, x_dot)
    }

    fn x(&mut self, t: f64) -> f64 {
        self.at(t).0
    }

    fn x_dot(&mut self, t: f64) -> f64 {
        self.at(t).1
    }

    /// No breakpoint of the road within a few ulps of `t` (false for a NaN time).
    fn smooth_at(&self, t: f64) -> bool {
        let d = 4.0 * f64::EPSILON * t.abs() + f64::MIN_POSITIVE;
        t.is_finite() && self.road.breakpoints(t - d, t + d).is_empty()
    }

    fn x_left(&mut self, t: f64) -> f64 {
        if self.smooth_at(t) {
            self.x(t)
        } else {
            self.road.x_left(t)
        }
    }

    fn x_dot_left(&mut self, t: f64) -> f64 {
        if self.smooth_at(t) {
            self.x_dot(t)
        } else {
            self.road.x_dot_left(t)
        }
    }
}

/// The slack tyre's stepper: advances a model's physical state over a piece of road, switching
/// between the bonded dynamics and the airborne dynamics (no tyre terms, the static load no
/// longer supported) where the tyre would pull or the wheel lands, each advanced exactly, the
/// switching instants located by regula falsi (Illinois) to within 1e-12 of the piece. Used by
/// [`simulate_with_contact`] and, one communication step at a time, by the FMUs.
#[derive(Debug, Clone)]
pub struct SlackTire<M, const N: usize> {
    model: M,
    static_load: f64,
    /// Full-step discretisations in contact and in the air (the root finder's sub-steps are not cached).
    cache: [DiscretizationCache<N>; 2],
}

impl<M: QuarterCarModel<N>, const N: usize> SlackTire<M, N> {
    /// The width, relative to the piece, to which a switch instant is bracketed.
    pub const SWITCH_WIDTH: f64 = 1e-12;
    /// The most sub-steps one switch search takes (three per halving of the bracket, 40
    /// halvings from the piece to [`Self::SWITCH_WIDTH`]).
    pub const SWITCH_ITERATIONS: usize = 120;

    /// The stepper of `model`.
    pub fn new(model: M) -> Self {
        Self {
            static_load: model.static_tire_load(),
            model,
            cache: [DiscretizationCache::new(), DiscretizationCache::new()],
        }
    }

    /// The model stepped.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The static tyre load \[N\] (the `tire_force` reported while the wheel is in the air).
    pub fn static_load(&self) -> f64 {
        self.static_load
    }

    fn linear(&self, mode: Mode, c: f64) -> LinearModel<N> {
        match mode {
            Mode::Contact => self.model.linear_model(c),
            Mode::Air => self.model.airborne_model(c),
        }
    }

    /// Physical state after `h` from `s` in `mode`, the road going linearly from `xa` to `xb`.
    fn advance(
        &mut self,
        mode: Mode,
        c: f64,
        s: &SVector<f64, N>,
        h: f64,
        (xa, xb): (f64, f64),
        cache: bool,
    ) -> Result<SVector<f64, N>, SolverError> {
        let lin = self.linear(mode, c);
        let (b, slot) = match mode {
            Mode::Contact => (lin.shifted_input(), 0),
            Mode::Air => (lin.b, 1),
        };
        let d = if cache {
            *self.cache[slot].get_or_insert(h, c, &lin.a, &b)?
        } else {
            ExactDiscretization::new(&lin.a, &b, h)?
        };
        let s_b = match mode {
            Mode::Contact => {
                let q = lin.shifted_state(s, xa);
                lin.physical_state(&d.step(&q, xa, xb), xb)
            }
            Mode::Air => d.step(s, -self.static_load, -self.static_load),
        };
        if s_b.iter().all(|v| v.is_finite()) {
            Ok(s_b)
        } else {
            Err(SolverError::NonFinite(h))
        }
    }

    /// The margin of `mode`, positive while the mode holds: in contact the tyre's compressive
    /// force (spring and damper); in the air how far the wheel is from being pushed again.
    ///
    /// The tyre is a spring and a damper in parallel that can push but not pull (a clipped
    /// Kelvin–Voigt contact): it pushes with k3·δ + c2·δ̇ while that is positive and the tyre
    /// is compressed (δ > 0), and with nothing otherwise. In the air the wheel lands when both
    /// hold again, so the air margin is max(−k3·δ, −(k3·δ + c2·δ̇)) (in force units, from the
    /// static load): it is ≥ 0 at a lift-off, where the force has just reached 0 though the
    /// tyre may still be compressed (the damper was pulling), so the wheel does not re-land at
    /// once; it lands where the tyre is compressed again while approaching (δ = 0, δ̇ > 0) or
    /// where, still compressed, the force k3·δ + c2·δ̇ turns positive. (A landing on the spring
    /// alone, δ > 0, re-landed at every lift-off the damper carried and chattered between the
    /// modes for the rest of the step.)
    fn margin(&self, mode: Mode, c: f64, s: &SVector<f64, N>, x: f64, x_dot: f64) -> f64 {
        match mode {
            Mode::Contact => self.contact_force(c, s, x, x_dot),
            Mode::Air => {
                let (spring, force) = self.air_branches(c, s, x, x_dot);
                spring.max(force)
            }
        }
    }

    /// The contact margin: the tyre's compressive force from the static load, static load −
    /// `tire_force` (spring and damper) [N].
    fn contact_force(&self, c: f64, s: &SVector<f64, N>, x: f64, x_dot: f64) -> f64 {
        self.static_load - self.model.outputs(c, s, x, x_dot).tire_force
    }

    /// The two branches of the air margin, whose max it is ([`Self::margin`]): the spring's,
    /// k3·(y − x) − static load = −k3·δ, and the whole force's, −(k3·δ + c2·δ̇) (the negated
    /// [`Self::contact_force`]). One home for both, so that the margin and its rate
    /// ([`Self::margin_rate`]) pick the same active branch.
    fn air_branches(&self, c: f64, s: &SVector<f64, N>, x: f64, x_dot: f64) -> (f64, f64) {
        (
            self.model.tire_spring_force(s, x) - self.static_load,
            -self.contact_force(c, s, x, x_dot),
        )
    }

    /// The margin of the contact mode `airborne` (see `margin`) at physical state `s`,
    /// the road at `x` moving at `x_dot`: positive while the mode holds. An FMU's event
    /// indicator.
    pub fn contact_margin(
        &self,
        airborne: bool,
        c: f64,
        s: &SVector<f64, N>,
        x: f64,
        x_dot: f64,
    ) -> f64 {
        self.margin(Mode::of(airborne), c, s, x, x_dot)
    }

    /// A road jump from `x_left` to `x` now: in contact it acts through the tyre damping (the
    /// exact impulse c2·Δx of the shifted state); in the air it changes nothing.
    pub fn jump(&self, airborne: bool, c: f64, s: &mut SVector<f64, N>, x_left: f64, x: f64) {
        if !airborne {
            let lin = self.model.linear_model(c);
            *s = lin.physical_state(&lin.shifted_state(s, x_left), x);
        }
    }

    /// The outputs of physical state `s` (the airborne wheel's `tire_force` is the static load:
    /// no compression).
    pub fn outputs(
        &self,
        airborne: bool,
        c: f64,
        s: &SVector<f64, N>,
        x: f64,
        x_dot: f64,
    ) -> Outputs {
        let mut o = self.model.outputs(c, s, x, x_dot);
        if airborne {
            o.tire_force = self.static_load;
        }
        o
    }

    /// The physical state's time derivative ṡ in the current mode: A·s + b·x + e·ẋ on the
    /// road, the airborne model's A·s − b·W (W the static load) in the air.
    pub fn derivative(
        &self,
        airborne: bool,
        c: f64,
        s: &SVector<f64, N>,
        x: f64,
        x_dot: f64,
    ) -> SVector<f64, N> {
        if airborne {
            let lin = self.model.airborne_model(c);
            lin.a * s - lin.b * self.static_load
        } else {
            let lin = self.model.linear_model(c);
            lin.a * s + lin.b * x + lin.e * x_dot
        }
    }

    /// The rate of [`Self::margin`] at physical state `s` in `mode`, the road at `x` rising at
    /// `slope` (a piece's road is linear: ẍ = 0). Each branch of the margin is linear in
    /// (s, x, ẋ), so its rate is that branch's linear part at (ṡ, ẋ, ẍ); in the air, the rate
    /// of the branch of the max active at s.
    fn margin_rate(&self, mode: Mode, c: f64, s: &SVector<f64, N>, x: f64, slope: f64) -> f64 {
        let s_dot = self.derivative(mode == Mode::Air, c, s, x, slope);
        let force_rate = || -self.model.outputs(c, &s_dot, slope, 0.0).tire_force;
        match mode {
            Mode::Contact => force_rate(),
            Mode::Air => {
                // The rate of the branch of the max that is active at s (ẋ = slope there).
                let (spring, force) = self.air_branches(c, s, x, slope);
                if spring >= force {
                    self.model.tire_spring_force(&s_dot, slope)
                } else {
                    -force_rate()
                }
            }
        }
    }

    /// The switch instant in a piece of length `h` from physical state `s` in `mode` (road
    /// linear from `xa` to `xb`; `x_dot_at(τ)`: the road velocity τ into the piece), where the
    /// margin is `m_a` at the start (taken as 0 if negative) and `m_b` < 0 at the end: the
    /// upper end `hi` of a bracket [lo, hi] ∋ switch with hi − lo < [`Self::SWITCH_WIDTH`]·h,
    /// the margin ≥ 0 at lo and < 0 at hi.
    ///
    /// Regula falsi with the Illinois modification (Dowell & Jarratt 1971, BIT 11:168–174):
    /// the margin is smooth over the piece, so the bracket shrinks superlinearly, in fewer exact
    /// sub-steps than bisection's 40. Safeguarded: when two secant steps have not halved the
    /// bracket, the next step bisects, so every three steps at least halve it and the search
    /// ends within [`Self::SWITCH_ITERATIONS`] = 3 × 40 steps whatever the margin does. A search
    /// that has not closed its bracket by then (impossible for finite margins; NaN margins
    /// count as negative) is an error, never a silently wrong instant.
    #[allow(clippy::too_many_arguments)]
    fn locate_switch(
        &mut self,
        mode: Mode,
        c: f64,
        s: &SVector<f64, N>,
        h: f64,
        (xa, xb): (f64, f64),
        (m_a, m_b): (f64, f64),
        mut x_dot_at: impl FnMut(f64) -> f64,
    ) -> Result<f64, SolverError> {
        let width = Self::SWITCH_WIDTH * h;
        bracket_switch(h, (m_a, m_b), width, Self::SWITCH_ITERATIONS, |mid| {
            let xm = xa + (xb - xa) * mid / h;
            let sm = self.advance(mode, c, s, mid, (xa, xm), false)?;
            Ok(self.margin(mode, c, &sm, xm, x_dot_at(mid)))
        })
    }

    /// Advances the physical state `s` from `a` to `b` along `road` (linear between the ends
    /// of each piece; no breakpoint inside) at damper `c`, switching `airborne` where the tyre
    /// would pull or the wheel lands. `full`: the piece is a whole step of that nominal length,
    /// its discretisation cached. On error `s` and `airborne` may have moved: the caller
    /// restores them.
    #[allow(clippy::too_many_arguments)]
    pub fn advance_piece(
        &mut self,
        road: &dyn Road,
        airborne: &mut bool,
        c: f64,
        s: &mut SVector<f64, N>,
        a: f64,
        b: f64,
        full: Option<f64>,
    ) -> Result<(), SolverError> {
        self.advance_piece_reading(&mut Reads::new(road), airborne, c, s, a, b, full)
    }

    /// [`Self::advance_piece`] reading the road through `road` (shared with the caller's
    /// reads at the same instants).
    #[allow(clippy::too_many_arguments)]
    fn advance_piece_reading(
        &mut self,
        road: &mut Reads<'_>,
        airborne: &mut bool,
        c: f64,
        s: &mut SVector<f64, N>,
        mut a: f64,
        b: f64,
        full: Option<f64>,
    ) -> Result<(), SolverError> {
        let mut mode = Mode::of(*airborne);
        let mut guard = 0;
        while a < b {
            guard += 1;
            let (xa, xb) = (road.x(a), road.x_left(b));
            crate::solver::check_road(xa, road.x_dot(a))?;
            crate::solver::check_road(xb, road.x_dot_left(b))?;
            // An unsplit step has exactly the grid's length: one exponential per run.
            let first = guard == 1 && full.is_some();
            let h = match full {
                Some(h) if first => h,
                _ => b - a,
            };
            let s_b = self.advance(mode, c, s, h, (xa, xb), first)?;
            // After a few switches inside one step (grazing contact) finish it in the
            // current mode rather than chatter.
            let m_b = self.margin(mode, c, &s_b, xb, road.x_dot_left(b));
            if guard >= 8 || m_b >= 0.0 {
                *s = s_b;
                break;
            }
            let m_a = self.margin(mode, c, s, xa, road.x_dot(a));
            // A mode whose margin is not positive at `a` and falling fails at `a`: switch at
            // once. (Back in contact at a lift-off instant, the tyre still pulling harder:
            // a search there has no bracket and bisected 40 times onto `a`, 64 of a class D
            // run's 693 searches. With a rising margin, e.g. the airborne wheel's tyre spring
            // still compressed by the damping that carried it at lift-off, the search stays:
            // it may find the wheel clear a moment later; landing at once instead moved the
            // paper study's slack figures by up to 6 %.)
            let hi = if m_a <= 0.0 && self.margin_rate(mode, c, s, xa, (xb - xa) / h) < 0.0 {
                0.0
            } else {
                self.locate_switch(mode, c, s, h, (xa, xb), (m_a, m_b), |t| road.x_dot(a + t))
                    .map_err(|e| match e {
                        SolverError::NoSwitch(t) => SolverError::NoSwitch(a + t),
                        e => e,
                    })?
            };
            if hi > 0.0 {
                let xs = xa + (xb - xa) * hi / h;
                *s = self.advance(mode, c, s, hi, (xa, xs), false)?;
            }
            a += hi;
            mode = match mode {
                Mode::Contact => Mode::Air,
                Mode::Air => Mode::Contact,
            };
            *airborne = mode == Mode::Air;
        }
        *airborne = mode == Mode::Air;
        Ok(())
    }
}

/// The bracketing search of [`SlackTire`]'s switch instants, on its own: `margin(τ)` over
/// [0, h] is `m_a` (taken as 0 if negative) at 0 and `m_b` < 0 at `h`; returns `hi` of a bracket
/// [lo, hi] with margin(lo) ≥ 0 > margin(hi) (NaN counts as negative) and hi − lo < `width`, or
/// [`SolverError::NoSwitch`] (with lo) if `max_iter` margin evaluations did not close it.
/// Illinois regula falsi, safeguarded: when two secant steps have not halved the bracket the
/// next one bisects, so every three evaluations at least halve it.
fn bracket_switch(
    h: f64,
    (m_a, m_b): (f64, f64),
    width: f64,
    max_iter: usize,
    mut margin: impl FnMut(f64) -> Result<f64, SolverError>,
) -> Result<f64, SolverError> {
    let (mut lo, mut hi) = (0.0, h);
    let (mut m_lo, mut m_hi) = (m_a.max(0.0), m_b);
    // n > 0: hi moved n times in a row (lo kept), n < 0: lo moved.
    let mut stale = 0i8;
    // The safeguard: the bracket's width when the current pair of secant steps began.
    let (mut w_ref, mut secants) = (h, 0u8);
    for _ in 0..max_iter {
        if hi - lo < width {
            return Ok(hi);
        }
        let bisect = secants >= 2;
        if bisect || hi - lo <= 0.5 * w_ref {
            w_ref = hi - lo;
            secants = 0;
        }
        // The secant estimate, kept half the width from either end: once it is that close
        // to the switch, the next sub-step lands beyond it and closes the bracket.
        let secant = lo + (hi - lo) * (m_lo / (m_lo - m_hi));
        let mid = if !bisect && secant > lo && secant < hi {
            secants += 1;
            secant.clamp(lo + 0.5 * width, hi - 0.5 * width)
        } else {
            0.5 * (lo + hi)
        };
        if mid <= lo || mid >= hi {
            // The bracket is at the resolution of f64.
            return Ok(hi);
        }
        let m = margin(mid)?;
        if m >= 0.0 {
            lo = mid;
            m_lo = m;
            stale = if stale < 0 { stale - 1 } else { -1 };
            if stale <= -2 {
                m_hi *= 0.5;
            }
        } else {
            hi = mid;
            m_hi = m;
            stale = if stale > 0 { stale + 1 } else { 1 };
            if stale >= 2 {
                m_lo *= 0.5;
            }
        }
    }
    if hi - lo < width {
        Ok(hi)
    } else {
        // Relative to the piece; the caller adds its start.
        Err(SolverError::NoSwitch(lo))
    }
}

/// Simulates like [`simulate`] with the tyre contact `contact`. With [`TireContact::Slack`] the
/// outputs report `tire_force` = static load while the wheel is in the air (no compression),
/// and [`Trajectory::airborne`] marks those samples.
pub fn simulate_with_contact<M: QuarterCarModel<N> + Clone, const N: usize>(
    model: &M,
    road: &dyn Road,
    opts: &RunOptions,
    mut damper: DamperControl,
    contact: TireContact,
) -> Result<Trajectory, SolverError> {
    if contact == TireContact::Bonded {
        return simulate(model, road, opts, damper, None);
    }
    let steps = opts.check_for(road)?;
    damper.check()?;
    crate::solver::check_model(model)?;
    let mut st = SlackTire::new(model.clone());
    let w = st.static_load();
    // Static equilibrium over x(0⁻) is every body at that height; the step at 0 then acts
    // through the tyre damping as an impulse, exactly as in the bonded model.
    let x0 = road.x_left(0.0);
    let nominal = model.nominal_damper();
    damper.restart();
    let mut c = damper.coefficient_at(nominal, 0.0, &Outputs::default())?;
    // The coefficient at rest only: the first step's update reads the real outputs afresh
    // (see `simulate`).
    damper.restart();
    let eq = -model
        .linear_model(c)
        .a
        .try_inverse()
        .map_or(SVector::zeros(), |ai| ai * model.linear_model(c).b * x0);
    let mut s = eq.map(|v| v + 0.0); // −0 → +0 in the CSV of a run from rest
    let mut airborne = false;
    let mut traj = Trajectory::default();
    let mut reads = Reads::new(road);
    let record = |traj: &mut Trajectory,
                  reads: &mut Reads<'_>,
                  s: &SVector<f64, N>,
                  airborne: bool,
                  c: f64,
                  t: f64| {
        let (x, x_dot) = reads.at(t);
        let mut o = model.outputs(c, s, x, x_dot);
        if airborne {
            o.tire_force = w;
        }
        traj.time.push(t);
        traj.outputs.push(o);
        traj.road.push(x);
        traj.damper.push(c);
        traj.energy.push(model.energy(s, x));
        traj.airborne.push(airborne);
    };
    traj.try_reserve(steps + 1)?;
    // A road jump on a grid node acts before that node's sample, so that the sample shows the
    // state after it, as the bonded run's does (its shifted state): the sample at a step at 0
    // showed the wheel's velocity before the impulse c2·Δx/m2 beside the road after it.
    st.jump(airborne, c, &mut s, reads.x_left(0.0), reads.x(0.0));
    record(&mut traj, &mut reads, &s, airborne, c, 0.0);
    // The grid's steps (t0 = k·dt, never accumulated), breakpoints fetched a block at a time.
    let mut grid_steps = GridSteps::new(road, opts.dt, steps);
    while let Some((t0, t1, grid)) = grid_steps.next() {
        let out = *traj.outputs.last().expect("recorded");
        c = damper.coefficient_at(nominal, t0, &out)?;
        let unsplit = grid.cuts.is_empty();
        let mut a = grid.start;
        for b in grid.cuts.iter().copied().chain(std::iter::once(grid.end)) {
            // A road jump at a cut acts through the tyre damping (shifted state); one at the
            // step's start acted before its sample.
            if a != grid.start {
                st.jump(airborne, c, &mut s, reads.x_left(a), reads.x(a));
            }
            let full = (unsplit && a == grid.start).then_some(opts.dt);
            st.advance_piece_reading(&mut reads, &mut airborne, c, &mut s, a, b, full)?;
            a = b;
        }
        st.jump(airborne, c, &mut s, reads.x_left(t1), reads.x(t1));
        record(&mut traj, &mut reads, &s, airborne, c, t1);
    }
    Ok(traj)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs [`bracket_switch`] on `f` over [0, h], counting evaluations.
    fn search(
        f: impl Fn(f64) -> f64,
        h: f64,
        max_iter: usize,
    ) -> (Result<f64, SolverError>, usize) {
        let mut n = 0;
        let r = bracket_switch(h, (f(0.0), f(h)), 1e-12 * h, max_iter, |t| {
            n += 1;
            Ok(f(t))
        });
        (r, n)
    }

    /// A smooth margin: cos τ − ½ on [0, 2], root π/3 (closed form). The bracket's upper end
    /// is within the width 2e-12 above it, in fewer evaluations than bisection's 41
    /// (measured 15, the safeguard's bisections included; unguarded Illinois took 9; bound 22
    /// ≈ 1.5×).
    #[test]
    fn a_smooth_margin_is_bracketed_superlinearly() {
        let (r, n) = search(
            |t| t.cos() - 0.5,
            2.0,
            SlackTire::<crate::ChangingStiffnessModel, 6>::SWITCH_ITERATIONS,
        );
        let hi = r.unwrap();
        let root = std::f64::consts::FRAC_PI_3;
        assert!(hi >= root && hi - root < 2e-12, "{hi} vs {root}");
        assert!(n <= 22, "{n} evaluations");
    }

    /// Margins on which plain Illinois stalls (one end creeping: a flat high-order root, a
    /// margin with a jump) or on which the secant is useless (NaN beyond the root, m_a = 0 after
    /// a switch) still close the bracket within 3 × 40 evaluations, around the true root
    /// (closed form; within the width). Measured 117, 96, 40 and 11 evaluations. Before the
    /// safeguard (60 evaluations at most, then silence) the flat root's search returned 1.0
    /// with its bracket 0.70 wide and the jump's 0.709 with it 0.10 wide.
    #[test]
    fn hard_margins_close_the_bracket_within_the_guarantee() {
        let cases: [(&dyn Fn(f64) -> f64, f64); 4] = [
            (
                &|t: f64| (0.3 - t).powi(9) * 1e6 + if t < 0.3 { 1e-300 } else { 0.0 },
                0.3,
            ),
            (&|t: f64| if t < 0.7 { 1.0 } else { -1e-9 }, 0.7),
            (&|t: f64| if t < 0.25 { 0.25 - t } else { f64::NAN }, 0.25),
            (&|t: f64| if t == 0.0 { 0.0 } else { (0.6 - t) * t }, 0.6),
        ];
        for (k, (f, root)) in cases.iter().enumerate() {
            let (r, n) = search(f, 1.0, 120);
            let hi = r.unwrap_or_else(|e| panic!("case {k}: {e}"));
            assert!(hi >= *root && hi - root < 1e-12, "case {k}: {hi} vs {root}");
            assert!(n <= 120, "case {k}: {n}");
        }
    }

    /// The check after the loop: a search whose last allowed evaluation closes the bracket
    /// returns that bracket's end (the same as an unlimited search), one evaluation fewer is
    /// an error. cos τ − ½ on [0, 2] needs 15 evaluations here (see above).
    #[test]
    fn the_last_allowed_evaluation_may_close_the_bracket() {
        let f = |t: f64| t.cos() - 0.5;
        let (unlimited, n) = search(f, 2.0, 120);
        let hi = unlimited.unwrap();
        let (exact, m) = search(f, 2.0, n);
        assert_eq!((exact.unwrap(), m), (hi, n));
        let (short, _) = search(f, 2.0, n - 1);
        assert!(matches!(short, Err(SolverError::NoSwitch(_))), "{short:?}");
    }

    /// `margin_rate` is the rate of `margin` along the piece's motion (ṡ from the mode's
    /// dynamics, the road rising at `slope`): each branch of the margin is linear in (s, x, ẋ),
    /// so a central difference of the margin along s + τ·ṡ, x + τ·slope is exact up to
    /// rounding away from the air margin's kink. Checked on random states in both modes, with
    /// the air margin's spring branch and its force branch each active in some of them.
    /// Measured relative difference ≤ 1.02e-8 (the difference's rounding at τ = 1e-7 s), bound
    /// 1.5e-8; the other branch's rate is off by c2·(ÿ − ẍ), ~1e-2 relative here.
    #[test]
    fn the_margin_rate_is_the_rate_of_the_active_branch() {
        let tire = SlackTire::<crate::ChangingStiffnessModel, 6>::new(Default::default());
        let c = 1500.0;
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = |a: f64, b: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            a + (b - a) * (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut spring_active, mut force_active) = (0, 0);
        for _ in 0..400 {
            let s = SVector::<f64, 6>::from_fn(|i, _| {
                if i % 2 == 0 {
                    uniform(-0.05, 0.05)
                } else {
                    uniform(-1.0, 1.0)
                }
            });
            let (x, slope) = (uniform(-0.05, 0.05), uniform(-2.0, 2.0));
            for mode in [Mode::Contact, Mode::Air] {
                let s_dot = tire.derivative(mode == Mode::Air, c, &s, x, slope);
                let at =
                    |tau: f64| tire.margin(mode, c, &(s + s_dot * tau), x + slope * tau, slope);
                let tau = 1e-7;
                let fd = (at(tau) - at(-tau)) / (2.0 * tau);
                let rate = tire.margin_rate(mode, c, &s, x, slope);
                if mode == Mode::Air {
                    let (spring, force) = tire.air_branches(c, &s, x, slope);
                    // Near the kink the difference straddles both branches: skip. (The
                    // branches differ by c2·δ̇, which moves by ~1e-2 N over ±τ here.)
                    if (spring - force).abs() < 1.0 {
                        continue;
                    }
                    if spring > force {
                        spring_active += 1;
                    } else {
                        force_active += 1;
                    }
                }
                let scale = rate.abs().max(1.0);
                assert!(
                    (rate - fd).abs() <= 1.5e-8 * scale,
                    "{mode:?}: rate {rate} against the margin's difference {fd}"
                );
            }
        }
        assert!(
            spring_active > 50 && force_active > 50,
            "{spring_active} / {force_active}"
        );
    }

    /// A search stopped before its bracket closes is an error naming where it got to, never
    /// a silent instant.
    #[test]
    fn an_unclosed_bracket_is_an_error() {
        let (r, n) = search(|t| 0.5 - t * t, 1.0, 5);
        assert_eq!(n, 5);
        assert!(
            matches!(r, Err(SolverError::NoSwitch(lo)) if lo > 0.0 && lo < 0.5f64.sqrt()),
            "{r:?}"
        );
    }
}
