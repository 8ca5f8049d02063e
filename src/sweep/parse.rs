//! The command lines' list parsers of sweep axes (numbers, ranges, whole numbers, openings,
//! classes), one each, shared by `suspension sweep` and `suspension control-study`.

use super::case::DamperSetting;
use super::{SweepError, MAX_SWEEP_CASES};
use crate::control::{ControllerSpec, LawKind};
use crate::domain::{short, Quantity};
use crate::orifice::c1_for_openings;
use crate::road::IsoClass;

/// Parses a list of numbers for axis `field`: comma-separated items, each a number (see
/// [`crate::domain::parse_number`]) or a range `A..B:N` (N ≥ 2 evenly spaced values from A to
/// B, both included). Every value is checked against `q`; at most [`MAX_SWEEP_CASES`]
/// values. The error is one line naming the field and the item.
pub fn parse_values(field: &str, text: &str, q: Quantity) -> Result<Vec<f64>, String> {
    parse_values_with(field, text, |v| {
        q.check(field, v).map_err(|e| SweepError::from(e).message)
    })
}

/// Parses damper scales (see [`parse_values`]): finite and ≥ 0 (the scaled c1 is checked
/// per case).
pub fn parse_scales(field: &str, text: &str) -> Result<Vec<f64>, String> {
    parse_values_with(field, text, |v| {
        if v >= 0.0 {
            Ok(())
        } else {
            Err(format!("{field}: must not be negative, got {}", short(v)))
        }
    })
}

fn parse_values_with(
    field: &str,
    text: &str,
    check: impl Fn(f64) -> Result<(), String>,
) -> Result<Vec<f64>, String> {
    let mut out = Vec::new();
    for item in items(field, text)? {
        let values = match item.split_once("..") {
            None => vec![crate::domain::parse_number(item).map_err(|e| format!("{field}: {e}"))?],
            Some((a, rest)) => {
                let bad = || format!("{field}: `{item}` is not a number or a range A..B:N");
                let (b, n) = rest.split_once(':').ok_or_else(bad)?;
                let num = |s: &str| {
                    crate::domain::parse_number(s).map_err(|e| format!("{field}: {e} in `{item}`"))
                };
                let (a, b) = (num(a)?, num(b)?);
                let n: usize = n.trim().parse().map_err(|_| bad())?;
                if !(2..=MAX_SWEEP_CASES).contains(&n) {
                    return Err(format!(
                        "{field}: `{item}` asks for {n} values, 2 … {MAX_SWEEP_CASES}"
                    ));
                }
                (0..n)
                    .map(|i| {
                        if i + 1 == n {
                            b
                        } else {
                            a + (b - a) * (i as f64 / (n - 1) as f64)
                        }
                    })
                    .collect()
            }
        };
        for v in &values {
            check(*v)?;
        }
        out.extend(values);
        if out.len() > MAX_SWEEP_CASES {
            return Err(format!("{field}: more than {MAX_SWEEP_CASES} values"));
        }
    }
    Ok(out)
}

/// The comma-separated items of `text`, none empty.
fn items<'t>(field: &str, text: &'t str) -> Result<Vec<&'t str>, String> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.iter().any(|s| s.is_empty()) {
        return Err(format!("{field}: `{text}` has an empty item"));
    }
    Ok(items)
}

/// Parses whole numbers for axis `field`: comma-separated items, each a number or an
/// inclusive range `A..B` (A ≤ B); at most [`MAX_SWEEP_CASES`] values.
pub fn parse_integers(field: &str, text: &str) -> Result<Vec<u64>, String> {
    let mut out = Vec::new();
    for item in items(field, text)? {
        let int = |s: &str| {
            s.trim()
                .parse::<u64>()
                .map_err(|_| format!("{field}: `{s}` is not a whole number ≥ 0 (in `{item}`)"))
        };
        let (a, b) = match item.split_once("..") {
            None => (int(item)?, int(item)?),
            Some((a, b)) => (int(a)?, int(b)?),
        };
        if b < a {
            return Err(format!("{field}: range `{item}` runs backwards"));
        }
        if b - a >= MAX_SWEEP_CASES as u64 || out.len() + ((b - a) as usize) >= MAX_SWEEP_CASES {
            return Err(format!("{field}: more than {MAX_SWEEP_CASES} values"));
        }
        out.extend(a..=b);
    }
    Ok(out)
}

/// Parses orifice openings: comma-separated counts, each one of Table 2's, or ranges `A..B`
/// (inclusive), which stand for Table 2's counts from A to B (`2..10`: 2, 4, 6, 8, 10).
pub fn parse_openings(field: &str, text: &str) -> Result<Vec<DamperSetting>, String> {
    let mut out = Vec::new();
    for item in items(field, text)? {
        let Some((a, b)) = item.split_once("..") else {
            for n in parse_integers(field, item)? {
                let n = u32::try_from(n).map_err(|_| format!("{field}: {n} is not in Table 2"))?;
                c1_for_openings(n).map_err(|e| format!("{field}: {e}"))?;
                out.push(DamperSetting::Openings(n));
            }
            continue;
        };
        let (a, b) = (parse_integers(field, a)?, parse_integers(field, b)?);
        let (a, b) = (a[0], b[0]);
        if b < a {
            return Err(format!("{field}: range `{item}` runs backwards"));
        }
        let counts: Vec<u32> = crate::orifice::TABLE_2
            .iter()
            .map(|(n, _)| *n)
            .filter(|n| (a..=b).contains(&u64::from(*n)))
            .collect();
        if counts.is_empty() {
            return Err(format!(
                "{field}: range `{item}` holds none of Table 2's counts (2, 4, 6, 8, 10)"
            ));
        }
        out.extend(counts.into_iter().map(DamperSetting::Openings));
    }
    Ok(out)
}

/// Parses ISO 8608 classes: comma-separated letters A–H or ranges `A..D` (either case).
pub fn parse_classes(field: &str, text: &str) -> Result<Vec<IsoClass>, String> {
    const ALL: [IsoClass; 8] = [
        IsoClass::A,
        IsoClass::B,
        IsoClass::C,
        IsoClass::D,
        IsoClass::E,
        IsoClass::F,
        IsoClass::G,
        IsoClass::H,
    ];
    let mut out = Vec::new();
    for item in items(field, text)? {
        let class = |s: &str| {
            IsoClass::from_letter(s.trim())
                .ok_or_else(|| format!("{field}: ISO 8608 class `{}` is not one of A–H", s.trim()))
        };
        match item.split_once("..") {
            None => out.push(class(item)?),
            Some((a, b)) => {
                let (a, b) = (class(a)? as usize, class(b)? as usize);
                if b < a {
                    return Err(format!("{field}: range `{item}` runs backwards"));
                }
                out.extend_from_slice(&ALL[a..=b]);
            }
        }
    }
    Ok(out)
}

/// Parses a controller axis: comma-separated `none` (c1 fixed) or law names
/// ([`LawKind::name`]: `skyhook-on-off`, `skyhook`, `groundhook`, `hybrid`, `add`), each law at
/// its default tuning ([`ControllerSpec::new`]). An entry given twice is refused by the grid
/// ([`crate::sweep::SweepGrid::case_count`], the one home of every axis's repeat check).
pub fn parse_controllers(field: &str, text: &str) -> Result<Vec<Option<ControllerSpec>>, String> {
    items(field, text)?
        .into_iter()
        .map(|item| match item {
            "none" => Ok(None),
            name => name
                .parse::<LawKind>()
                .map(|k| Some(ControllerSpec::new(k)))
                .map_err(|e| match e {
                    crate::ParamError::Invalid { reason, .. } => {
                        format!("{field}: {reason} or none")
                    }
                    other => format!("{field}: {other}"),
                }),
        })
        .collect()
}
