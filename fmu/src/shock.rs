//! `ChangingStiffnessShock`: the suspension element alone between a chassis mount and a wheel
//! mount. The equations and the exact solver are the core's ([`suspension::shock`]).

use crate::model::Model;
use crate::variables::{ModelInfo, Quantity, Variable};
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

/// The outputs in value-reference order.
pub const OUTPUT_NAMES: [&str; 6] = [
    "f_chassis",
    "f_wheel",
    "z1",
    "z1_dot",
    "damper_force",
    "travel",
];

/// The variable table (value reference = index).
pub const VARIABLES: [Variable; 15] = [
    Variable::input("c1", TABLE_1_CS.c1, Quantity::Damping, "Variable damper coefficient c1 (Table 2: 2239.2128 at 2 orifice openings)"),
    Variable::input("x_chassis", 0.0, Quantity::Displacement, "Chassis mount displacement along the strut axis from the design position, up positive"),
    Variable::input("v_chassis", 0.0, Quantity::Velocity, "Chassis mount velocity along the strut axis"),
    Variable::input("x_wheel", 0.0, Quantity::Displacement, "Wheel mount displacement along the strut axis from the design position, up positive"),
    Variable::input("v_wheel", 0.0, Quantity::Velocity, "Wheel mount velocity along the strut axis"),
    Variable::output("f_chassis", "N", "Force on the chassis mount along the axis, up positive: -k1*travel - k2*(x_chassis - z1) + preload", &["x_chassis", "x_wheel"]),
    Variable::output("f_wheel", "N", "Force on the wheel mount along the axis, up positive: k1*travel + c1*(z1_dot - v_wheel) - preload", &["c1", "x_chassis", "x_wheel", "v_wheel"]),
    Variable::output("z1", "m", "Displacement of m3", &[]),
    Variable::output("z1_dot", "m/s", "Velocity of m3", &[]),
    Variable::output("damper_force", "N", "Damper force c1*(z1_dot - v_wheel)", &["c1", "v_wheel"]),
    Variable::output("travel", "m", "Suspension travel x_chassis - x_wheel", &["x_chassis", "x_wheel"]),
    Variable::parameter("m3", TABLE_1_SHOCK.m3, Quantity::Mass, "Mass between spring 2 and damper 1"),
    Variable::parameter("k1", TABLE_1_SHOCK.k1, Quantity::Stiffness, "Peripheral (main) spring stiffness"),
    Variable::parameter("k2", TABLE_1_SHOCK.k2, Quantity::Stiffness, "Central spring stiffness"),
    Variable::parameter("preload", TABLE_1_SHOCK.preload, Quantity::Force, "Main-spring force at the design position, compression positive (the static load it carries under gravity)"),
];

/// The model's description.
pub static INFO: ModelInfo = ModelInfo {
    identifier: "ChangingStiffnessShock",
    description: "Changing-stiffness shock absorber element (spring k1 in parallel with spring k2 - mass m3 - variable damper c1) between a chassis and a wheel mount, exact first-order-hold solver",
    variables: &VARIABLES,
    default_experiment: (0.0, 1.0, 0.001),
};

/// The shock behind the FMU: the core element, once configured.
#[derive(Debug, Default)]
pub struct ShockFmu {
    shock: Option<ChangingStiffnessShock>,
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

fn mounts_from(values: &[f64], derivatives: Option<(&[f64], f64)>) -> MountMotion {
    let at = |i: u32| {
        let k = (VR_X_CHASSIS + i) as usize;
        match derivatives {
            None => values[k],
            Some((d, h)) => values[k] + d[k] * h,
        }
    };
    MountMotion {
        x_chassis: at(0),
        v_chassis: at(1),
        x_wheel: at(2),
        v_wheel: at(3),
    }
}

impl Model for ShockFmu {
    fn info(&self) -> &'static ModelInfo {
        &INFO
    }

    fn configure(&mut self, values: &[f64]) -> Result<(), String> {
        let params = params_from(values);
        params.validate().map_err(|e| e.to_string())?;
        let c1 = values[VR_C1 as usize];
        let mounts = mounts_from(values, None);
        // Same parameters: keep the element and its cached discretisations (fmi2SetFMUstate
        // reconfigures on every call; a fresh element would redo the matrix exponential).
        if let Some(s) = self.shock.as_mut().filter(|s| *s.params() == params) {
            let before = s.snapshot();
            let result = (|| {
                s.reset();
                s.set_c1(c1).map_err(|e| e.to_string())?;
                s.set_mounts(mounts).map_err(|e| e.to_string())?;
                s.settle();
                check_finite(s)
            })();
            if result.is_err() {
                // Its own snapshot always restores.
                let _ = s.restore(&before);
            }
            return result;
        }
        let mut shock = ChangingStiffnessShock::new(params, c1).map_err(|e| e.to_string())?;
        shock.set_mounts(mounts).map_err(|e| e.to_string())?;
        shock.settle();
        check_finite(&shock)?;
        self.shock = Some(shock);
        Ok(())
    }

    fn set_input(&mut self, vr: u32, value: f64, _derivative: f64) -> Result<(), String> {
        let shock = self.shock.as_mut().ok_or("model not configured")?;
        let mut m = shock.mounts();
        match vr {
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
        let o = s.outputs();
        match vr.checked_sub(VR_FIRST_OUTPUT) {
            Some(0) => o.f_chassis,
            Some(1) => o.f_wheel,
            Some(2) => o.z1,
            Some(3) => o.z1_dot,
            Some(4) => o.damper_force,
            Some(5) => o.travel,
            _ => f64::NAN,
        }
    }

    fn do_step(&mut self, h: f64, values: &mut [f64], derivatives: &[f64]) -> Result<(), String> {
        let before = self
            .shock
            .as_ref()
            .ok_or("model not configured")?
            .snapshot();
        let first = VR_C1 as usize;
        let mut inputs = [0.0; 5];
        inputs.copy_from_slice(&values[first..first + 5]);
        // The core's `advance` refuses a step whose state would not be finite and leaves the
        // element unchanged; fmi2GetReal refuses an output that overflows from a finite state.
        let result = self.step_inner(h, values, derivatives);
        if result.is_err() {
            if let Some(s) = self.shock.as_mut() {
                // Its own snapshot always restores.
                let _ = s.restore(&before);
            }
            values[first..first + 5].copy_from_slice(&inputs);
        }
        result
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
            state: nalgebra::SVector::<f64, 2>::new(data[0], data[1]),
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
        let (m, now) = (snap.mounts, mounts_from(values, None));
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        if !(same(snap.c1, values[VR_C1 as usize])
            && same(m.x_chassis, now.x_chassis)
            && same(m.v_chassis, now.v_chassis)
            && same(m.x_wheel, now.x_wheel)
            && same(m.v_wheel, now.v_wheel))
        {
            return Err("shock state disagrees with the inputs c1 and mount motion".into());
        }
        let params = params_from(values);
        params.validate().map_err(|e| e.to_string())?;
        // Same parameters: keep the element and its cached discretisations.
        if let Some(s) = self.shock.as_mut().filter(|s| *s.params() == params) {
            return s.restore(&snap).map_err(|e| e.to_string());
        }
        let mut shock = ChangingStiffnessShock::new(params, snap.c1).map_err(|e| e.to_string())?;
        shock.restore(&snap).map_err(|e| e.to_string())?;
        self.shock = Some(shock);
        Ok(())
    }
}

impl ShockFmu {
    /// The step itself; [`Model::do_step`] wraps it with the finiteness check and rollback.
    fn step_inner(
        &mut self,
        h: f64,
        values: &mut [f64],
        derivatives: &[f64],
    ) -> Result<(), String> {
        let shock = self.shock.as_mut().ok_or("model not configured")?;
        let end = mounts_from(values, Some((derivatives, h)));
        let (c1, dc1) = (values[VR_C1 as usize], derivatives[VR_C1 as usize]);
        if dc1 == 0.0 {
            shock.advance(h, end).map_err(|e| e.to_string())?;
        } else {
            // On error the caller restores the element's snapshot.
            let (c_mid, c_end) = crate::model::damper_ramp(c1, dc1, h)?;
            shock.set_c1(c_mid).map_err(|e| e.to_string())?;
            shock.advance(h, end).map_err(|e| e.to_string())?;
            shock.set_c1(c_end).map_err(|e| e.to_string())?;
            values[VR_C1 as usize] = c_end;
        }
        values[VR_X_CHASSIS as usize] = end.x_chassis;
        values[VR_X_CHASSIS as usize + 1] = end.v_chassis;
        values[VR_X_CHASSIS as usize + 2] = end.x_wheel;
        values[VR_X_CHASSIS as usize + 3] = end.v_wheel;
        Ok(())
    }
}

/// Refuses a state that is not finite (parameters or a step size beyond the element's numerical
/// range): the caller rolls back.
fn check_finite(shock: &ChangingStiffnessShock) -> Result<(), String> {
    // One sum: NaN or ±inf anywhere makes it non-finite (outputs that overflow from a finite
    // state are refused by fmi2GetReal).
    if shock.state().iter().sum::<f64>().is_finite() {
        Ok(())
    } else {
        Err(
            "the element's state would not be finite (parameters or step size beyond its \
             numerical range); nothing was changed"
                .into(),
        )
    }
}
