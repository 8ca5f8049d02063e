//! What a run records: per corner, the core's [`Trajectory`] (so the core's metrics, CSV writer
//! and plots apply unchanged), plus the chassis pose for pitch, roll and the 3D replay.

use crate::car::Corner;
use crate::DemoError;
use rapier3d_f64::prelude::*;
use suspension::{Outputs, Trajectory};

/// One corner at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CornerSample {
    /// The corner's outputs with the quarter car's names and signs (deviations from the design
    /// position; `tire_force` is tension-positive: static load − normal force).
    pub outputs: Outputs,
    /// Road height under the wheel \[m\].
    pub road: f64,
    /// Tyre normal force, compression positive, 0 when the wheel is off the road \[N\].
    pub tyre_normal: f64,
    /// Whether the tyre touched the road over the last step. Off the road is this, not a
    /// normal force ≤ 0: a tyre that pulls (never slack) also has a force ≤ 0 but is on it.
    pub in_contact: bool,
    /// Wheel centre in the world \[m\].
    pub wheel_centre: [f64; 3],
}

/// The whole car at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CarSample {
    /// Simulated time \[s\].
    pub time: f64,
    /// Chassis centre of mass in the world \[m\].
    pub chassis_translation: [f64; 3],
    /// Chassis orientation quaternion (x, y, z, w).
    pub chassis_rotation: [f64; 4],
    /// Pitch, nose up positive \[rad\].
    pub pitch: f64,
    /// Roll, left side up positive \[rad\].
    pub roll: f64,
    /// Damper coefficient in force \[N·s/m\].
    pub c1: f64,
    /// The four corners in [`Corner::ALL`] order.
    pub corners: [CornerSample; 4],
}

/// A car simulation that can be stepped and sampled.
pub trait CarSim {
    /// Advances one rigid-body step.
    fn step(&mut self) -> Result<(), DemoError>;
    /// The state now.
    fn sample(&self) -> CarSample;
    /// The rigid-body step \[s\].
    fn dt(&self) -> f64;
    /// Simulated time \[s\].
    fn time(&self) -> f64;
}

/// Pitch (nose up positive) and roll (left side up positive) of a chassis rotation \[rad\].
pub fn pitch_roll(rotation: Rotation) -> (f64, f64) {
    let forward = rotation * Vector::X;
    let right = rotation * Vector::Z;
    (
        forward.y.clamp(-1.0, 1.0).asin(),
        (-right.y).clamp(-1.0, 1.0).asin(),
    )
}

/// Vertical motion of a chassis point (a strut top mount), tracked for the corner outputs:
/// displacement from the design position, velocity, and acceleration as the change of velocity
/// over the last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountTracker {
    /// The point in the chassis frame.
    pub local: Vector,
    /// Its design height in the world \[m\].
    pub design_height: f64,
    last_velocity: f64,
    acceleration: f64,
}

impl MountTracker {
    /// Tracks `local` on `chassis`, whose current pose is the design pose.
    pub fn new(chassis: &RigidBody, local: Vector) -> Self {
        let p = chassis.position() * local;
        Self {
            local,
            design_height: p.y,
            last_velocity: chassis.velocity_at_point(p).y,
            acceleration: 0.0,
        }
    }

    /// (z, ż) of the point now.
    pub fn motion(&self, chassis: &RigidBody) -> (f64, f64) {
        let p = chassis.position() * self.local;
        (p.y - self.design_height, chassis.velocity_at_point(p).y)
    }

    /// Call once after every step: updates the acceleration over that step.
    pub fn after_step(&mut self, chassis: &RigidBody, dt: f64) {
        let (_, v) = self.motion(chassis);
        self.acceleration = (v - self.last_velocity) / dt;
        self.last_velocity = v;
    }

    /// Mean vertical acceleration over the last step [m/s²].
    pub fn acceleration(&self) -> f64 {
        self.acceleration
    }
}

/// A run's samples.
#[derive(Debug, Clone, Default)]
pub struct CarRecord {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Per corner, in [`Corner::ALL`] order, as the core's trajectory type.
    pub corners: [Trajectory; 4],
    /// Tyre normal force per corner \[N\].
    pub tyre_normal: [Vec<f64>; 4],
    /// Wheel centres per corner \[m\].
    pub wheels: [Vec<[f64; 3]>; 4],
    /// Chassis translation \[m\].
    pub chassis_translation: Vec<[f64; 3]>,
    /// Chassis rotation (x, y, z, w).
    pub chassis_rotation: Vec<[f64; 4]>,
    /// Pitch \[rad\].
    pub pitch: Vec<f64>,
    /// Roll \[rad\].
    pub roll: Vec<f64>,
    /// Wall-clock seconds spent stepping.
    pub wall_seconds: f64,
    /// Rigid-body steps taken.
    pub steps: usize,
}

impl CarRecord {
    /// Appends one sample.
    pub fn push(&mut self, s: &CarSample) {
        self.time.push(s.time);
        for c in Corner::ALL {
            let k = c.index();
            let cs = &s.corners[k];
            let tr = &mut self.corners[k];
            tr.time.push(s.time);
            tr.outputs.push(cs.outputs);
            tr.road.push(cs.road);
            tr.damper.push(s.c1);
            tr.energy.push(f64::NAN);
            tr.airborne.push(!cs.in_contact);
            self.tyre_normal[k].push(cs.tyre_normal);
            self.wheels[k].push(cs.wheel_centre);
        }
        self.chassis_translation.push(s.chassis_translation);
        self.chassis_rotation.push(s.chassis_rotation);
        self.pitch.push(s.pitch);
        self.roll.push(s.roll);
    }

    /// The trajectory of one corner.
    pub fn corner(&self, c: Corner) -> &Trajectory {
        &self.corners[c.index()]
    }

    /// Simulated seconds per wall-clock second of stepping.
    pub fn real_time_factor(&self) -> f64 {
        let simulated = self.time.last().copied().unwrap_or(0.0);
        simulated / self.wall_seconds.max(1e-12)
    }
}

/// Runs `sim` for `duration` seconds, sampling every step, and fails on a non-finite or
/// runaway state (an unstable run).
pub fn run(sim: &mut dyn CarSim, duration: f64) -> Result<CarRecord, DemoError> {
    let steps = (duration / sim.dt()).round() as usize;
    let mut rec = CarRecord::default();
    rec.push(&sim.sample());
    let mut stepping = std::time::Duration::ZERO;
    for _ in 0..steps {
        let t0 = std::time::Instant::now();
        sim.step()?;
        stepping += t0.elapsed();
        let s = sim.sample();
        check_sane(&s)?;
        rec.push(&s);
    }
    rec.wall_seconds = stepping.as_secs_f64();
    rec.steps = steps;
    Ok(rec)
}

/// Refuses a sample with a non-finite value or a chassis that has left the road (more than a
/// metre from its design height, or rolled/pitched past 45°): the signature of an instability.
pub fn check_sane(s: &CarSample) -> Result<(), DemoError> {
    let unstable = |what: String| DemoError::Unstable { time: s.time, what };
    for c in Corner::ALL {
        let o = &s.corners[c.index()].outputs;
        for (name, v) in suspension::OUTPUT_NAMES.iter().zip(o.values()) {
            if v.is_infinite() {
                return Err(unstable(format!("{} {name} is infinite", c.name())));
            }
        }
        if !(o.z.is_finite() && o.y.is_finite()) || o.z.abs() > 1.0 || o.y.abs() > 1.0 {
            return Err(unstable(format!(
                "{} corner left its range (z = {}, y = {})",
                c.name(),
                o.z,
                o.y
            )));
        }
    }
    let limit = std::f64::consts::FRAC_PI_4;
    if !(s.pitch.abs() < limit && s.roll.abs() < limit) {
        return Err(unstable(format!(
            "pitch {} rad, roll {} rad",
            s.pitch, s.roll
        )));
    }
    Ok(())
}
