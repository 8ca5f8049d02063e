//! The car in rapier as the plugin's [`Vehicle`]: a free chassis body and four vertical-only
//! corners ([`CornerBuilder::vertical_only`]: wheel body, prismatic strut, changing-stiffness
//! shock and implicit tyre, no road-plane tyre), the shock computed natively or by the FMU.
//!
//! The car drives at the road's speed along +X (nothing pushes or brakes it: with vertical tyre
//! forces only it keeps its speed); each tyre reads the road height under its wheel from the
//! [`TwoTrackRoad`] as a height field, so the rear wheels meet the front's road one wheelbase
//! later by construction.

use crate::car::{CarParams, Corner};
use crate::record::{pitch_roll, CarSample, CarSim, CornerSample, MountTracker};
use crate::road::TwoTrackRoad;
use crate::scenario::DamperSetting;
use crate::DemoError;
use rapier3d_f64::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;
use suspension::params::GRAVITY;
use suspension::shock::{ShockOutputs, ShockParams};
use suspension::Outputs;
use suspension_rapier::{
    CornerBuilder, CornerHandle, FmuShock, FmuShockOptions, Ground, HeightField, NativeShock,
    ShockBackend, TyreParams, Vehicle,
};

/// Where the shock's equations are computed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Backend {
    /// The core's element, in process.
    Native,
    /// An FMI 2.0 Co-Simulation FMU with the Shock interface.
    Fmu(PathBuf),
}

impl Backend {
    /// The FMU file name `package-fmu` writes into `<target>/fmu/`.
    pub const FMU_FILE: &'static str = "ChangingStiffnessShock.fmu";

    /// Where `--backend fmu` looks without `--fmu`, in order: `$SUSPENSION_SHOCK_FMU`;
    /// `fmu/ChangingStiffnessShock.fmu` in the folder of the running executable or one of its
    /// two parents (cargo puts binaries in `target/<profile>/` and tests in
    /// `target/<profile>/deps/`, the FMU in `target/fmu/`); `$CARGO_TARGET_DIR/fmu/…`;
    /// `target/fmu/…` under the current folder. Nothing is baked in at build time, so a moved
    /// or installed binary does not look into the tree it was built in.
    pub fn fmu_candidates() -> Vec<PathBuf> {
        let mut out = Vec::new();
        if let Some(p) = std::env::var_os("SUSPENSION_SHOCK_FMU") {
            out.push(PathBuf::from(p));
        }
        if let Ok(exe) = std::env::current_exe() {
            for dir in exe.ancestors().skip(1).take(3) {
                out.push(dir.join("fmu").join(Self::FMU_FILE));
            }
        }
        if let Some(dir) = std::env::var_os("CARGO_TARGET_DIR") {
            out.push(PathBuf::from(dir).join("fmu").join(Self::FMU_FILE));
        }
        out.push(PathBuf::from("target/fmu").join(Self::FMU_FILE));
        out
    }

    /// The first of [`Self::fmu_candidates`] that is a file, or `None`.
    pub fn default_fmu() -> Option<PathBuf> {
        Self::fmu_candidates().into_iter().find(|p| p.is_file())
    }

    /// [`Self::default_fmu`], or an error that lists where it looked and how to build it. A
    /// `$SUSPENSION_SHOCK_FMU` that names no file is an error of its own: the user asked for
    /// that FMU, and another one found further down the list would be used without a word.
    pub fn find_fmu() -> Result<PathBuf, DemoError> {
        if let Some(p) = std::env::var_os("SUSPENSION_SHOCK_FMU") {
            let p = PathBuf::from(p);
            if !p.is_file() {
                return Err(DemoError::Config(format!(
                    "$SUSPENSION_SHOCK_FMU = {}: not a file",
                    p.display()
                )));
            }
        }
        Self::default_fmu().ok_or_else(|| {
            let looked: Vec<String> = Self::fmu_candidates()
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            DemoError::Config(format!(
                "no {} found (looked in {}): build it with `cargo run --release -p \
                 suspension-fmu --bin package-fmu`, or give --fmu PATH or $SUSPENSION_SHOCK_FMU",
                Self::FMU_FILE,
                looked.join(", ")
            ))
        })
    }

    /// Short name for reports.
    pub fn name(&self) -> &'static str {
        match self {
            Backend::Native => "native",
            Backend::Fmu(_) => "fmu",
        }
    }

    fn make(&self, params: ShockParams, c1: f64) -> Result<Box<dyn ShockBackend>, DemoError> {
        let plugin = |e: suspension_rapier::PluginError| DemoError::Plugin(e.to_string());
        match self {
            Backend::Native => Ok(Box::new(NativeShock::new(params, c1).map_err(plugin)?)),
            Backend::Fmu(path) => crate::shock_car::fmu_backend(path, params, c1),
        }
    }
}

/// Loads the FMU backend for one corner (its own instance, named after nothing in particular:
/// every instance unpacks into its own temporary folder).
fn fmu_backend(
    path: &std::path::Path,
    params: ShockParams,
    c1: f64,
) -> Result<Box<dyn ShockBackend>, DemoError> {
    let shock = FmuShock::load(path, params, c1, &FmuShockOptions::default())
        .map_err(|e| DemoError::Plugin(format!("{}: {e}", path.display())))?;
    Ok(Box::new(shock))
}

/// The shock's main- and central-spring forces, k1·(z − y) and k2·(z − z1) (the core's
/// `spring1_force` and `spring2_force`), recovered from the mount forces the element reports.
/// The law is the core's (`suspension::shock`): this only inverts
/// f_chassis = −k1(z − y) − k2(z − z1) + preload and f_wheel = k1(z − y) + c1(ż1 − ẏ) − preload,
/// so that no copy of k1 or k2 lives here.
pub fn spring_forces(shock: &ShockOutputs, preload: f64) -> (f64, f64) {
    let spring1 = shock.f_wheel - shock.damper_force + preload;
    let spring2 = shock.damper_force - shock.f_chassis - shock.f_wheel;
    (spring1, spring2)
}

/// Rapier settings of the car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShockCarOptions {
    /// Rigid-body step \[s\].
    pub dt: f64,
    /// Gauss–Seidel sweeps per step (the strut and tyre motors share each wheel). Default 1,
    /// as rapier's ray-cast car: against the core's full car and the decoupled car's corners
    /// against the exact quarter car (`tests/pgs_iterations.rs`) 1, 2, 4 and 8 sweeps give the
    /// same errors to 4 digits at 1 ms and 1/60 s (full car 0.2086 % and 5.916 % of peak), and
    /// 1 sweep costs 11 % fewer instructions a car step than 4 (23 % fewer than 8). Before the
    /// car was a plugin `Vehicle`, 1 sweep was 29 % less accurate at 1/60 s and 2 sagged 25 µm
    /// at rest.
    pub pgs_iterations: usize,
}

impl Default for ShockCarOptions {
    fn default() -> Self {
        Self {
            dt: 1e-3,
            pgs_iterations: 1,
        }
    }
}

/// The car on four changing-stiffness shocks.
pub struct ShockCar {
    world: PhysicsWorld,
    vehicle: Vehicle,
    corners: [CornerHandle; 4],
    car: CarParams,
    damper: DamperSetting,
    c1: f64,
    mounts: [MountTracker; 4],
    design_wheel_height: [f64; 4],
    static_load: [f64; 4],
    preload: [f64; 4],
    time: f64,
}

impl ShockCar {
    /// Wheel's own rotational inertia about each axis [kg·m²]: the wheels do not spin here
    /// (the strut locks their rotation to the chassis), so this only adds to the chassis'.
    pub const WHEEL_INERTIA: f64 = CarParams::WHEEL_INERTIA;

    /// The car at rest at its design height, moving at the road's speed, shocks computed by
    /// `backend`, damper set by `damper`.
    pub fn new(
        car: CarParams,
        road: TwoTrackRoad,
        damper: DamperSetting,
        backend: &Backend,
        options: ShockCarOptions,
    ) -> Result<Self, DemoError> {
        car.validate().map_err(DemoError::Config)?;
        let plugin = |e: suspension_rapier::PluginError| DemoError::Plugin(e.to_string());
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
        world.integration_parameters = IntegrationParameters {
            dt: options.dt,
            num_solver_iterations: 1,
            num_internal_pgs_iterations: options.pgs_iterations,
            ..IntegrationParameters::default()
        };
        let speed = Vector::new(road.speed, 0.0, 0.0);
        let [ixx, iyy, izz] = car.principal_inertia();
        let cg = Vector::new(-car.cg_to_front(), car.design_cg_height(), 0.0);
        let chassis = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(cg)
                .linvel(speed)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    car.sprung_mass,
                    Vector::new(ixx, iyy, izz),
                ))
                .can_sleep(false),
        );
        let terrain_road = road.clone();
        let terrain = Arc::new(HeightField(move |x: f64, z: f64| {
            terrain_road.height(z < 0.0, x)
        }));
        let mut vehicle =
            Vehicle::new(&mut world.bodies, chassis, Ground::Terrain(terrain)).map_err(plugin)?;
        let c1 = damper.value(0.0);
        let mut corners = Vec::new();
        let mut mounts = Vec::new();
        let mut design_wheel_height = [0.0; 4];
        let mut static_load = [0.0; 4];
        let mut preload = [0.0; 4];
        for corner in Corner::ALL {
            let [x, y, z] = car.wheel_local(corner);
            let [mx, my, mz] = car.mount_local(corner);
            let mount = Vector::new(mx, my, mz);
            let params = ShockParams {
                m3: car.corner.m3,
                k1: car.corner.k1,
                k2: car.corner.k2,
                preload: car.shock_preload(corner),
            };
            let load = car.static_tire_load(corner);
            let tyre = TyreParams {
                stiffness: car.corner.k3,
                damping: car.corner.c2,
                static_load: load,
            };
            // The wheel centre carries its static load where it starts: its height over the
            // road under it at t = 0 (z is from rest over the road at the start).
            let centre = cg + Vector::new(x, y, z);
            let over_road = centre.y - road.height(centre.z < 0.0, centre.x);
            let builder = CornerBuilder::new(mount, backend.make(params, c1)?, tyre)
                .rest_length(my - y)
                .radius(over_road)
                .wheel(car.corner.m2, Self::WHEEL_INERTIA)
                .vertical_only();
            let w = &mut world;
            let handle = vehicle
                .add_corner(
                    &mut w.bodies,
                    &mut w.colliders,
                    &mut w.impulse_joints,
                    builder,
                )
                .map_err(plugin)?;
            mounts.push(MountTracker::new(&world.bodies[chassis], mount));
            design_wheel_height[corner.index()] = centre.y;
            preload[corner.index()] = params.preload;
            static_load[corner.index()] = load;
            corners.push(handle);
        }
        let four = |what: &str| DemoError::Config(format!("expected four {what}"));
        Ok(Self {
            world,
            vehicle,
            corners: corners.try_into().map_err(|_| four("corners"))?,
            car,
            damper,
            c1,
            mounts: mounts.try_into().map_err(|_| four("mounts"))?,
            design_wheel_height,
            static_load,
            preload,
            time: 0.0,
        })
    }

    /// The car's description.
    pub fn car(&self) -> &CarParams {
        &self.car
    }

    /// Static tyre loads fl, fr, rl, rr \[N\].
    pub fn static_loads(&self) -> [f64; 4] {
        self.static_load
    }
}

impl CarSim for ShockCar {
    fn step(&mut self) -> Result<(), DemoError> {
        let plugin = |e: suspension_rapier::PluginError| DemoError::Plugin(e.to_string());
        let c1 = self.damper.value(self.time);
        if c1 != self.c1 {
            // All corners or none: a refusal leaves every corner's c1 as it was.
            self.vehicle.set_c1_all(c1).map_err(plugin)?;
            self.c1 = c1;
        }
        // Completes the last step, then sets the shocks', tyres' and m3's forces of this one.
        self.vehicle.update_world(&mut self.world).map_err(plugin)?;
        let w = &mut self.world;
        w.step();
        self.vehicle
            .sync(&w.bodies, &w.impulse_joints)
            .map_err(plugin)?;
        let body = &w.bodies[self.vehicle.chassis()];
        let dt = w.integration_parameters.dt;
        for m in &mut self.mounts {
            m.after_step(body, dt);
        }
        self.time += dt;
        Ok(())
    }

    fn sample(&self) -> CarSample {
        let body = &self.world.bodies[self.vehicle.chassis()];
        let pose = body.position();
        let (pitch, roll) = pitch_roll(pose.rotation);
        let q = pose.rotation;
        let mut corners = [CornerSample::default(); 4];
        for corner in Corner::ALL {
            let k = corner.index();
            let handle = self.corners[k];
            let wheel = &self.world.bodies[self.vehicle.wheel(handle).expect("the car's wheel")];
            let strut = self.vehicle.strut(handle).expect("the car's strut");
            let tyre = self.vehicle.tyre(handle).expect("the car's tyre").outputs();
            let shock = strut.outputs();
            let (spring1_force, spring2_force) = spring_forces(&shock, self.preload[k]);
            let (z, z_dot) = self.mounts[k].motion(body);
            let centre = wheel.translation();
            corners[k] = CornerSample {
                outputs: Outputs {
                    z,
                    z_dot,
                    z_ddot: self.mounts[k].acceleration(),
                    y: centre.y - self.design_wheel_height[k],
                    y_dot: wheel.linvel().y,
                    z1: shock.z1,
                    z1_dot: shock.z1_dot,
                    travel: shock.travel,
                    damper_force: shock.damper_force,
                    spring1_force,
                    spring2_force,
                    tire_force: self.static_load[k] - tyre.force,
                },
                road: tyre.road,
                tyre_normal: tyre.force,
                in_contact: tyre.in_contact,
                wheel_centre: [centre.x, centre.y, centre.z],
            };
        }
        CarSample {
            time: self.time,
            chassis_translation: [pose.translation.x, pose.translation.y, pose.translation.z],
            chassis_rotation: [q.x, q.y, q.z, q.w],
            pitch,
            roll,
            c1: self.c1,
            corners,
        }
    }

    fn dt(&self) -> f64 {
        self.world.integration_parameters.dt
    }

    fn time(&self) -> f64 {
        self.time
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use suspension::shock::{ChangingStiffnessShock, MountMotion};

    #[test]
    fn spring_forces_are_the_cores() {
        let params = ShockParams {
            preload: 1971.81,
            ..ShockParams::default()
        };
        let mut shock = ChangingStiffnessShock::new(params, 2239.2128).unwrap();
        let end = MountMotion {
            x_chassis: 0.012,
            v_chassis: 0.3,
            x_wheel: -0.004,
            v_wheel: -0.7,
        };
        shock.advance(0.01, end).unwrap();
        let out = shock.outputs();
        let (s1, s2) = spring_forces(&out, params.preload);
        // The core's own spring1/spring2 values, from its documented law.
        let (e1, e2) = (params.k1 * out.travel, params.k2 * (end.x_chassis - out.z1));
        assert!((s1 - e1).abs() < 1e-9, "{s1} vs {e1}");
        assert!((s2 - e2).abs() < 1e-9, "{s2} vs {e2}");
        assert!(e2.abs() > 1.0, "the k2 branch must be loaded in this check");
    }
}
