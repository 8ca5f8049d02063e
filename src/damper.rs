//! Damper laws and travel stops for the nonlinear quarter car ([`crate::nonlinear`]).
//!
//! The paper's damper is linear, f = c1·(ż1 − ẏ). A real damper is not: a [`DamperTable`]
//! gives its force as a piecewise-linear function of the velocity across it, with different
//! rebound and compression branches if wanted. [`TravelStops`] are the bump and rebound
//! stops: an elastic force between sprung and unsprung mass once the travel z − y leaves the
//! clearances.
//!
//! In the parameter file (both sections optional; without them the damper is the paper's):
//!
//! ```toml
//! [changing_stiffness.damper]
//! law = "table"
//! velocity = [-1.5, -0.3, 0.0, 0.3, 1.5]         # ż1 − ẏ [m/s]
//! force = [-1900.0, -700.0, 0.0, 300.0, 1100.0]   # damper_force [N]
//!
//! [changing_stiffness.stops]
//! compression = 0.05   # clearance below the static position [m]
//! rebound = 0.04       # clearance above it [m]
//! stiffness = 2.0e5    # [N/m]
//! ```

use crate::domain::{Quantity, MAX_POINTS};
use crate::params::{ParamError, TABLE_1_CS};
use serde::{Deserialize, Serialize};

/// The damper force as a function of the velocity across it, v = ż1 − ẏ (positive when the
/// damper extends, the sign of the paper's c1·(ż1 − ẏ)): what a parameter file's
/// `[changing_stiffness.damper]` says ([`crate::ParameterFile::damper`]).
///
/// Serialised with the tag `law`: `law = "linear"` with `c1`, or `law = "table"` with
/// `velocity` and `force`. The cars take c1 from their parameters
/// ([`crate::ChangingStiffnessParams::c1`], the linear solver's and the nonlinear car's one
/// home of c1) and a table as a [`DamperTable`]; this enum is the file's form of the choice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum DamperLaw {
    /// The paper's linear damper, f = c1·v.
    Linear {
        /// Damping coefficient [N·s/m], finite and ≥ 0.
        c1: f64,
    },
    /// The piecewise-linear [`DamperTable`].
    Table(DamperTable),
}

/// A damper force table: piecewise linear through the points (velocityᵢ, forceᵢ), continued
/// beyond the first and last point with the slopes of the end segments. Velocities strictly
/// increasing, at least two points, all values finite, both lists of one length. The force
/// need not be odd (rebound and compression differ) nor zero at v = 0 (a gas force): the
/// nonlinear car starts from the static equilibrium that force gives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamperTable {
    /// Velocities ż1 − ẏ [m/s], strictly increasing.
    pub velocity: Vec<f64>,
    /// Damper force at each velocity \[N\] (the `damper_force` output).
    pub force: Vec<f64>,
}

impl Default for DamperLaw {
    /// The paper's damper: linear with Table 1's c1 (2 openings).
    fn default() -> Self {
        Self::Linear { c1: TABLE_1_CS.c1 }
    }
}

fn invalid(field: String, reason: String) -> ParamError {
    ParamError::Invalid { field, reason }
}

impl DamperLaw {
    /// Where the law lives in the parameter file; [`Self::validate`] names fields under it.
    pub const SECTION: &'static str = "changing_stiffness.damper.";

    /// The paper's linear law f = c1·v.
    pub fn linear(c1: f64) -> Self {
        Self::Linear { c1 }
    }

    /// Validates the law; the error names the field as `changing_stiffness.damper.<field>`.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_as(Self::SECTION)
    }

    /// Validates the law; the error names the field as `<prefix><field>` (`c1`, `velocity` or
    /// `force`): c1 in [`crate::domain`]'s damping interval, a table as
    /// [`DamperTable::validate_as`] says.
    pub fn validate_as(&self, prefix: &str) -> Result<(), ParamError> {
        match self {
            Self::Linear { c1 } => Quantity::Damping.check(&format!("{prefix}c1"), *c1),
            Self::Table(table) => table.validate_as(prefix),
        }
    }

    /// Whether this is the paper's linear law (then the exact linear solver applies).
    pub fn is_linear(&self) -> bool {
        matches!(self, Self::Linear { .. })
    }

    /// The coefficient of the linear law, `None` for a table.
    pub fn linear_coefficient(&self) -> Option<f64> {
        match self {
            Self::Linear { c1 } => Some(*c1),
            Self::Table(_) => None,
        }
    }

    /// The table, `None` for the linear law.
    pub fn table(&self) -> Option<&DamperTable> {
        match self {
            Self::Linear { .. } => None,
            Self::Table(table) => Some(table),
        }
    }

    /// Damper force at velocity `v` = ż1 − ẏ \[N\] (validate the law first).
    #[inline]
    pub fn force(&self, v: f64) -> f64 {
        match self {
            Self::Linear { c1 } => c1 * v,
            Self::Table(table) => table.force(v),
        }
    }

    /// df/dv at `v` [N·s/m], for Jacobians (a table: [`DamperTable::slope`]).
    #[inline]
    pub fn slope(&self, v: f64) -> f64 {
        match self {
            Self::Linear { c1 } => *c1,
            Self::Table(table) => table.slope(v),
        }
    }
}

impl DamperTable {
    /// Validates the table; the error names the field as `changing_stiffness.damper.<field>`.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_as(DamperLaw::SECTION)
    }

    /// Validates the table; the error names the field as `<prefix><field>` (`velocity` or
    /// `force`). Values must lie in [`crate::domain`]'s intervals (velocities within ±10⁴ m/s,
    /// forces within ±10⁹ N, at most [`MAX_POINTS`] points), and so must every segment's slope
    /// in magnitude (≤ 10⁶ N·s/m, the damping interval), so that the system stays one the
    /// solver can integrate.
    pub fn validate_as(&self, prefix: &str) -> Result<(), ParamError> {
        let field = |name: &str| format!("{prefix}{name}");
        let Self { velocity, force } = self;
        if velocity.len() < 2 {
            return Err(invalid(
                field("velocity"),
                format!("needs at least 2 points, got {}", velocity.len()),
            ));
        }
        if velocity.len() > MAX_POINTS {
            return Err(invalid(
                field("velocity"),
                format!("has {} points, more than {MAX_POINTS}", velocity.len()),
            ));
        }
        if force.len() != velocity.len() {
            return Err(invalid(
                field("force"),
                format!(
                    "has {} values but velocity has {}: one force per velocity",
                    force.len(),
                    velocity.len()
                ),
            ));
        }
        for (name, values, q) in [
            ("velocity", velocity, Quantity::Velocity),
            ("force", force, Quantity::Force),
        ] {
            for (i, v) in values.iter().enumerate() {
                q.check(&field(name), *v).map_err(|e| match e {
                    ParamError::Invalid { field, reason } => ParamError::Invalid {
                        field,
                        reason: format!("point {}: {reason}", i + 1),
                    },
                    other => other,
                })?;
            }
        }
        for (i, w) in velocity.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(invalid(
                    field("velocity"),
                    format!(
                        "must increase strictly: point {} is {} after {}",
                        i + 2,
                        w[1],
                        w[0]
                    ),
                ));
            }
        }
        let max_slope = Quantity::Damping.bounds().1;
        for i in 0..velocity.len() - 1 {
            let slope = self.segment_slope(i);
            if !slope.is_finite() || slope.abs() > max_slope {
                return Err(invalid(
                    field("force"),
                    format!(
                        "segment {}–{} has slope {slope:e} N.s/m, steeper than ±{max_slope:e}",
                        i + 1,
                        i + 2
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The same table with every force times `factor` (the velocities unchanged): a damper
    /// `factor` times as strong at every velocity, as a sweep's `damper_scale` makes it.
    /// Unchecked: validate the result (a large factor can leave the force or slope domain).
    pub fn scaled(&self, factor: f64) -> Self {
        Self {
            velocity: self.velocity.clone(),
            force: self.force.iter().map(|f| f * factor).collect(),
        }
    }

    /// Index i of the segment [vᵢ, vᵢ₊₁) used at `v` (the end segments beyond the table).
    fn segment(&self, v: f64) -> usize {
        let n = self.velocity.len();
        self.velocity.partition_point(|p| *p <= v).clamp(1, n - 1) - 1
    }

    /// Slope of segment `i` [N·s/m].
    #[inline]
    fn segment_slope(&self, i: usize) -> f64 {
        let (v, f) = (&self.velocity, &self.force);
        (f[i + 1] - f[i]) / (v[i + 1] - v[i])
    }

    /// Damper force at velocity `v` = ż1 − ẏ \[N\] (validate the table first).
    #[inline]
    pub fn force(&self, v: f64) -> f64 {
        let i = self.segment(v);
        self.force[i] + self.segment_slope(i) * (v - self.velocity[i])
    }

    /// df/dv at `v` [N·s/m], for Jacobians: the slope of the segment holding `v` (at a table
    /// point, the segment to its right).
    #[inline]
    pub fn slope(&self, v: f64) -> f64 {
        self.segment_slope(self.segment(v))
    }
}

/// Bump and rebound stops: an elastic force between sprung and unsprung mass once the
/// suspension travel z − y (from the static position) leaves [−compression, +rebound]. Beyond
/// −compression it pushes the masses apart, beyond +rebound it pulls them together; inside
/// the clearances it is zero. Off unless configured (`Option<TravelStops>`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TravelStops {
    /// Clearance in compression (travel below the static position) \[m\], 0 < c ≤ 10⁴.
    pub compression: f64,
    /// Clearance in rebound (travel above the static position) \[m\], 0 < r ≤ 10⁴.
    pub rebound: f64,
    /// Stiffness of the stops beyond the clearances [N/m], 0 ≤ k ≤ 10⁸.
    pub stiffness: f64,
}

impl TravelStops {
    /// Where the stops live in the parameter file; [`Self::validate`] names fields under it.
    pub const SECTION: &'static str = "changing_stiffness.stops.";

    /// Validates the stops; the error names the field as `changing_stiffness.stops.<field>`.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_as(Self::SECTION)
    }

    /// Validates the stops; the error names the field as `<prefix><field>`.
    pub fn validate_as(&self, prefix: &str) -> Result<(), ParamError> {
        for (name, value) in [("compression", self.compression), ("rebound", self.rebound)] {
            let field = format!("{prefix}{name}");
            Quantity::Displacement.check(&field, value)?;
            if value <= 0.0 {
                return Err(invalid(field, format!("must be positive, got {value}")));
            }
        }
        Quantity::Stiffness.check(&format!("{prefix}stiffness"), self.stiffness)
    }

    /// How far `travel` = z − y is beyond a clearance \[m\]: negative in compression beyond
    /// −compression, positive in rebound beyond +rebound, zero between.
    #[inline]
    pub fn penetration(&self, travel: f64) -> f64 {
        if travel < -self.compression {
            travel + self.compression
        } else if travel > self.rebound {
            travel - self.rebound
        } else {
            0.0
        }
    }

    /// The stop's force at `travel`, tension-positive like `spring1_force` \[N\]: negative (it
    /// pushes apart) in compression, positive (it pulls together) in rebound, zero between.
    /// It acts on the two masses as the main spring does: −force on the sprung mass, +force on
    /// the unsprung mass.
    #[inline]
    pub fn force(&self, travel: f64) -> f64 {
        self.stiffness * self.penetration(travel)
    }

    /// d(force)/d(travel) [N/m], for Jacobians: the stiffness beyond a clearance, else 0.
    #[inline]
    pub fn slope(&self, travel: f64) -> f64 {
        if travel < -self.compression || travel > self.rebound {
            self.stiffness
        } else {
            0.0
        }
    }

    /// Elastic energy stored in the stops at `travel` \[J\].
    pub fn energy(&self, travel: f64) -> f64 {
        0.5 * self.stiffness * self.penetration(travel).powi(2)
    }
}
