//! Orifice openings → damper coefficient c1 (the paper's Table 2).

/// Table 2: (number of orifice openings, c1 [N·s/m]).
pub const TABLE_2: [(u32, f64); 5] = [
    (2, 2239.2128),
    (4, 1700.0),
    (6, 1000.0),
    (8, 550.0),
    (10, 330.0),
];

/// An opening count that Table 2 does not list.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0} orifice openings is not in Table 2: use one of 2, 4, 6, 8, 10, or give c1 directly")]
pub struct UnknownOpenings(pub u32);

/// The damper coefficient c1 for `openings` orifice openings, exactly as Table 2 gives it.
///
/// Counts between the table's rows are refused rather than interpolated: the paper measured
/// no such setting, and the damper's law between them is unknown.
pub fn c1_for_openings(openings: u32) -> Result<f64, UnknownOpenings> {
    TABLE_2
        .iter()
        .find(|(n, _)| *n == openings)
        .map(|(_, c1)| *c1)
        .ok_or(UnknownOpenings(openings))
}
