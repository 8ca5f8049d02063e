//! `SemiActiveController`: the core's semi-active damper controller
//! ([`suspension::control::SemiActive`]) as an FMI 2.0 Co-Simulation FMU: sensor inputs (the
//! quarter-car FMUs' outputs of the same names), the damper coefficient `c1` out. Connected to
//! a car FMU's input `c1` it closes the loop in a co-simulation master (libcosim, …).
//!
//! **Timing.** The controller is sampled: `fmi2DoStep(t, h)` sets `c1 = update(h, sensors)`
//! from the inputs as they are at the step's start `t` (the core's [`SemiActive::update`], the
//! rate limit moving at most `rate_limit·h` from the last `c1`), and `c1` then holds until the
//! next step. Before the first step (initialisation) `c1` is the law's demand at the initial
//! inputs. `c1` has no direct dependence on the inputs at the same communication point
//! (`dependencies=""`): no algebraic loop, and a master that exchanges values after each step
//! (libcosim) feeds the car over step k the coefficient computed from its outputs at the start
//! of step k − 1: a one-step coupling delay (see the crate README for its bound).
//!
//! **Sensors.** The damper's velocity is `z1_dot − y_dot` (the core's
//! [`Sensors::from_outputs`]): the changing-stiffness car's damper sits between m3 and the
//! wheel. For the passive car, which has no m3, connect its `z_dot` to both `z_dot` and
//! `z1_dot`: the damper velocity is then its strut's ż − ẏ.
//!
//! No Model Exchange (a sampled controller has no continuous dynamics to integrate), no input
//! interpolation, no directional derivatives; not in the FMI 3.0 archives.

use crate::model::Model;
use crate::variables::{ModelInfo, Quantity, Variable};
use nalgebra::DMatrix;
use suspension::control::{
    ControllerSpec, LawKind, SemiActive, Sensors, C1_MAX, C1_MIN, DEFAULT_GAIN,
    DEFAULT_HYBRID_ALPHA, MAX_RATE_LIMIT,
};
use suspension::Outputs;

/// Value reference of the input `z_dot`; `z_ddot`, `y_dot`, `z1_dot` follow.
pub const VR_Z_DOT: u32 = 0;
/// Value reference of the output `c1`.
pub const VR_C1: u32 = 4;
/// Value reference of the Integer parameter `law` (index into the core's [`LawKind::ALL`]).
pub const VR_LAW: u32 = 5;
/// Value reference of `c_sky`; `c_gnd`, `gain`, `alpha`, `c1_min`, `c1_max`, `rate_limit`
/// follow. The four law parameters are named as the core's [`ControllerSpec`] fields (and
/// [`LawKind::parameters`]) name them.
pub const VR_C_SKY: u32 = 6;

/// The largest value of `law`: the last index of the core's [`LawKind::ALL`].
const LAST_LAW: i32 = LawKind::ALL.len() as i32 - 1;

/// The variable table (value reference = index).
pub const VARIABLES: [Variable; 13] = [
    Variable::input("z_dot", 0.0, Quantity::Velocity, "Sprung-mass velocity (connect the car's z_dot)"),
    Variable::input_in("z_ddot", 0.0, (-f64::MAX, f64::MAX), "m/s2", "Sprung-mass acceleration (connect the car's z_ddot; any finite number, only its sign is used, by add)"),
    Variable::input("y_dot", 0.0, Quantity::Velocity, "Unsprung-mass velocity (connect the car's y_dot)"),
    Variable::input("z1_dot", 0.0, Quantity::Velocity, "Velocity of the damper's upper end, m3 (connect the changing-stiffness car's z1_dot; for the passive car, its z_dot): the damper velocity is z1_dot - y_dot, at most 1e4 m/s in magnitude"),
    Variable::output("c1", "N.s/m", "Damper coefficient to hold over the next step: the law's demand at the inputs of the last step's start, clamped to [c1_min, c1_max] and rate-limited (before the first step: the demand at the initial inputs)", &[]),
    Variable::integer_parameter("law", 1, (0, LAST_LAW), "Control law (the core's order): 0 skyhook-on-off, 1 skyhook, 2 groundhook, 3 hybrid, 4 add (Karnopp 1974; Valasek 1997; Ahmadian & Pare 2000; Savaresi 2005)"),
    Variable::parameter("c_sky", DEFAULT_GAIN, Quantity::Damping, "Sky damping of skyhook"),
    Variable::parameter("c_gnd", DEFAULT_GAIN, Quantity::Damping, "Ground damping of groundhook"),
    Variable::parameter("gain", DEFAULT_GAIN, Quantity::Damping, "Gain G of hybrid"),
    Variable::parameter_in("alpha", DEFAULT_HYBRID_ALPHA, (0.0, 1.0), "1", "Blend of hybrid: 1 skyhook, 0 groundhook"),
    Variable::parameter("c1_min", C1_MIN, Quantity::Damping, "Lower bound of c1 (start: Table 2's smallest c1, at 10 openings)"),
    Variable::parameter("c1_max", C1_MAX, Quantity::Damping, "Upper bound of c1 (start: Table 2's largest c1, at 2 openings), at least c1_min"),
    Variable::parameter_in("rate_limit", 0.0, (0.0, MAX_RATE_LIMIT), "N.s/m/s", "Largest change of c1 per second (0: none)"),
];

/// The model's description.
pub static INFO: ModelInfo = ModelInfo {
    identifier: "SemiActiveController",
    description: "Semi-active damper controller (skyhook on-off and continuous, groundhook, hybrid, acceleration-driven damping) of the changing-stiffness suspension: car sensors in, damper coefficient c1 out, sampled at each communication step (Co-Simulation only: a sampled controller has no Model Exchange form)",
    variables: &VARIABLES,
    default_experiment: (0.0, 1.0, 0.001),
    states: &[],
    co_simulation_only: true,
    event_indicator: None,
};

/// The controller behind the FMU, once configured.
#[derive(Debug, Default)]
pub struct ControllerFmu {
    live: Option<Live>,
}

/// A configured controller: the core's law and bounds, its rate limit, the sensors now and
/// the coefficient it gave last.
#[derive(Debug, Clone)]
pub struct Live {
    /// The core's controller: law, bounds, rate limit and the coefficient it gave last
    /// (restored from a saved state by `SemiActive::resumed_from`).
    law: SemiActive,
    /// The inputs z_dot, z_ddot, y_dot, z1_dot (value-reference order) and their sensors.
    inputs: [f64; 4],
    sensors: Sensors,
    c1: f64,
}

/// The core's controller spec for the parameters in `values` (`law` already checked to be an
/// index of [`LawKind::ALL`]): the law's own parameters ([`LawKind::parameters`], each from
/// the FMU parameter of its name), the bounds, and the rate limit (0: none). The one mapping
/// from a law's name and numbers to a controller is the core's ([`ControllerSpec::build`]).
pub fn spec_of(values: &[f64]) -> Result<ControllerSpec, String> {
    let kind = LawKind::ALL
        .get(values[VR_LAW as usize] as usize)
        .copied()
        .ok_or_else(|| format!("law = {} is not a law", values[VR_LAW as usize]))?;
    let p = |vr: u32| values[vr as usize];
    let mut spec = ControllerSpec::new(kind);
    for &name in kind.parameters() {
        let vr = INFO
            .vr(name)
            .ok_or_else(|| format!("no parameter {name} for the {kind} law"))?;
        // ControllerSpec has no setter by name: its four law fields, by their names.
        let field = match name {
            "c_sky" => &mut spec.c_sky,
            "c_gnd" => &mut spec.c_gnd,
            "gain" => &mut spec.gain,
            "alpha" => &mut spec.alpha,
            _ => return Err(format!("law parameter {name} unknown to the FMU")),
        };
        *field = Some(p(vr));
    }
    spec.c1_min = Some(p(VR_C_SKY + 4));
    spec.c1_max = Some(p(VR_C_SKY + 5));
    let rate = p(VR_C_SKY + 6);
    spec.rate_limit = (rate != 0.0).then_some(rate);
    Ok(spec)
}

/// The sensors of the inputs in `values`, checked by the core ([`Sensors::check`]); the damper
/// velocity is the core's ([`Sensors::from_outputs`]).
fn sensors_of(values: &[f64]) -> Result<Sensors, String> {
    let at = |i: u32| values[(VR_Z_DOT + i) as usize];
    let outputs = Outputs {
        z_dot: at(0),
        z_ddot: at(1),
        y_dot: at(2),
        z1_dot: at(3),
        ..Outputs::default()
    };
    let s = Sensors::from_outputs(&outputs);
    s.check().map_err(|e| e.to_string())?;
    Ok(s)
}

impl Live {
    /// The controller of the parameters and inputs in `values`, every value checked by the
    /// core; `c1` is the law's demand at the inputs.
    fn new(values: &[f64]) -> Result<Self, String> {
        let e = |e: suspension::ParamError| e.to_string();
        let law = spec_of(values)?.build().map_err(e)?;
        let mut inputs = [0.0; 4];
        inputs.copy_from_slice(&values[VR_Z_DOT as usize..VR_C1 as usize]);
        let sensors = sensors_of(&inputs)?;
        let mut live = Self {
            law,
            inputs,
            sensors,
            c1: 0.0,
        };
        live.c1 = live.law.update(0.0, &live.sensors).map_err(e)?;
        Ok(live)
    }

    /// The coefficient of a step of `h` from the sensors now: the core's update (checks, law,
    /// bounds, rate limit from the last coefficient).
    fn next(&mut self, h: f64) -> Result<f64, String> {
        self.law.update(h, &self.sensors).map_err(|e| e.to_string())
    }
}

impl ControllerFmu {
    fn live_mut(&mut self) -> Result<&mut Live, String> {
        self.live
            .as_mut()
            .ok_or_else(|| "model not configured".into())
    }
}

impl Model for ControllerFmu {
    type Snapshot = Live;
    const INFO: &'static ModelInfo = &INFO;

    fn configure(&mut self, values: &[f64]) -> Result<(), String> {
        self.live = Some(Live::new(values)?);
        Ok(())
    }

    fn set_input(&mut self, vr: u32, value: f64, _derivative: f64) -> Result<(), String> {
        let live = self.live_mut()?;
        let Some(slot) = live.inputs.get_mut(vr as usize) else {
            return Err(format!("value reference {vr} is not an input"));
        };
        let before = std::mem::replace(slot, value);
        match sensors_of(&live.inputs) {
            Ok(s) => {
                live.sensors = s;
                Ok(())
            }
            Err(e) => {
                live.inputs[vr as usize] = before;
                Err(e)
            }
        }
    }

    fn output(&self, vr: u32) -> f64 {
        match (&self.live, vr) {
            (Some(live), VR_C1) => live.c1,
            _ => f64::NAN,
        }
    }

    fn step(&mut self, h: f64, end: &[f64], _derivatives: &[f64]) -> Result<(), String> {
        let mut inputs = [0.0; 4];
        inputs.copy_from_slice(&end[VR_Z_DOT as usize..VR_C1 as usize]);
        let after = sensors_of(&inputs)?;
        let live = self.live_mut()?;
        live.c1 = live.next(h)?;
        (live.inputs, live.sensors) = (inputs, after);
        Ok(())
    }

    fn held_step(&mut self, h: f64) -> crate::model::HeldStep {
        let live = self.live_mut().map_err(crate::model::boxed)?;
        live.c1 = live.next(h).map_err(crate::model::boxed)?;
        Ok(())
    }

    fn snapshot(&self) -> Option<Live> {
        self.live.clone()
    }

    fn restore(&mut self, snapshot: Option<&Live>) {
        self.live = snapshot.cloned();
    }

    fn save(&self) -> Vec<f64> {
        self.live.iter().map(|l| l.c1).collect()
    }

    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String> {
        match data {
            [] => {
                self.live = None;
                Ok(())
            }
            &[c1] => {
                let mut live = Live::new(values)?;
                live.law = live
                    .law
                    .resumed_from(c1)
                    .map_err(|e| format!("controller state c1: {e}"))?;
                live.c1 = c1;
                self.live = Some(live);
                Ok(())
            }
            _ => Err(format!("controller state has 1 number, got {}", data.len())),
        }
    }

    fn states(&self, _x: &mut [f64]) {}

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        if x.is_empty() {
            Ok(())
        } else {
            Err("the controller has no continuous states".into())
        }
    }

    fn derivatives(&self, _dx: &mut [f64]) {}

    fn jacobian(&self) -> DMatrix<f64> {
        DMatrix::zeros(INFO.variables.len(), 4)
    }

    fn linearizable(&self) -> Result<(), String> {
        Err("the controller is sampled: it has no derivatives (Co-Simulation only)".into())
    }
}
