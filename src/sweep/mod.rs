//! Sweeps: many runs on all cores, one summary each.
//!
//! - [`sweep`] (`batch.rs`): the generic batch sweep of any quarter car over any road.
//! - The design sweep (`suspension sweep`): [`SweepCase`] (one CS car over an ISO 8608 road,
//!   `case.rs`), [`SweepGrid`] (the cartesian product of axes, `grid.rs`), [`run_case`] and
//!   [`sweep_cases`] (all cores, cases over the same road share one tabulation of it), the
//!   summary table [`SWEEP_COLUMNS`] with its CSV writer (`table.rs`) and the command line's
//!   list parsers `parse_*` (`parse.rs`, shared with `suspension control-study`).

mod batch;
mod case;
mod grid;
mod parse;
mod table;

pub use batch::sweep;
pub use case::{
    run_case, sweep_cases, DamperSetting, SweepBase, SweepCase, SweepMetrics, SweepRow,
};
pub use grid::SweepGrid;
pub use parse::{
    parse_classes, parse_controllers, parse_integers, parse_openings, parse_scales, parse_values,
};
pub use table::{row_cells, write_csv, Cell, ColumnKind, SWEEP_COLUMNS};

use crate::params::ParamError;
use serde::{Deserialize, Serialize};

/// Most cases one sweep may hold (a grid that expands beyond it is refused before any work).
pub const MAX_SWEEP_CASES: usize = 100_000;

/// Most time steps one sweep may take in all, Σ t_end/dt over its cases: 10⁹, a few hours on
/// two cores at the ~20 µs a slack-tyre step costs here (`benches/sweep.rs`).
pub const MAX_SWEEP_STEPS: u64 = 1_000_000_000;

/// Why a case did not give a row: its input (the field named) or its run. Plain data.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
#[error("{message}")]
pub struct SweepError {
    /// One line: the field and the reason, or what stopped the run.
    pub message: String,
}

impl SweepError {
    pub(crate) fn new(message: impl std::fmt::Display) -> Self {
        Self {
            message: message.to_string(),
        }
    }
}

impl From<ParamError> for SweepError {
    fn from(e: ParamError) -> Self {
        Self::new(match e {
            ParamError::Invalid { field, reason } => format!("{field}: {reason}"),
            other => other.to_string(),
        })
    }
}

/// Refuses a sweep of more than [`MAX_SWEEP_CASES`] cases or [`MAX_SWEEP_STEPS`] steps.
pub fn check_size(cases: usize, steps: u64) -> Result<(), SweepError> {
    if cases > MAX_SWEEP_CASES {
        return Err(SweepError::new(format!(
            "the sweep has {cases} cases, more than the {MAX_SWEEP_CASES} one sweep may hold"
        )));
    }
    if steps > MAX_SWEEP_STEPS {
        return Err(SweepError::new(format!(
            "the sweep takes {steps:.3e} steps in all, more than the {MAX_SWEEP_STEPS:.0e} one \
             sweep may take (fewer cases, shorter runs or a longer step)"
        )));
    }
    Ok(())
}
