//! The design sweep's summary table: its columns, cells and CSV writer.

use super::case::{SweepCase, SweepRow};
use super::SweepError;

/// The type of a column of the summary table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A double.
    Float,
    /// A whole number (unsigned, 64 bits).
    Int,
    /// UTF-8 text.
    Text,
    /// `true` / `false`.
    Bool,
}

/// The summary table's columns, in order: the row's index in the sweep (`case`), the case's
/// parameters (`openings` empty where c1 was given; `c1` the coefficient run, after the
/// scale; both empty when the setting does not act: on a controller's row, which sets c1 at
/// every step, and on a damper table's; `damper_scale` empty on a controller's row), the run settings, the base car, the ride figures
/// (empty on a refused or failed row), `error` (empty on a row that ran), `controller`
/// (`none`, a law's name at its default tuning, or it followed by the parameters given, see
/// [`SweepCase::controller_label`]) and `damper_law` (`linear`: c1·v, `damper_scale` on c1;
/// `table`: a damper table, `damper_scale` on its forces). Names and order are stable: add,
/// never rename.
pub const SWEEP_COLUMNS: [(&str, ColumnKind); 27] = {
    use ColumnKind::{Bool, Float, Int, Text};
    [
        ("case", Int),
        ("k2", Float),
        ("m3", Float),
        ("openings", Int),
        ("c1", Float),
        ("damper_scale", Float),
        ("class", Text),
        ("speed", Float),
        ("seed", Int),
        ("t_end", Float),
        ("dt", Float),
        ("tire", Text),
        ("m1", Float),
        ("m2", Float),
        ("k1", Float),
        ("k3", Float),
        ("c2", Float),
        ("wk_rms", Float),
        ("vdv", Float),
        ("tire_load_ratio", Float),
        ("travel_rms", Float),
        ("travel_peak", Float),
        ("airborne_fraction", Float),
        ("lift_off", Bool),
        ("error", Text),
        ("controller", Text),
        ("damper_law", Text),
    ]
};

/// One value of the summary table (`None`: empty / null).
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A [`ColumnKind::Float`] value.
    Float(Option<f64>),
    /// A [`ColumnKind::Int`] value.
    Int(Option<u64>),
    /// A [`ColumnKind::Text`] value.
    Text(Option<String>),
    /// A [`ColumnKind::Bool`] value.
    Bool(Option<bool>),
}

impl Cell {
    /// Whether the cell is empty (null).
    pub fn is_null(&self) -> bool {
        matches!(
            self,
            Cell::Float(None) | Cell::Int(None) | Cell::Text(None) | Cell::Bool(None)
        )
    }

    /// The value of a float cell.
    pub fn float(&self) -> Option<f64> {
        match self {
            Cell::Float(v) => *v,
            _ => None,
        }
    }

    /// The value of a whole-number cell.
    pub fn int(&self) -> Option<u64> {
        match self {
            Cell::Int(v) => *v,
            _ => None,
        }
    }

    /// The value of a text cell.
    pub fn text(&self) -> Option<&str> {
        match self {
            Cell::Text(v) => v.as_deref(),
            _ => None,
        }
    }

    /// The value of a boolean cell.
    pub fn bool(&self) -> Option<bool> {
        match self {
            Cell::Bool(v) => *v,
            _ => None,
        }
    }
}

/// Row `index` of the summary table, [`SWEEP_COLUMNS`]' values for `case` and its result.
pub fn row_cells(
    index: usize,
    case: &SweepCase,
    result: &Result<SweepRow, SweepError>,
) -> Vec<Cell> {
    let f = |v: f64| Cell::Float(Some(v));
    let ok = result.as_ref().ok();
    let c1 = match ok {
        Some(r) => r.c1,
        None => case.run_c1().ok().flatten(),
    };
    let b = &case.base;
    let mut cells = vec![
        Cell::Int(Some(index as u64)),
        f(case.k2),
        f(case.m3),
        Cell::Int(case.run_openings().map(u64::from)),
        Cell::Float(c1),
        // A controller sets c1 itself: its row shows no damper setting and no scale.
        Cell::Float(case.controller.is_none().then_some(case.damper_scale)),
        Cell::Text(Some(format!("{:?}", case.class))),
        f(case.speed),
        Cell::Int(Some(case.seed)),
        f(case.t_end),
        f(case.dt),
        Cell::Text(Some(
            if case.slack_tire { "slack" } else { "bonded" }.into(),
        )),
        f(b.m1),
        f(b.m2),
        f(b.k1),
        f(b.k3),
        f(b.c2),
    ];
    match ok {
        Some(r) => cells.extend(r.metrics.values().map(f)),
        None => cells.extend([None; 6].map(Cell::Float)),
    }
    cells.push(Cell::Bool(ok.map(|r| r.metrics.lift_off)));
    cells.push(Cell::Text(result.as_ref().err().map(|e| e.message.clone())));
    cells.push(Cell::Text(Some(case.controller_label())));
    cells.push(Cell::Text(Some(
        if case.damper_table.is_some() {
            "table"
        } else {
            "linear"
        }
        .into(),
    )));
    debug_assert_eq!(cells.len(), SWEEP_COLUMNS.len());
    cells
}

/// Writes the summary table as CSV: a header of [`SWEEP_COLUMNS`], one row per case in
/// case order (`results[i]` is case i's), numbers in shortest round-trip form (every bit
/// survives), empty cells for missing values, text quoted where it holds a comma or quote.
pub fn write_csv<W: std::io::Write>(
    cases: &[SweepCase],
    results: &[Result<SweepRow, SweepError>],
    w: W,
) -> std::io::Result<()> {
    use std::io::Write as _;
    let mut w = std::io::BufWriter::new(w);
    let header: Vec<&str> = SWEEP_COLUMNS.iter().map(|c| c.0).collect();
    writeln!(w, "{}", header.join(","))?;
    for (i, (case, r)) in cases.iter().zip(results).enumerate() {
        let cells: Vec<String> = row_cells(i, case, r)
            .into_iter()
            .map(|c| match c {
                // `+ 0.0` writes −0 as 0.
                Cell::Float(v) => v.map_or(String::new(), |v| format!("{}", v + 0.0)),
                Cell::Int(v) => v.map_or(String::new(), |v| v.to_string()),
                Cell::Bool(v) => v.map_or(String::new(), |v| v.to_string()),
                Cell::Text(v) => v.map_or(String::new(), |t| csv_text(&t)),
            })
            .collect();
        writeln!(w, "{}", cells.join(","))?;
    }
    w.flush()
}

/// A CSV field: as is, or quoted (quotes doubled) if it holds a comma, quote or line break.
fn csv_text(t: &str) -> String {
    if t.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", t.replace('"', "\"\""))
    } else {
        t.to_string()
    }
}
