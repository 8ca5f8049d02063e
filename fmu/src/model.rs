//! The model layer, independent of the FMI version (Reference-FMUs style): a [`Model`] is one
//! model's equations and stepping — the core crate's, mapped onto value references — and
//! nothing of the FMI plumbing. [`Glued`] wraps any model with the glue every model needs,
//! written once here: rollback of a failed configuration or step, the damper ramp of an input
//! derivative, the finiteness checks, the Jacobian lookup of directional derivatives. The FMI
//! 2.0 layer ([`crate::instance`], [`crate::exports`]) sees models only as [`DynModel`].

use crate::variables::{Causality, ModelInfo};
use nalgebra::DMatrix;
use suspension::domain::Quantity;

/// One model behind an FMU: what differs from model to model.
///
/// Values are indexed by value reference (see [`ModelInfo::variables`]); the FMI layer has
/// already checked each value against its variable's core [`Quantity`], so a model only ever
/// sees numbers of the core's input domain. A method that fails may leave the model half-way:
/// [`Glued`] puts back the [`Model::snapshot`] it took before.
pub trait Model: Send + Default + 'static {
    /// Everything needed to put the model back bit for bit (cheap to copy: taken before every
    /// step).
    type Snapshot: Clone + Send;

    /// The static description (variables, states).
    const INFO: &'static ModelInfo;

    /// (Re)builds the model from parameter and input `values`, at rest over the inputs.
    fn configure(&mut self, values: &[f64]) -> Result<(), String>;
    /// Input `vr` changed to `value` with time derivative `derivative` at the current point.
    fn set_input(&mut self, vr: u32, value: f64, derivative: f64) -> Result<(), String>;
    /// The value of computed variable `vr` (an output or a local) now; only called once
    /// configured.
    fn output(&self, vr: u32) -> f64;
    /// Advances by `h`, each moving input going linearly from its current value to `end[vr]`
    /// with derivative `derivatives[vr]` (inputs of [`Quantity::Damping`] are held: the glue
    /// sets them around the step).
    ///
    /// A step is atomic: on error the model is exactly as it was, and a step never takes a
    /// state that is not finite (the core's steppers check the new state before they take it).
    /// The glue relies on it: the common step (every input held) runs without a rollback
    /// snapshot.
    fn step(&mut self, h: f64, end: &[f64], derivatives: &[f64]) -> Result<(), String>;
    /// [`Model::step`] with every input held where the model has it (the values
    /// [`Model::configure`], [`Model::set_input`] or [`Model::load`] last gave it, derivatives
    /// 0): the common co-simulation step, bit for bit the same as `step(h, values, zeros)`.
    /// Atomic as [`Model::step`] is. The message is boxed ([`HeldStep`]).
    fn held_step(&mut self, h: f64) -> HeldStep;
    /// The state to put back on error (`None`: not configured).
    fn snapshot(&self) -> Option<Self::Snapshot>;
    /// Puts back what [`Model::snapshot`] gave.
    fn restore(&mut self, snapshot: Option<&Self::Snapshot>);
    /// The dynamic state as numbers (empty when not configured): the serialized FMU state.
    fn save(&self) -> Vec<f64>;
    /// Rebuilds the model from the parameters in `values` and restores what [`Model::save`]
    /// gave, without settling (empty `data`: unconfigured). Data that is not finite, or whose
    /// inputs differ from those in `values`, is refused.
    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String>;
    /// The continuous states ([`ModelInfo::states`] order) into `x`.
    fn states(&self, x: &mut [f64]);
    /// Sets the continuous states (refused when the core's state check refuses them).
    fn set_states(&mut self, x: &[f64]) -> Result<(), String>;
    /// Their time derivatives now, from the core's linear model, into `dx`.
    fn derivatives(&self, dx: &mut [f64]);
    /// The Jacobian now: one row per variable (by value reference; rows of outputs, state
    /// locals and derivatives filled, the others zero), one column per continuous state
    /// ([`ModelInfo::states`] order) then per input (table order): ∂(row)/∂(column) at fixed
    /// parameters.
    fn jacobian(&self) -> DMatrix<f64>;
    /// Whether the model now has the linear model [`Model::jacobian`] describes (directional
    /// derivatives); the error says why not (e.g. a slack tyre, whose Jacobian switches).
    fn linearizable(&self) -> Result<(), String> {
        Ok(())
    }
    /// The event indicators now ([`ModelInfo::n_event_indicators`] of them) into `z`; only
    /// called once configured. The default: none.
    fn event_indicators(&self, _z: &mut [f64]) {}
    /// Model Exchange's event update (`fmi2NewDiscreteStates`, `fmi3UpdateDiscreteStates`):
    /// switches the discrete mode where an indicator has crossed zero. Returns whether the
    /// continuous states changed. The default: nothing to switch.
    fn update_discrete_states(&mut self) -> Result<bool, String> {
        Ok(false)
    }
}

/// What the FMI layer calls: [`Model`] with the glue, object-safe.
pub trait DynModel: Send {
    /// The static description.
    fn info(&self) -> &'static ModelInfo;
    /// Configures from `values`; on error the model is as it was.
    fn configure(&mut self, values: &[f64]) -> Result<(), String>;
    /// An input changed; on error the model is as it was.
    fn set_input(&mut self, vr: u32, value: f64, derivative: f64) -> Result<(), String>;
    /// A computed variable's value now.
    fn output(&self, vr: u32) -> f64;
    /// One co-simulation step of `h` with inputs `values` moving by `derivatives`; writes
    /// the inputs' values at the end of the step back into `values`. A moving input must end
    /// the step inside its variable's domain (it is linear, so checking the end suffices). On
    /// error nothing has changed.
    fn do_step(&mut self, h: f64, values: &mut [f64], derivatives: &[f64]) -> Result<(), String>;
    /// [`DynModel::do_step`] when every input's derivative is 0 (the caller knows): the
    /// inputs end where they are, which the model knows ([`Model::held_step`]). On error
    /// nothing has changed.
    fn do_held_step(&mut self, h: f64) -> HeldStep;
    /// See [`Model::save`].
    fn save(&self) -> Vec<f64>;
    /// See [`Model::load`]; on error the model is as it was.
    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String>;
    /// Number of continuous states.
    fn n_states(&self) -> usize;
    /// See [`Model::states`].
    fn states(&self, x: &mut [f64]);
    /// Sets the continuous states (finite, accepted by the core); on error nothing changed.
    fn set_states(&mut self, x: &[f64]) -> Result<(), String>;
    /// The state derivatives; refused if not finite.
    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String>;
    /// The event indicators into `z` (exactly [`ModelInfo::n_event_indicators`] of them);
    /// refused if not finite.
    fn event_indicators(&self, z: &mut [f64]) -> Result<(), String>;
    /// See [`Model::update_discrete_states`]; on error nothing changed.
    fn update_discrete_states(&mut self) -> Result<bool, String>;
    /// `dv_unknown = J·dv_known` for the rows `unknown` and the columns `known` (value
    /// references, already checked to be computed variables and states or inputs); refused if
    /// not finite.
    fn directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), String>;
}

/// A [`Model`] with the glue every model needs.
pub struct Glued<M: Model> {
    model: M,
    /// Value references of the inputs (computed once: the step path allocates nothing).
    inputs: Vec<u32>,
    /// Scratch for the inputs' values at the end of a step.
    end: Vec<f64>,
}

impl<M: Model> Glued<M> {
    /// `model` with the glue.
    pub fn new(model: M) -> Self {
        Self {
            model,
            inputs: M::INFO.with_causality(Causality::Input),
            end: Vec::with_capacity(M::INFO.variables.len()),
        }
    }

    /// The model inside.
    pub fn model(&self) -> &M {
        &self.model
    }
}

impl<M: Model> Default for Glued<M> {
    fn default() -> Self {
        Self::new(M::default())
    }
}

/// The result of a held step: the message boxed, so that the result fits in two registers all
/// the way up to the export (the hot path of fmi2DoStep and fmi3DoStep).
pub type HeldStep = Result<(), Box<str>>;

/// A message boxed (out of the step's hot path).
#[cold]
#[inline(never)]
pub fn boxed(e: String) -> Box<str> {
    e.into_boxed_str()
}

/// A core error as a boxed message (out of the step's hot path).
#[cold]
#[inline(never)]
pub fn core_error(e: suspension::solver::SolverError) -> Box<str> {
    e.to_string().into_boxed_str()
}

/// Most inputs of a model held over a step (dampers) at once.
const MAX_HELD: usize = 4;

impl<M: Model> Glued<M> {
    /// Runs `f` on the model; if it fails, or leaves states that are not finite, puts the
    /// model back as it was.
    fn atomically(&mut self, f: impl FnOnce(&mut M) -> Result<(), String>) -> Result<(), String> {
        let before = self.model.snapshot();
        let result = f(&mut self.model).and_then(|()| self.check_finite());
        if result.is_err() {
            self.model.restore(before.as_ref());
        }
        result
    }

    /// Refuses states that are not finite (parameters or a step beyond the model's numerical
    /// range).
    fn check_finite(&self) -> Result<(), String> {
        // Both models have at most 8 states (a longer slice would panic, caught at the ABI).
        let mut x = [0.0; 8];
        let x = &mut x[..M::INFO.states.len()];
        self.model.states(x);
        // One sum: NaN or ±inf anywhere makes it non-finite.
        if x.iter().sum::<f64>().is_finite() {
            Ok(())
        } else {
            Err(
                "the model's state would not be finite (parameters or step size beyond its \
                 numerical range); nothing was changed"
                    .into(),
            )
        }
    }

    /// The column of `vr` in [`Model::jacobian`].
    fn column(vr: u32) -> Option<usize> {
        let info = M::INFO;
        if let Some(i) = info.state_vrs().iter().position(|&s| s == vr) {
            return Some(i);
        }
        info.with_causality(Causality::Input)
            .iter()
            .position(|&i| i == vr)
            .map(|k| info.states.len() + k)
    }
}

impl<M: Model> Glued<M> {
    /// [`DynModel::do_step`] with some input moving: each input's end value, the dampers
    /// held at their mid-step value, all rolled back on error.
    #[inline(never)]
    fn step_moving(
        &mut self,
        h: f64,
        values: &mut [f64],
        derivatives: &[f64],
    ) -> Result<(), String> {
        let info = M::INFO;
        // An input moving with its derivative must stay in its domain over the step.
        for &vr in &self.inputs {
            let (i, d) = (vr as usize, derivatives[vr as usize]);
            if d != 0.0 {
                info.variables[i].check(values[i] + d * h).map_err(|e| {
                    format!("extrapolated with its derivative {d} over the step, {e}")
                })?;
            }
        }
        // Each input's value at the end of the step; a damper is held over the step at its
        // mid-step value and ends on its final one.
        let mut end = std::mem::take(&mut self.end);
        end.clear();
        end.extend_from_slice(values);
        let mut held = [(0u32, 0.0, 0.0); MAX_HELD];
        let mut n_held = 0;
        for &vr in &self.inputs {
            let (i, d) = (vr as usize, derivatives[vr as usize]);
            if d == 0.0 {
                continue;
            }
            if info.variables[i].quantity == Some(Quantity::Damping) {
                let (mid, last) = match damper_ramp(info.variables[i].name, values[i], d, h) {
                    Ok(v) => v,
                    Err(e) => {
                        self.end = end;
                        return Err(e);
                    }
                };
                held[n_held] = (vr, mid, last);
                n_held += 1;
            } else {
                end[i] = values[i] + d * h;
            }
        }
        let held = &held[..n_held];
        let result = self.atomically(|m| {
            for &(vr, mid, _) in held {
                m.set_input(vr, mid, 0.0)?;
            }
            m.step(h, &end, derivatives)?;
            for &(vr, _, last) in held {
                m.set_input(vr, last, 0.0)?;
                end[vr as usize] = last;
            }
            Ok(())
        });
        if result.is_ok() {
            for &vr in &self.inputs {
                values[vr as usize] = end[vr as usize];
            }
        }
        self.end = end;
        result
    }
}

impl<M: Model> DynModel for Glued<M> {
    fn info(&self) -> &'static ModelInfo {
        M::INFO
    }

    fn configure(&mut self, values: &[f64]) -> Result<(), String> {
        self.atomically(|m| m.configure(values))
    }

    fn set_input(&mut self, vr: u32, value: f64, derivative: f64) -> Result<(), String> {
        self.atomically(|m| m.set_input(vr, value, derivative))
    }

    fn output(&self, vr: u32) -> f64 {
        self.model.output(vr)
    }

    fn do_step(&mut self, h: f64, values: &mut [f64], derivatives: &[f64]) -> Result<(), String> {
        if self
            .inputs
            .iter()
            .all(|&vr| derivatives.get(vr as usize) == Some(&0.0))
        {
            // Every input held (the common step): they end where they are, and the step is
            // atomic by itself (see [`Model::step`]): no snapshot, no second finiteness check.
            return self.model.step(h, values, derivatives);
        }
        self.step_moving(h, values, derivatives)
    }

    fn do_held_step(&mut self, h: f64) -> HeldStep {
        // Atomic by itself (see [`Model::step`]).
        self.model.held_step(h)
    }

    fn save(&self) -> Vec<f64> {
        self.model.save()
    }

    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String> {
        let before = self.model.snapshot();
        let result = self.model.load(values, data);
        if result.is_err() {
            self.model.restore(before.as_ref());
        }
        result
    }

    fn n_states(&self) -> usize {
        M::INFO.states.len()
    }

    fn states(&self, x: &mut [f64]) {
        self.model.states(x)
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(format!("a continuous state is not finite ({v})"));
        }
        self.atomically(|m| m.set_states(x))
    }

    fn derivatives(&self, dx: &mut [f64]) -> Result<(), String> {
        self.model.derivatives(dx);
        finite("a state derivative", dx)
    }

    fn event_indicators(&self, z: &mut [f64]) -> Result<(), String> {
        self.model.event_indicators(z);
        finite("an event indicator", z)
    }

    fn update_discrete_states(&mut self) -> Result<bool, String> {
        let mut changed = false;
        self.atomically(|m| {
            changed = m.update_discrete_states()?;
            Ok(())
        })?;
        Ok(changed)
    }

    fn directional_derivative(
        &self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), String> {
        self.model.linearizable()?;
        let columns: Vec<usize> = known
            .iter()
            .map(|&vr| {
                Self::column(vr).ok_or_else(|| format!("{vr} is neither a state nor an input"))
            })
            .collect::<Result<_, _>>()?;
        let j = self.model.jacobian();
        for (out, &row) in dv_unknown.iter_mut().zip(unknown) {
            *out = columns
                .iter()
                .zip(dv_known)
                .map(|(&c, &dv)| j[(row as usize, c)] * dv)
                .sum();
        }
        finite("a directional derivative", dv_unknown)
    }
}

fn finite(what: &str, v: &[f64]) -> Result<(), String> {
    match v.iter().find(|x| !x.is_finite()) {
        None => Ok(()),
        Some(x) => Err(format!(
            "{what} is not finite ({x}): the state or parameters are beyond the model's \
             numerical range"
        )),
    }
}

/// The model for a GUID, if it is one of this library's.
pub fn model_for_guid(guid: &str) -> Option<Box<dyn DynModel>> {
    if guid == crate::guids().0 {
        Some(Box::<Glued<crate::quarter_car::QuarterCarFmu>>::default())
    } else if guid == crate::guids().1 {
        Some(Box::<Glued<crate::shock::ShockFmu>>::default())
    } else if guid == crate::guids().2 {
        Some(Box::<Glued<crate::passive::PassiveFmu>>::default())
    } else if guid == crate::guids().3 {
        Some(Box::<Glued<crate::controller::ControllerFmu>>::default())
    } else {
        None
    }
}

/// A damper `name` = `c1` over a step with derivative `dc1`: it is held constant at its
/// mid-step value and the step ends on its final value. Returns (mid, end) after checking both
/// are in the core's damping domain.
pub fn damper_ramp(name: &str, c1: f64, dc1: f64, h: f64) -> Result<(f64, f64), String> {
    let (c_mid, c_end) = (c1 + 0.5 * dc1 * h, c1 + dc1 * h);
    for c in [c_mid, c_end] {
        Quantity::Damping
            .check(name, c)
            .map_err(|e| format!("{name} extrapolated over the step: {e}"))?;
    }
    Ok((c_mid, c_end))
}

/// The damper a model runs with for parameter `openings` and input `c1`: Table 2's c1 for
/// that count if it is set (the core's mapping), else the input (the quarter car's and the
/// shock's `openings`).
pub fn damper_for_openings(openings: f64, c1: f64) -> Result<f64, String> {
    match openings {
        0.0 => Ok(c1),
        // The FMI layer has checked it against Quantity::Openings: a Table 2 count.
        n => suspension::c1_for_openings(n as u32).map_err(|e| e.to_string()),
    }
}
