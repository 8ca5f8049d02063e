//! Grids of design-sweep cases: the cartesian product of axes.

use super::case::{DamperSetting, SweepBase, SweepCase};
use super::{check_size, SweepError};
use crate::control::ControllerSpec;
use crate::domain::check_run;
use crate::road::IsoClass;
use serde::{Deserialize, Serialize};

/// A grid of cases: every combination of the axes' values (the cartesian product), the rest
/// from `base` and the run settings.
///
/// Order ([`SweepGrid::cases`]): k2, then m3, damper, damper_scale, controller, class, speed
/// and seed, the last axis varying fastest (like nested loops in that order); within an axis
/// its values in the order given. The order is part of the interface: row i of a sweep is case
/// i. A controller sets c1 from t = 0, so the damper setting and scale do not act on its run:
/// a controller's cases are made once per (k2, m3, class, speed, seed), at the first damper
/// setting with scale 1 (its loop turn of the first setting and scale), not once per setting
/// (which would repeat the same run).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepGrid {
    /// The car's other parameters (m1, m2, k1, k3, c2).
    pub base: SweepBase,
    /// k2 values [N/m].
    pub k2: Vec<f64>,
    /// m3 values \[kg\].
    pub m3: Vec<f64>,
    /// Damper settings.
    pub damper: Vec<DamperSetting>,
    /// Damper scales.
    pub damper_scale: Vec<f64>,
    /// Controllers (`None`: c1 fixed); absent in JSON: `[None]`.
    #[serde(default = "no_controller")]
    pub controller: Vec<Option<ControllerSpec>>,
    /// Road classes.
    #[serde(with = "class_letters")]
    pub class: Vec<IsoClass>,
    /// Speeds [m/s].
    pub speed: Vec<f64>,
    /// Road seeds.
    pub seed: Vec<u64>,
    /// Run length of every case \[s\].
    pub t_end: f64,
    /// Step of every case \[s\].
    pub dt: f64,
    /// The slack tyre for every case (`false`: bonded).
    pub slack_tire: bool,
    /// The damper table of every case (see [`SweepCase::damper_table`]; `damper_scale` then
    /// scales its forces); absent in JSON: `None`, the linear damper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damper_table: Option<crate::damper::DamperTable>,
}

/// The controller axis of a grid that gives none: c1 fixed.
fn no_controller() -> Vec<Option<ControllerSpec>> {
    vec![None]
}

/// A list of [`IsoClass`] as letters.
mod class_letters {
    use crate::road::IsoClass;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(c: &[IsoClass], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(c.iter().map(|c| format!("{c:?}")))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<IsoClass>, D::Error> {
        Vec::<String>::deserialize(d)?
            .iter()
            .map(|s| {
                IsoClass::from_letter(s).ok_or_else(|| {
                    serde::de::Error::custom(format!("ISO 8608 class `{s}` is not one of A–H"))
                })
            })
            .collect()
    }
}

impl SweepGrid {
    /// The grid of the single case `case` (every axis one value): extend its axes.
    pub fn of(case: &SweepCase) -> Self {
        Self {
            base: case.base,
            k2: vec![case.k2],
            m3: vec![case.m3],
            damper: vec![case.damper],
            damper_scale: vec![case.damper_scale],
            controller: vec![case.controller.clone()],
            class: vec![case.class],
            speed: vec![case.speed],
            seed: vec![case.seed],
            t_end: case.t_end,
            dt: case.dt,
            slack_tire: case.slack_tire,
            damper_table: case.damper_table.clone(),
        }
    }

    /// The number of controllers (`Some`) and of fixed entries (`None`) on the controller axis.
    fn controller_counts(&self) -> (usize, usize) {
        let n = self.controller.iter().filter(|c| c.is_some()).count();
        (n, self.controller.len() - n)
    }

    /// The number of cases, refused if an axis is empty or the grid holds more than
    /// [`MAX_SWEEP_CASES`](crate::sweep::MAX_SWEEP_CASES) cases or
    /// [`MAX_SWEEP_STEPS`](crate::sweep::MAX_SWEEP_STEPS) steps (checked before expanding).
    pub fn case_count(&self) -> Result<usize, SweepError> {
        let axes = [
            ("k2", self.k2.len()),
            ("m3", self.m3.len()),
            ("damper", self.damper.len()),
            ("damper_scale", self.damper_scale.len()),
            ("controller", self.controller.len()),
            ("class", self.class.len()),
            ("speed", self.speed.len()),
            ("seed", self.seed.len()),
        ];
        for (name, len) in axes {
            if len == 0 {
                return Err(SweepError::new(format!("{name}: the axis has no values")));
            }
        }
        // Fixed entries run every damper setting and scale, controllers once (see the order).
        let (ctl, fixed) = self.controller_counts();
        let roads = [self.class.len(), self.speed.len(), self.seed.len()]
            .into_iter()
            .fold(
                self.k2.len().saturating_mul(self.m3.len()),
                usize::saturating_mul,
            );
        let settings = self.damper.len().saturating_mul(self.damper_scale.len());
        let n = roads.saturating_mul(fixed.saturating_mul(settings).saturating_add(ctl));
        let steps = check_run(self.t_end, self.dt)?;
        check_size(n, (n as u64).saturating_mul(steps as u64))?;
        let number = |v: &f64| crate::domain::short(*v + 0.0);
        repeats("k2", &self.k2, number)?;
        repeats("m3", &self.m3, number)?;
        repeats("damper", &self.damper, |d| match d {
            DamperSetting::Openings(n) => format!("{n} openings"),
            DamperSetting::C1(c) => format!("c1 = {}", number(c)),
        })?;
        repeats("damper_scale", &self.damper_scale, number)?;
        repeats("controller", &self.controller, |c| match c {
            None => "none".to_string(),
            // A law at its default tuning by its name (as `--controller` gives it).
            Some(spec) if *spec == ControllerSpec::new(spec.law) => spec.law.name().to_string(),
            Some(spec) => format!("{spec:?}"),
        })?;
        repeats("class", &self.class, |c| format!("{c:?}"))?;
        repeats("speed", &self.speed, number)?;
        repeats("seed", &self.seed, u64::to_string)?;
        Ok(n)
    }

    /// Every case, in the documented order. The grid's size is checked first; the cases'
    /// values are checked by [`sweep_cases`](crate::sweep::sweep_cases) (each in its own row).
    pub fn cases(&self) -> Result<Vec<SweepCase>, SweepError> {
        let mut out = Vec::with_capacity(self.case_count()?);
        for &k2 in &self.k2 {
            for &m3 in &self.m3 {
                for (i, &damper) in self.damper.iter().enumerate() {
                    for (j, &damper_scale) in self.damper_scale.iter().enumerate() {
                        for controller in &self.controller {
                            // A controller's run: once, at the first setting with scale 1.
                            let damper_scale = match controller {
                                None => damper_scale,
                                Some(_) if i == 0 && j == 0 => 1.0,
                                Some(_) => continue,
                            };
                            for &class in &self.class {
                                for &speed in &self.speed {
                                    for &seed in &self.seed {
                                        out.push(SweepCase {
                                            base: self.base,
                                            k2,
                                            m3,
                                            damper,
                                            damper_scale,
                                            class,
                                            speed,
                                            seed,
                                            t_end: self.t_end,
                                            dt: self.dt,
                                            slack_tire: self.slack_tire,
                                            controller: controller.clone(),
                                            damper_table: self.damper_table.clone(),
                                        });
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        Ok(out)
    }
}

/// Refuses an axis that gives a value twice: it would repeat the same runs, row for row (as
/// `--controller skyhook,skyhook` always was; `--k2 4e4,4e4` ran every case twice). Hashed by
/// the shown value, so a 100,000-value axis costs milliseconds.
fn repeats<T>(name: &str, values: &[T], show: impl Fn(&T) -> String) -> Result<(), SweepError> {
    let mut seen = std::collections::HashSet::with_capacity(values.len());
    for v in values {
        let shown = show(v);
        if !seen.insert(shown.clone()) {
            return Err(SweepError::new(format!(
                "{name}: `{shown}` is given twice (it would repeat the same runs)"
            )));
        }
    }
    Ok(())
}
