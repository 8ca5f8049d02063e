//! A linear quarter car behind an FMU, written once for every core car: [`LinearCar`] is a
//! [`Model`] over any core [`QuarterCarModel`] and its exact [`QuarterCarSolver`]; what differs
//! from car to car is a small [`CarSpec`] (the variable table, where the road, the damper, the
//! outputs and the Model-Exchange local sit in it, and how the parameters make the core
//! model). The passive car is a [`LinearCar`] as it stands; the changing-stiffness car keeps
//! one inside for its linear path and its continuous states.
//!
//! Every car has the tyre contact parameter (`tire_contact`, [`CarSpec::VR_TIRE_CONTACT`]):
//! bonded (the linear tyre, which pulls) or slack (the core's [`SlackTire`]: the wheel leaves
//! the road instead of pulling), written once here for every car.
//!
//! **The slack tyre in Model Exchange.** The contact switches are state events of one event
//! indicator, the local `tire_margin` ([`LinearCar::event_indicator`]): on the road the tyre's
//! compressive force (it crosses zero at lift-off), in the air how far the tyre is from
//! pushing again, compressed and with a positive spring and damper force (it crosses zero
//! downwards at landing) — the core's margins ([`SlackTire::contact_margin`]), with which it
//! locates its own switches. `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates` switch the
//! mode ([`LinearCar::update_contact`]) and the derivatives switch with it. The continuous
//! states are the core's shifted state q = s − e·x on the road (the tyre damping's c·ẋ is
//! folded into it, so no ẋ is needed) and the physical state s in the air, where the tyre
//! acts on nothing: the wheel's last state `y_dot_shifted` is then ẏ itself, and each switch
//! reports `valuesOfContinuousStatesChanged`. With the bonded tyre the indicator is the static
//! load, constant: it never crosses zero.

use crate::model::{boxed, core_error, HeldStep, Model};
use crate::variables::ModelInfo;
use nalgebra::{DMatrix, SVector};
use std::fmt::Debug;
use std::marker::PhantomData;
use suspension::lift_off::{SlackTire, TireContact};
use suspension::models::QuarterCarModel;
use suspension::road::Road;
use suspension::solver::SolverSnapshot;
use suspension::{QuarterCarSolver, SolverKind};

/// What one car's FMU adds to [`LinearCar`]: its table and how its values make the core model.
pub trait CarSpec<const N: usize>: Send + 'static {
    /// The core's model.
    type Core: QuarterCarModel<N> + Copy + PartialEq + Debug + Send + 'static;
    /// The static description (value reference = index into its variables).
    const INFO: &'static ModelInfo;
    /// Value reference of the road input `x`.
    const VR_X: u32;
    /// Value reference of the damper input, if the damper is an input (`c1`): it is then a
    /// column of the Jacobian and part of the saved state. `None`: the damper is the core
    /// model's parameter (`c4`).
    const VR_DAMPER: Option<u32>;
    /// Value reference of the first output; [`CarSpec::OUTPUTS`] follow.
    const VR_FIRST_OUTPUT: u32;
    /// For each output in value-reference order, its index in the core's
    /// [`suspension::Outputs::values`].
    const OUTPUTS: &'static [usize];
    /// Value reference of the Model-Exchange local `y_dot_shifted` (the last state); the N
    /// derivatives follow in state order.
    const VR_Y_DOT_SHIFTED: u32;
    /// Value reference of the parameter `tire_contact` (0 bonded, 1 slack).
    const VR_TIRE_CONTACT: u32;
    /// Value reference of the local `tire_margin`: the event indicator
    /// ([`LinearCar::event_indicator`]).
    const VR_TIRE_MARGIN: u32;
    /// The car's name in messages ("quarter-car").
    const NAME: &'static str;
    /// The core model the parameter and input `values` give, validated by the core.
    fn core(values: &[f64]) -> Result<Self::Core, String>;
}

/// The core's solver of a [`CarSpec`].
pub type Solver<S, const N: usize> = QuarterCarSolver<<S as CarSpec<N>>::Core, N>;

/// The slack tyre of a configured car: the core's stepper and whether the wheel is in the air.
#[derive(Debug, Clone)]
struct Slack<M, const N: usize> {
    tire: SlackTire<M, N>,
    airborne: bool,
}

/// The road over one communication step of length `h`: linear from `x0` to `x1` (the FMU's
/// first-order hold), moving at the input derivative `x_dot` (what the outputs and the
/// contact test see, as the core's slack run sees its road's ẋ).
pub struct StepRoad {
    /// The step's start time.
    pub t0: f64,
    /// The road at the start.
    pub x0: f64,
    /// The road at the end.
    pub x1: f64,
    /// The road's derivative over the step.
    pub x_dot: f64,
    /// The step.
    pub h: f64,
}

impl Road for StepRoad {
    fn x(&self, t: f64) -> f64 {
        let tau = t - self.t0;
        if tau >= self.h {
            self.x1
        } else if tau <= 0.0 {
            self.x0
        } else {
            self.x0 + (self.x1 - self.x0) * (tau / self.h)
        }
    }

    fn x_dot(&self, _t: f64) -> f64 {
        self.x_dot
    }

    fn describe(&self) -> String {
        "one communication step".into()
    }
}

/// The refusal of what the slack tyre cannot do.
pub const SLACK_HAS_NO_JACOBIAN: &str = "tire_contact = 1 (slack tyre) has no directional \
     derivatives: its Jacobian changes at the contact switches (use tire_contact = 0)";

/// A linear car: the core's exact solver once configured, and the slack tyre if
/// `tire_contact` = 1.
pub struct LinearCar<S: CarSpec<N>, const N: usize> {
    solver: Option<Solver<S, N>>,
    slack: Option<Slack<S::Core, N>>,
    spec: PhantomData<S>,
}

impl<S: CarSpec<N>, const N: usize> Default for LinearCar<S, N> {
    fn default() -> Self {
        Self {
            solver: None,
            slack: None,
            spec: PhantomData,
        }
    }
}

impl<S: CarSpec<N>, const N: usize> Debug for LinearCar<S, N> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LinearCar")
            .field("model", &self.solver.as_ref().map(|s| s.model()))
            .finish()
    }
}

/// q̇ = A·q + b̃·x, the core's shifted linear model of `model` at damper `damper`.
pub fn q_dot<M: QuarterCarModel<N>, const N: usize>(
    model: &M,
    damper: f64,
    q: &SVector<f64, N>,
    x: f64,
) -> SVector<f64, N> {
    let lin = model.linear_model(damper);
    lin.a * q + lin.shifted_input() * x
}

/// The error of a model used before it is configured.
#[cold]
#[inline(never)]
fn not_configured() -> String {
    "model not configured".into()
}

/// A core error as the FMU layer's message (out of the step's hot path).
#[cold]
#[inline(never)]
pub fn message(e: suspension::solver::SolverError) -> String {
    e.to_string()
}

impl<S: CarSpec<N>, const N: usize> LinearCar<S, N> {
    /// The solver, if configured.
    pub fn get(&self) -> Option<&Solver<S, N>> {
        self.solver.as_ref()
    }

    /// The solver, or an error when not configured.
    pub fn solver(&self) -> Result<&Solver<S, N>, String> {
        self.solver
            .as_ref()
            .ok_or_else(|| "model not configured".into())
    }

    /// The solver, mutably, or an error when not configured.
    #[inline]
    pub fn solver_mut(&mut self) -> Result<&mut Solver<S, N>, String> {
        self.solver.as_mut().ok_or_else(not_configured)
    }

    /// Drops the solver (not configured).
    pub fn clear(&mut self) {
        self.solver = None;
        self.slack = None;
    }

    /// The tyre contact of `values` (the parameter `tire_contact`).
    pub fn contact_from(values: &[f64]) -> Result<TireContact, String> {
        let v = values[S::VR_TIRE_CONTACT as usize];
        TireContact::from_code(v).ok_or_else(|| format!("tire_contact = {v} is neither 0 nor 1"))
    }

    /// The tyre contact it runs with.
    pub fn contact(&self) -> TireContact {
        if self.slack.is_some() {
            TireContact::Slack
        } else {
            TireContact::Bonded
        }
    }

    /// Whether the slack tyre's wheel is in the air (never with the bonded tyre).
    pub fn airborne(&self) -> bool {
        self.slack.as_ref().is_some_and(|s| s.airborne)
    }

    /// [`Self::build`] with tyre contact `contact`; a slack tyre starts in contact (its stepper
    /// and cached exponentials kept when the model is the same).
    pub fn build_with(
        &mut self,
        core: S::Core,
        contact: TireContact,
    ) -> Result<&mut Solver<S, N>, String> {
        self.build(core)?;
        self.set_contact(contact);
        self.solver_mut()
    }

    /// Sets the tyre contact for the configured model (the slack tyre's wheel on the road).
    fn set_contact(&mut self, contact: TireContact) {
        let Some(model) = self.solver.as_ref().map(|s| *s.model()) else {
            self.slack = None;
            return;
        };
        self.slack = match contact {
            TireContact::Bonded => None,
            TireContact::Slack => match self.slack.take() {
                Some(s) if *s.tire.model() == model => Some(Slack {
                    airborne: false,
                    ..s
                }),
                _ => Some(Slack {
                    tire: SlackTire::new(model),
                    airborne: false,
                }),
            },
        };
    }

    /// A slack-tyre step of `h`, the road going linearly to `x_end` at `x_dot`: the core's
    /// stepper on the physical state, which then goes back into the solver. Atomic.
    #[inline(never)]
    fn step_slack(&mut self, h: f64, x_end: f64, x_dot: f64) -> Result<(), String> {
        let (Some(solver), Some(slack)) = (self.solver.as_mut(), self.slack.as_mut()) else {
            return Err(not_configured());
        };
        suspension::solver::check_step(h).map_err(|e| e.to_string())?;
        suspension::solver::check_road(x_end, x_dot).map_err(|e| e.to_string())?;
        let mut snap = solver.snapshot();
        let road = StepRoad {
            t0: 0.0,
            x0: snap.x,
            x1: x_end,
            x_dot,
            h,
        };
        let mut s = solver.state();
        let mut airborne = slack.airborne;
        slack
            .tire
            .advance_piece(&road, &mut airborne, snap.damper, &mut s, 0.0, h, Some(h))
            .map_err(|e| e.to_string())?;
        let lin = solver.model().linear_model(snap.damper);
        snap.q = lin.shifted_state(&s, x_end);
        snap.x = x_end;
        snap.x_dot = x_dot;
        snap.time += h;
        suspension::solver::check_state(&snap.q, snap.time).map_err(|e| e.to_string())?;
        solver.restore(&snap).map_err(|e| e.to_string())?;
        slack.airborne = airborne;
        Ok(())
    }

    /// [`Self::step_slack`] with the road held where it is.
    #[cold]
    #[inline(never)]
    fn held_slack(&mut self, h: f64) -> HeldStep {
        let x = self.solver().map_err(boxed)?.road();
        self.step_slack(h, x, 0.0).map_err(boxed)
    }

    /// The value of output, local or derivative `vr` with the slack tyre (the current
    /// mode's; the states and derivatives those of Model Exchange, see the module's docs).
    fn slack_output(&self, s: &Solver<S, N>, slack: &Slack<S::Core, N>, vr: u32) -> f64 {
        let snap = s.snapshot();
        match vr.checked_sub(S::VR_FIRST_OUTPUT) {
            Some(i) if (i as usize) < S::OUTPUTS.len() => slack
                .tire
                .outputs(slack.airborne, snap.damper, &s.state(), snap.x, snap.x_dot)
                .values()[S::OUTPUTS[i as usize]],
            _ if vr == S::VR_TIRE_MARGIN => Self::margin(s, slack),
            _ if vr == S::VR_Y_DOT_SHIFTED => Self::me_states(s, slack)[N - 1],
            _ => match vr.checked_sub(S::VR_Y_DOT_SHIFTED + 1) {
                Some(i) if (i as usize) < N => Self::me_derivatives(s, slack)[i as usize],
                _ => self.linear_output(vr),
            },
        }
    }

    /// Model Exchange's states with the slack tyre: the shifted state q on the road, the
    /// physical state s in the air (see the module's docs).
    fn me_states(s: &Solver<S, N>, slack: &Slack<S::Core, N>) -> SVector<f64, N> {
        if slack.airborne {
            s.state()
        } else {
            s.snapshot().q
        }
    }

    /// Their time derivatives in the current mode: on the road the bonded model's
    /// q̇ = A·q + b̃·x, in the air the airborne model's ṡ (no road term).
    fn me_derivatives(s: &Solver<S, N>, slack: &Slack<S::Core, N>) -> SVector<f64, N> {
        let snap = s.snapshot();
        if slack.airborne {
            slack
                .tire
                .derivative(true, snap.damper, &s.state(), snap.x, snap.x_dot)
        } else {
            q_dot(s.model(), snap.damper, &snap.q, snap.x)
        }
    }

    /// The slack tyre's margin in the current mode, > 0 while the mode holds: the core's
    /// switching criterion ([`SlackTire::contact_margin`]): on the road the tyre's compressive
    /// force, static load − `tire_force`; in the air how far the tyre is from pushing again
    /// (compressed and its spring and damper force positive).
    fn margin(s: &Solver<S, N>, slack: &Slack<S::Core, N>) -> f64 {
        let snap = s.snapshot();
        slack
            .tire
            .contact_margin(slack.airborne, snap.damper, &s.state(), snap.x, snap.x_dot)
    }

    /// The event indicator now (the local `tire_margin`): with the slack tyre its
    /// margin in the current mode; with the bonded tyre the static load,
    /// constant (it never crosses zero); NaN when not configured.
    pub fn event_indicator(&self) -> f64 {
        match (&self.solver, &self.slack) {
            (Some(s), Some(slack)) => Self::margin(s, slack),
            (Some(s), None) => s.model().static_tire_load(),
            _ => f64::NAN,
        }
    }

    /// The event update of Model Exchange (`fmi2NewDiscreteStates`): switches the slack
    /// tyre's contact where the indicator has crossed zero — on the road to the air when the
    /// compressive force is negative; in the air back onto the road when the tyre is
    /// compressed again and its force would push (the core's clipped Kelvin–Voigt contact,
    /// `SlackTire::contact_margin`: at a lift-off the air margin is ≥ 0, so the wheel does not
    /// re-land at once). Returns whether the continuous states changed (their form switches
    /// with the mode, the physical state does not). Nothing happens with the bonded tyre.
    pub fn update_contact(&mut self) -> Result<bool, String> {
        let (Some(s), Some(slack)) = (self.solver.as_ref(), self.slack.as_ref()) else {
            return Ok(false);
        };
        let switch = Self::margin(s, slack) < 0.0;
        if switch {
            if let Some(slack) = self.slack.as_mut() {
                slack.airborne = !slack.airborne;
            }
        }
        Ok(switch)
    }

    /// The solver for `core`, keeping the current one (and its cached discretisations) when
    /// only the damper differs: fmi2SetFMUstate reconfigures on every call, and a fresh solver
    /// would redo the matrix exponential. The damper is left as it was (set it).
    pub fn build(&mut self, core: S::Core) -> Result<&mut Solver<S, N>, String> {
        let same = self
            .solver
            .as_ref()
            .is_some_and(|s| s.model().with_damper(core.nominal_damper()) == core);
        if !same {
            let solver =
                QuarterCarSolver::new(core, SolverKind::Exact).map_err(|e| e.to_string())?;
            self.solver = Some(solver);
        }
        Ok(self.solver.as_mut().expect("just set"))
    }

    /// Builds for `core` and puts the car at rest over a road at `x0`, damper at its nominal
    /// value.
    pub fn settle(&mut self, core: S::Core, x0: f64) -> Result<&mut Solver<S, N>, String> {
        let s = self.build(core)?;
        s.reset();
        s.set_damper(core.nominal_damper())
            .map_err(|e| e.to_string())?;
        s.settle_on(x0).map_err(|e| e.to_string())?;
        Ok(s)
    }

    /// The saved numbers of the solver (without a damper input: q, x, ẋ, t; with: q, x, ẋ,
    /// damper, t), then with the slack tyre its contact (0 on the road, 1 in the air).
    fn save_into(&self, v: &mut Vec<f64>) {
        if let Some(s) = &self.solver {
            let snap = s.snapshot();
            v.extend(snap.q.iter());
            v.extend([snap.x, snap.x_dot]);
            if S::VR_DAMPER.is_some() {
                v.push(snap.damper);
            }
            v.push(snap.time);
            if let Some(slack) = &self.slack {
                v.push(f64::from(u8::from(slack.airborne)));
            }
        }
    }

    /// How many numbers of the solver's `save_into` writes when configured (one more
    /// with the slack tyre).
    pub const SAVED: usize = N + if S::VR_DAMPER.is_some() { 4 } else { 3 };

    /// Restores what `save_into` wrote (exactly [`Self::SAVED`] numbers, and the
    /// contact with the slack tyre) for the model and tyre contact the parameters in `values`
    /// give; refused if not finite or if its inputs are not those of `values`, bit for bit.
    pub fn load_saved(&mut self, values: &[f64], data: &[f64]) -> Result<(), String> {
        let contact = Self::contact_from(values)?;
        let n = Self::SAVED + usize::from(contact == TireContact::Slack);
        if data.len() != n {
            return Err(format!(
                "{} state has {} numbers, got {}",
                S::NAME,
                n,
                data.len()
            ));
        }
        let (data, airborne) = match contact {
            TireContact::Bonded => (data, false),
            TireContact::Slack => match data[Self::SAVED] {
                v if v == 0.0 || v == 1.0 => (&data[..Self::SAVED], v == 1.0),
                v => return Err(format!("{} tyre contact {v} is neither 0 nor 1", S::NAME)),
            },
        };
        if !data.iter().all(|v| v.is_finite()) {
            return Err(format!("{} state is not finite", S::NAME));
        }
        let core = S::core(values)?;
        let damper = match S::VR_DAMPER {
            Some(_) => data[N + 2],
            // The damper is a parameter (its one home).
            None => core.nominal_damper(),
        };
        let snap = SolverSnapshot {
            q: SVector::<f64, N>::from_column_slice(&data[..N]),
            x: data[N],
            x_dot: data[N + 1],
            damper,
            time: data[Self::SAVED - 1],
        };
        if snap.x.to_bits() != values[S::VR_X as usize].to_bits()
            || damper.to_bits() != core.nominal_damper().to_bits()
        {
            return Err(format!(
                "{} state disagrees with the inputs ({})",
                S::NAME,
                if S::VR_DAMPER.is_some() { "x, c1" } else { "x" }
            ));
        }
        self.build_with(core, contact)?
            .restore(&snap)
            .map_err(|e| e.to_string())?;
        if let Some(slack) = self.slack.as_mut() {
            slack.airborne = airborne;
        }
        Ok(())
    }

    /// The value of output, state local or derivative `vr` from the linear model.
    pub fn linear_output(&self, vr: u32) -> f64 {
        let Some(s) = self.solver.as_ref() else {
            return f64::NAN;
        };
        match vr.checked_sub(S::VR_FIRST_OUTPUT) {
            Some(i) if (i as usize) < S::OUTPUTS.len() => {
                s.outputs().values()[S::OUTPUTS[i as usize]]
            }
            _ if vr == S::VR_Y_DOT_SHIFTED => s.snapshot().q[N - 1],
            // The bonded tyre's indicator: the static load, constant.
            _ if vr == S::VR_TIRE_MARGIN => s.model().static_tire_load(),
            _ => match vr.checked_sub(S::VR_Y_DOT_SHIFTED + 1) {
                Some(i) if (i as usize) < N => {
                    let snap = s.snapshot();
                    q_dot(s.model(), snap.damper, &snap.q, snap.x)[i as usize]
                }
                _ => f64::NAN,
            },
        }
    }

    /// The Jacobian of the linear model now (see [`Model::jacobian`]): columns the N states,
    /// x, then the damper input if there is one.
    pub fn linear_jacobian(&self) -> DMatrix<f64> {
        let n_vars = S::INFO.variables.len();
        let damper_col = S::VR_DAMPER.map(|_| N + 1);
        let mut j = DMatrix::<f64>::zeros(n_vars, N + 1 + usize::from(damper_col.is_some()));
        let Some(s) = self.solver.as_ref() else {
            return j.add_scalar(f64::NAN);
        };
        let (model, snap) = (s.model(), s.snapshot());
        let (c, x) = (snap.damper, snap.x);
        let lin = model.linear_model(c);
        let b_tilde = lin.shifted_input();
        let first_der = (S::VR_Y_DOT_SHIFTED + 1) as usize;
        for r in 0..N {
            for k in 0..N {
                j[(first_der + r, k)] = lin.a[(r, k)];
            }
            j[(first_der + r, N)] = b_tilde[r];
        }
        j[(S::VR_Y_DOT_SHIFTED as usize, N - 1)] = 1.0;
        // Outputs: the core's output map is linear in the physical state s = q + e·x and in
        // x, ẋ; its columns are its values on unit vectors (exact: each is one coefficient).
        let first_out = S::VR_FIRST_OUTPUT as usize;
        let zero = SVector::<f64, N>::zeros();
        let out = |c: f64, s: &SVector<f64, N>, x: f64, x_dot: f64| {
            model.outputs(c, s, x, x_dot).values()
        };
        let at_x = out(c, &zero, 1.0, 0.0);
        let mut d_dx: Vec<f64> = S::OUTPUTS.iter().map(|&i| at_x[i]).collect();
        for k in 0..N {
            let col = out(
                c,
                &SVector::<f64, N>::from_fn(|i, _| f64::from(i == k)),
                0.0,
                0.0,
            );
            for (o, &ci) in S::OUTPUTS.iter().enumerate() {
                j[(first_out + o, k)] = col[ci];
                // s = q + e·x: x moves the physical state by e at fixed q.
                d_dx[o] += col[ci] * lin.e[k];
            }
        }
        for (o, d) in d_dx.iter().enumerate() {
            j[(first_out + o, N)] = *d;
        }
        if let Some(col) = damper_col {
            // The core's model is affine in the damper, so ∂/∂c is the difference of its
            // values at 1 and 0.
            let (lin1, lin0) = (model.linear_model(1.0), model.linear_model(0.0));
            let dq_dc =
                (lin1.a - lin0.a) * snap.q + (lin1.shifted_input() - lin0.shifted_input()) * x;
            for r in 0..N {
                j[(first_der + r, col)] = dq_dc[r];
            }
            let phys = lin.physical_state(&snap.q, x);
            let (o1, o0) = (
                out(1.0, &phys, x, snap.x_dot),
                out(0.0, &phys, x, snap.x_dot),
            );
            for (o, &ci) in S::OUTPUTS.iter().enumerate() {
                j[(first_out + o, col)] = o1[ci] - o0[ci];
            }
        }
        j
    }
}

impl<S: CarSpec<N>, const N: usize> Model for LinearCar<S, N> {
    /// The core model (a failed reconfiguration may have replaced the solver), the solver's
    /// snapshot and the tyre contact (`None`: bonded; `Some(airborne)`: slack).
    type Snapshot = (S::Core, SolverSnapshot<N>, Option<bool>);
    const INFO: &'static ModelInfo = S::INFO;

    fn configure(&mut self, values: &[f64]) -> Result<(), String> {
        let core = S::core(values)?;
        let contact = Self::contact_from(values)?;
        self.settle(core, values[S::VR_X as usize])?;
        self.set_contact(contact);
        Ok(())
    }

    fn set_input(&mut self, vr: u32, value: f64, derivative: f64) -> Result<(), String> {
        let airborne = self.airborne();
        let solver = self.solver_mut()?;
        if vr == S::VR_X && airborne {
            // In the air a road jump does not reach the wheel.
            let s = solver.state();
            solver
                .set_road(value, derivative)
                .map_err(|e| e.to_string())?;
            solver.set_state(&s);
            Ok(())
        } else if vr == S::VR_X {
            solver
                .set_road(value, derivative)
                .map_err(|e| e.to_string())
        } else if Some(vr) == S::VR_DAMPER {
            solver.set_damper(value).map_err(|e| e.to_string())
        } else {
            Err(format!("value reference {vr} is not an input"))
        }
    }

    fn output(&self, vr: u32) -> f64 {
        match (&self.solver, &self.slack) {
            (Some(s), Some(slack)) => self.slack_output(s, slack, vr),
            _ => self.linear_output(vr),
        }
    }

    // The linear step is the hot path of fmi2DoStep: one function with the glue.
    #[inline(always)]
    fn step(&mut self, h: f64, end: &[f64], derivatives: &[f64]) -> Result<(), String> {
        // The core refuses a step whose state would not be finite (or would leave its bound)
        // and leaves the solver unchanged.
        let i = S::VR_X as usize;
        if self.slack.is_some() {
            return self.step_slack(h, end[i], derivatives[i]);
        }
        self.solver_mut()?
            .advance(h, end[i], derivatives[i])
            .map_err(message)
    }

    #[inline(always)]
    fn held_step(&mut self, h: f64) -> HeldStep {
        if self.slack.is_some() {
            return self.held_slack(h);
        }
        match self.solver.as_mut() {
            // The road held where set_input or configure put it (end = its value, ẋ = 0).
            Some(s) => s.advance(h, s.road(), 0.0).map_err(core_error),
            None => Err(boxed(not_configured())),
        }
    }

    fn snapshot(&self) -> Option<Self::Snapshot> {
        let slack = self.slack.as_ref().map(|s| s.airborne);
        self.solver
            .as_ref()
            .map(|s| (*s.model(), s.snapshot(), slack))
    }

    fn restore(&mut self, snapshot: Option<&Self::Snapshot>) {
        match snapshot {
            // A model and a snapshot the car had: they always rebuild and restore.
            Some((core, snap, slack)) => {
                let contact = match slack {
                    Some(_) => TireContact::Slack,
                    None => TireContact::Bonded,
                };
                if let Ok(s) = self.build_with(*core, contact) {
                    let _ = s.restore(snap);
                }
                if let (Some(s), Some(airborne)) = (self.slack.as_mut(), slack) {
                    s.airborne = *airborne;
                }
            }
            None => self.clear(),
        }
    }

    fn save(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(Self::SAVED);
        self.save_into(&mut v);
        v
    }

    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String> {
        if data.is_empty() {
            self.clear();
            return Ok(());
        }
        self.load_saved(values, data)
    }

    fn states(&self, x: &mut [f64]) {
        match (&self.solver, &self.slack) {
            (Some(s), Some(slack)) => x.copy_from_slice(Self::me_states(s, slack).as_slice()),
            (Some(s), None) => x.copy_from_slice(s.snapshot().q.as_slice()),
            (None, _) => x.fill(0.0),
        }
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        let airborne = self.airborne();
        let s = self.solver_mut()?;
        let mut snap = s.snapshot();
        snap.q = SVector::<f64, N>::from_column_slice(x);
        if airborne {
            // In the air the states are the physical state (see the module's docs).
            snap.q = s
                .model()
                .linear_model(snap.damper)
                .shifted_state(&snap.q, snap.x);
        }
        suspension::solver::check_state(&snap.q, snap.time).map_err(|e| e.to_string())?;
        s.restore(&snap).map_err(|e| e.to_string())
    }

    fn derivatives(&self, dx: &mut [f64]) {
        match (&self.solver, &self.slack) {
            (Some(s), Some(slack)) => {
                dx.copy_from_slice(Self::me_derivatives(s, slack).as_slice());
            }
            (Some(s), None) => {
                let snap = s.snapshot();
                dx.copy_from_slice(q_dot(s.model(), snap.damper, &snap.q, snap.x).as_slice());
            }
            (None, _) => dx.fill(f64::NAN),
        }
    }

    fn event_indicators(&self, z: &mut [f64]) {
        z.fill(self.event_indicator());
    }

    fn update_discrete_states(&mut self) -> Result<bool, String> {
        self.update_contact()
    }

    fn jacobian(&self) -> DMatrix<f64> {
        self.linear_jacobian()
    }

    fn linearizable(&self) -> Result<(), String> {
        match self.slack {
            Some(_) => Err(SLACK_HAS_NO_JACOBIAN.into()),
            None => Ok(()),
        }
    }
}
