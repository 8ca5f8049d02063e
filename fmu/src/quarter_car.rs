//! `ChangingStiffnessQuarterCar`: the paper's whole quarter car, road in, body motion out.
//! The equations and the exact solver are the core's ([`suspension::QuarterCarSolver`]).

use crate::car::{CarSpec, LinearCar, Solver, StepRoad};
use crate::model::Model;
use crate::variables::{ModelInfo, Quantity, Variable};
use nalgebra::{DMatrix, SVector};
use suspension::damper::{DamperTable, TravelStops};
use suspension::lift_off::TireContact;
use suspension::models::QuarterCarModel;
use suspension::nonlinear::{NonlinearCar, StiffSettings};
use suspension::{ChangingStiffnessModel, ChangingStiffnessParams};

/// Value reference of the road input `x`.
pub const VR_X: u32 = 0;
/// Value reference of the damper input `c1`.
pub const VR_C1: u32 = 1;
/// Value reference of the first output (`z`); the 12 outputs follow in the core's order.
pub const VR_FIRST_OUTPUT: u32 = 2;
/// Value reference of the first parameter (`m1`).
pub const VR_FIRST_PARAMETER: u32 = 14;
/// Value reference of the parameter `openings` (Table 2; 0: the `c1` input is used).
pub const VR_OPENINGS: u32 = 28;
/// Value reference of the parameter `tire_contact` (0 bonded, 1 slack).
pub const VR_TIRE_CONTACT: u32 = 29;
/// Value reference of the local `tire_margin`, the event indicator (the table's last variable).
pub const VR_TIRE_MARGIN: u32 = 67;
/// Value reference of `damper_points` (0: linear c1; n: the table of the first n points).
pub const VR_DAMPER_POINTS: u32 = 30;
/// Value reference of `damper_velocity_1`; the 16 velocities, then the 16 forces, follow.
pub const VR_DAMPER_VELOCITY_1: u32 = 31;
/// Value reference of `damper_force_1`.
pub const VR_DAMPER_FORCE_1: u32 = VR_DAMPER_VELOCITY_1 + TABLE_POINTS as u32;
/// Value reference of `stops` (0 none, 1 on); `stop_compression`, `stop_rebound`,
/// `stop_stiffness` follow.
pub const VR_STOPS: u32 = VR_DAMPER_FORCE_1 + TABLE_POINTS as u32;

/// Points of the damper table (the core's fixed-size table domain).
pub const TABLE_POINTS: usize = suspension::domain::MAX_FIXED_TABLE_POINTS;

/// The table's start forces: Table 1's linear damper c1·v at the start velocities, so that a
/// table of all 16 start points is the paper's linear damper.
const TABLE_FORCE: [f64; TABLE_POINTS] = {
    let mut f = [0.0; TABLE_POINTS];
    let mut i = 0;
    while i < TABLE_POINTS {
        f[i] = P.c1 * (-1.0 + i as f64 * 2.0 / (TABLE_POINTS - 1) as f64);
        i += 1;
    }
    f
};

/// Table 1, from the core (the start values of the parameters and of `c1`).
const P: ChangingStiffnessParams = suspension::params::TABLE_1_CS;

/// The variable table (value reference = index).
pub const VARIABLES: [Variable; 68] = [
    Variable::input(
        "x",
        0.0,
        Quantity::Displacement,
        "Road displacement under the tyre, up positive",
    ),
    Variable::input(
        "c1",
        P.c1,
        Quantity::Damping,
        "Variable damper coefficient c1 (Table 2: 2239.2128 at 2 orifice openings); ignored while the parameter openings is not 0",
    ),
    Variable::output(
        "z",
        "m",
        "Sprung-mass displacement from static equilibrium",
        &[],
    )
    .on(&["z"], &[]),
    Variable::output("z_dot", "m/s", "Sprung-mass velocity", &[]).on(&["z_dot"], &[]),
    Variable::output("z_ddot", "m/s2", "Sprung-mass acceleration", &[]).on(&["z", "z1", "y"], &[]),
    Variable::output(
        "y",
        "m",
        "Unsprung-mass displacement from static equilibrium",
        &[],
    )
    .on(&["y"], &[]),
    Variable::output(
        "y_dot",
        "m/s",
        "Unsprung-mass velocity (a road jump changes it at once by c2*dx/m2)",
        &["x"],
    )
    .on(&["y_dot_shifted"], &[]),
    Variable::output(
        "z1",
        "m",
        "Displacement of the m3 point between spring 2 and damper 1",
        &[],
    )
    .on(&["z1"], &[]),
    Variable::output("z1_dot", "m/s", "Velocity of the m3 point", &[]).on(&["z1_dot"], &[]),
    Variable::output("travel", "m", "Suspension travel z - y", &[]).on(&["z", "y"], &[]),
    Variable::output(
        "damper_force",
        "N",
        "Damper force c1*(z1_dot - y_dot)",
        &["x", "c1"],
    )
    .on(&["z1_dot", "y_dot_shifted"], &[]),
    Variable::output("spring1_force", "N", "Main spring force k1*(z - y)", &[]).on(&["z", "y"], &[]),
    Variable::output(
        "spring2_force",
        "N",
        "Central spring force k2*(z - z1)",
        &[],
    )
    .on(&["z", "z1"], &[]),
    Variable::output(
        "tire_force",
        "N",
        "Dynamic tyre force k3*(y - x) + c2*(y_dot - x_dot), tension positive",
        &["x"],
    )
    .on(&["y", "y_dot_shifted"], &[]),
    Variable::parameter("m1", P.m1, Quantity::Mass, "Sprung mass"),
    Variable::parameter("m2", P.m2, Quantity::Mass, "Unsprung mass"),
    Variable::parameter(
        "m3",
        P.m3,
        Quantity::Mass,
        "Mass between spring 2 and damper 1",
    ),
    Variable::parameter(
        "k1",
        P.k1,
        Quantity::Stiffness,
        "Peripheral (main) spring stiffness",
    ),
    Variable::parameter("k2", P.k2, Quantity::Stiffness, "Central spring stiffness"),
    Variable::parameter("k3", P.k3, Quantity::Stiffness, "Tyre rate"),
    Variable::parameter("c2", P.c2, Quantity::Damping, "Tyre damping"),
    // Model Exchange: the core's shifted state q = s - e*x (only the wheel velocity differs
    // from the physical state), so that a road jump is the exact c2 impulse and no road
    // velocity is needed.
    Variable::local(
        "y_dot_shifted",
        "m/s",
        "Continuous state y_dot - (c2/m2)*x: the wheel velocity the solver integrates (continuous across a road jump)",
    ),
    Variable::derivative("der(z)", "z", "m/s", "Derivative of z").on(&["z_dot"], &[]),
    Variable::derivative("der(z_dot)", "z_dot", "m/s2", "Derivative of z_dot")
        .on(&["z", "z1", "y"], &[]),
    Variable::derivative("der(z1)", "z1", "m/s", "Derivative of z1").on(&["z1_dot"], &[]),
    Variable::derivative("der(z1_dot)", "z1_dot", "m/s2", "Derivative of z1_dot")
        .on(&["z", "z1", "z1_dot", "y_dot_shifted"], &["x", "c1"]),
    Variable::derivative("der(y)", "y", "m/s", "Derivative of y").on(&["y_dot_shifted"], &["x"]),
    Variable::derivative(
        "der(y_dot_shifted)",
        "y_dot_shifted",
        "m/s2",
        "Derivative of y_dot_shifted",
    )
    .on(&["z", "z1_dot", "y", "y_dot_shifted"], &["x", "c1"]),
    Variable::parameter(
        "openings",
        0.0,
        Quantity::Openings,
        "Orifice openings (Table 2): 0 = the damper is the input c1; 2, 4, 6, 8 or 10 = the damper is Table 2's c1 for that count for the whole run (the input c1 is then ignored)",
    ),
    Variable::parameter(
        "tire_contact",
        0.0,
        Quantity::Switch,
        "Tyre contact: 0 = bonded (the paper's linear tyre, which pulls when the wheel would lift); 1 = slack (the wheel leaves the road instead of pulling; tire_force then reads the static load; in Model Exchange its contact switches are state events of the indicator tire_margin)",
    ),
    Variable::parameter(
        "damper_points",
        0.0,
        Quantity::TablePoints,
        "Damper law: 0 = linear, c1 (the paper's); n = 2..16 = the table of the first n points (damper_velocity_i, damper_force_i), piecewise linear, continued with the end slopes (the core's `table` law; the input c1 is then ignored, and the run uses the core's stiff nonlinear solver)",
    ),
    Variable::parameter(
        "damper_velocity_1",
        -1.0,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 1 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_2",
        -0.8666666666666667,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 2 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_3",
        -0.7333333333333334,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 3 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_4",
        -0.6,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 4 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_5",
        -0.4666666666666667,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 5 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_6",
        -0.33333333333333337,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 6 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_7",
        -0.19999999999999996,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 7 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_8",
        -0.06666666666666665,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 8 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_9",
        0.06666666666666665,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 9 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_10",
        0.19999999999999996,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 10 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_11",
        0.33333333333333326,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 11 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_12",
        0.46666666666666656,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 12 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_13",
        0.6000000000000001,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 13 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_14",
        0.7333333333333334,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 14 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_15",
        0.8666666666666667,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 15 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_velocity_16",
        1.0,
        Quantity::Velocity,
        "Damper table: velocity z1_dot - y_dot of point 16 (strictly increasing over the points used)",
    ),
    Variable::parameter(
        "damper_force_1",
        TABLE_FORCE[0],
        Quantity::Force,
        "Damper table: force at damper_velocity_1 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_2",
        TABLE_FORCE[1],
        Quantity::Force,
        "Damper table: force at damper_velocity_2 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_3",
        TABLE_FORCE[2],
        Quantity::Force,
        "Damper table: force at damper_velocity_3 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_4",
        TABLE_FORCE[3],
        Quantity::Force,
        "Damper table: force at damper_velocity_4 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_5",
        TABLE_FORCE[4],
        Quantity::Force,
        "Damper table: force at damper_velocity_5 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_6",
        TABLE_FORCE[5],
        Quantity::Force,
        "Damper table: force at damper_velocity_6 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_7",
        TABLE_FORCE[6],
        Quantity::Force,
        "Damper table: force at damper_velocity_7 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_8",
        TABLE_FORCE[7],
        Quantity::Force,
        "Damper table: force at damper_velocity_8 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_9",
        TABLE_FORCE[8],
        Quantity::Force,
        "Damper table: force at damper_velocity_9 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_10",
        TABLE_FORCE[9],
        Quantity::Force,
        "Damper table: force at damper_velocity_10 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_11",
        TABLE_FORCE[10],
        Quantity::Force,
        "Damper table: force at damper_velocity_11 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_12",
        TABLE_FORCE[11],
        Quantity::Force,
        "Damper table: force at damper_velocity_12 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_13",
        TABLE_FORCE[12],
        Quantity::Force,
        "Damper table: force at damper_velocity_13 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_14",
        TABLE_FORCE[13],
        Quantity::Force,
        "Damper table: force at damper_velocity_14 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_15",
        TABLE_FORCE[14],
        Quantity::Force,
        "Damper table: force at damper_velocity_15 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "damper_force_16",
        TABLE_FORCE[15],
        Quantity::Force,
        "Damper table: force at damper_velocity_16 (tension positive, as damper_force)",
    ),
    Variable::parameter(
        "stops",
        0.0,
        Quantity::Switch,
        "Travel stops: 0 = none (the paper's); 1 = elastic stops beyond stop_compression and stop_rebound of travel z - y (the core's [changing_stiffness.stops]; the run uses the core's stiff nonlinear solver)",
    ),
    Variable::parameter(
        "stop_compression",
        0.05,
        Quantity::Displacement,
        "Travel stops: clearance in compression (travel below the static position), > 0",
    ),
    Variable::parameter(
        "stop_rebound",
        0.05,
        Quantity::Displacement,
        "Travel stops: clearance in rebound (travel above the static position), > 0",
    ),
    Variable::parameter(
        "stop_stiffness",
        100000.0,
        Quantity::Stiffness,
        "Travel stops: stiffness beyond the clearances",
    ),
    Variable::local(
        "tire_margin",
        "N",
        "Event indicator of the slack tyre (Model Exchange's one state event) [N]: on the road the tyre's compressive force, static load - tire_force (crosses 0 at lift-off); in the air max(tyre spring force - static load, tire_force - static load), how far the tyre is from pushing again (compressed, and its spring and damper force positive; crosses 0 downwards at landing). With the bonded tyre (tire_contact = 0) the static load, constant: it never crosses zero",
    ),
];

/// The model's description.
pub static INFO: ModelInfo = ModelInfo {
    identifier: "ChangingStiffnessQuarterCar",
    description: "Changing-stiffness 3-DOF quarter car (spring k1 in parallel with spring k2 - mass m3 - variable damper c1; tyre k3, c2), exact first-order-hold solver",
    variables: &VARIABLES,
    default_experiment: (0.0, 2.0, 0.001),
    states: &STATES,
    co_simulation_only: false,
    event_indicator: Some(VR_TIRE_MARGIN),
};

/// Model Exchange's continuous states: the core's state order `[z, ż, z1, ż1, y, ẏ − (c2/m2)·x]`.
pub const STATES: [&str; 6] = ["z", "z_dot", "z1", "z1_dot", "y", "y_dot_shifted"];

/// What the changing-stiffness car adds to [`LinearCar`]: its table and its parameters.
#[derive(Debug, Default)]
pub struct CsSpec;

impl CarSpec<6> for CsSpec {
    type Core = ChangingStiffnessModel;
    const INFO: &'static ModelInfo = &INFO;
    const VR_X: u32 = VR_X;
    const VR_DAMPER: Option<u32> = Some(VR_C1);
    const VR_FIRST_OUTPUT: u32 = VR_FIRST_OUTPUT;
    const OUTPUTS: &'static [usize] = &[0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11];
    const VR_TIRE_CONTACT: u32 = VR_TIRE_CONTACT;
    const VR_TIRE_MARGIN: u32 = VR_TIRE_MARGIN;
    const VR_Y_DOT_SHIFTED: u32 = VR_Y_DOT_SHIFTED;
    const NAME: &'static str = "quarter-car";

    fn core(values: &[f64]) -> Result<ChangingStiffnessModel, String> {
        let params = params_from(values)?;
        params.validate().map_err(|e| e.to_string())?;
        Ok(ChangingStiffnessModel::new(params))
    }
}

/// Value reference of the first Model-Exchange local (`y_dot_shifted`); the six derivatives
/// `der(z)` … `der(y_dot_shifted)` follow in state order.
pub const VR_Y_DOT_SHIFTED: u32 = 21;

/// The quarter car behind the FMU: the linear car (the core solver, once configured, and the
/// slack tyre if `tire_contact` = 1), and the core's nonlinear car with a table or stops.
#[derive(Debug, Default)]
pub struct QuarterCarFmu {
    /// The linear car: the core's solver and the tyre contact (with a nonlinear car it carries
    /// the state only).
    car: LinearCar<CsSpec, 6>,
    /// `openings` is set: the input `c1` is ignored.
    openings: bool,
    /// The core's nonlinear car when a damper table or stops are configured (the solver then
    /// only carries the state).
    nonlinear: Option<NonlinearCar>,
}

/// The damper the model runs with: Table 2's c1 for `openings` if set (the core's mapping),
/// else the input `c1`.
fn damper_from(values: &[f64]) -> Result<f64, String> {
    crate::model::damper_for_openings(values[VR_OPENINGS as usize], values[VR_C1 as usize])
}

/// Whether `openings` is set (the input `c1` is then ignored).
fn openings_set(values: &[f64]) -> bool {
    values[VR_OPENINGS as usize] != 0.0
}

fn params_from(values: &[f64]) -> Result<ChangingStiffnessParams, String> {
    let p = |i: u32| values[(VR_FIRST_PARAMETER + i) as usize];
    Ok(ChangingStiffnessParams {
        m1: p(0),
        m2: p(1),
        m3: p(2),
        k1: p(3),
        k2: p(4),
        k3: p(5),
        c1: damper_from(values)?,
        c2: p(6),
    })
}

/// What a model is configured with besides its state: the parameters, the tyre contact and
/// a nonlinear damper law or travel stops.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    params: ChangingStiffnessParams,
    contact: TireContact,
    openings: bool,
    /// A damper table or stops: the table (`None`: `params.c1`) and the stops of the core's
    /// nonlinear car.
    nonlinear: Option<(Option<DamperTable>, Option<TravelStops>)>,
}

/// The damper table of `values` (`None`: `damper_points` = 0, the linear damper).
fn table_from(values: &[f64]) -> Option<DamperTable> {
    // The FMI layer has checked it against Quantity::TablePoints: 0 or 2..=16.
    let n = values[VR_DAMPER_POINTS as usize] as usize;
    (n > 0).then(|| {
        let v = VR_DAMPER_VELOCITY_1 as usize;
        let f = VR_DAMPER_FORCE_1 as usize;
        DamperTable {
            velocity: values[v..v + n].to_vec(),
            force: values[f..f + n].to_vec(),
        }
    })
}

fn stops_from(values: &[f64]) -> Option<TravelStops> {
    let p = |i: u32| values[(VR_STOPS + i) as usize];
    (p(0) == 1.0).then(|| TravelStops {
        compression: p(1),
        rebound: p(2),
        stiffness: p(3),
    })
}

fn config_from(values: &[f64]) -> Result<Config, String> {
    let params = params_from(values)?;
    let contact = LinearCar::<CsSpec, 6>::contact_from(values)?;
    let table = table_from(values);
    let stops = stops_from(values);
    if table.is_some() && openings_set(values) {
        return Err(
            "openings and a damper table (damper_points > 0) exclude each other: \
                    set one of them"
                .into(),
        );
    }
    let nonlinear = match (table, stops) {
        (None, None) => None,
        (table, stops) => Some((table, stops)),
    };
    if nonlinear.is_some() && contact == TireContact::Slack {
        return Err(
            "the slack tyre (tire_contact = 1) runs with the linear damper and no \
                    stops only (the core's slack tyre is linear)"
                .into(),
        );
    }
    Ok(Config {
        params,
        contact,
        openings: openings_set(values),
        nonlinear,
    })
}

/// The stiff solver's settings for one communication step: the core's defaults (BDF, rtol
/// 1e-9, atol 1e-12) with at most 10⁵ steps, so that no fmi2DoStep can run away.
fn stiff_settings() -> StiffSettings {
    StiffSettings {
        max_steps: 100_000,
        ..StiffSettings::default()
    }
}

impl QuarterCarFmu {
    /// Builds (or keeps) the solver and the slack tyre for `config`; the slack tyre starts in
    /// contact.
    fn build(&mut self, config: &Config) -> Result<&mut Solver<CsSpec, 6>, String> {
        self.nonlinear = match &config.nonlinear {
            None => None,
            Some((table, stops)) => match self.nonlinear.take() {
                Some(car)
                    if car.params() == &config.params
                        && car.table() == table.as_ref()
                        && car.stops() == stops.as_ref() =>
                {
                    Some(car)
                }
                _ => Some(
                    NonlinearCar::new(&config.params, table.as_ref(), stops.as_ref())
                        .map_err(|e| e.to_string())?,
                ),
            },
        };
        config.params.validate().map_err(|e| e.to_string())?;
        self.car
            .build_with(ChangingStiffnessModel::new(config.params), config.contact)
    }

    fn config(&self) -> Option<Config> {
        // The nonlinear car's c1 follows the input c1 as the solver's does (a table ignores it).
        self.car.get().map(|s| Config {
            params: s.model().params,
            contact: self.car.contact(),
            openings: self.openings,
            nonlinear: self
                .nonlinear
                .as_ref()
                .map(|car| (car.table().cloned(), car.stops().copied())),
        })
    }

    /// A nonlinear step of `h`, the road going linearly to `x_end` at `x_dot`: the core's stiff
    /// solver on the shifted state (the same shift as the linear solver's, which keeps it).
    fn step_nonlinear(&mut self, h: f64, x_end: f64, x_dot: f64) -> Result<(), String> {
        let (Ok(solver), Some(car)) = (self.car.solver_mut(), self.nonlinear.as_ref()) else {
            return Err("model not configured".into());
        };
        suspension::solver::check_step(h).map_err(|e| e.to_string())?;
        suspension::solver::check_road(x_end, x_dot).map_err(|e| e.to_string())?;
        let mut snap = solver.snapshot();
        let t0 = snap.time;
        let road = StepRoad {
            t0,
            x0: snap.x,
            x1: x_end,
            x_dot,
            h,
        };
        let q: [f64; 6] = snap.q.into();
        let (q, _) = car
            .advance(&q, &road, t0, t0 + h, &stiff_settings())
            .map_err(|e| e.to_string())?;
        snap.q = SVector::<f64, 6>::from_column_slice(&q);
        snap.x = x_end;
        snap.x_dot = x_dot;
        snap.time = t0 + h;
        suspension::solver::check_state(&snap.q, snap.time).map_err(|e| e.to_string())?;
        solver.restore(&snap).map_err(|e| e.to_string())
    }

    /// A step of the nonlinear car (out of the linear step's path).
    #[inline(never)]
    fn step_other(&mut self, h: f64, end: &[f64], derivatives: &[f64]) -> Result<(), String> {
        self.step_nonlinear(h, end[VR_X as usize], derivatives[VR_X as usize])
    }

    /// [`Self::step_other`] with the road held where it is.
    #[inline(never)]
    fn held_other(&mut self, h: f64) -> Result<(), String> {
        let x = self.car.solver()?.road();
        self.step_nonlinear(h, x, 0.0)
    }

    /// The nonlinear car's q̇ now, at the solver's shifted state and road height (ẋ does not
    /// enter it: the shift takes the tyre damping's ẋ out).
    fn nonlinear_q_dot(car: &NonlinearCar, s: &Solver<CsSpec, 6>) -> SVector<f64, 6> {
        let snap = s.snapshot();
        let q: [f64; 6] = snap.q.into();
        // The core's shifted right-hand side, the one its stiff solver integrates.
        SVector::<f64, 6>::from(car.shifted_q_dot(&q, snap.x))
    }

    /// The nonlinear car's Jacobian (see [`Model::jacobian`]), exact on each piece of the
    /// damper table and the stops (the core's [`NonlinearCar::jacobian_times`]): the linear
    /// car's, with the rows that the table and the stops enter (the derivatives, `z_ddot`,
    /// `damper_force`) replaced.
    fn nonlinear_jacobian(&self, car: &NonlinearCar) -> DMatrix<f64> {
        let mut j = self.car.linear_jacobian();
        let Ok(solver) = self.car.solver() else {
            return j;
        };
        let snap = solver.snapshot();
        let lin = solver.model().linear_model(snap.damper);
        let q: [f64; 6] = snap.q.into();
        let s = car.physical_state(&q, snap.x);
        let unit = |k: usize| -> [f64; 6] { std::array::from_fn(|i| f64::from(i == k)) };
        let e: [f64; 6] = lin.e.into();
        // Columns 0..6 the states (∂s/∂q = I), 6 the road x at fixed q (s moves by e, and the
        // tyre spring's k3·x enters through b).
        let first_der = (VR_Y_DOT_SHIFTED + 1) as usize;
        let z_ddot = (VR_FIRST_OUTPUT + 2) as usize;
        let damper_force = (VR_FIRST_OUTPUT + 8) as usize;
        let slope = car
            .table()
            .map_or(car.params().c1, |t| t.slope(car.damper_velocity(&s)));
        for (col, v) in (0..6).map(unit).chain([e]).enumerate() {
            let mut jv = car.jacobian_times(&s, &v);
            if col == 6 {
                for (d, b) in jv.iter_mut().zip(lin.b.iter()) {
                    *d += b;
                }
            }
            for r in 0..6 {
                j[(first_der + r, col)] = jv[r];
            }
            // z̈ is ṡ[1]; the damper force is the law at the damper velocity.
            j[(z_ddot, col)] = jv[1];
            j[(damper_force, col)] = slope * car.damper_velocity(&v);
        }
        if car.table().is_some() {
            // The table rules: the input c1 is ignored.
            j.column_mut(7).fill(0.0);
        }
        j
    }
}

impl Model for QuarterCarFmu {
    /// The configuration (a failed reconfiguration may have replaced the solver) and the
    /// linear car's snapshot (the solver's, and whether the slack tyre's wheel is in the air).
    type Snapshot = (Config, <LinearCar<CsSpec, 6> as Model>::Snapshot);
    const INFO: &'static ModelInfo = &INFO;

    fn configure(&mut self, values: &[f64]) -> Result<(), String> {
        let config = config_from(values)?;
        self.openings = config.openings;
        let x0 = values[VR_X as usize];
        self.build(&config)?;
        self.car
            .settle(ChangingStiffnessModel::new(config.params), x0)?;
        if let Some(car) = &self.nonlinear {
            // The nonlinear car's own static equilibrium (a table's force at rest may be
            // nonzero: a gas force), as the core's nonlinear run starts.
            let s0 = car.static_equilibrium(x0).map_err(|e| e.to_string())?;
            let q0 = car.shifted_state(&s0, x0);
            let solver = self.car.solver_mut()?;
            let mut snap = solver.snapshot();
            snap.q = SVector::<f64, 6>::from_column_slice(&q0);
            solver.restore(&snap).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    fn set_input(&mut self, vr: u32, value: f64, derivative: f64) -> Result<(), String> {
        if vr == VR_C1 && !self.openings {
            if let Some(car) = &self.nonlinear {
                // The nonlinear car's c1 follows the input as the solver's does (a table
                // ignores it in the dynamics); built first, so a refused c1 changes neither.
                let car = car.with_damper(value).map_err(|e| e.to_string())?;
                self.car.set_input(vr, value, derivative)?;
                self.nonlinear = Some(car);
                return Ok(());
            }
        }
        match vr {
            // Table 2's c1 rules while openings is set.
            VR_C1 if self.openings => self.car.solver().map(|_| ()),
            _ => self.car.set_input(vr, value, derivative),
        }
    }

    fn output(&self, vr: u32) -> f64 {
        let Some(s) = self.car.get() else {
            return f64::NAN;
        };
        let first_der = VR_Y_DOT_SHIFTED + 1;
        match &self.nonlinear {
            // The linear car, with its tyre contact.
            None => self.car.output(vr),
            Some(car) => match vr.checked_sub(VR_FIRST_OUTPUT) {
                Some(i) if i < 12 => {
                    let snap = s.snapshot();
                    let q: [f64; 6] = snap.q.into();
                    car.outputs(&car.physical_state(&q, snap.x), snap.x, snap.x_dot)
                        .values()[i as usize]
                }
                _ => match vr.checked_sub(first_der) {
                    Some(i) if i < 6 => Self::nonlinear_q_dot(car, s)[i as usize],
                    _ => self.car.linear_output(vr),
                },
            },
        }
    }

    // The linear step is the hot path of fmi2DoStep: one function with the glue.
    #[inline(always)]
    fn step(&mut self, h: f64, end: &[f64], derivatives: &[f64]) -> Result<(), String> {
        if self.nonlinear.is_some() {
            return self.step_other(h, end, derivatives);
        }
        self.car.step(h, end, derivatives)
    }

    #[inline(always)]
    fn held_step(&mut self, h: f64) -> crate::model::HeldStep {
        if self.nonlinear.is_some() {
            return self.held_other(h).map_err(crate::model::boxed);
        }
        self.car.held_step(h)
    }

    fn snapshot(&self) -> Option<Self::Snapshot> {
        self.config().zip(self.car.snapshot())
    }

    fn restore(&mut self, snapshot: Option<&Self::Snapshot>) {
        match snapshot {
            // A configuration and a snapshot the model had: they always rebuild and restore.
            Some((config, car)) => {
                self.openings = config.openings;
                let _ = self.build(config);
                self.car.restore(Some(car));
            }
            None => {
                self.car.clear();
                self.nonlinear = None;
            }
        }
    }

    fn save(&self) -> Vec<f64> {
        // The slack tyre's contact is the linear car's last number.
        self.car.save()
    }

    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String> {
        if data.is_empty() {
            self.car.clear();
            self.nonlinear = None;
            return Ok(());
        }
        let config = config_from(values)?;
        self.openings = config.openings;
        self.build(&config)?;
        self.car.load_saved(values, data)
    }

    fn states(&self, x: &mut [f64]) {
        self.car.states(x)
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        self.car.set_states(x)
    }

    fn derivatives(&self, dx: &mut [f64]) {
        match (&self.nonlinear, self.car.get()) {
            (Some(car), Some(s)) => dx.copy_from_slice(Self::nonlinear_q_dot(car, s).as_slice()),
            (None, _) => self.car.derivatives(dx),
            _ => dx.fill(f64::NAN),
        }
    }

    fn linearizable(&self) -> Result<(), String> {
        self.car.linearizable()
    }

    fn event_indicators(&self, z: &mut [f64]) {
        // With a table or stops the tyre is bonded (the slack tyre is refused there): the
        // linear car's constant indicator.
        self.car.event_indicators(z)
    }

    fn update_discrete_states(&mut self) -> Result<bool, String> {
        self.car.update_discrete_states()
    }

    fn jacobian(&self) -> DMatrix<f64> {
        let mut j = match &self.nonlinear {
            Some(car) => self.nonlinear_jacobian(car),
            None => self.car.linear_jacobian(),
        };
        if self.openings {
            // The input c1 is ignored: nothing depends on it.
            j.column_mut(7).fill(0.0);
        }
        j
    }
}
