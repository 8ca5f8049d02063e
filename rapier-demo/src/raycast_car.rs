//! The baseline: the same chassis on rapier's `DynamicRayCastVehicleController` (a port of
//! Bullet's `btRaycastVehicle`), driven over the same two-track road built as a triangle mesh.
//!
//! What the baseline is, and is not (read from rapier's source):
//! - no wheel bodies: a ray per wheel, and the suspension force
//!   `(stiffness·compression − damping·v)·chassis mass` applied to the chassis as an impulse,
//!   so there is **no unsprung mass, no tyre stiffness and no wheel hop**;
//! - `v` is the chassis' own vertical velocity at the contact point, not the compression
//!   rate: on a bump the damper does not see the road (a "skyhook" damper by construction);
//! - a plain spring and damper: it cannot represent the k2–m3–c1 branch, i.e. the changing
//!   stiffness; the force is clamped at zero when the spring would pull.
//!
//! Tuning, like for like with the quarter car: stiffness per unit chassis mass from the ride
//! rate k1·k3/(k1 + k3) (the static stiffness of spring and tyre in series), damping c1/M from
//! the damper setting in force (so a c1 schedule applies here too).

use crate::car::{CarParams, Corner};
use crate::record::{pitch_roll, CarSample, CarSim, CornerSample, MountTracker};
use crate::road::TwoTrackRoad;
use crate::scenario::DamperSetting;
use crate::DemoError;
use rapier3d_f64::control::{DynamicRayCastVehicleController, WheelTuning};
use rapier3d_f64::prelude::*;
use suspension::params::GRAVITY;
use suspension::Outputs;

/// Spacing of the road mesh along the track \[m\].
pub const MESH_SPACING: f64 = 0.02;

/// The ray-cast car in its own rapier world.
pub struct RaycastCar {
    world: PhysicsWorld,
    vehicle: DynamicRayCastVehicleController,
    chassis: RigidBodyHandle,
    car: CarParams,
    road: TwoTrackRoad,
    damper: DamperSetting,
    mounts: [MountTracker; 4],
    design_wheel_height: [f64; 4],
    time: f64,
}

/// Builds the road's two tracks as one triangle mesh covering world x in `[x0, x1]`: two strips
/// 0.8 m wide centred on the tracks (heights constant across a strip, exact under the ray) and
/// a strip between them.
pub fn road_mesh(road: &TwoTrackRoad, car: &CarParams, x0: f64, x1: f64) -> Collider {
    let half = 0.5 * car.track;
    let zs = [-half - 0.4, -half + 0.4, half - 0.4, half + 0.4];
    let rows = ((x1 - x0) / MESH_SPACING).ceil() as usize + 1;
    let mut vertices = Vec::with_capacity(rows * zs.len());
    for i in 0..rows {
        let x = x0 + i as f64 * MESH_SPACING;
        let left = road.height(true, x);
        let right = road.height(false, x);
        for (j, z) in zs.iter().enumerate() {
            let h = if j < 2 { left } else { right };
            vertices.push(Vector::new(x, h, *z));
        }
    }
    let cols = zs.len() as u32;
    let mut indices = Vec::with_capacity(rows * 6);
    for i in 0..(rows as u32 - 1) {
        for j in 0..cols - 1 {
            let a = i * cols + j;
            let (b, c, d) = (a + 1, a + cols, a + cols + 1);
            // Wound so that the normals point up (+Y).
            indices.push([a, b, c]);
            indices.push([b, d, c]);
        }
    }
    ColliderBuilder::trimesh(vertices, indices)
        .expect("a regular grid is a valid mesh")
        .build()
}

impl RaycastCar {
    /// Rest length of the ray suspension above the static compression \[m\]: the wheel hangs this
    /// far below the hard point at rest.
    pub const STATIC_LENGTH: f64 = 0.30;

    /// Stiffness per unit chassis mass [1/s²] (the controller's `suspension_stiffness`).
    pub fn stiffness_per_mass(car: &CarParams) -> f64 {
        let p = &car.corner;
        p.k1 * p.k3 / (p.k1 + p.k3) / car.sprung_mass
    }

    /// The car at rest at its design height on the road, moving at the road's speed, ready to
    /// run for `duration` seconds with rigid-body step `dt`.
    pub fn new(
        car: CarParams,
        road: TwoTrackRoad,
        damper: DamperSetting,
        dt: f64,
        duration: f64,
    ) -> Result<Self, DemoError> {
        car.validate().map_err(DemoError::Config)?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, -GRAVITY, 0.0);
        world.integration_parameters.dt = dt;
        // One substep, like our car: with rapier's default of four, the controller's
        // once-per-step impulse against per-substep gravity left this car 1.6 mm high at rest.
        world.integration_parameters.num_solver_iterations = 1;

        // Road from behind the rear axle to past the end of the run.
        let x0 = -car.wheelbase - 2.0;
        let x1 = road.speed * duration + 2.0;
        world.insert_collider(road_mesh(&road, &car, x0, x1), None);

        let [ixx, iyy, izz] = car.principal_inertia();
        let chassis_x = -car.cg_to_front(); // front axle starts at world x = 0
        let body = RigidBodyBuilder::dynamic()
            .translation(Vector::new(chassis_x, car.design_cg_height(), 0.0))
            .linvel(Vector::new(road.speed, 0.0, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                car.sprung_mass,
                Vector::new(ixx, iyy, izz),
            ))
            .can_sleep(false)
            .build();
        let chassis = world.insert_body(body);
        world.bodies[chassis].recompute_mass_properties_from_colliders(&world.colliders);

        let k = Self::stiffness_per_mass(&car);
        let c = damper.value(0.0) / car.sprung_mass;
        let mut vehicle = DynamicRayCastVehicleController::new(chassis);
        let mut mounts = Vec::new();
        let mut design_wheel_height = [0.0; 4];
        for corner in Corner::ALL {
            // Each ray spring carries its corner's sprung weight at STATIC_LENGTH.
            let static_compression =
                car.corner_sprung_mass(corner) * GRAVITY / (k * car.sprung_mass);
            let rest = static_compression + Self::STATIC_LENGTH;
            let tuning = WheelTuning {
                suspension_stiffness: k,
                suspension_compression: c,
                suspension_damping: c,
                max_suspension_travel: rest,
                side_friction_stiffness: 1.0,
                friction_slip: 10.5,
                max_suspension_force: 1e9,
            };
            let [x, y, z] = car.wheel_local(corner);
            let hard_point = Vector::new(x, y + Self::STATIC_LENGTH, z);
            vehicle.add_wheel(
                hard_point,
                -Vector::Y,
                Vector::Z,
                rest,
                car.wheel_radius,
                &tuning,
            );
            mounts.push(MountTracker::new(
                &world.bodies[chassis],
                Vector::new(x, 0.0, z),
            ));
            design_wheel_height[corner.index()] = car.design_cg_height() + y;
        }
        let mounts: [MountTracker; 4] = mounts.try_into().expect("four corners");
        let mut sim = Self {
            world,
            vehicle,
            chassis,
            car,
            road,
            damper,
            mounts,
            design_wheel_height,
            time: 0.0,
        };
        // Build the scene queries (the road's BVH) before the first ray cast.
        sim.world.detect_collisions(&(), &());
        sim.update_vehicle();
        Ok(sim)
    }

    fn update_vehicle(&mut self) {
        let c = self.damper.value(self.time) / self.car.sprung_mass;
        for w in self.vehicle.wheels_mut() {
            w.damping_compression = c;
            w.damping_relaxation = c;
        }
        let dt = self.world.integration_parameters.dt;
        let filter = QueryFilter::default().exclude_rigid_body(self.chassis);
        let queries = self.world.broad_phase.as_query_pipeline_mut(
            self.world.narrow_phase.query_dispatcher(),
            &mut self.world.bodies,
            &mut self.world.colliders,
            filter,
        );
        self.vehicle.update_vehicle(dt, queries);
    }

    /// Static load on the ray wheel of `corner`: its share of the chassis weight \[N\].
    pub fn static_load(&self, corner: Corner) -> f64 {
        self.car.corner_sprung_mass(corner) * GRAVITY
    }
}

impl CarSim for RaycastCar {
    fn step(&mut self) -> Result<(), DemoError> {
        if self.time > 0.0 {
            self.update_vehicle();
        }
        self.world.step();
        let dt = self.world.integration_parameters.dt;
        let body = &self.world.bodies[self.chassis];
        for m in &mut self.mounts {
            m.after_step(body, dt);
        }
        self.time += dt;
        Ok(())
    }

    fn sample(&self) -> CarSample {
        let body = &self.world.bodies[self.chassis];
        let pose = body.position();
        let (pitch, roll) = pitch_roll(pose.rotation);
        let q = pose.rotation;
        let c1 = self.damper.value(self.time);
        let mut corners = [CornerSample::default(); 4];
        for corner in Corner::ALL {
            let k = corner.index();
            let wheel = &self.vehicle.wheels()[k];
            let (z, z_dot) = self.mounts[k].motion(body);
            // The wheel centre of the last ray cast (`Wheel::center` lags one update).
            let info = wheel.raycast_info();
            let centre = info.hard_point_ws + wheel.suspension() * info.suspension_length;
            let y = centre.y - self.design_wheel_height[k];
            let normal = if wheel.raycast_info().is_in_contact {
                wheel.wheel_suspension_force
            } else {
                0.0
            };
            let road = self.road.height_at(corner.is_left(), centre.x).0;
            corners[k] = CornerSample {
                outputs: Outputs {
                    z,
                    z_dot,
                    z_ddot: self.mounts[k].acceleration(),
                    y,
                    y_dot: f64::NAN,
                    z1: f64::NAN,
                    z1_dot: f64::NAN,
                    travel: z - y,
                    damper_force: f64::NAN,
                    spring1_force: f64::NAN,
                    spring2_force: f64::NAN,
                    tire_force: self.static_load(corner) - normal,
                },
                road,
                tyre_normal: normal,
                // A ray that finds no road carries nothing; its spring only pushes.
                in_contact: normal > 0.0,
                wheel_centre: [centre.x, centre.y, centre.z],
            };
        }
        CarSample {
            time: self.time,
            chassis_translation: [pose.translation.x, pose.translation.y, pose.translation.z],
            chassis_rotation: [q.x, q.y, q.z, q.w],
            pitch,
            roll,
            c1,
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
