//! The changing-stiffness quarter car with a nonlinear damper law and travel stops, integrated
//! by a stiff solver with error control.
//!
//! The equations are the paper's (1)–(3) with the damper force c1·(ż1 − ẏ) replaced, when a
//! [`DamperTable`] is given, by f(ż1 − ẏ) from it and, with [`TravelStops`], the stop force
//! g(z − y) added between sprung and unsprung mass (without a table f(v) = c1·v, c1 the
//! parameters' own, as for the linear solvers: c1 has one home, changed by
//! [`NonlinearCar::with_damper`]):
//!
//! ```text
//! m1·z̈  = −k1(z − y) − k2(z − z1)                           − g(z − y)
//! m3·z̈1 =              k2(z − z1) − f(ż1 − ẏ)
//! m2·ÿ  =  k1(z − y) − k3(y − x) − c2(ẏ − ẋ) + f(ż1 − ẏ)   + g(z − y)
//! ```
//!
//! The linear part (k1, k2, the tyre) is the one [`ChangingStiffnessModel`] assembles from the
//! shock's links ([`crate::shock::ShockParams::forms`]) and the [`Tyre`], with the damper link's
//! gain set to zero; f enters with the damper link's signs and g with the main spring's (the
//! stops sit in parallel with it). `damper_force` reports f.
//!
//! # Solver
//!
//! The m3 mode is stiff (|λ| ≈ 2400 1/s: explicit RK4 is unstable above ≈ 1.16 ms), so the
//! system is integrated by an implicit method with error control from the `diffsol` crate:
//! variable-order BDF (the default, [`StiffMethod::Bdf`]) or ESDIRK34 ([`StiffMethod::Esdirk34`]),
//! Newton iterations with the analytic Jacobian and dense LU (nalgebra). As the linear solvers
//! do, it integrates the shifted state q = s − e·x (see [`crate::state_space`]), so the tyre
//! damping's c2·ẋ term is exact and a road step acts as its impulse c2·Δx on the wheel. The
//! integrator is restarted at every road breakpoint ([`Road::breakpoints`]: jumps and kinks)
//! and stops exactly on every output time t = n·dt, which also keeps its steps ≤ dt so that it
//! cannot step over a road feature while the car is at rest. Kinks of the damper table and the
//! stop engagement are left to the error control.

use crate::damper::{DamperLaw, DamperTable, TravelStops};
use crate::domain::Quantity;
use crate::models::{ChangingStiffnessModel, QuarterCarModel};
use crate::outputs::Outputs;
use crate::params::{ChangingStiffnessParams, ParamError};
use crate::road::Road;
use crate::shock::corner::{Y, Y_DOT, Z, Z1, Z1_DOT, Z_DOT};
use crate::shock::{ShockForms, Tyre, DAMPER, SPRING1, SPRING2};
use crate::simulate::{RunOptions, Trajectory};
use crate::solver::SolverError;
use crate::state_space::LinearModel;
use diffsol::error::OdeSolverError;
use diffsol::{
    DiffsolError, NalgebraLU, NalgebraMat, OdeBuilder, OdeEquations, OdeSolverMethod,
    OdeSolverStopReason, Vector,
};
use nalgebra::{SMatrix, SVector};

/// A state of the CS car, `[z, ż, z1, ż1, y, ẏ]` ([`crate::shock::corner`] order), deviations
/// from the static equilibrium of the linear car.
pub type State = [f64; 6];

/// A failure of a nonlinear run; nothing is returned in part.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NonlinearError {
    /// A parameter, the damper law, the stops or a solver setting is unusable (named).
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The output step or a road value is unusable.
    #[error(transparent)]
    Solver(#[from] SolverError),
    /// The car has no static equilibrium to start from (a damper force at zero velocity that
    /// no spring can hold).
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(String),
    /// The run needed more than [`StiffSettings::max_steps`] integrator steps.
    #[error("more than {max_steps} integrator steps, stopped at t = {time} s")]
    TooManySteps {
        /// The limit that was reached.
        max_steps: usize,
        /// Simulated time reached \[s\].
        time: f64,
    },
    /// The integrator failed (step size too small, Newton not converging, non-finite values).
    #[error("integrator failed at t = {time} s: {reason}")]
    Integrator {
        /// Simulated time of the failure \[s\].
        time: f64,
        /// The integrator's message.
        reason: String,
    },
}

/// The implicit method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StiffMethod {
    /// Variable-order (1–5) BDF/NDF with error control (diffsol's `bdf`): the fastest here.
    #[default]
    Bdf,
    /// ESDIRK34, a 4-stage L-stable singly diagonally implicit Runge–Kutta pair of order 3(4)
    /// (diffsol's `esdirk34`): a one-step method, for cross-checks.
    Esdirk34,
}

/// Error control and work bound of the stiff solver.
///
/// The local error of every state component is kept below `atol + rtol·|value|` (RMS over the
/// components). [`Self::validate`] accepts rtol in [`Self::RTOL_RANGE`] and atol in
/// [`Self::ATOL_RANGE`] (tighter than f64 can deliver fails at once with a step size too small;
/// looser gives results of no accuracy) and 1 ≤ `max_steps` ≤ [`Self::MAX_STEPS`]. At the defaults a 5 s run on a kinked road with a table damper and engaged
/// stops matches a converged RK4 reference to 1.2e-7 of each state's peak at worst (3e-8 for
/// the positions) and takes ≈ 20 ms; the error falls about tenfold per tenfold tighter `rtol`
/// (see `tests/nonlinear.rs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffSettings {
    /// Relative tolerance (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance on every state, metres and metres per second alike (default 1e-12).
    pub atol: f64,
    /// The most integrator steps a run may take before it fails with
    /// [`NonlinearError::TooManySteps`] (default 2 000 000: at 1.2–2.5 µs a step measured here,
    /// 2.5–5 s of work; a 5 s run at the defaults takes some tens of thousands, a second of a
    /// 3 Hz sine about 4,700).
    pub max_steps: usize,
    /// The method (default [`StiffMethod::Bdf`]).
    pub method: StiffMethod,
}

impl Default for StiffSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
            max_steps: 2_000_000,
            method: StiffMethod::Bdf,
        }
    }
}

impl StiffSettings {
    /// Accepted relative tolerances (inclusive): below 1e-14 BDF fails at its first step
    /// (measured: "step size is too small" at 1e-16), above 1e-3 a run has no accuracy worth
    /// the name (rtol 0.5 put a 1 s sine run's z at 4.5e-4 instead of −6.07e-3).
    pub const RTOL_RANGE: (f64, f64) = (1e-14, 1e-3);
    /// Accepted absolute tolerances [m, m/s] (inclusive): the states are centimetres, so
    /// beyond 1e-6 the error control loses them; below 1e-20 it asks for less than rounding
    /// leaves of a micrometre.
    pub const ATOL_RANGE: (f64, f64) = (1e-20, 1e-6);
    /// The largest accepted `max_steps`: [`crate::domain::MAX_STEPS`], 10⁷ (24–28 s of work
    /// measured on a loaded machine).
    pub const MAX_STEPS: usize = crate::domain::MAX_STEPS as usize;

    /// Validates the settings; the error names the field (`rtol`, `atol`, `max_steps`).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (name, value, (lo, hi)) in [
            ("rtol", self.rtol, Self::RTOL_RANGE),
            ("atol", self.atol, Self::ATOL_RANGE),
        ] {
            if !(value.is_finite() && value >= lo && value <= hi) {
                return Err(ParamError::Invalid {
                    field: name.into(),
                    reason: format!("must be a finite number in [{lo:e}, {hi:e}], got {value:e}"),
                });
            }
        }
        if !(1..=Self::MAX_STEPS).contains(&self.max_steps) {
            return Err(ParamError::Invalid {
                field: "max_steps".into(),
                reason: format!(
                    "must be in [1, {:e}], got {}",
                    Self::MAX_STEPS as f64,
                    self.max_steps
                ),
            });
        }
        Ok(())
    }
}

/// Work done by a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SolveStats {
    /// Accepted integrator steps.
    pub steps: usize,
    /// Integrator restarts (one per road piece between breakpoints).
    pub restarts: usize,
}

/// The CS quarter car with a damper table or its parameters' linear c1, and optional stops.
#[derive(Debug, Clone, PartialEq)]
pub struct NonlinearCar {
    /// Its parameters; without a table `params.c1` is the damper (c1's one home).
    params: ChangingStiffnessParams,
    /// The damper table replacing c1·v, if any.
    table: Option<DamperTable>,
    stops: Option<TravelStops>,
    /// The shock's links with the damper's gain at zero: springs only.
    forms: ShockForms,
    tyre: Tyre,
    /// ṡ = A·s + b·x + e·ẋ of the car without damper and stops.
    linear: LinearModel<6>,
    /// q̇'s road input A·e + b.
    b_tilde: SVector<f64, 6>,
    /// Acceleration per unit damper force on [ż, ż1, ẏ] rows.
    damper_dir: SVector<f64, 6>,
    /// Acceleration per unit stop force.
    stop_dir: SVector<f64, 6>,
}

impl NonlinearCar {
    /// The car with parameters `params`, damper `table` and `stops`; every one is validated
    /// (fields named `changing_stiffness.<field>`, `changing_stiffness.damper.<field>`,
    /// `changing_stiffness.stops.<field>`). Without a table the damper is the paper's linear
    /// `params.c1`, as for [`ChangingStiffnessModel`]; a table replaces it (`params.c1` is then
    /// validated but does not act). [`crate::ParameterFile::damper_table`] is a file's table.
    pub fn new(
        params: &ChangingStiffnessParams,
        table: Option<&DamperTable>,
        stops: Option<&TravelStops>,
    ) -> Result<Self, ParamError> {
        params.validate_as("changing_stiffness.")?;
        if let Some(t) = table {
            t.validate()?;
        }
        if let Some(s) = stops {
            s.validate()?;
        }
        let model = ChangingStiffnessModel::new(*params);
        let forms = model.shock().forms(0.0);
        let linear = model.linear_model(0.0);
        // Acceleration of each mass per unit force of a link, from the link's signs.
        let dir = |link: usize| {
            let mut d = SVector::<f64, 6>::zeros();
            d[Z_DOT] = forms.on_chassis[link] / params.m1;
            d[Z1_DOT] = forms.on_m3[link] / params.m3;
            d[Y_DOT] = forms.on_wheel[link] / params.m2;
            d
        };
        Ok(Self {
            params: *params,
            table: table.cloned(),
            stops: stops.copied(),
            tyre: model.tyre(),
            b_tilde: linear.shifted_input(),
            linear,
            damper_dir: dir(DAMPER),
            stop_dir: dir(SPRING1),
            forms,
        })
    }

    /// Its parameters.
    pub fn params(&self) -> &ChangingStiffnessParams {
        &self.params
    }

    /// The same car with linear damper `c1` (the parameters' c1, as
    /// [`ChangingStiffnessModel::with_damper`] sets it), validated first (a refused c1 builds
    /// nothing). Under a table c1 does not act: the table stays.
    pub fn with_damper(&self, c1: f64) -> Result<Self, ParamError> {
        Quantity::Damping.check("changing_stiffness.c1", c1)?;
        let mut car = self.clone();
        car.params.c1 = c1;
        Ok(car)
    }

    /// Its damper table, `None` for the linear damper `params().c1`.
    pub fn table(&self) -> Option<&DamperTable> {
        self.table.as_ref()
    }

    /// Its damper law as a parameter file states it: the table, or linear with `params().c1`.
    pub fn law(&self) -> DamperLaw {
        match &self.table {
            Some(t) => DamperLaw::Table(t.clone()),
            None => DamperLaw::linear(self.params.c1),
        }
    }

    /// The damper force f at damper velocity `v` = ż1 − ẏ \[N\].
    #[inline]
    pub fn damper_force(&self, v: f64) -> f64 {
        match &self.table {
            Some(t) => t.force(v),
            None => self.params.c1 * v,
        }
    }

    /// df/dv at damper velocity `v` [N·s/m] (the table's slope, or c1).
    #[inline]
    pub fn damper_slope(&self, v: f64) -> f64 {
        match &self.table {
            Some(t) => t.slope(v),
            None => self.params.c1,
        }
    }

    /// Its travel stops, if any.
    pub fn stops(&self) -> Option<&TravelStops> {
        self.stops.as_ref()
    }

    /// Velocity across the damper ż1 − ẏ at `s` (the damper link's ends).
    #[inline]
    pub fn damper_velocity(&self, s: &State) -> f64 {
        let l = &self.forms.links[DAMPER];
        s[l.plus] - s[l.minus]
    }

    /// Travel z − y at `s` (the main spring's ends, where the stops act).
    #[inline]
    pub fn travel(&self, s: &State) -> f64 {
        let l = &self.forms.links[SPRING1];
        s[l.plus] - s[l.minus]
    }

    /// The stop force at `s`, tension-positive (0 without stops) \[N\].
    #[inline]
    pub fn stop_force(&self, s: &State) -> f64 {
        self.stops
            .as_ref()
            .map_or(0.0, |st| st.force(self.travel(s)))
    }

    /// ṡ at physical state `s`, road `x`, road velocity `x_dot`.
    pub fn derivative(&self, s: &State, x: f64, x_dot: f64) -> State {
        let sv = SVector::<f64, 6>::from_column_slice(s);
        let d = self.linear.derivative(&sv, x, x_dot) + self.nonlinear_part(s);
        d.into()
    }

    /// Damper and stop accelerations at `s`.
    #[inline]
    fn nonlinear_part(&self, s: &State) -> SVector<f64, 6> {
        self.damper_dir * self.damper_force(self.damper_velocity(s))
            + self.stop_dir * self.stop_force(s)
    }

    /// q̇ of the shifted state q = s − e·x ([`Self::shifted_state`]) at road `x`: the
    /// right-hand side the stiff solver integrates, and the one a Model-Exchange importer
    /// integrates (the road velocity does not enter it).
    pub fn shifted_q_dot(&self, q: &State, x: f64) -> State {
        let mut out = [0.0; 6];
        self.shifted_derivative(q, x, &mut out);
        out
    }

    /// q̇ of the shifted state q = s − e·x at road `x` (no ẋ term).
    fn shifted_derivative(&self, q: &[f64], x: f64, out: &mut [f64]) {
        let qv = SVector::<f64, 6>::from_column_slice(q);
        let s: State = (qv + self.linear.e * x).into();
        let d = self.linear.a * qv + self.b_tilde * x + self.nonlinear_part(&s);
        out.copy_from_slice(d.as_slice());
    }

    /// J·v with J = ∂ṡ/∂s the Jacobian of [`Self::derivative`] at physical state `s` (the
    /// damper law's slope and the stops' rate included; the road does not enter it): what the
    /// stiff solver's Newton iterations use.
    pub fn jacobian_times(&self, s: &State, v: &State) -> State {
        let vv = SVector::<f64, 6>::from_column_slice(v);
        let mut d = self.linear.a * vv
            + self.damper_dir
                * (self.damper_slope(self.damper_velocity(s)) * self.damper_velocity(v));
        if let Some(st) = &self.stops {
            d += self.stop_dir * (st.slope(self.travel(s)) * self.travel(v));
        }
        d.into()
    }

    /// J·v, J = ∂q̇/∂q = ∂ṡ/∂s at shifted state q, road `x`.
    fn shifted_jacobian_times(&self, q: &[f64], x: f64, v: &[f64], out: &mut [f64]) {
        let qv = SVector::<f64, 6>::from_column_slice(q);
        let s: State = (qv + self.linear.e * x).into();
        let vs: State = std::array::from_fn(|i| v[i]);
        out.copy_from_slice(&self.jacobian_times(&s, &vs));
    }

    /// The outputs at physical state `s`, road `x` and road velocity `x_dot`.
    pub fn outputs(&self, s: &State, x: f64, x_dot: f64) -> Outputs {
        let f = self.damper_force(self.damper_velocity(s));
        let g = self.stop_force(s);
        let forms = &self.forms;
        let chassis =
            forms.chassis_force(s) + forms.on_chassis[DAMPER] * f + forms.on_chassis[SPRING1] * g;
        Outputs {
            z: s[Z],
            z_dot: s[Z_DOT],
            z_ddot: chassis / self.params.m1,
            y: s[Y],
            y_dot: s[Y_DOT],
            z1: s[Z1],
            z1_dot: s[Z1_DOT],
            travel: self.travel(s),
            damper_force: f,
            spring1_force: forms.links[SPRING1].force(s),
            spring2_force: forms.links[SPRING2].force(s),
            tire_force: self.tyre.reported_force(s[Y], s[Y_DOT], x, x_dot),
        }
    }

    /// Mechanical energy at `s` over road `x` \[J\]: the linear car's kinetic and spring energy
    /// plus the stops' elastic energy.
    pub fn energy(&self, s: &State, x: f64) -> f64 {
        let sv = SVector::<f64, 6>::from_column_slice(s);
        let stops = self
            .stops
            .as_ref()
            .map_or(0.0, |st| st.energy(self.travel(s)));
        ChangingStiffnessModel::new(self.params).energy(&sv, x) + stops
    }

    /// The state at rest over a flat road at height `x0`: every mass displaced by x0 when the
    /// damper force at zero velocity is zero; otherwise that force f(0) is held by the springs
    /// (and stops) and the static position shifts.
    pub fn static_equilibrium(&self, x0: f64) -> Result<State, NonlinearError> {
        finite_road(x0)?;
        let f0 = self.damper_force(0.0);
        let mut rigid = [0.0; 6];
        for i in [Z, Z1, Y] {
            rigid[i] = x0;
        }
        if f0 == 0.0 {
            return Ok(rigid);
        }
        // Positions p = (z, z1, y) with zero velocities: the velocity rows of
        // A·s + b·x0 + f0·damper_dir + g(travel)·stop_dir = 0, g affine on each side of a stop.
        let pos = [Z, Z1, Y];
        let rows = [Z_DOT, Z1_DOT, Y_DOT];
        let link = &self.forms.links[SPRING1];
        let travel_coeff = |j: usize| {
            if pos[j] == link.plus {
                1.0
            } else if pos[j] == link.minus {
                -1.0
            } else {
                0.0
            }
        };
        // (stiffness, edge) of the stop force g = k·(travel − edge) in each regime.
        let mut regimes = vec![(0.0, 0.0, f64::NEG_INFINITY, f64::INFINITY)];
        if let Some(st) = &self.stops {
            regimes = vec![
                (0.0, 0.0, -st.compression, st.rebound),
                (
                    st.stiffness,
                    -st.compression,
                    f64::NEG_INFINITY,
                    -st.compression,
                ),
                (st.stiffness, st.rebound, st.rebound, f64::INFINITY),
            ];
        }
        for (k, edge, lo, hi) in regimes {
            let m = SMatrix::<f64, 3, 3>::from_fn(|i, j| {
                self.linear.a[(rows[i], pos[j])] + k * self.stop_dir[rows[i]] * travel_coeff(j)
            });
            let rhs = SVector::<f64, 3>::from_fn(|i, _| {
                let r = rows[i];
                -(self.linear.b[r] * x0 + f0 * self.damper_dir[r] - k * edge * self.stop_dir[r])
            });
            if let Some(p) = m.lu().solve(&rhs) {
                let mut s = [0.0; 6];
                for (j, &i) in pos.iter().enumerate() {
                    s[i] = p[j];
                }
                let d = self.travel(&s);
                let slack = 1e-12 * (1.0 + d.abs());
                if p.iter().all(|v| v.is_finite()) && d >= lo - slack && d <= hi + slack {
                    return Ok(s);
                }
            }
        }
        Err(NonlinearError::NoEquilibrium(format!(
            "the damper force at zero velocity, {f0} N, cannot be held by the springs"
        )))
    }

    /// Simulates the car over `road` on the output grid t = n·dt, n = 0 … round(t_end/dt), from
    /// rest in static equilibrium on the road's height at t = 0⁻ (as [`crate::simulate()`] does).
    /// `opts.solver` is ignored (it names the linear steppers). The trajectory's `damper` is the
    /// law's slope df/dv at each sample (c1 for the linear law).
    pub fn simulate(
        &self,
        road: &dyn Road,
        opts: &RunOptions,
        settings: &StiffSettings,
    ) -> Result<(Trajectory, SolveStats), NonlinearError> {
        settings.validate()?;
        let n_out = opts.check_for(road)?;
        let dt = opts.dt;
        if n_out > settings.max_steps {
            return Err(NonlinearError::TooManySteps {
                max_steps: settings.max_steps,
                time: 0.0,
            });
        }
        let t_final = n_out as f64 * dt;
        let grid = |n: usize| n as f64 * dt;
        // Times closer than this are one time (a breakpoint on an output time).
        let tol = 1e-9 * dt + 1e4 * f64::EPSILON * (t_final + dt);

        let x_left0 = finite_road(road.x_left(0.0))?;
        let s0 = self.static_equilibrium(x_left0)?;
        let mut q: State = self
            .linear
            .shifted_state(&SVector::from_column_slice(&s0), x_left0)
            .into();

        let mut traj = Trajectory::default();
        let mut stats = SolveStats::default();
        self.record(&mut traj, road, &q, 0.0)?;

        let mut ends: Vec<f64> = road
            .breakpoints(0.0, t_final)
            .into_iter()
            .filter(|t| t.is_finite() && *t > tol && *t < t_final - tol)
            .collect();
        ends.sort_by(f64::total_cmp);
        ends.push(t_final);
        let mut next = 1;
        let mut ta = 0.0;
        for tb in ends {
            if tb - ta <= tol {
                continue;
            }
            stats.restarts += 1;
            q = self.piece(
                &q,
                road,
                (ta, tb),
                settings,
                &mut PieceOutputs {
                    traj: &mut traj,
                    next: &mut next,
                    n_out,
                    grid: &grid,
                },
                tol,
                &mut stats.steps,
            )?;
            ta = tb;
        }
        // Output times no piece reached (none: the last piece ends on the last output time).
        while next <= n_out {
            let t = grid(next);
            self.record(&mut traj, road, &q, t)?;
            next += 1;
        }
        Ok((traj, stats))
    }

    /// The shifted state q = s − e·x of physical state `s` over road height `x` (the state the
    /// integrator carries: a road jump at fixed q is the exact c2 impulse).
    pub fn shifted_state(&self, s: &State, x: f64) -> State {
        self.linear
            .shifted_state(&SVector::from_column_slice(s), x)
            .into()
    }

    /// The physical state s = q + e·x of shifted state `q` over road height `x`.
    pub fn physical_state(&self, q: &State, x: f64) -> State {
        self.linear
            .physical_state(&SVector::from_column_slice(q), x)
            .into()
    }

    /// Integrates the shifted state `q` from `ta` to `tb` along `road` (smooth on the piece:
    /// its right limit at `ta`, its left limit at `tb`), restarted afresh as [`Self::simulate`]
    /// restarts at each breakpoint, with at most `settings.max_steps` steps; returns the
    /// shifted state at `tb` and the steps taken. One piece of [`Self::simulate`] without the
    /// output times inside it (the FMUs take one per communication step). `ta` and `tb` must
    /// be times ([`Quantity::Time`], |t| ≤ 10⁹ s) and the span tb − ta a step (0 < tb − ta ≤
    /// [`Quantity::Step`]'s 10 s): a longer span is refused before any work (the integrator's
    /// steps are not bounded by output times here, so a long span is a long run); the state
    /// must be finite and within 10⁷ m (m/s).
    pub fn advance(
        &self,
        q: &State,
        road: &dyn Road,
        ta: f64,
        tb: f64,
        settings: &StiffSettings,
    ) -> Result<(State, usize), NonlinearError> {
        settings.validate()?;
        Quantity::Time.check("ta", ta)?;
        Quantity::Time.check("tb", tb)?;
        if !(tb > ta && tb - ta <= Quantity::Step.bounds().1) {
            return Err(SolverError::InvalidStep(tb - ta).into());
        }
        crate::solver::check_state(&SVector::<f64, 6>::from_column_slice(q), ta)?;
        let tol = 1e-9 * (tb - ta) + 1e4 * f64::EPSILON * tb.abs().max(ta.abs());
        let mut traj = Trajectory::default();
        let mut steps = 0;
        let grid = |_: usize| f64::INFINITY;
        let mut next = 1;
        let q = self.piece(
            q,
            road,
            (ta, tb),
            settings,
            &mut PieceOutputs {
                traj: &mut traj,
                next: &mut next,
                n_out: 0,
                grid: &grid,
            },
            tol,
            &mut steps,
        )?;
        Ok((q, steps))
    }

    /// Integrates one piece [ta, tb] from shifted state `q`, recording the output times of
    /// `out` inside it.
    #[allow(clippy::too_many_arguments)]
    fn piece<G: Fn(usize) -> f64>(
        &self,
        q: &State,
        road: &dyn Road,
        (ta, tb): (f64, f64),
        settings: &StiffSettings,
        out: &mut PieceOutputs<'_, G>,
        tol: f64,
        steps: &mut usize,
    ) -> Result<State, NonlinearError> {
        let q = *q;
        let piece = Piece { road, ta, tb };
        finite_road(road.x(ta))?;
        finite_road(road.x_left(tb))?;
        let budget = settings.max_steps - (*steps).min(settings.max_steps);
        let mut problem = OdeBuilder::<NalgebraMat<f64>>::new()
            .t0(ta)
            .rtol(settings.rtol)
            .atol([settings.atol])
            .rhs_implicit(
                |x, _p, t, y| self.shifted_derivative(x, piece.x(t), y),
                |x, _p, t, v, y| self.shifted_jacobian_times(x, piece.x(t), v, y),
            )
            .init(move |_p, _t, y| y.copy_from_slice(&q), 6)
            .build()
            .map_err(|e| integrator_error(ta, e))?;
        // One more than the budget, so that running out is reported as ours.
        problem.ode_options.max_number_timesteps = budget.saturating_add(1);
        let mut run = PieceRun {
            car: self,
            road,
            traj: &mut *out.traj,
            next: &mut *out.next,
            n_out: out.n_out,
            grid: out.grid,
            tol,
            tb,
            steps,
            max_steps: settings.max_steps,
        };
        // Each restart starts afresh (order 1, step from the starting heuristic): carrying
        // the last step size over was measured faster on a road sampled every millisecond
        // (176 ms against 300 ms for 5 s) but a hundred times less accurate (2e-6 of peak).
        match settings.method {
            StiffMethod::Bdf => run.drive(
                problem
                    .bdf::<NalgebraLU<f64>>()
                    .map_err(|e| integrator_error(ta, e))?,
            ),
            StiffMethod::Esdirk34 => run.drive(
                problem
                    .esdirk34::<NalgebraLU<f64>>()
                    .map_err(|e| integrator_error(ta, e))?,
            ),
        }
    }

    /// Appends the sample at time `t` from shifted state `q` (road's right limit at `t`).
    fn record(
        &self,
        traj: &mut Trajectory,
        road: &dyn Road,
        q: &State,
        t: f64,
    ) -> Result<(), NonlinearError> {
        let x = finite_road(road.x(t))?;
        let x_dot = road.x_dot(t);
        if !Quantity::Velocity.contains(x_dot) {
            return Err(SolverError::InvalidRoad(x, x_dot).into());
        }
        let s: State = self
            .linear
            .physical_state(&SVector::from_column_slice(q), x)
            .into();
        if !s.iter().all(|v| v.is_finite()) {
            return Err(NonlinearError::Integrator {
                time: t,
                reason: "the state is not finite".into(),
            });
        }
        traj.time.push(t);
        traj.outputs.push(self.outputs(&s, x, x_dot));
        traj.road.push(x);
        traj.damper
            .push(self.damper_slope(self.damper_velocity(&s)));
        traj.energy.push(self.energy(&s, x));
        traj.airborne.push(false);
        Ok(())
    }
}

/// The road over one piece [ta, tb] between breakpoints: its right limit at ta, its left limit
/// at tb, so the integrator sees a smooth input.
#[derive(Clone, Copy)]
struct Piece<'r> {
    road: &'r dyn Road,
    ta: f64,
    tb: f64,
}

impl Piece<'_> {
    #[inline]
    fn x(&self, t: f64) -> f64 {
        if t >= self.tb {
            self.road.x_left(self.tb)
        } else if t <= self.ta {
            self.road.x(self.ta)
        } else {
            self.road.x(t)
        }
    }
}

/// Where a piece records its output times.
struct PieceOutputs<'a, G: Fn(usize) -> f64> {
    traj: &'a mut Trajectory,
    next: &'a mut usize,
    n_out: usize,
    grid: &'a G,
}

/// The output bookkeeping of one piece.
struct PieceRun<'a, 'r, G: Fn(usize) -> f64> {
    car: &'a NonlinearCar,
    road: &'r dyn Road,
    traj: &'a mut Trajectory,
    next: &'a mut usize,
    n_out: usize,
    grid: &'a G,
    tol: f64,
    tb: f64,
    steps: &'a mut usize,
    max_steps: usize,
}

impl<G: Fn(usize) -> f64> PieceRun<'_, '_, G> {
    /// Integrates to the piece's end, recording every output time on the way; returns the
    /// shifted state at the end.
    fn drive<'p, Eqn, S>(&mut self, mut solver: S) -> Result<State, NonlinearError>
    where
        Eqn: OdeEquations<T = f64> + 'p,
        S: OdeSolverMethod<'p, Eqn>,
    {
        while *self.next <= self.n_out && (self.grid)(*self.next) <= self.tb + self.tol {
            let t = (self.grid)(*self.next);
            let target = if t >= self.tb - self.tol { self.tb } else { t };
            self.advance_to(&mut solver, target)?;
            let q = state_of(&solver);
            self.car.record(self.traj, self.road, &q, t)?;
            *self.next += 1;
        }
        self.advance_to(&mut solver, self.tb)?;
        Ok(state_of(&solver))
    }

    fn advance_to<'p, Eqn, S>(&mut self, solver: &mut S, target: f64) -> Result<(), NonlinearError>
    where
        Eqn: OdeEquations<T = f64> + 'p,
        S: OdeSolverMethod<'p, Eqn>,
    {
        let now = solver.state().t;
        if target - now <= self.tol {
            return Ok(());
        }
        match solver.set_stop_time(target) {
            Ok(()) => {}
            Err(DiffsolError::OdeSolverError(OdeSolverError::StopTimeAtCurrentTime)) => {
                return Ok(())
            }
            Err(e) => return Err(integrator_error(now, e)),
        }
        loop {
            if *self.steps >= self.max_steps {
                return Err(NonlinearError::TooManySteps {
                    max_steps: self.max_steps,
                    time: solver.state().t,
                });
            }
            let reason = solver
                .step()
                .map_err(|e| integrator_error(solver.state().t, e))?;
            *self.steps += 1;
            if matches!(reason, OdeSolverStopReason::TstopReached) {
                return Ok(());
            }
        }
    }
}

fn state_of<'p, Eqn, S>(solver: &S) -> State
where
    Eqn: OdeEquations<T = f64> + 'p,
    S: OdeSolverMethod<'p, Eqn>,
{
    let y = solver.state().y;
    std::array::from_fn(|i| y.get_index(i))
}

fn integrator_error(time: f64, e: DiffsolError) -> NonlinearError {
    NonlinearError::Integrator {
        time,
        reason: e.to_string(),
    }
}

fn finite_road(x: f64) -> Result<f64, NonlinearError> {
    if Quantity::Displacement.contains(x) {
        Ok(x)
    } else {
        Err(SolverError::InvalidRoad(x, f64::NAN).into())
    }
}

/// Simulates the CS car `params` with damper `table` (`None`: linear with `params.c1`) and
/// optional `stops` over `road` on the
/// output grid of `opts` (t = n·dt), with the stiff solver at `settings`
/// ([`StiffSettings::default`]: BDF, rtol 1e-9, atol 1e-12). Every input is validated first;
/// non-finite road values and runs needing more than `settings.max_steps` steps fail with an
/// error. See [`NonlinearCar::simulate`] for the start and the recorded quantities; it also
/// returns the work done ([`SolveStats`]).
pub fn simulate_nonlinear(
    params: &ChangingStiffnessParams,
    table: Option<&DamperTable>,
    stops: Option<&TravelStops>,
    road: &dyn Road,
    opts: &RunOptions,
    settings: &StiffSettings,
) -> Result<Trajectory, NonlinearError> {
    let car = NonlinearCar::new(params, table, stops)?;
    Ok(car.simulate(road, opts, settings)?.0)
}
