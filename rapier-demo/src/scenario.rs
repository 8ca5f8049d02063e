//! The named runs: which road under which track, for how long, with which damper setting.

use crate::road::{FadeIn, Flat, Tabulated, TwoTrackRoad};
use crate::DemoError;
use std::path::PathBuf;
use std::sync::Arc;
use suspension::road::{Bump, IsoClass, IsoRoad, Road, SampledRoad, Sine, Step};
use suspension::DamperControl;

/// The scenarios `--scenario` accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ScenarioKind {
    /// A cosine bump (5 cm high, 0.5 m long) under both tracks: heave, then pitch.
    BumpBoth,
    /// The same bump under the left track only: roll.
    BumpOne,
    /// A sine road (0.01 m, `--frequency` Hz, the paper's input) under both tracks.
    Sine,
    /// An ISO 8608 random road (`--iso-class`, `--speed`), independent left and right tracks.
    Iso,
    /// A road read from CSV (`--road-csv`, columns `time` and `x`; `--road-csv-right` optional).
    Csv,
    /// The paper's 0.01 m step under both tracks.
    Step,
}

impl ScenarioKind {
    /// Every scenario, for tests and `--help`.
    pub const ALL: [ScenarioKind; 6] = [
        ScenarioKind::BumpBoth,
        ScenarioKind::BumpOne,
        ScenarioKind::Sine,
        ScenarioKind::Iso,
        ScenarioKind::Csv,
        ScenarioKind::Step,
    ];

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::BumpBoth => "bump-both",
            ScenarioKind::BumpOne => "bump-one",
            ScenarioKind::Sine => "sine",
            ScenarioKind::Iso => "iso",
            ScenarioKind::Csv => "csv",
            ScenarioKind::Step => "step",
        }
    }

    /// Speed used when `--speed` is not given \[m/s\].
    pub fn default_speed(self) -> f64 {
        match self {
            ScenarioKind::Iso => 20.0,
            _ => 10.0,
        }
    }

    /// Duration used when `--duration` is not given \[s\].
    pub fn default_duration(self) -> f64 {
        match self {
            ScenarioKind::BumpBoth | ScenarioKind::BumpOne => 3.0,
            ScenarioKind::Sine => 5.0,
            ScenarioKind::Iso => 10.0,
            ScenarioKind::Csv => 5.0,
            ScenarioKind::Step => 3.0,
        }
    }
}

/// The damper setting of a run, the same at all four corners.
#[derive(Debug, Clone, PartialEq)]
pub enum DamperSetting {
    /// One c1 for the whole run \[N·s/m\].
    Constant(f64),
    /// Piecewise-constant (from time \[s\], c1 \[N·s/m\]), sorted by time.
    Schedule(Vec<(f64, f64)>),
}

impl DamperSetting {
    /// c1 in force at time `t` (the core's rule: the last entry whose time has come).
    pub fn value(&self, t: f64) -> f64 {
        match self {
            DamperSetting::Constant(c) => *c,
            DamperSetting::Schedule(table) => {
                let first = table.first().map_or(0.0, |e| e.1);
                suspension::simulate::scheduled_damper(table, first, t)
            }
        }
    }

    /// The same setting for the core's [`suspension::simulate()`]: the model's c1 to start
    /// with (its one home) and how it changes.
    pub fn to_core(&self) -> (f64, DamperControl) {
        match self {
            DamperSetting::Constant(c) => (*c, DamperControl::Fixed),
            DamperSetting::Schedule(t) => (self.value(0.0), DamperControl::Schedule(t.clone())),
        }
    }

    /// Parses `t:c1,t:c1,…` (the core's schedule syntax and checks: times increasing, c1 in
    /// the damping domain, numbers or fractions).
    pub fn parse_schedule(text: &str) -> Result<Self, DemoError> {
        suspension::simulate::parse_schedule(text)
            .map(DamperSetting::Schedule)
            .map_err(DemoError::Config)
    }

    /// A short description for reports.
    pub fn describe(&self) -> String {
        match self {
            DamperSetting::Constant(c) => format!("c1 = {c} N·s/m"),
            DamperSetting::Schedule(t) => {
                let items: Vec<String> = t.iter().map(|(t, c)| format!("{c} from {t} s")).collect();
                format!("c1 schedule: {}", items.join(", "))
            }
        }
    }
}

/// Everything that defines the road of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioSpec {
    /// Which scenario.
    pub kind: ScenarioKind,
    /// Vehicle speed \[m/s\].
    pub speed: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// Sine frequency \[Hz\] (sine scenario).
    pub frequency: f64,
    /// Bump height \[m\] (bump scenarios).
    pub bump_height: f64,
    /// Step height \[m\] (step scenario; the paper's 0.01 m).
    pub step_height: f64,
    /// ISO 8608 class (iso scenario).
    pub iso_class: IsoClass,
    /// Random seed of the left ISO track (the right one uses seed + 1).
    pub seed: u64,
    /// CSV profile of the left track (csv scenario).
    pub road_csv: Option<PathBuf>,
    /// CSV profile of the right track (csv scenario; defaults to the left one).
    pub road_csv_right: Option<PathBuf>,
}

impl ScenarioSpec {
    /// The decoupled car's roads against the quarter car (`tests/validation.rs`,
    /// `tests/pgs_iterations.rs`), small enough that no tyre lifts off (the standalone quarter
    /// car's tyre is linear): a 5 mm bump and a 5 mm step at 10 m/s, and the paper's 0.01 m
    /// sine at 1 Hz over 3 s.
    pub fn small_roads() -> [Self; 3] {
        let mut bump = Self::new(ScenarioKind::BumpBoth);
        bump.bump_height = 0.005;
        let mut sine = Self::new(ScenarioKind::Sine);
        sine.duration = 3.0;
        let mut step = Self::new(ScenarioKind::Step);
        step.step_height = 0.005;
        [bump, sine, step]
    }

    /// The scenario with its default speed, duration and road parameters.
    pub fn new(kind: ScenarioKind) -> Self {
        Self {
            kind,
            speed: kind.default_speed(),
            duration: kind.default_duration(),
            frequency: 1.0,
            bump_height: 0.05,
            step_height: 0.01,
            iso_class: IsoClass::C,
            seed: 1,
            road_csv: None,
            road_csv_right: None,
        }
    }

    /// Grid of the tabulated ISO road \[s\].
    pub const ISO_TABLE_STEP: f64 = 2.5e-4;

    /// Time the front wheels reach the bump or the step \[s\].
    pub const EVENT_TIME: f64 = 0.2;

    /// Builds the two-track road.
    pub fn road(&self) -> Result<TwoTrackRoad, DemoError> {
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return Err(DemoError::Config(format!(
                "speed must be positive, got {}",
                suspension::domain::short(self.speed)
            )));
        }
        let v = self.speed;
        let bump = || Bump {
            height: self.bump_height,
            length: 0.5,
            speed: v,
            start: Self::EVENT_TIME,
        };
        Ok(match self.kind {
            ScenarioKind::BumpBoth => TwoTrackRoad::both(Arc::new(bump()), v),
            ScenarioKind::BumpOne => TwoTrackRoad {
                left: Arc::new(bump()),
                right: Arc::new(Flat),
                speed: v,
            },
            ScenarioKind::Sine => TwoTrackRoad::both(
                Arc::new(Sine {
                    amplitude: 0.01,
                    frequency: self.frequency,
                }),
                v,
            ),
            ScenarioKind::Step => TwoTrackRoad::both(
                Arc::new(Step {
                    amplitude: self.step_height,
                    time: Self::EVENT_TIME,
                }),
                v,
            ),
            ScenarioKind::Iso => {
                // Tabulated over the run (the rear wheels reach back one wheelbase).
                let (t0, t1) = (-10.0 / v, self.duration + 1.0);
                let track = |seed: u64| -> Result<Arc<dyn Road>, DemoError> {
                    let faded = FadeIn {
                        inner: Arc::new(IsoRoad::new(self.iso_class, v, seed)?),
                        start: 0.0,
                        duration: 1.0,
                    };
                    Ok(Arc::new(Tabulated::new(
                        &faded,
                        t0,
                        t1,
                        Self::ISO_TABLE_STEP,
                    )))
                };
                TwoTrackRoad {
                    left: track(self.seed)?,
                    right: track(self.seed.wrapping_add(1))?,
                    speed: v,
                }
            }
            ScenarioKind::Csv => {
                let left = self.road_csv.as_ref().ok_or_else(|| {
                    DemoError::Config("scenario csv needs --road-csv PATH".into())
                })?;
                let left: Arc<dyn Road> = Arc::new(SampledRoad::from_csv(left)?);
                let right: Arc<dyn Road> = match &self.road_csv_right {
                    Some(p) => Arc::new(SampledRoad::from_csv(p)?),
                    None => left.clone(),
                };
                TwoTrackRoad {
                    left,
                    right,
                    speed: v,
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_parses_and_applies_like_the_core() {
        let s = DamperSetting::parse_schedule("0:2239.2128, 1.5:330").unwrap();
        assert_eq!(s.value(0.0), 2239.2128);
        assert_eq!(s.value(1.49), 2239.2128);
        assert_eq!(s.value(1.5), 330.0);
        assert!(DamperSetting::parse_schedule("1:3,0.5:2").is_err());
        assert!(DamperSetting::parse_schedule("1;3").is_err());
        assert!(DamperSetting::parse_schedule("1:-3").is_err());
    }

    #[test]
    fn every_scenario_but_csv_builds_without_input() {
        for kind in ScenarioKind::ALL {
            let r = ScenarioSpec::new(kind).road();
            assert_eq!(r.is_ok(), kind != ScenarioKind::Csv, "{}", kind.name());
        }
    }

    #[test]
    fn bump_one_has_a_flat_right_track() {
        let road = ScenarioSpec::new(ScenarioKind::BumpOne).road().unwrap();
        let t = ScenarioSpec::EVENT_TIME + 0.025;
        assert!(road.left.x(t) > 0.04);
        assert_eq!(road.right.x(t), 0.0);
    }
}
