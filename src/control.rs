//! Semi-active control of the damper coefficient c1: skyhook (on-off and continuous),
//! groundhook, their hybrid and acceleration-driven damping (ADD).
//!
//! A semi-active damper cannot push: its force is always c·v with c ≥ 0 and v its own rate of
//! extension. Each law below asks for a force (a "sky" damper on the body, a "ground" damper on
//! the wheel, …) and sets c to the coefficient that delivers it when the damper can, its lower
//! bound when it cannot. The output is clamped to `[c_min, c_max]` (by default Table 2's range,
//! [`C1_MIN`] … [`C1_MAX`]) and optionally rate-limited.
//!
//! Shaped like rapier's controllers: a value with builder-style configuration
//! ([`SemiActive::skyhook`]`(…)?.`[`with_bounds`](SemiActive::with_bounds)`(…)?.`
//! [`with_rate_limit`](SemiActive::with_rate_limit)`(…)?`) and one call per step,
//! [`SemiActive::update`]`(dt, &sensors) → c1`. A run of the core takes one as
//! [`DamperControl::Controller`](crate::DamperControl::Controller): it is updated at the start
//! of every step with the outputs then and its c1 is held over the step (zero-order hold).
//!
//! ## Sensors and sign conventions
//! [`Sensors`] holds the sprung velocity ż, the unsprung velocity ẏ, the sprung acceleration z̈
//! (all positive up) and the damper's own rate of extension v. In the CS car the damper sits
//! between m3 and the wheel m2, so **v = ż1 − ẏ**, not the strut's ż − ẏ: the condition "can
//! the damper give the asked-for force" is about the damper's own velocity (its force is
//! c1·(ż1 − ẏ), whatever the strut does), and because m3 is small (Table 1: 1 kg against the
//! body's 200 kg) the k2 spring passes that same force on to the body, up to m3·z̈1. Using ż − ẏ
//! instead would mis-sign the law whenever k2's deflection rate ż − ż1 outweighs ż1 − ẏ, as near
//! the wheel-hop frequency, where the k2–c1 branch is nearly locked. The passive car has no m3
//! (it reports `z1_dot` as NaN), and there v = ż − ẏ ([`Sensors::from_outputs`] picks it).
//!
//! The damper's force on its upper end (m3, and through k2 the body) is −c·v, on the wheel +c·v.

use crate::domain::{short, Quantity};
use crate::orifice::TABLE_2;
use crate::outputs::Outputs;
use crate::params::ParamError;
use serde::{Deserialize, Serialize};

/// The smallest c1 of Table 2 [N·s/m] (10 openings): the default lower bound of a controller.
pub const C1_MIN: f64 = {
    let mut m = TABLE_2[0].1;
    let mut i = 1;
    while i < TABLE_2.len() {
        if TABLE_2[i].1 < m {
            m = TABLE_2[i].1;
        }
        i += 1;
    }
    m
};

/// The largest c1 of Table 2 [N·s/m] (2 openings): the default upper bound of a controller.
pub const C1_MAX: f64 = {
    let mut m = TABLE_2[0].1;
    let mut i = 1;
    while i < TABLE_2.len() {
        if TABLE_2[i].1 > m {
            m = TABLE_2[i].1;
        }
        i += 1;
    }
    m
};

/// The default gain of the laws that take one [N·s/m]: skyhook's c_sky, groundhook's c_gnd and
/// the hybrid's G (the CLI's and the control study's default; the skyhook figure measured best
/// for comfort on ISO class B, see the README's "Semi-active control").
pub const DEFAULT_GAIN: f64 = 2000.0;

/// The hybrid law's default blend α (halfway between skyhook and groundhook).
pub const DEFAULT_HYBRID_ALPHA: f64 = 0.5;

/// The fastest rate limit accepted [N·s/m per s]: 10⁹, Table 2's whole range in 2 µs (faster
/// is the same as none: leave the limit out).
pub const MAX_RATE_LIMIT: f64 = 1e9;

/// What a controller measures at the start of a step (all velocities positive up).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensors {
    /// Sprung-mass velocity ż [m/s].
    pub z_dot: f64,
    /// Unsprung-mass (wheel) velocity ẏ [m/s].
    pub y_dot: f64,
    /// The damper's rate of extension v [m/s]: ż1 − ẏ in the CS car (the damper is between m3
    /// and the wheel), ż − ẏ in the passive car.
    pub damper_velocity: f64,
    /// Sprung-mass acceleration z̈ [m/s²].
    pub z_ddot: f64,
}

impl Sensors {
    /// The sensors of a model's outputs: ż, ẏ, z̈ as reported, and the damper's velocity
    /// ż1 − ẏ where the model has an m3 point, ż − ẏ where it does not (the passive car reports
    /// `z1_dot` as NaN).
    pub fn from_outputs(o: &Outputs) -> Self {
        let upper = if o.z1_dot.is_nan() { o.z_dot } else { o.z1_dot };
        Self {
            z_dot: o.z_dot,
            y_dot: o.y_dot,
            damper_velocity: upper - o.y_dot,
            z_ddot: o.z_ddot,
        }
    }

    /// Checks every reading: velocities in [`Quantity::Velocity`] (|v| ≤ 10⁴ m/s), the
    /// acceleration finite (only its sign is used). The error names the reading.
    pub fn check(&self) -> Result<(), ParamError> {
        Quantity::Velocity.check("sensors.z_dot", self.z_dot)?;
        Quantity::Velocity.check("sensors.y_dot", self.y_dot)?;
        Quantity::Velocity.check("sensors.damper_velocity", self.damper_velocity)?;
        if !self.z_ddot.is_finite() {
            return Err(invalid(
                "sensors.z_ddot",
                format!("must be a finite number, got {}", self.z_ddot),
            ));
        }
        Ok(())
    }
}

/// A control law: the coefficient asked for from the sensors (before bounds and rate limit).
///
/// With v the damper's rate of extension (see [`Sensors`]):
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Skyhook on-off (Karnopp, Crosby & Harwood 1974, "Vibration control using semi-active
    /// force generators", ASME J. Eng. Industry 96(2):619–626): c_max when the damper's force
    /// on the body opposes its velocity (ż·v > 0), c_min otherwise.
    SkyhookOnOff,
    /// Continuous skyhook (Karnopp et al. 1974): the damper mimics a damper `c_sky` from the
    /// body to the sky, c = c_sky·ż/v when ż·v > 0, c_min otherwise, clipped to the bounds.
    Skyhook {
        /// Sky damping c_sky [N·s/m], in [`Quantity::Damping`].
        c_sky: f64,
    },
    /// Continuous groundhook (Valášek, Novák, Šika & Vaculín 1997, "Extended ground-hook — new
    /// concept of semi-active control of truck's suspension", Vehicle System Dynamics 27(5–6):
    /// 289–303): a damper `c_gnd` from the wheel to the ground, c = −c_gnd·ẏ/v when
    /// −ẏ·v > 0 (the damper's force on the wheel opposes ẏ), c_min otherwise.
    Groundhook {
        /// Ground damping c_gnd [N·s/m], in [`Quantity::Damping`].
        c_gnd: f64,
    },
    /// Hybrid skyhook–groundhook (Ahmadian & Pare 2000, "A quarter-car experimental analysis of
    /// alternative semiactive control methods", J. Intelligent Material Systems and Structures
    /// 11(8):604–612): force G·(α·σ_sky + (1 − α)·σ_gnd) with σ_sky = ż if ż·v > 0 else 0 and
    /// σ_gnd = −ẏ if −ẏ·v > 0 else 0, so c = G·(α·σ_sky + (1 − α)·σ_gnd)/v (c_min when both
    /// vanish). α = 1 is [`Law::Skyhook`] with c_sky = G, α = 0 [`Law::Groundhook`].
    Hybrid {
        /// Gain G [N·s/m], in [`Quantity::Damping`].
        gain: f64,
        /// Blend α \[1\], 0 (groundhook) ≤ α ≤ 1 (skyhook).
        alpha: f64,
    },
    /// Acceleration-driven damping (Savaresi, Silani & Bittanti 2005, "Acceleration-Driven-
    /// Damper (ADD): an optimal control algorithm for comfort-oriented semiactive
    /// suspensions", ASME J. Dyn. Sys. Meas. Control 127(2):218–229): c_max when z̈·v > 0 (more
    /// damping then lowers |z̈|: the body's ∂z̈/∂c = −v/m1), c_min otherwise.
    Add,
}

impl Law {
    /// Checks the law's parameters; the error names the field.
    pub fn check(&self) -> Result<(), ParamError> {
        match *self {
            Law::SkyhookOnOff | Law::Add => Ok(()),
            Law::Skyhook { c_sky } => Quantity::Damping.check("control.c_sky", c_sky),
            Law::Groundhook { c_gnd } => Quantity::Damping.check("control.c_gnd", c_gnd),
            Law::Hybrid { gain, alpha } => {
                Quantity::Damping.check("control.gain", gain)?;
                if alpha.is_finite() && (0.0..=1.0).contains(&alpha) {
                    Ok(())
                } else {
                    Err(invalid(
                        "control.alpha",
                        format!("must be in [0, 1], got {}", short(alpha)),
                    ))
                }
            }
        }
    }

    /// The law's short name (the CLI's `--controller` value): its [`LawKind::name`].
    pub const fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// The law's kind, without its parameters.
    pub const fn kind(&self) -> LawKind {
        match self {
            Law::SkyhookOnOff => LawKind::SkyhookOnOff,
            Law::Skyhook { .. } => LawKind::Skyhook,
            Law::Groundhook { .. } => LawKind::Groundhook,
            Law::Hybrid { .. } => LawKind::Hybrid,
            Law::Add => LawKind::Add,
        }
    }
}

/// The kind of a [`Law`] without its parameters, named as the CLI's `--controller`, Python's
/// `Controller(law)` and a sweep case's `controller.law` spell it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LawKind {
    /// [`Law::SkyhookOnOff`]: `skyhook-on-off`.
    SkyhookOnOff,
    /// [`Law::Skyhook`]: `skyhook`.
    Skyhook,
    /// [`Law::Groundhook`]: `groundhook`.
    Groundhook,
    /// [`Law::Hybrid`]: `hybrid`.
    Hybrid,
    /// [`Law::Add`]: `add`.
    Add,
}

impl LawKind {
    /// Every kind, in the order the documentation lists them.
    pub const ALL: [LawKind; 5] = [
        LawKind::SkyhookOnOff,
        LawKind::Skyhook,
        LawKind::Groundhook,
        LawKind::Hybrid,
        LawKind::Add,
    ];

    /// The kind's name (`skyhook-on-off`, `skyhook`, `groundhook`, `hybrid`, `add`).
    pub const fn name(self) -> &'static str {
        match self {
            LawKind::SkyhookOnOff => "skyhook-on-off",
            LawKind::Skyhook => "skyhook",
            LawKind::Groundhook => "groundhook",
            LawKind::Hybrid => "hybrid",
            LawKind::Add => "add",
        }
    }

    /// One line on what the law does and its source (the CLI's `--controller` help).
    pub const fn summary(self) -> &'static str {
        match self {
            LawKind::SkyhookOnOff => "skyhook on-off (Karnopp 1974), c1_max when ż·v > 0, c1_min otherwise",
            LawKind::Skyhook => "continuous skyhook (Karnopp 1974), c = c_sky·ż/v where the damper can (--c-sky)",
            LawKind::Groundhook => "continuous groundhook (Valášek 1997), c = −c_gnd·ẏ/v where the damper can (--c-gnd)",
            LawKind::Hybrid => "hybrid skyhook/groundhook (Ahmadian & Pare 2000), --gain and --alpha (1 skyhook, 0 groundhook)",
            LawKind::Add => "acceleration-driven damping (Savaresi 2005), c1_max when z̈·v > 0, c1_min otherwise",
        }
    }

    /// Which of [`ControllerSpec`]'s law parameters (`c_sky`, `c_gnd`, `gain`, `alpha`) this
    /// kind takes.
    pub const fn parameters(self) -> &'static [&'static str] {
        match self {
            LawKind::SkyhookOnOff | LawKind::Add => &[],
            LawKind::Skyhook => &["c_sky"],
            LawKind::Groundhook => &["c_gnd"],
            LawKind::Hybrid => &["gain", "alpha"],
        }
    }
}

impl std::str::FromStr for LawKind {
    type Err = ParamError;

    /// A kind from its [`name`](LawKind::name); the error lists the names.
    fn from_str(s: &str) -> Result<Self, ParamError> {
        LawKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = LawKind::ALL.iter().map(|k| k.name()).collect();
                invalid(
                    "control.law",
                    format!("`{s}` is not one of {}", names.join(", ")),
                )
            })
    }
}

impl std::fmt::Display for LawKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A controller as plain data: its law's kind and parameters, bounds and rate limit, each
/// optional with the documented default. The one mapping from names and numbers to a
/// [`SemiActive`], shared by the CLI's `--controller` flags, the Python package and sweep
/// cases (serde: unknown fields are refused by name, absent ones take their defaults).
///
/// ```
/// use suspension::control::{ControllerSpec, LawKind, C1_MAX, DEFAULT_GAIN};
/// let spec: ControllerSpec = serde_json::from_str(r#"{"law": "skyhook", "c1_min": 500}"#).unwrap();
/// let ctl = spec.build()?;
/// assert_eq!(ctl.bounds(), (500.0, C1_MAX));
/// assert_eq!(ctl.law(), suspension::control::Law::Skyhook { c_sky: DEFAULT_GAIN });
/// // A parameter the law does not take is refused by name.
/// let bad = ControllerSpec { c_gnd: Some(1e3), ..ControllerSpec::new(LawKind::Skyhook) };
/// assert!(bad.build().unwrap_err().to_string().contains("c_gnd"));
/// # Ok::<(), suspension::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// The law.
    pub law: LawKind,
    /// Skyhook's sky damping [N·s/m] (default [`DEFAULT_GAIN`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_sky: Option<f64>,
    /// Groundhook's ground damping [N·s/m] (default [`DEFAULT_GAIN`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c_gnd: Option<f64>,
    /// Hybrid's gain G [N·s/m] (default [`DEFAULT_GAIN`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain: Option<f64>,
    /// Hybrid's blend α (default [`DEFAULT_HYBRID_ALPHA`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha: Option<f64>,
    /// Lower bound on c1 [N·s/m] (default [`C1_MIN`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c1_min: Option<f64>,
    /// Upper bound on c1 [N·s/m] (default [`C1_MAX`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c1_max: Option<f64>,
    /// Rate limit [N·s/m per s] (default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_limit: Option<f64>,
}

impl ControllerSpec {
    /// `law` with every parameter at its default.
    pub const fn new(law: LawKind) -> Self {
        Self {
            law,
            c_sky: None,
            c_gnd: None,
            gain: None,
            alpha: None,
            c1_min: None,
            c1_max: None,
            rate_limit: None,
        }
    }

    /// The numbers given (`Some`), by field name in the struct's order (`c_sky`, `c_gnd`,
    /// `gain`, `alpha`, `c1_min`, `c1_max`, `rate_limit`): what a label or a binding's keyword
    /// arguments list.
    pub fn given(&self) -> Vec<(&'static str, f64)> {
        [
            ("c_sky", self.c_sky),
            ("c_gnd", self.c_gnd),
            ("gain", self.gain),
            ("alpha", self.alpha),
            ("c1_min", self.c1_min),
            ("c1_max", self.c1_max),
            ("rate_limit", self.rate_limit),
        ]
        .into_iter()
        .filter_map(|(name, v)| v.map(|v| (name, v)))
        .collect()
    }

    /// The controller: every value checked by [`Law::check`], [`SemiActive::with_bounds`] and
    /// [`SemiActive::with_rate_limit`]; a law parameter the law does not take is refused
    /// (`control.<field>: does not apply to the <law> law`). Error fields are `control.`
    /// and this struct's field names.
    pub fn build(&self) -> Result<SemiActive, ParamError> {
        let takes = self.law.parameters();
        for (field, given) in [
            ("c_sky", self.c_sky.is_some()),
            ("c_gnd", self.c_gnd.is_some()),
            ("gain", self.gain.is_some()),
            ("alpha", self.alpha.is_some()),
        ] {
            if given && !takes.contains(&field) {
                return Err(invalid(
                    &format!("control.{field}"),
                    format!("does not apply to the {} law", self.law),
                ));
            }
        }
        let gain = |g: Option<f64>| g.unwrap_or(DEFAULT_GAIN);
        let law = match self.law {
            LawKind::SkyhookOnOff => Law::SkyhookOnOff,
            LawKind::Skyhook => Law::Skyhook {
                c_sky: gain(self.c_sky),
            },
            LawKind::Groundhook => Law::Groundhook {
                c_gnd: gain(self.c_gnd),
            },
            LawKind::Hybrid => Law::Hybrid {
                gain: gain(self.gain),
                alpha: self.alpha.unwrap_or(DEFAULT_HYBRID_ALPHA),
            },
            LawKind::Add => Law::Add,
        };
        let mut ctl = SemiActive::new(law)?;
        if let (None, Some(hi)) = (self.c1_min, self.c1_max) {
            // Only the upper bound given: an error names it, not the default lower bound.
            Quantity::Damping.check("control.c1_max", hi)?;
            if hi < C1_MIN {
                return Err(invalid(
                    "control.c1_max",
                    format!(
                        "{} is below the default lower bound {} (give c1_min too)",
                        short(hi),
                        short(C1_MIN)
                    ),
                ));
            }
        }
        if self.c1_min.is_some() || self.c1_max.is_some() {
            ctl = ctl.with_bounds(self.c1_min.unwrap_or(C1_MIN), self.c1_max.unwrap_or(C1_MAX))?;
        }
        if let Some(rate) = self.rate_limit {
            ctl = ctl.with_rate_limit(rate)?;
        }
        Ok(ctl)
    }

    /// The spec of `ctl` (every value explicit): `ControllerSpec::of(&c).build()` equals `c`
    /// before its first update.
    pub fn of(ctl: &SemiActive) -> Self {
        let mut spec = Self::new(ctl.law().kind());
        match ctl.law() {
            Law::SkyhookOnOff | Law::Add => {}
            Law::Skyhook { c_sky } => spec.c_sky = Some(c_sky),
            Law::Groundhook { c_gnd } => spec.c_gnd = Some(c_gnd),
            Law::Hybrid { gain, alpha } => {
                spec.gain = Some(gain);
                spec.alpha = Some(alpha);
            }
        }
        let (lo, hi) = ctl.bounds();
        spec.c1_min = Some(lo);
        spec.c1_max = Some(hi);
        spec.rate_limit = ctl.rate_limit();
        spec
    }
}

/// A semi-active controller of the damper coefficient: a [`Law`], bounds and an optional rate
/// limit, and the coefficient it gave last (the rate limit's memory).
///
/// ```
/// use suspension::control::{SemiActive, Sensors, C1_MAX, C1_MIN};
/// let mut sky = SemiActive::skyhook(2500.0)?.with_rate_limit(1e5)?;
/// // Body rising at 0.1 m/s, damper extending at 0.2 m/s: c = 2500·0.1/0.2 = 1250 N·s/m.
/// let s = Sensors { z_dot: 0.1, y_dot: -0.1, damper_velocity: 0.2, z_ddot: 0.0 };
/// assert_eq!(sky.update(1e-3, &s)?, 1250.0);
/// // Damper now compressing: skyhook asks for C1_MIN, the rate limit allows 100 N·s/m per ms.
/// let s = Sensors { damper_velocity: -0.2, ..s };
/// assert_eq!(sky.update(1e-3, &s)?, 1150.0);
/// assert_eq!(sky.bounds(), (C1_MIN, C1_MAX));
/// # Ok::<(), suspension::ParamError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SemiActive {
    law: Law,
    c_min: f64,
    c_max: f64,
    rate_limit: Option<f64>,
    last: Option<f64>,
    last_time: Option<f64>,
}

impl SemiActive {
    /// A controller running `law` (checked) between Table 2's bounds, without a rate limit.
    pub fn new(law: Law) -> Result<Self, ParamError> {
        law.check()?;
        Ok(Self {
            law,
            c_min: C1_MIN,
            c_max: C1_MAX,
            rate_limit: None,
            last: None,
            last_time: None,
        })
    }

    /// [`Law::SkyhookOnOff`].
    pub fn skyhook_on_off() -> Self {
        Self::new(Law::SkyhookOnOff).expect("no parameters")
    }

    /// [`Law::Skyhook`] with sky damping `c_sky` [N·s/m].
    pub fn skyhook(c_sky: f64) -> Result<Self, ParamError> {
        Self::new(Law::Skyhook { c_sky })
    }

    /// [`Law::Groundhook`] with ground damping `c_gnd` [N·s/m].
    pub fn groundhook(c_gnd: f64) -> Result<Self, ParamError> {
        Self::new(Law::Groundhook { c_gnd })
    }

    /// [`Law::Hybrid`] with gain `gain` [N·s/m] and blend `alpha` (1 skyhook, 0 groundhook).
    pub fn hybrid(gain: f64, alpha: f64) -> Result<Self, ParamError> {
        Self::new(Law::Hybrid { gain, alpha })
    }

    /// [`Law::Add`].
    pub fn add() -> Self {
        Self::new(Law::Add).expect("no parameters")
    }

    /// The same controller clamping its output to `[c_min, c_max]` [N·s/m]: both in
    /// [`Quantity::Damping`], c_min ≤ c_max. Forgets the last coefficient.
    pub fn with_bounds(mut self, c_min: f64, c_max: f64) -> Result<Self, ParamError> {
        Quantity::Damping.check("control.c1_min", c_min)?;
        Quantity::Damping.check("control.c1_max", c_max)?;
        if c_min > c_max {
            return Err(invalid(
                "control.c1_min",
                format!("{} is above the upper bound {}", short(c_min), short(c_max)),
            ));
        }
        self.c_min = c_min;
        self.c_max = c_max;
        self.reset();
        Ok(self)
    }

    /// The same controller changing its output by at most `rate` [N·s/m per s] (0 < rate ≤
    /// [`MAX_RATE_LIMIT`]) from the last coefficient it gave. The first update after
    /// construction or [`reset`](Self::reset) is not limited (there is no last coefficient).
    pub fn with_rate_limit(mut self, rate: f64) -> Result<Self, ParamError> {
        if !(rate.is_finite() && rate > 0.0 && rate <= MAX_RATE_LIMIT) {
            return Err(invalid(
                "control.rate_limit",
                format!(
                    "must be positive and at most {} N.s/m per s, got {}",
                    short(MAX_RATE_LIMIT),
                    short(rate)
                ),
            ));
        }
        self.rate_limit = Some(rate);
        Ok(self)
    }

    /// The law.
    pub fn law(&self) -> Law {
        self.law
    }

    /// The output bounds (c_min, c_max) [N·s/m].
    pub fn bounds(&self) -> (f64, f64) {
        (self.c_min, self.c_max)
    }

    /// The rate limit [N·s/m per s], if any.
    pub fn rate_limit(&self) -> Option<f64> {
        self.rate_limit
    }

    /// The coefficient the last update gave [N·s/m] (`None` before the first).
    pub fn last(&self) -> Option<f64> {
        self.last
    }

    /// The same controller continuing from `last` [N·s/m], the coefficient it gave last (an
    /// FMU restoring a saved state): the next update is rate-limited from it. `last` must lie
    /// within the bounds; the time of the last timed update is forgotten, so the first
    /// [`update_at`](Self::update_at) after it has dt = 0 and, with a rate limit, holds `last`
    /// over one step (no elapsed time is known, so no change is allowed; without a rate limit
    /// nothing is held). To continue a timed run exactly, say when `last` was given:
    /// [`resumed_at`](Self::resumed_at). [`update`](Self::update) (its own dt) is unaffected.
    pub fn resumed_from(mut self, last: f64) -> Result<Self, ParamError> {
        if !(last.is_finite() && (self.c_min..=self.c_max).contains(&last)) {
            return Err(invalid(
                "control.last",
                format!(
                    "{} is outside the bounds [{}, {}]",
                    short(last),
                    short(self.c_min),
                    short(self.c_max)
                ),
            ));
        }
        self.last = Some(last);
        self.last_time = None;
        Ok(self)
    }

    /// The same controller continuing from `last` [N·s/m], given by a timed update at `time`
    /// \[s\] (in [`Quantity::Time`]): the next [`update_at`](Self::update_at) at t is
    /// rate-limited over t − `time`, exactly as if the controller had run without a break.
    /// `last` as [`resumed_from`](Self::resumed_from) checks it; a refused call builds nothing.
    pub fn resumed_at(self, last: f64, time: f64) -> Result<Self, ParamError> {
        Quantity::Time.check("control.time", time)?;
        let mut c = self.resumed_from(last)?;
        c.last_time = Some(time);
        Ok(c)
    }

    /// The time of the last timed update \[s\] ([`update_at`](Self::update_at), or the time
    /// given to [`resumed_at`](Self::resumed_at)); `None` before the first.
    pub fn last_time(&self) -> Option<f64> {
        self.last_time
    }

    /// Forgets the last coefficient (and the time of the last timed update): the next update
    /// is not rate-limited.
    pub fn reset(&mut self) {
        self.last = None;
        self.last_time = None;
    }

    /// The coefficient the law asks for from `s`, clamped to the bounds, without the rate limit
    /// [N·s/m]. `s` must be finite (see [`Sensors::check`]; [`update`](Self::update) checks).
    pub fn demand(&self, s: &Sensors) -> f64 {
        let v = s.damper_velocity;
        let (lo, hi) = (self.c_min, self.c_max);
        // The coefficient that makes the damper's force c·v equal `force` (same sign as v, or
        // zero: the caller only asks for forces the damper can give).
        let ratio = |force: f64| (force / v).clamp(lo, hi);
        match self.law {
            Law::SkyhookOnOff => {
                if s.z_dot * v > 0.0 {
                    hi
                } else {
                    lo
                }
            }
            Law::Skyhook { c_sky } => {
                if s.z_dot * v > 0.0 {
                    ratio(c_sky * s.z_dot)
                } else {
                    lo
                }
            }
            Law::Groundhook { c_gnd } => {
                if -s.y_dot * v > 0.0 {
                    ratio(-c_gnd * s.y_dot)
                } else {
                    lo
                }
            }
            Law::Hybrid { gain, alpha } => {
                let sky = if s.z_dot * v > 0.0 { s.z_dot } else { 0.0 };
                let gnd = if -s.y_dot * v > 0.0 { -s.y_dot } else { 0.0 };
                if sky == 0.0 && gnd == 0.0 {
                    lo
                } else {
                    ratio(gain * (alpha * sky + (1.0 - alpha) * gnd))
                }
            }
            Law::Add => {
                if s.z_ddot * v > 0.0 {
                    hi
                } else {
                    lo
                }
            }
        }
    }

    /// One step: the coefficient [N·s/m] to hold over the coming step from the sensors now,
    /// `dt` \[s\] after the last update (0 ≤ dt ≤ 10, the largest [`Quantity::Step`]; 0 means
    /// the same instant: the rate limit then allows no change). The law's
    /// [`demand`](Self::demand), moved at most rate·dt from the last coefficient. A refused
    /// call (a reading or `dt` out of range) changes nothing.
    pub fn update(&mut self, dt: f64, s: &Sensors) -> Result<f64, ParamError> {
        let (_, max_step) = Quantity::Step.bounds();
        if !(dt.is_finite() && (0.0..=max_step).contains(&dt)) {
            return Err(invalid(
                "control.dt",
                format!("must be in [0, {}] s, got {}", short(max_step), short(dt)),
            ));
        }
        s.check()?;
        let want = self.demand(s);
        let c = match (self.rate_limit, self.last) {
            (Some(rate), Some(last)) => {
                let most = rate * dt;
                if (want - last).abs() <= most {
                    want
                } else {
                    last + (want - last).clamp(-most, most)
                }
            }
            _ => want,
        };
        self.last = Some(c);
        Ok(c)
    }

    /// [`update`](Self::update) at time `t` \[s\] from a model's outputs (dt from the last timed
    /// update, 0 at the first): what a run of the core calls once per step. Time must not go
    /// back.
    pub fn update_at(&mut self, t: f64, out: &Outputs) -> Result<f64, ParamError> {
        Quantity::Time.check("control.time", t)?;
        let dt = self.last_time.map_or(0.0, |t0| t - t0);
        if dt < 0.0 {
            return Err(invalid(
                "control.time",
                format!("went back from {} s to {} s", short(t + 0.0 - dt), short(t)),
            ));
        }
        let c = self.update(dt, &Sensors::from_outputs(out))?;
        self.last_time = Some(t);
        Ok(c)
    }
}

fn invalid(field: &str, reason: String) -> ParamError {
    ParamError::Invalid {
        field: field.to_string(),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_table_2s_ends() {
        assert_eq!(C1_MIN, 330.0);
        assert_eq!(C1_MAX, 2239.2128);
    }

    #[test]
    fn a_refused_update_changes_nothing() {
        let mut c = SemiActive::add().with_rate_limit(1e4).unwrap();
        let s = Sensors {
            z_dot: 0.0,
            y_dot: 0.0,
            damper_velocity: 0.1,
            z_ddot: 1.0,
        };
        assert_eq!(c.update(1e-3, &s).unwrap(), C1_MAX);
        let before = c.clone();
        let bad = Sensors {
            z_ddot: f64::NAN,
            ..s
        };
        assert!(c.update(1e-3, &bad).is_err());
        assert!(c.update(-1e-3, &s).is_err());
        assert!(c.update(f64::INFINITY, &s).is_err());
        assert_eq!(c, before);
    }

    #[test]
    fn a_spec_builds_each_law_with_its_defaults_and_round_trips() {
        let expected = [
            Law::SkyhookOnOff,
            Law::Skyhook { c_sky: 2000.0 },
            Law::Groundhook { c_gnd: 2000.0 },
            Law::Hybrid {
                gain: 2000.0,
                alpha: 0.5,
            },
            Law::Add,
        ];
        for (kind, law) in LawKind::ALL.into_iter().zip(expected) {
            assert_eq!(kind.name().parse::<LawKind>().unwrap(), kind);
            let ctl = ControllerSpec::new(kind).build().unwrap();
            assert_eq!(ctl.law(), law);
            assert_eq!(ctl.law().kind(), kind);
            assert_eq!(ctl.bounds(), (330.0, 2239.2128));
            assert_eq!(ctl.rate_limit(), None);
            let spec = ControllerSpec {
                c1_min: Some(400.0),
                c1_max: Some(1500.0),
                rate_limit: Some(5e4),
                ..ControllerSpec::of(&ctl)
            };
            let again = spec.build().unwrap();
            assert_eq!(ControllerSpec::of(&again), spec);
            assert_eq!(again.bounds(), (400.0, 1500.0));
            assert_eq!(again.rate_limit(), Some(5e4));
        }
        assert!("sky"
            .parse::<LawKind>()
            .unwrap_err()
            .to_string()
            .contains("skyhook-on-off"));
    }

    #[test]
    fn a_spec_refuses_what_its_law_does_not_take_and_bad_values_by_name() {
        let refused = |spec: ControllerSpec, field: &str| {
            let e = spec.build().unwrap_err().to_string();
            assert!(e.contains(field), "{e} should name {field}");
        };
        let sky = ControllerSpec::new(LawKind::Skyhook);
        refused(
            ControllerSpec {
                c_gnd: Some(1.0),
                ..sky.clone()
            },
            "control.c_gnd",
        );
        refused(
            ControllerSpec {
                alpha: Some(0.5),
                ..sky.clone()
            },
            "control.alpha",
        );
        let add = ControllerSpec::new(LawKind::Add);
        refused(
            ControllerSpec {
                c_sky: Some(1.0),
                ..add.clone()
            },
            "control.c_sky",
        );
        refused(
            ControllerSpec {
                c_sky: Some(f64::NAN),
                ..sky.clone()
            },
            "control.c_sky",
        );
        refused(
            ControllerSpec {
                c1_min: Some(-1.0),
                ..add.clone()
            },
            "control.c1_min",
        );
        refused(
            ControllerSpec {
                c1_max: Some(1e308),
                ..add.clone()
            },
            "control.c1_max",
        );
        // Only c1_max given, below the default c1_min: the error names the bound given.
        refused(
            ControllerSpec {
                c1_max: Some(200.0),
                ..add.clone()
            },
            "control.c1_max",
        );
        refused(
            ControllerSpec {
                c1_min: Some(900.0),
                c1_max: Some(800.0),
                ..add.clone()
            },
            "control.c1_min",
        );
        refused(
            ControllerSpec {
                rate_limit: Some(0.0),
                ..add.clone()
            },
            "control.rate_limit",
        );
        let hybrid = ControllerSpec::new(LawKind::Hybrid);
        refused(
            ControllerSpec {
                alpha: Some(1.5),
                ..hybrid
            },
            "control.alpha",
        );
    }

    #[test]
    fn a_resumed_controller_is_rate_limited_from_its_last_coefficient() {
        let s = Sensors {
            z_dot: 0.0,
            y_dot: 0.0,
            damper_velocity: 0.1,
            z_ddot: 1.0,
        };
        let c = SemiActive::add().with_rate_limit(1e5).unwrap();
        // ADD asks for C1_MAX here; from 1000 the limit allows 100 N·s/m in 1 ms.
        let mut r = c.clone().resumed_from(1000.0).unwrap();
        assert_eq!(r.update(1e-3, &s).unwrap(), 1100.0);
        for bad in [f64::NAN, 100.0, 3000.0, f64::INFINITY] {
            assert!(c.clone().resumed_from(bad).is_err(), "{bad}");
        }
    }

    /// `resumed_at` continues a timed, rate-limited run exactly; `resumed_from` holds the
    /// resumed coefficient over the first timed update (dt = 0: no elapsed time known), as
    /// documented. Tolerance: none (the same arithmetic).
    #[test]
    fn a_resumed_timed_run_continues_exactly_at_its_time() {
        let out = |k: usize| Outputs {
            z_dot: 0.1,
            y_dot: -0.1,
            z1_dot: if k % 2 == 0 { 0.1 } else { -0.3 },
            z_ddot: 1.0,
            ..Outputs::default()
        };
        let fresh = SemiActive::skyhook(2000.0)
            .unwrap()
            .with_rate_limit(1e5)
            .unwrap();
        let h = 1e-3;
        let mut run = fresh.clone();
        let all: Vec<f64> = (0..8)
            .map(|k| run.update_at(k as f64 * h, &out(k)).unwrap())
            .collect();
        // Stop after step 3 and resume from its coefficient and time.
        let mut first = fresh.clone();
        for k in 0..4 {
            first.update_at(k as f64 * h, &out(k)).unwrap();
        }
        let (last, t) = (first.last().unwrap(), first.last_time().unwrap());
        let mut at = fresh.clone().resumed_at(last, t).unwrap();
        let mut from = fresh.clone().resumed_from(last).unwrap();
        for (k, want) in all.iter().enumerate().skip(4) {
            assert_eq!(
                at.update_at(k as f64 * h, &out(k)).unwrap(),
                *want,
                "step {k}"
            );
        }
        // Without the time: the first timed update holds `last` (the run above moves).
        assert_ne!(all[4], last);
        assert_eq!(from.update_at(4.0 * h, &out(4)).unwrap(), last);
        assert!(fresh.clone().resumed_at(last, f64::NAN).is_err());
        assert!(fresh.resumed_at(1e9, 0.0).is_err());
    }
}
