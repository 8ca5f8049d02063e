//! `PassiveQuarterCar`: the paper's passive 2-DOF comparison car (Fig. 3), road in, body motion
//! out. The equations and the exact solver are the core's ([`suspension::PassiveModel`],
//! [`suspension::QuarterCarSolver`]).

use crate::car::{CarSpec, LinearCar};
use crate::variables::{ModelInfo, Quantity, Variable};
use suspension::params::TABLE_1_PASSIVE;
use suspension::{PassiveModel, PassiveParams};

/// Value reference of the road input `x`.
pub const VR_X: u32 = 0;
/// Value reference of the first output (`z`); the nine outputs follow in [`OUTPUT_NAMES`] order.
pub const VR_FIRST_OUTPUT: u32 = 1;
/// Value reference of the first parameter (`m1`); `m4 ks c4 k5 c_tire` follow.
pub const VR_FIRST_PARAMETER: u32 = 10;
/// Value reference of the Model-Exchange local `y_dot_shifted`; the four derivatives
/// `der(z)` … `der(y_dot_shifted)` follow in state order.
pub const VR_Y_DOT_SHIFTED: u32 = 16;
/// Value reference of the parameter `tire_contact` (0 bonded, 1 slack), after the derivatives.
pub const VR_TIRE_CONTACT: u32 = 21;
/// Value reference of the local `tire_margin`, the event indicator (the table's last variable).
pub const VR_TIRE_MARGIN: u32 = 22;

/// The outputs in value-reference order (the core's names; the passive car has no m3 point).
pub const OUTPUT_NAMES: [&str; 9] = [
    "z",
    "z_dot",
    "z_ddot",
    "y",
    "y_dot",
    "travel",
    "damper_force",
    "spring1_force",
    "tire_force",
];

/// Index of each output in the core's [`suspension::Outputs::values`].
const CORE_INDEX: [usize; 9] = [0, 1, 2, 3, 4, 7, 8, 9, 11];

/// Table 1's passive car (ks = k1 assumed, no tyre damping: see [`PassiveParams`]).
const P: PassiveParams = TABLE_1_PASSIVE;

/// The variable table (value reference = index).
pub const VARIABLES: [Variable; 23] = [
    Variable::input(
        "x",
        0.0,
        Quantity::Displacement,
        "Road displacement under the tyre, up positive",
    ),
    Variable::output("z", "m", "Sprung-mass displacement from static equilibrium", &[])
        .on(&["z"], &[]),
    Variable::output("z_dot", "m/s", "Sprung-mass velocity", &[]).on(&["z_dot"], &[]),
    Variable::output("z_ddot", "m/s2", "Sprung-mass acceleration", &["x"])
        .on(&["z", "z_dot", "y", "y_dot_shifted"], &[]),
    Variable::output("y", "m", "Unsprung-mass displacement from static equilibrium", &[])
        .on(&["y"], &[]),
    Variable::output(
        "y_dot",
        "m/s",
        "Unsprung-mass velocity (a road jump changes it at once by c_tire*dx/m4)",
        &["x"],
    )
    .on(&["y_dot_shifted"], &[]),
    Variable::output("travel", "m", "Suspension travel z - y", &[]).on(&["z", "y"], &[]),
    Variable::output(
        "damper_force",
        "N",
        "Damper force c4*(z_dot - y_dot)",
        &["x"],
    )
    .on(&["z_dot", "y_dot_shifted"], &[]),
    Variable::output(
        "spring1_force",
        "N",
        "Suspension spring force ks*(z - y) (the core's spring1_force)",
        &[],
    )
    .on(&["z", "y"], &[]),
    Variable::output(
        "tire_force",
        "N",
        "Dynamic tyre force k5*(y - x) + c_tire*(y_dot - x_dot), tension positive",
        &["x"],
    )
    .on(&["y", "y_dot_shifted"], &[]),
    Variable::parameter("m1", P.m1, Quantity::Mass, "Sprung mass"),
    Variable::parameter("m4", P.m4, Quantity::Mass, "Unsprung mass"),
    Variable::parameter(
        "ks",
        P.ks,
        Quantity::Stiffness,
        "Suspension spring (not given by the paper: k1 = 5190 N/m like for like; k1 + k2 = 54240 N/m is the CS car's locked stiffness)",
    ),
    Variable::parameter("c4", P.c4, Quantity::Damping, "Suspension damping"),
    Variable::parameter("k5", P.k5, Quantity::Stiffness, "Tyre rate"),
    Variable::parameter(
        "c_tire",
        P.c_tire,
        Quantity::Damping,
        "Tyre damping (not in the paper: 0)",
    ),
    Variable::local(
        "y_dot_shifted",
        "m/s",
        "Continuous state y_dot - (c_tire/m4)*x: the wheel velocity the solver integrates (continuous across a road jump)",
    ),
    Variable::derivative("der(z)", "z", "m/s", "Derivative of z").on(&["z_dot"], &[]),
    Variable::derivative("der(z_dot)", "z_dot", "m/s2", "Derivative of z_dot")
        .on(&["z", "z_dot", "y", "y_dot_shifted"], &["x"]),
    Variable::derivative("der(y)", "y", "m/s", "Derivative of y").on(&["y_dot_shifted"], &["x"]),
    Variable::derivative(
        "der(y_dot_shifted)",
        "y_dot_shifted",
        "m/s2",
        "Derivative of y_dot_shifted",
    )
    .on(&["z", "z_dot", "y", "y_dot_shifted"], &["x"]),
    Variable::parameter(
        "tire_contact",
        0.0,
        Quantity::Switch,
        "Tyre contact: 0 = bonded (the linear tyre, which pulls when the wheel would lift); 1 = slack (the wheel leaves the road instead of pulling; tire_force then reads the static load; in Model Exchange its contact switches are state events of the indicator tire_margin)",
    ),
    Variable::local(
        "tire_margin",
        "N",
        "Event indicator of the slack tyre (Model Exchange's one state event) [N]: on the road the tyre's compressive force, static load (m1 + m4)*g - tire_force (crosses 0 at lift-off); in the air max(k5*(y - x) - static load, tire_force - static load), how far the tyre is from pushing again (compressed, and its spring and damper force positive; crosses 0 downwards at landing). With the bonded tyre (tire_contact = 0) the static load, constant: it never crosses zero",
    ),
];

/// Model Exchange's continuous states: the core's state order `[z, ż, y, ẏ − (c_tire/m4)·x]`.
pub const STATES: [&str; 4] = ["z", "z_dot", "y", "y_dot_shifted"];

/// The model's description.
pub static INFO: ModelInfo = ModelInfo {
    identifier: "PassiveQuarterCar",
    description: "Passive 2-DOF quarter car, the paper's comparison (spring ks and damper c4 between m1 and m4; tyre k5, c_tire), exact first-order-hold solver",
    variables: &VARIABLES,
    default_experiment: (0.0, 2.0, 0.001),
    states: &STATES,
    co_simulation_only: false,
    event_indicator: Some(VR_TIRE_MARGIN),
};

/// What the passive car adds to [`LinearCar`]: its table and its parameters.
#[derive(Debug, Default)]
pub struct PassiveSpec;

impl CarSpec<4> for PassiveSpec {
    type Core = PassiveModel;
    const INFO: &'static ModelInfo = &INFO;
    const VR_X: u32 = VR_X;
    // The damper is the parameter c4.
    const VR_DAMPER: Option<u32> = None;
    const VR_FIRST_OUTPUT: u32 = VR_FIRST_OUTPUT;
    const OUTPUTS: &'static [usize] = &CORE_INDEX;
    const VR_Y_DOT_SHIFTED: u32 = VR_Y_DOT_SHIFTED;
    const VR_TIRE_CONTACT: u32 = VR_TIRE_CONTACT;
    const VR_TIRE_MARGIN: u32 = VR_TIRE_MARGIN;
    const NAME: &'static str = "passive-car";

    fn core(values: &[f64]) -> Result<PassiveModel, String> {
        let p = |i: u32| values[(VR_FIRST_PARAMETER + i) as usize];
        let params = PassiveParams {
            m1: p(0),
            m4: p(1),
            ks: p(2),
            c4: p(3),
            k5: p(4),
            c_tire: p(5),
        };
        params.validate().map_err(|e| e.to_string())?;
        Ok(PassiveModel::new(params))
    }
}

/// The passive car behind the FMU: the core's exact solver, once configured.
pub type PassiveFmu = LinearCar<PassiveSpec, 4>;

#[cfg(test)]
mod tests {
    use super::*;

    /// The event indicator's description is in the passive car's symbols (m1, m4, k5, …): the
    /// tyre is k5 here (k3 is the CS car's), and every symbol it names is one of this FMU's
    /// variables or the road's x, y and g.
    #[test]
    fn tire_margin_is_described_in_the_passive_symbols() {
        let v = VARIABLES[VR_TIRE_MARGIN as usize];
        assert_eq!(v.name, "tire_margin");
        assert!(v.description.contains("k5*(y - x)"), "{}", v.description);
        let names: Vec<&str> = VARIABLES.iter().map(|v| v.name).collect();
        let symbols = v
            .description
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|w| {
                let mut c = w.chars();
                matches!(c.next(), Some('k' | 'm' | 'c'))
                    && c.next().is_some_and(|d| d.is_ascii_digit())
            });
        for s in symbols {
            assert!(names.contains(&s), "`{s}` is not a passive FMU variable");
        }
    }
}
