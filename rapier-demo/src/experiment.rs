//! One experiment: a scenario run on our car, on the ray-cast car and on the quarter car under
//! each corner, with the metrics and every output file.

use crate::car::{CarParams, Corner};
use crate::raycast_car::RaycastCar;
use crate::record::{run, CarRecord};
use crate::reference::quarter_car;
use crate::replay::Replay;
use crate::report::{car_metrics, plot_corner, write_corner_csvs, CarMetrics, CarSummary};
use crate::road::TwoTrackRoad;
use crate::scenario::{DamperSetting, ScenarioSpec};
use crate::shock_car::{Backend, ShockCar, ShockCarOptions};
use crate::DemoError;
use serde::Serialize;
use std::path::Path;
use suspension::Trajectory;

/// What to run.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// Scenario and road.
    pub scenario: ScenarioSpec,
    /// The car.
    pub car: CarParams,
    /// Damper setting (all four corners).
    pub damper: DamperSetting,
    /// Shock backend of our car.
    pub backend: Backend,
    /// Rigid-body step \[s\].
    pub dt: f64,
    /// Also run the ray-cast baseline.
    pub raycast: bool,
    /// Gauss–Seidel sweeps per step of our car ([`ShockCarOptions::pgs_iterations`]).
    pub pgs_iterations: usize,
}

/// Everything an experiment produced.
pub struct Outcome {
    /// The road used.
    pub road: TwoTrackRoad,
    /// Our car.
    pub ours: CarRecord,
    /// The ray-cast car, if run.
    pub raycast: Option<CarRecord>,
    /// The quarter car under each corner (fl, fr, rl, rr).
    pub quarter: [Trajectory; 4],
    /// The metrics file's content.
    pub metrics: MetricsFile,
}

/// The metrics JSON.
#[derive(Debug, Clone, Serialize)]
pub struct MetricsFile {
    /// Scenario name.
    pub scenario: String,
    /// Road description.
    pub road: String,
    /// Backend of our car.
    pub backend: String,
    /// Speed \[m/s\].
    pub speed: f64,
    /// Rigid-body step \[s\].
    pub dt: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Damper setting.
    pub damper: String,
    /// The car's numbers.
    pub car: CarSummary,
    /// Our car on the plugin's shocks.
    pub shock_car: CarMetrics,
    /// The ray-cast baseline.
    pub raycast_car: Option<CarMetrics>,
}

impl Experiment {
    /// The scenario's defaults on the decoupled car, native backend, 2 openings, dt = 1 ms.
    pub fn new(scenario: ScenarioSpec) -> Self {
        Self {
            scenario,
            car: CarParams::decoupled(),
            damper: DamperSetting::Constant(suspension::ChangingStiffnessParams::default().c1),
            backend: Backend::Native,
            dt: 1e-3,
            raycast: true,
            pgs_iterations: ShockCarOptions::default().pgs_iterations,
        }
    }

    /// Runs the three models.
    pub fn run(&self) -> Result<Outcome, DemoError> {
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(DemoError::Config(format!(
                "dt must be positive, got {}",
                suspension::domain::short(self.dt)
            )));
        }
        let road = self.scenario.road()?;
        let duration = self.scenario.duration;
        let options = ShockCarOptions {
            dt: self.dt,
            pgs_iterations: self.pgs_iterations,
        };
        let mut car = ShockCar::new(
            self.car,
            road.clone(),
            self.damper.clone(),
            &self.backend,
            options,
        )?;
        let loads = car.static_loads();
        let ours = run(&mut car, duration)?;
        let mut quarter = Vec::new();
        for c in Corner::ALL {
            quarter.push(quarter_car(
                &self.car,
                &road,
                c,
                &self.damper,
                duration,
                self.dt,
            )?);
        }
        let quarter: [Trajectory; 4] = quarter
            .try_into()
            .map_err(|_| DemoError::Config("four corners".into()))?;
        let raycast = if self.raycast {
            let mut rc = RaycastCar::new(
                self.car,
                road.clone(),
                self.damper.clone(),
                self.dt,
                duration,
            )?;
            let load = Corner::ALL.map(|c| rc.static_load(c));
            let rec = run(&mut rc, duration)?;
            Some((rec, load))
        } else {
            None
        };
        let metrics = MetricsFile {
            scenario: self.scenario.kind.name().to_string(),
            road: road.describe(),
            backend: self.backend.name().to_string(),
            speed: road.speed,
            dt: self.dt,
            duration,
            damper: self.damper.describe(),
            car: CarSummary::from(&self.car),
            shock_car: car_metrics(&ours, |c| loads[c.index()], Some(&quarter))?,
            raycast_car: raycast
                .as_ref()
                .map(|(r, load)| car_metrics(r, |c| load[c.index()], Some(&quarter)))
                .transpose()?,
        };
        Ok(Outcome {
            road,
            ours,
            raycast: raycast.map(|(r, _)| r),
            quarter,
            metrics,
        })
    }
}

impl Outcome {
    /// Writes the metrics JSON, per-corner CSVs (car, ray-cast car, quarter car), one SVG per
    /// corner and the replay trajectory into `dir`.
    pub fn write(&self, dir: &Path, car: &CarParams) -> Result<(), DemoError> {
        std::fs::create_dir_all(dir)?;
        let json =
            serde_json::to_string_pretty(&self.metrics).map_err(|e| DemoError::Io(e.into()))?;
        std::fs::write(dir.join("metrics.json"), json)?;
        write_corner_csvs(&self.ours, dir, "car")?;
        if let Some(r) = &self.raycast {
            write_corner_csvs(r, dir, "raycast")?;
        }
        let title = format!("{} ({})", self.metrics.scenario, self.metrics.damper);
        for c in Corner::ALL {
            let tr = &self.quarter[c.index()];
            crate::report::write_quarter_csv(
                tr,
                car.static_tire_load(c),
                &dir.join(format!("quarter_{}.csv", c.name())),
            )?;
            plot_corner(
                &dir.join(format!("{}.svg", c.name())),
                c,
                &title,
                &self.ours,
                tr,
                self.raycast.as_ref(),
                car.static_tire_load(c),
            )?;
        }
        let replay = Replay::new(&title, car, &self.road, &self.ours);
        let replay = match &self.raycast {
            Some(twin) => replay.with_ghost(twin),
            None => replay,
        };
        replay.write(&dir.join("trajectory.json"))
    }
}
