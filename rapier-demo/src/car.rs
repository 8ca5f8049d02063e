//! The car's description: chassis mass and inertia, wheelbase, track, corner masses, and the
//! per-corner suspension (the paper's Table 1).
//!
//! The default car is the **decoupled** configuration: equal corner masses (200 kg sprung each,
//! the paper's m1) and a dynamic index of 1 in pitch and in roll, so that each corner of the car
//! behaves as the paper's quarter car. Numbers (stated once, here):
//!
//! | quantity | value |
//! | --- | --- |
//! | sprung (chassis) mass M | 800 kg (4 × 200 kg) |
//! | wheelbase L / track T | 2.70 m / 1.55 m |
//! | CG to front / rear axle a, b | 1.35 m / 1.35 m |
//! | pitch inertia I_yy = DI·M·a·b | 1458.0 kg·m² (DI = 1) |
//! | roll inertia I_xx = DI·M·(T/2)² | 480.5 kg·m² (DI = 1) |
//! | yaw inertia I_zz = I_xx + I_yy | 1938.5 kg·m² |
//! | unsprung mass per corner m2, shock mass m3 | 12 kg, 1 kg |
//! | wheel radius (drawing and ray length) | 0.30 m |

use suspension::domain::{short, Quantity};
use suspension::full_car::{FullCarCorner, FullCarParams};
use suspension::params::GRAVITY;
use suspension::shock::{ShockParams, Tyre};
use suspension::{ChangingStiffnessParams, ParamError};

/// One of the four corners: the core full car's, so that the rigid car and its linear
/// reference index corners alike.
pub use suspension::full_car::Corner;

/// The car: chassis, geometry and the suspension of each corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarParams {
    /// Per-corner suspension and tyre (Table 1). `m1` is ignored: the corner sprung masses
    /// follow from [`CarParams::sprung_mass`] and [`CarParams::front_fraction`].
    pub corner: ChangingStiffnessParams,
    /// Chassis (sprung) mass M \[kg\].
    pub sprung_mass: f64,
    /// Wheelbase L \[m\].
    pub wheelbase: f64,
    /// Track T \[m\] (the same front and rear).
    pub track: f64,
    /// Share of the sprung mass on the front axle (0.5: equal corner masses).
    pub front_fraction: f64,
    /// Dynamic index in pitch, I_yy / (M·a·b).
    pub pitch_index: f64,
    /// Dynamic index in roll, I_xx / (M·(T/2)²).
    pub roll_index: f64,
    /// Height of the chassis centre of mass (and of the strut top mounts) above the wheel
    /// centres at the design position \[m\]. 0 keeps wheel inertia out of pitch and roll.
    pub cg_above_wheel_centre: f64,
    /// Wheel radius \[m\]: the wheel centre's height above the road at rest.
    pub wheel_radius: f64,
}

impl Default for CarParams {
    fn default() -> Self {
        Self::decoupled()
    }
}

impl CarParams {
    /// Each wheel's own rotational inertia about each axis [kg·m²]. The wheels do not spin
    /// here: the struts lock their rotation to the chassis, so this only adds to the chassis'.
    pub const WHEEL_INERTIA: f64 = 0.05;

    /// The decoupled car of the module docs: every corner is the paper's quarter car.
    pub fn decoupled() -> Self {
        Self {
            corner: ChangingStiffnessParams::default(),
            sprung_mass: 800.0,
            wheelbase: 2.70,
            track: 1.55,
            front_fraction: 0.5,
            pitch_index: 1.0,
            roll_index: 1.0,
            cg_above_wheel_centre: 0.0,
            wheel_radius: 0.30,
        }
    }

    /// Checks that the numbers describe a car.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("sprung_mass", self.sprung_mass),
            ("wheelbase", self.wheelbase),
            ("track", self.track),
            ("pitch_index", self.pitch_index),
            ("roll_index", self.roll_index),
            ("wheel_radius", self.wheel_radius),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "car parameter `{name}` must be positive, got {}",
                    short(v)
                ));
            }
        }
        if !(self.front_fraction > 0.0 && self.front_fraction < 1.0) {
            return Err(format!(
                "car parameter `front_fraction` must lie in (0, 1), got {}",
                short(self.front_fraction)
            ));
        }
        if !self.cg_above_wheel_centre.is_finite() {
            return Err("car parameter `cg_above_wheel_centre` must be finite".into());
        }
        self.check_inertias()
            .map_err(|(field, reason)| format!("car parameter `{field}`: {reason}"))?;
        self.corner.validate().map_err(|e| e.to_string())
    }

    /// The chassis inertias the dynamic indices give (I = index·M·a·b in pitch,
    /// index·M·(T/2)² in roll), each inside the core's inertia domain, or rapier would
    /// integrate a NaN or inf body: the refusal names the index (`pitch_index`,
    /// `roll_index`) and says why.
    /// The pitch inertia is index·M·a·b: when it falls outside but the same index with the
    /// centre of mass mid-wheelbase would not, the cause is `front_fraction` (a centre of mass
    /// on an axle), named instead of the index.
    pub fn check_inertias(&self) -> Result<(), (&'static str, String)> {
        let [roll, _, pitch] = self.principal_inertia();
        let mid_pitch = self.pitch_index * self.sprung_mass * (0.5 * self.wheelbase).powi(2);
        let pitch_field = if Quantity::Inertia.contains(mid_pitch) {
            "front_fraction"
        } else {
            "pitch_index"
        };
        for (field, axis, i) in [(pitch_field, "pitch", pitch), ("roll_index", "roll", roll)] {
            Quantity::Inertia.check("", i).map_err(|e| {
                let reason = match e {
                    ParamError::Invalid { reason, .. } => reason,
                    other => other.to_string(),
                };
                (field, format!("the chassis' {axis} inertia {reason}"))
            })?;
        }
        Ok(())
    }

    /// Distance from the centre of mass forward to the front axle, a \[m\].
    pub fn cg_to_front(&self) -> f64 {
        self.wheelbase * (1.0 - self.front_fraction)
    }

    /// Distance from the centre of mass back to the rear axle, b \[m\].
    pub fn cg_to_rear(&self) -> f64 {
        self.wheelbase * self.front_fraction
    }

    /// Sprung mass carried by one corner \[kg\].
    pub fn corner_sprung_mass(&self, corner: Corner) -> f64 {
        let axle = if corner.is_front() {
            self.front_fraction
        } else {
            1.0 - self.front_fraction
        };
        0.5 * self.sprung_mass * axle
    }

    /// Principal inertia of the chassis about its centre of mass, (I_xx roll, I_yy yaw,
    /// I_zz pitch) in rapier's frame (X forward, Y up, Z right) [kg·m²].
    pub fn principal_inertia(&self) -> [f64; 3] {
        let roll = self.roll_index * self.sprung_mass * (0.5 * self.track).powi(2);
        let pitch = self.pitch_index * self.sprung_mass * self.cg_to_front() * self.cg_to_rear();
        [roll, roll + pitch, pitch]
    }

    /// Strut top mount of `corner` in the chassis frame (origin at the centre of mass) \[m\].
    pub fn mount_local(&self, corner: Corner) -> [f64; 3] {
        let x = if corner.is_front() {
            self.cg_to_front()
        } else {
            -self.cg_to_rear()
        };
        let z = if corner.is_left() {
            -0.5 * self.track
        } else {
            0.5 * self.track
        };
        [x, 0.0, z]
    }

    /// Wheel centre of `corner` at the design position, in the chassis frame \[m\].
    pub fn wheel_local(&self, corner: Corner) -> [f64; 3] {
        let [x, _, z] = self.mount_local(corner);
        [x, -self.cg_above_wheel_centre, z]
    }

    /// Height of the centre of mass above a flat road at the design position \[m\].
    pub fn design_cg_height(&self) -> f64 {
        self.wheel_radius + self.cg_above_wheel_centre
    }

    /// The standalone quarter car that `corner` should behave like (m1 = its sprung mass).
    pub fn quarter_car(&self, corner: Corner) -> ChangingStiffnessParams {
        ChangingStiffnessParams {
            m1: self.corner_sprung_mass(corner),
            ..self.corner
        }
    }

    /// Static load on the tyre of `corner`: sprung share, unsprung mass and shock mass,
    /// (m1 + m2 + m3)·g, the core's quarter-car figure \[N\]. The one definition the car's tyres,
    /// its shocks' preload ([`Self::shock_preload`]), its metrics and its plots use.
    pub fn static_tire_load(&self, corner: Corner) -> f64 {
        self.quarter_car(corner).static_tire_load()
    }

    /// The core's linear full car ([`suspension::full_car`]) for this car: the same masses,
    /// inertias, geometry and corners, derived from these fields (the one source), so that it
    /// is the rigid car's reference for every configuration.
    pub fn full_car(&self) -> FullCarParams {
        let [roll, _, pitch] = self.principal_inertia();
        // The struts lock the wheels' rotation and their motion across the strut to the
        // chassis: in pitch and roll each wheel turns with it and, hanging h below the centre
        // of mass, swings with it by h·angle. Both add to the chassis' inertia.
        let locked =
            4.0 * (Self::WHEEL_INERTIA + self.corner.m2 * self.cg_above_wheel_centre.powi(2));
        let corner = |c: Corner| FullCarCorner {
            shock: ShockParams {
                m3: self.corner.m3,
                k1: self.corner.k1,
                k2: self.corner.k2,
                preload: self.shock_preload(c),
            },
            c1: self.corner.c1,
            wheel_mass: self.corner.m2,
            tyre: Tyre {
                k: self.corner.k3,
                c: self.corner.c2,
            },
        };
        FullCarParams {
            sprung_mass: self.sprung_mass,
            pitch_inertia: pitch + locked,
            roll_inertia: roll + locked,
            wheelbase: self.wheelbase,
            front_track: self.track,
            rear_track: self.track,
            cg_to_front_axle: self.cg_to_front(),
            cg_lateral_offset: 0.0,
            cg_height: self.cg_above_wheel_centre,
            corners: Corner::ALL.map(corner),
        }
    }

    /// Preload of the main spring of `corner`: everything the tyre carries above the wheel,
    /// sprung share and shock mass, (m1 + m3)·g = [`Self::static_tire_load`] − m2·g \[N\]. At rest
    /// the damper carries nothing, so the k2 branch hands m3's weight to the chassis mount.
    pub fn shock_preload(&self, corner: Corner) -> f64 {
        self.static_tire_load(corner) - self.corner.m2 * GRAVITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A library user's car (not only the CLI's) is refused when an index gives an inertia
    /// outside the core's domain (1e-300 → ~1e-297 kg·m², 1e308 → inf), naming the index.
    #[test]
    fn validate_refuses_chassis_inertias_outside_the_domain() {
        for (pitch_index, roll_index, field) in [
            (1e-300, 1.0, "pitch_index"),
            (1e308, 1.0, "pitch_index"),
            (1.0, 1e-300, "roll_index"),
        ] {
            let car = CarParams {
                pitch_index,
                roll_index,
                ..CarParams::decoupled()
            };
            assert_refused(&car, field);
        }
        // A centre of mass on an axle (a·b ≈ 0) is the front fraction's fault, not the index's.
        for front_fraction in [1e-300, 1.0 - 1e-16] {
            let car = CarParams {
                front_fraction,
                ..CarParams::decoupled()
            };
            assert_refused(&car, "front_fraction");
        }
        fn assert_refused(car: &CarParams, field: &str) {
            let e = car.validate().unwrap_err();
            assert!(
                e.starts_with(&format!("car parameter `{field}`: the chassis'")),
                "{e}"
            );
        }
        assert!(CarParams::decoupled().validate().is_ok());
    }

    #[test]
    fn decoupled_car_has_dynamic_index_one_and_equal_corners() {
        let car = CarParams::decoupled();
        let [roll, yaw, pitch] = car.principal_inertia();
        assert!((pitch - 1458.0).abs() < 1e-9);
        assert!((roll - 480.5).abs() < 1e-9);
        assert!((yaw - 1938.5).abs() < 1e-9);
        for c in Corner::ALL {
            assert_eq!(car.corner_sprung_mass(c), 200.0);
            assert_eq!(car.quarter_car(c), ChangingStiffnessParams::default());
        }
        // Dynamic index 1: the chassis is dynamically two point masses on each axle.
        let (a, b) = (car.cg_to_front(), car.cg_to_rear());
        assert!((pitch / (car.sprung_mass * a * b) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_bad_field() {
        let car = CarParams {
            track: -1.0,
            ..CarParams::decoupled()
        };
        assert!(car.validate().unwrap_err().contains("track"));
    }
}
