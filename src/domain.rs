//! The input domain: every number the library, the CLI, the FMUs and the plugin accept, in one
//! place. A value outside it is refused with one error naming the field, before any work.
//!
//! The bounds are wide enough for any road vehicle (a 1 g inner mass, a 100 t body, a 10⁸ N/m
//! bump stop) and narrow enough that every model built from them stays inside what the exact
//! solver can compute: with masses ≥ 10⁻³ kg, rates ≤ 10⁸ N/m and damping ≤ 10⁶ N·s/m the system
//! matrix has ‖A‖ ≤ ~10¹¹ s⁻¹, and with steps ≤ 10 s the matrix exponential's argument stays
//! below [`MAX_EXPONENT_NORM`]. nalgebra's exponential never returns for arguments beyond
//! ~10³⁰ (measured), so the bound is also checked where the exponential is called.

use crate::params::ParamError;

/// The kind of a number, with its accepted interval and unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A mass \[kg\]: 10⁻³ ≤ m ≤ 10⁵.
    Mass,
    /// A spring rate [N/m]: 0 ≤ k ≤ 10⁸.
    Stiffness,
    /// A damping coefficient, c1 included [N·s/m]: 0 ≤ c ≤ 10⁶ (c1 = 0 is a valid limit: the
    /// branch's m3 then rides on k2 alone).
    Damping,
    /// A rotational inertia [kg·m²]: 10⁻³ ≤ I ≤ 10⁶.
    Inertia,
    /// A length of the vehicle's geometry \[m\]: 10⁻³ ≤ l ≤ 100.
    Length,
    /// A displacement: road height, state, clearance \[m\]: |x| ≤ 10⁴.
    Displacement,
    /// A velocity [m/s]: |v| ≤ 10⁴.
    Velocity,
    /// A force \[N\]: |f| ≤ 10⁹.
    Force,
    /// A simulated time (a point on the time axis: a start, a schedule's switch) \[s\]:
    /// |t| ≤ 10⁹.
    Time,
    /// A run's length or another duration \[s\]: 0 < d ≤ 10⁹ (the upper end [`Quantity::Time`]'s;
    /// zero is no run, so the interval is open at 0).
    Duration,
    /// An integration or communication step \[s\]: 10⁻⁷ ≤ h ≤ 10.
    Step,
    /// A vehicle speed [m/s]: 10⁻³ ≤ v ≤ 200.
    Speed,
    /// A frequency \[Hz\]: 10⁻⁶ ≤ f ≤ 10⁴.
    Frequency,
    /// Orifice openings of the CS damper \[1\]: 0 (none given: c1 is used) or one of Table 2's
    /// counts (2, 4, 6, 8, 10; see [`crate::orifice::TABLE_2`]); nothing in between.
    Openings,
    /// A switch \[1\]: 0 (off, the paper's model) or 1 (on), nothing in between (e.g. the slack
    /// tyre, [`crate::lift_off::TireContact::code`]).
    Switch,
    /// The number of points of a damper table in an interface of fixed size (the FMI 2.0
    /// FMUs) \[1\]: 0 (no table: the linear damper) or a whole number 2 ≤ n ≤
    /// [`MAX_FIXED_TABLE_POINTS`] (a [`crate::damper::DamperLaw::Table`] needs two points).
    TablePoints,
}

impl Quantity {
    /// The smallest and largest accepted value (both inclusive, but for
    /// [`Quantity::Duration`], which refuses its lower end 0).
    pub const fn bounds(self) -> (f64, f64) {
        match self {
            Quantity::Mass => (1e-3, 1e5),
            Quantity::Stiffness => (0.0, 1e8),
            Quantity::Damping => (0.0, 1e6),
            Quantity::Inertia => (1e-3, 1e6),
            Quantity::Length => (1e-3, 100.0),
            Quantity::Displacement => (-1e4, 1e4),
            Quantity::Velocity => (-1e4, 1e4),
            Quantity::Force => (-1e9, 1e9),
            Quantity::Time => (-1e9, 1e9),
            Quantity::Duration => (0.0, 1e9),
            Quantity::Step => (1e-7, 10.0),
            Quantity::Speed => (1e-3, 200.0),
            Quantity::Frequency => (1e-6, 1e4),
            Quantity::Openings => (0.0, MAX_OPENINGS),
            Quantity::Switch => (0.0, 1.0),
            Quantity::TablePoints => (0.0, MAX_FIXED_TABLE_POINTS as f64),
        }
    }

    /// Its SI unit as written in errors and model descriptions.
    pub const fn unit(self) -> &'static str {
        match self {
            Quantity::Mass => "kg",
            Quantity::Stiffness => "N/m",
            Quantity::Damping => "N.s/m",
            Quantity::Inertia => "kg.m2",
            Quantity::Length | Quantity::Displacement => "m",
            Quantity::Velocity | Quantity::Speed => "m/s",
            Quantity::Force => "N",
            Quantity::Time | Quantity::Duration | Quantity::Step => "s",
            Quantity::Frequency => "Hz",
            Quantity::Openings | Quantity::Switch | Quantity::TablePoints => "1",
        }
    }

    /// Whether `v` is accepted.
    #[inline]
    pub fn contains(self, v: f64) -> bool {
        let (lo, hi) = self.bounds();
        // An interval (every step checks a few of these), or one of a few values (parameters).
        v.is_finite()
            && v >= lo
            && v <= hi
            && (!matches!(
                self,
                Quantity::Openings | Quantity::Switch | Quantity::TablePoints | Quantity::Duration
            ) || self.is_one_of(v))
    }

    /// Whether `v` (inside the bounds) is one of a discrete quantity's values (or, for
    /// [`Quantity::Duration`], not its excluded lower end).
    #[cold]
    #[inline(never)]
    fn is_one_of(self, v: f64) -> bool {
        match self {
            Quantity::Openings => {
                v == 0.0
                    || crate::orifice::TABLE_2
                        .iter()
                        .any(|&(n, _)| f64::from(n) == v)
            }
            Quantity::Switch => v == 0.0 || v == 1.0,
            Quantity::TablePoints => v == 0.0 || (v >= 2.0 && v.fract() == 0.0),
            Quantity::Duration => v > 0.0,
            _ => true,
        }
    }

    /// The accepted values of a quantity that takes only a few (in order), `None` for an
    /// interval.
    pub fn discrete_values(self) -> Option<Vec<f64>> {
        match self {
            Quantity::Openings => Some(
                std::iter::once(0.0)
                    .chain(crate::orifice::TABLE_2.iter().map(|&(n, _)| f64::from(n)))
                    .collect(),
            ),
            Quantity::Switch => Some(vec![0.0, 1.0]),
            Quantity::TablePoints => Some(
                std::iter::once(0.0)
                    .chain((2..=MAX_FIXED_TABLE_POINTS).map(|n| n as f64))
                    .collect(),
            ),
            _ => None,
        }
    }

    /// Parses `s` (see [`parse_number`]) and checks it for field `field`: the one parser of
    /// the command lines' numbers; the error is one line naming the field.
    pub fn parse(self, field: &str, s: &str) -> Result<f64, String> {
        let v = parse_number(s).map_err(|e| format!("{field}: {e}"))?;
        self.check(field, v).map_err(|e| match e {
            ParamError::Invalid { field, reason } => format!("{field}: {reason}"),
            other => other.to_string(),
        })?;
        Ok(v)
    }

    /// Checks `v` for field `field`; the error names the field, the value and the interval.
    pub fn check(self, field: &str, v: f64) -> Result<(), ParamError> {
        if self.contains(v) {
            return Ok(());
        }
        let (lo, hi) = self.bounds();
        let why = if !v.is_finite() {
            format!("must be a finite number, got {v}")
        } else if let Some(values) = self.discrete_values() {
            let list: Vec<String> = values.iter().map(|&x| short(x)).collect();
            format!("must be one of {}, got {}", list.join(", "), short(v))
        } else if v <= 0.0 && (lo > 0.0 || self == Quantity::Duration) {
            format!("must be positive, got {}", short(v))
        } else if v < 0.0 && lo == 0.0 {
            format!("must not be negative, got {}", short(v))
        } else {
            // The interval that applies: a duration's is open at 0.
            let open = if self == Quantity::Duration { "(" } else { "[" };
            format!(
                "{} is outside {open}{}, {}] {}",
                short(v),
                short(lo),
                short(hi),
                self.unit()
            )
        };
        Err(ParamError::Invalid {
            field: field.to_string(),
            reason: why,
        })
    }
}

/// `v` as an engineer writes it: plain between 10⁻⁴ and 10⁶, in exponent form beyond.
pub fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-4..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The most orifice openings Table 2 lists (the upper end of [`Quantity::Openings`]).
pub const MAX_OPENINGS: f64 = {
    let t = crate::orifice::TABLE_2;
    t[t.len() - 1].0 as f64
};

/// Most points of a damper table in an interface of fixed size ([`Quantity::TablePoints`]).
pub const MAX_FIXED_TABLE_POINTS: usize = 16;

/// Most steps one run may take (output samples are one per step): 10⁷, about 1.3 GB of
/// trajectory in memory. A longer run is refused before it starts instead of aborting on
/// allocation.
pub const MAX_STEPS: u64 = 10_000_000;

/// Largest ‖A·h‖₁ handed to the matrix exponential. Padé scaling and squaring needs about
/// log₂ of it squarings (40 here); nalgebra's `exp` never returns far beyond it.
pub const MAX_EXPONENT_NORM: f64 = 1e12;

/// Most points of a road CSV or a damper table (10⁷).
pub const MAX_POINTS: usize = 10_000_000;

/// A number as a user writes it on a command line: decimal (`0.001`, `1e-3`) or a fraction
/// (`1/60`); refused if it is not finite.
pub fn parse_number(s: &str) -> Result<f64, String> {
    let parse = |t: &str| t.trim().parse::<f64>();
    let v = match s.split_once('/') {
        Some((n, d)) => match (parse(n), parse(d)) {
            (Ok(n), Ok(d)) => n / d,
            _ => return Err(format!("`{s}` is not a number or a fraction")),
        },
        None => parse(s).map_err(|_| format!("`{s}` is not a number"))?,
    };
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("`{s}` is not a finite number"))
    }
}

/// A command-line flag's refusal as one line, `FLAG: reason`: `arg` is the flag as a parser
/// names it (`--dt` or `--dt <DT>`, clap's form), `reason` the value parser's message, which
/// may name the flag itself, with or without its dashes (`--dt: …`, `c1-schedule: …`; then
/// the flag is written once). The one error style of every binary.
pub fn flag_error(arg: &str, reason: &str) -> String {
    let flag = arg.split_whitespace().next().unwrap_or(arg);
    let named = |name: &str| {
        reason
            .strip_prefix(name)
            .filter(|rest| rest.starts_with(':'))
            .map(str::to_string)
    };
    match named(flag).or_else(|| named(flag.trim_start_matches('-'))) {
        Some(rest) => format!("{flag}{rest}"),
        None => format!("{flag}: {reason}"),
    }
}

/// A command-line parser's error (clap's rendering, `e.to_string()`) as one line: a value a
/// flag's value parser refused (`invalid value 'V' for '--dt <DT>': reason`) in the style of
/// every other refusal, [`flag_error`] (`--dt: reason`); anything else its first line, without
/// clap's usage block, and a pointer to `--help`. Plain text in and out, so every binary (the
/// CLI, rapier-demo) shares it without the library depending on clap.
pub fn cli_error_line(rendered: &str) -> String {
    let first = rendered.lines().next().unwrap_or("invalid arguments");
    let first = first.trim_start_matches("error: ");
    let refused = first
        .strip_prefix("invalid value '")
        .and_then(|rest| rest.split_once("' for '"))
        .and_then(|(_, rest)| rest.split_once("': "));
    if let Some((arg, reason)) = refused {
        return flag_error(arg, reason);
    }
    // What clap says below its first line and above its usage block: the allowed values, the
    // arguments missing, a similar flag's name. Dropping it left `--model xyz` without the
    // models' names and a missing argument unnamed.
    let detail: Vec<&str> = rendered
        .lines()
        .skip(1)
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .map(|l| l.trim_start_matches('[').trim_end_matches(']'))
        .collect();
    match (first.strip_suffix(':'), detail.is_empty()) {
        (_, true) => format!("{first} (see --help)"),
        (Some(head), false) => format!("{head}: {} (see --help)", detail.join(", ")),
        (None, false) => format!("{first} ({}; see --help)", detail.join("; ")),
    }
}

/// Creates the output folder `out` (and its parents) for a command that writes several files,
/// or says in one line why not: a path that exists and is not a folder (a file, `/dev/null`) is
/// named as such instead of as the operating system's "File exists".
pub fn create_out_folder(out: &std::path::Path) -> Result<(), String> {
    check_out_folder(out)?;
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))
}

/// Checks, without creating anything, that `out` can be an output folder: it is one, or it does
/// not exist yet. A command checks it before any work; [`create_out_folder`] checks it again.
pub fn check_out_folder(out: &std::path::Path) -> Result<(), String> {
    if out.exists() && !out.is_dir() {
        return Err(format!("{} exists and is not a folder", out.display()));
    }
    Ok(())
}

/// Checks a run's end time and step and returns its number of steps: the step in
/// [`Quantity::Step`], the run (from t = 0) in [`Quantity::Duration`], the step not longer than
/// the run, at most [`MAX_STEPS`] steps.
pub fn check_run(t_end: f64, dt: f64) -> Result<usize, ParamError> {
    Quantity::Step.check("dt", dt)?;
    Quantity::Duration.check("t_end", t_end)?;
    let invalid = |reason: String| ParamError::Invalid {
        field: "t_end".into(),
        reason,
    };
    if dt > t_end * (1.0 + 1e-12) {
        return Err(ParamError::Invalid {
            field: "dt".into(),
            reason: format!(
                "step {} s is longer than the run ({} s)",
                short(dt),
                short(t_end)
            ),
        });
    }
    let steps = (t_end / dt).round();
    if steps > MAX_STEPS as f64 {
        return Err(invalid(format!(
            "{} s at dt = {} s is {steps:.3e} steps, more than the {MAX_STEPS:.0e} a run may take",
            short(t_end),
            short(dt)
        )));
    }
    Ok((steps as usize).max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_refuse_non_finite_and_out_of_range() {
        for q in [
            Quantity::Mass,
            Quantity::Stiffness,
            Quantity::Damping,
            Quantity::Step,
            Quantity::Displacement,
        ] {
            assert!(!q.contains(f64::NAN));
            assert!(!q.contains(f64::INFINITY));
            assert!(!q.contains(1e308));
            assert!(!q.contains(-1e308));
        }
        assert!(Quantity::Damping.contains(0.0));
        assert!(!Quantity::Mass.contains(0.0));
        assert!(Quantity::Damping.contains(2239.2128));
        assert!(!Quantity::Damping.contains(1e50));
        for v in [0.0, 2.0, 4.0, 6.0, 8.0, 10.0] {
            assert!(Quantity::Openings.contains(v), "{v}");
        }
        for v in [-2.0, 1.0, 3.0, 2.5, 12.0, f64::NAN] {
            assert!(!Quantity::Openings.contains(v), "{v}");
        }
        assert_eq!(Quantity::Openings.bounds(), (0.0, 10.0));
        assert!(Quantity::Switch.contains(0.0) && Quantity::Switch.contains(1.0));
        assert!(!Quantity::Switch.contains(0.5) && !Quantity::Switch.contains(2.0));
        let e = Quantity::Openings
            .check("openings", 3.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("one of 0, 2, 4, 6, 8, 10, got 3"), "{e}");
    }

    #[test]
    fn flag_errors_name_the_flag_once() {
        assert_eq!(
            flag_error("--dt <DT>", "`x` is not a number"),
            "--dt: `x` is not a number"
        );
        assert_eq!(
            flag_error("--dt", "--dt: must be positive"),
            "--dt: must be positive"
        );
        assert_eq!(
            flag_error("--c1-schedule", "c1-schedule: time: bad"),
            "--c1-schedule: time: bad"
        );
        assert_eq!(flag_error("--c1", "c1-min: x"), "--c1: c1-min: x");
    }

    #[test]
    fn cli_errors_are_one_line_in_the_flag_style() {
        assert_eq!(
            cli_error_line(
                "error: invalid value 'nan' for '--dt <DT>': `nan` is not a finite number\n\n\
                 For more information, try '--help'.\n"
            ),
            "--dt: `nan` is not a finite number"
        );
        assert_eq!(
            cli_error_line("error: invalid value 'x' for '--c1 <C1>': --c1: `x` is not a number"),
            "--c1: `x` is not a number"
        );
        assert_eq!(
            cli_error_line("error: unexpected argument '-q' found\n\nUsage: suspension\n"),
            "unexpected argument '-q' found (see --help)"
        );
        // clap 4's renderings of a value outside a list, a missing argument, a near miss.
        assert_eq!(
            cli_error_line(
                "error: invalid value 'xyz' for '--model <MODEL>'\n  [possible values: cs, \
                 passive, full-car]\n\nFor more information, try '--help'.\n"
            ),
            "invalid value 'xyz' for '--model <MODEL>' (possible values: cs, passive, \
             full-car; see --help)"
        );
        assert_eq!(
            cli_error_line(
                "error: the following required arguments were not provided:\n  --scenario \
                 <SCENARIO>\n\nUsage: rapier-demo --scenario <SCENARIO>\n\nFor more \
                 information, try '--help'.\n"
            ),
            "the following required arguments were not provided: --scenario <SCENARIO> (see \
             --help)"
        );
        assert_eq!(
            cli_error_line(
                "error: unexpected argument '--modl' found\n\n  tip: a similar argument \
                 exists: '--model'\n\nUsage: suspension simulate [OPTIONS]\n"
            ),
            "unexpected argument '--modl' found (tip: a similar argument exists: '--model'; \
             see --help)"
        );
    }

    #[test]
    fn durations_show_their_open_interval() {
        let e = Quantity::Duration
            .check("t_end", 1e308)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1e308 is outside (0, 1e9] s"), "{e}");
        let e = Quantity::Duration
            .check("t_end", 0.0)
            .unwrap_err()
            .to_string();
        assert!(e.contains("must be positive, got 0"), "{e}");
        assert!(Quantity::Duration.contains(1e9) && !Quantity::Duration.contains(0.0));
    }

    #[test]
    fn runs_are_bounded() {
        assert_eq!(check_run(5.0, 1e-3).unwrap(), 5000);
        assert!(check_run(1.0, 1e-9).is_err());
        assert!(check_run(1e7, 1e-3).is_err());
        assert!(check_run(1.0, 10.0).is_err());
        assert!(check_run(f64::NAN, 1e-3).is_err());
        assert!(check_run(1.0, 0.0).is_err());
        let e = check_run(1.0, -1e-3).unwrap_err().to_string();
        assert!(e.contains("dt"), "{e}");
    }
}
