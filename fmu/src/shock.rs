//! `ChangingStiffnessShock`: the suspension element alone between a chassis mount and a wheel
//! mount. The equations and the exact solver are the core's ([`suspension::shock`]).

use crate::model::Model;
use crate::variables::{ModelInfo, Quantity, Variable};
use nalgebra::{DMatrix, SVector};
use suspension::params::TABLE_1_CS;
use suspension::shock::{
    ChangingStiffnessShock, MountMotion, ShockParams, ShockSnapshot, TABLE_1_SHOCK,
};

/// Value reference of the damper input `c1`.
pub const VR_C1: u32 = 0;
/// Value reference of `x_chassis`; `v_chassis`, `x_wheel`, `v_wheel` follow.
pub const VR_X_CHASSIS: u32 = 1;
/// Value reference of the first output (`f_chassis`); six outputs follow in [`OUTPUT_NAMES`] order.
pub const VR_FIRST_OUTPUT: u32 = 5;
/// Value reference of the first parameter (`m3`); `k1`, `k2`, `preload` follow.
pub const VR_FIRST_PARAMETER: u32 = 11;
/// Value reference of the parameter `openings` (Table 2; 0: the `c1` input is used).
pub const VR_OPENINGS: u32 = 17;

/// The outputs in value-reference order (the core element's names).
pub const OUTPUT_NAMES: [&str; 6] = suspension::shock::OUTPUT_NAMES;

/// The variable table (value reference = index).
pub const VARIABLES: [Variable; 18] = [
    Variable::input("c1", TABLE_1_CS.c1, Quantity::Damping, "Variable damper coefficient c1 (Table 2: 2239.2128 at 2 orifice openings); ignored while the parameter openings is not 0"),
    Variable::input("x_chassis", 0.0, Quantity::Displacement, "Chassis mount displacement along the strut axis from the design position, up positive"),
    Variable::input("v_chassis", 0.0, Quantity::Velocity, "Chassis mount velocity along the strut axis"),
    Variable::input("x_wheel", 0.0, Quantity::Displacement, "Wheel mount displacement along the strut axis from the design position, up positive"),
    Variable::input("v_wheel", 0.0, Quantity::Velocity, "Wheel mount velocity along the strut axis"),
    Variable::output("f_chassis", "N", "Force on the chassis mount along the axis, up positive: -k1*travel - k2*(x_chassis - z1) + preload", &["x_chassis", "x_wheel"]).on(&["z1"], &[]),
    Variable::output("f_wheel", "N", "Force on the wheel mount along the axis, up positive: k1*travel + c1*(z1_dot - v_wheel) - preload", &["c1", "x_chassis", "x_wheel", "v_wheel"]).on(&["z1_dot"], &[]),
    Variable::output("z1", "m", "Displacement of m3", &[]).on(&["z1"], &[]),
    Variable::output("z1_dot", "m/s", "Velocity of m3", &[]).on(&["z1_dot"], &[]),
    Variable::output("damper_force", "N", "Damper force c1*(z1_dot - v_wheel)", &["c1", "v_wheel"]).on(&["z1_dot"], &[]),
    Variable::output("travel", "m", "Suspension travel x_chassis - x_wheel", &["x_chassis", "x_wheel"]),
    Variable::parameter("m3", TABLE_1_SHOCK.m3, Quantity::Mass, "Mass between spring 2 and damper 1"),
    Variable::parameter("k1", TABLE_1_SHOCK.k1, Quantity::Stiffness, "Peripheral (main) spring stiffness"),
    Variable::parameter("k2", TABLE_1_SHOCK.k2, Quantity::Stiffness, "Central spring stiffness"),
    Variable::parameter("preload", TABLE_1_SHOCK.preload, Quantity::Force, "Main-spring force at the design position, compression positive (the static load it carries under gravity)"),
    Variable::derivative("der(z1)", "z1", "m/s", "Derivative of z1").on(&["z1_dot"], &[]),
    Variable::derivative("der(z1_dot)", "z1_dot", "m/s2", "Derivative of z1_dot").on(&["z1", "z1_dot"], &["c1", "x_chassis", "v_wheel"]),
    Variable::parameter("openings", 0.0, Quantity::Openings, "Orifice openings (Table 2): 0 = the damper is the input c1; 2, 4, 6, 8 or 10 = the damper is Table 2's c1 for that count for the whole run (the input c1 is then ignored)"),
];

/// The model's description.
pub static INFO: ModelInfo = ModelInfo {
    identifier: "ChangingStiffnessShock",
    description: "Changing-stiffness shock absorber element (spring k1 in parallel with spring k2 - mass m3 - variable damper c1) between a chassis and a wheel mount, exact first-order-hold solver",
    variables: &VARIABLES,
    default_experiment: (0.0, 1.0, 0.001),
    states: &["z1", "z1_dot"],
    co_simulation_only: false,
    event_indicator: None,
};

/// Value reference of `der(z1)`; `der(z1_dot)` follows.
pub const VR_FIRST_DERIVATIVE: u32 = 15;
/// Value references of the continuous states `z1`, `z1_dot` (outputs).
pub const VR_STATES: [u32; 2] = [7, 8];

/// The shock behind the FMU: the core element, once configured.
#[derive(Debug, Default)]
pub struct ShockFmu {
    shock: Option<ChangingStiffnessShock>,
    /// `openings` is set: the input `c1` is ignored.
    openings: bool,
}

/// The damper the element runs with: Table 2's c1 for `openings` if set (the core's
/// mapping), else the input `c1`.
fn c1_from(values: &[f64]) -> Result<f64, String> {
    crate::model::damper_for_openings(values[VR_OPENINGS as usize], values[VR_C1 as usize])
}

fn params_from(values: &[f64]) -> ShockParams {
    let p = |i: u32| values[(VR_FIRST_PARAMETER + i) as usize];
    ShockParams {
        m3: p(0),
        k1: p(1),
        k2: p(2),
        preload: p(3),
    }
}

fn mounts_from(values: &[f64]) -> MountMotion {
    let at = |i: u32| values[(VR_X_CHASSIS + i) as usize];
    MountMotion {
        x_chassis: at(0),
        v_chassis: at(1),
        x_wheel: at(2),
        v_wheel: at(3),
    }
}

/// The element for `params`, reusing `current` (and its cached discretisations) when they are
/// its parameters: fmi2SetFMUstate reconfigures on every call, and a fresh element would redo
/// the matrix exponential.
fn shock_for(
    current: &mut Option<ChangingStiffnessShock>,
    params: ShockParams,
    c1: f64,
) -> Result<&mut ChangingStiffnessShock, String> {
    params.validate().map_err(|e| e.to_string())?;
    if !current.as_ref().is_some_and(|s| *s.params() == params) {
        *current = Some(ChangingStiffnessShock::new(params, c1).map_err(|e| e.to_string())?);
    }
    Ok(current.as_mut().expect("just set"))
}

/// The mount inputs that drive m3 in the core's [`ChangingStiffnessShock::linear_dynamics`]:
/// (z, ẏ) = (x_chassis, v_wheel).
fn drive(m: &MountMotion) -> SVector<f64, 2> {
    SVector::<f64, 2>::new(m.x_chassis, m.v_wheel)
}

impl ShockFmu {
    fn shock(&self) -> Result<&ChangingStiffnessShock, String> {
        self.shock
            .as_ref()
            .ok_or_else(|| "model not configured".into())
    }

    fn shock_mut(&mut self) -> Result<&mut ChangingStiffnessShock, String> {
        self.shock
            .as_mut()
            .ok_or_else(|| "model not configured".into())
    }

    /// d/dt (z1, ż1) from the core's linear dynamics of `s`.
    fn m3_dot(s: &ChangingStiffnessShock) -> SVector<f64, 2> {
        let (a, b) = s.linear_dynamics();
        a * s.state() + b * drive(&s.mounts())
    }

    /// The outputs in value-reference order.
    fn outputs_of(s: &ChangingStiffnessShock) -> [f64; 6] {
        let o = s.outputs();
        [
            o.f_chassis,
            o.f_wheel,
            o.z1,
            o.z1_dot,
            o.damper_force,
            o.travel,
        ]
    }
}

impl Model for ShockFmu {
    /// The parameters (a failed reconfiguration may have replaced the element), the
    /// element's snapshot and whether `openings` is set.
    type Snapshot = (ShockParams, ShockSnapshot, bool);
    const INFO: &'static ModelInfo = &INFO;

    fn configure(&mut self, values: &[f64]) -> Result<(), String> {
        let c1 = c1_from(values)?;
        self.openings = values[VR_OPENINGS as usize] != 0.0;
        let s = shock_for(&mut self.shock, params_from(values), c1)?;
        s.reset();
        s.set_c1(c1).map_err(|e| e.to_string())?;
        s.set_mounts(mounts_from(values))
            .map_err(|e| e.to_string())?;
        s.settle();
        Ok(())
    }

    fn set_input(&mut self, vr: u32, value: f64, _derivative: f64) -> Result<(), String> {
        let openings = self.openings;
        let shock = self.shock_mut()?;
        let mut m = shock.mounts();
        match vr {
            // Table 2's c1 rules while openings is set.
            VR_C1 if openings => return Ok(()),
            VR_C1 => return shock.set_c1(value).map_err(|e| e.to_string()),
            1 => m.x_chassis = value,
            2 => m.v_chassis = value,
            3 => m.x_wheel = value,
            4 => m.v_wheel = value,
            _ => return Err(format!("value reference {vr} is not an input")),
        }
        shock.set_mounts(m).map_err(|e| e.to_string())
    }

    fn output(&self, vr: u32) -> f64 {
        let Some(s) = self.shock.as_ref() else {
            return f64::NAN;
        };
        match (
            vr.checked_sub(VR_FIRST_OUTPUT),
            vr.checked_sub(VR_FIRST_DERIVATIVE),
        ) {
            (Some(i), _) if i < 6 => Self::outputs_of(s)[i as usize],
            (_, Some(i)) if i < 2 => Self::m3_dot(s)[i as usize],
            _ => f64::NAN,
        }
    }

    fn step(&mut self, h: f64, end: &[f64], _derivatives: &[f64]) -> Result<(), String> {
        // The core refuses a step whose state would not be finite and leaves the element
        // unchanged.
        self.shock_mut()?
            .advance(h, mounts_from(end))
            .map_err(|e| e.to_string())
    }

    fn held_step(&mut self, h: f64) -> crate::model::HeldStep {
        // The mounts held where set_input or configure put them.
        let s = self.shock_mut().map_err(crate::model::boxed)?;
        s.advance(h, s.mounts()).map_err(crate::model::core_error)
    }

    fn snapshot(&self) -> Option<Self::Snapshot> {
        self.shock
            .as_ref()
            .map(|s| (*s.params(), s.snapshot(), self.openings))
    }

    fn restore(&mut self, snapshot: Option<&Self::Snapshot>) {
        match snapshot {
            // Parameters and a snapshot the model had: they always rebuild and restore.
            Some((params, snap, openings)) => {
                self.openings = *openings;
                if let Ok(s) = shock_for(&mut self.shock, *params, snap.c1) {
                    let _ = s.restore(snap);
                }
            }
            None => self.shock = None,
        }
    }

    fn save(&self) -> Vec<f64> {
        match &self.shock {
            None => Vec::new(),
            Some(s) => {
                let snap = s.snapshot();
                let m = snap.mounts;
                vec![
                    snap.state[0],
                    snap.state[1],
                    m.x_chassis,
                    m.v_chassis,
                    m.x_wheel,
                    m.v_wheel,
                    snap.c1,
                    snap.time,
                ]
            }
        }
    }

    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String> {
        if data.is_empty() {
            self.shock = None;
            return Ok(());
        }
        if data.len() != 8 {
            return Err(format!("shock state has 8 numbers, got {}", data.len()));
        }
        if !data.iter().all(|v| v.is_finite()) {
            return Err("shock state is not finite".into());
        }
        let snap = ShockSnapshot {
            state: SVector::<f64, 2>::new(data[0], data[1]),
            mounts: MountMotion {
                x_chassis: data[2],
                v_chassis: data[3],
                x_wheel: data[4],
                v_wheel: data[5],
            },
            c1: data[6],
            time: data[7],
        };
        // The element's inputs are the instance's c1 and mount motion, bit for bit.
        let (m, now) = (snap.mounts, mounts_from(values));
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        if !(same(snap.c1, c1_from(values)?)
            && same(m.x_chassis, now.x_chassis)
            && same(m.v_chassis, now.v_chassis)
            && same(m.x_wheel, now.x_wheel)
            && same(m.v_wheel, now.v_wheel))
        {
            return Err("shock state disagrees with the inputs c1 and mount motion".into());
        }
        shock_for(&mut self.shock, params_from(values), snap.c1)?
            .restore(&snap)
            .map_err(|e| e.to_string())?;
        self.openings = values[VR_OPENINGS as usize] != 0.0;
        Ok(())
    }

    fn states(&self, x: &mut [f64]) {
        match &self.shock {
            Some(s) => x.copy_from_slice(s.state().as_slice()),
            None => x.fill(0.0),
        }
    }

    fn set_states(&mut self, x: &[f64]) -> Result<(), String> {
        let s = self.shock_mut()?;
        let mut snap = s.snapshot();
        snap.state = SVector::<f64, 2>::from_column_slice(x);
        suspension::solver::check_state(&snap.state, snap.time).map_err(|e| e.to_string())?;
        s.restore(&snap).map_err(|e| e.to_string())
    }

    fn derivatives(&self, dx: &mut [f64]) {
        match self.shock() {
            Ok(s) => dx.copy_from_slice(Self::m3_dot(s).as_slice()),
            Err(_) => dx.fill(f64::NAN),
        }
    }

    fn jacobian(&self) -> DMatrix<f64> {
        let n_vars = INFO.variables.len();
        // Columns: z1, ż1, then the inputs c1, x_chassis, v_chassis, x_wheel, v_wheel.
        let mut j = DMatrix::<f64>::zeros(n_vars, 7);
        let Ok(s) = self.shock() else {
            return j.add_scalar(f64::NAN);
        };
        let snap = s.snapshot();
        // The same element without preload, at the current c1, on any state and mounts: its
        // outputs are linear in them (the preload is a constant), so its values on unit
        // vectors are the columns, exactly.
        let params = ShockParams {
            preload: 0.0,
            ..*s.params()
        };
        let at = |c1: f64, state: [f64; 2], mounts: [f64; 4]| {
            let mut e = ChangingStiffnessShock::new(params, c1).expect("a c1 the element has");
            let probe = ShockSnapshot {
                state: SVector::<f64, 2>::from(state),
                mounts: MountMotion {
                    x_chassis: mounts[0],
                    v_chassis: mounts[1],
                    x_wheel: mounts[2],
                    v_wheel: mounts[3],
                },
                c1,
                time: snap.time,
            };
            e.restore(&probe).expect("a finite probe");
            let mut row = [0.0; 8];
            row[..6].copy_from_slice(&Self::outputs_of(&e));
            row[6..].copy_from_slice(Self::m3_dot(&e).as_slice());
            row
        };
        // Rows: the outputs (vr 5..11), then der(z1), der(ż1) (vr 15, 16).
        let rows: Vec<usize> = (VR_FIRST_OUTPUT..VR_FIRST_OUTPUT + 6)
            .chain(VR_FIRST_DERIVATIVE..VR_FIRST_DERIVATIVE + 2)
            .map(|vr| vr as usize)
            .collect();
        let unit = |k: usize| -> ([f64; 2], [f64; 4]) {
            let mut v = [0.0; 6];
            v[k] = 1.0;
            ([v[0], v[1]], [v[2], v[3], v[4], v[5]])
        };
        // States and mounts: columns 0, 1 and 3..7.
        for (k, col) in [0usize, 1, 3, 4, 5, 6].into_iter().enumerate() {
            let (st, mo) = unit(k);
            for (r, v) in rows.iter().zip(at(snap.c1, st, mo)) {
                j[(*r, col)] = v;
            }
        }
        // c1: the element is affine in it, so ∂/∂c1 is the difference at 1 and 0 (column 2).
        let m = snap.mounts;
        let (st, mo) = (
            [snap.state[0], snap.state[1]],
            [m.x_chassis, m.v_chassis, m.x_wheel, m.v_wheel],
        );
        if !self.openings {
            for ((r, a), b) in rows.iter().zip(at(1.0, st, mo)).zip(at(0.0, st, mo)) {
                j[(*r, 2)] = a - b;
            }
        }
        j
    }
}
