//! What the FMI plumbing ([`crate::instance`]) needs from a model: the equations stay in the
//! core crate, a model here only maps variables onto the core's solver.

use crate::variables::ModelInfo;

/// A co-simulation model behind one FMU.
///
/// Values are indexed by value reference (see [`ModelInfo::variables`]); the instance has
/// already checked each value against its variable's core [`crate::variables::Quantity`], so a
/// model only ever sees numbers of the core's input domain.
pub trait Model: Send {
    /// The static description.
    fn info(&self) -> &'static ModelInfo;
    /// (Re)builds the model from parameter and input `values`, at rest over the inputs. On
    /// error the model is as it was.
    fn configure(&mut self, values: &[f64]) -> Result<(), String>;
    /// Input `vr` changed to `value` with time derivative `derivative` at the current point.
    /// On error nothing has changed.
    fn set_input(&mut self, vr: u32, value: f64, derivative: f64) -> Result<(), String>;
    /// The value of output `vr` now (only called once configured).
    fn output(&self, vr: u32) -> f64;
    /// Advances by `h` with each input `v` moving as `values[v] + derivatives[v]·τ`; writes the
    /// inputs' values at the end of the step back into `values`. On error nothing has changed.
    fn do_step(&mut self, h: f64, values: &mut [f64], derivatives: &[f64]) -> Result<(), String>;
    /// The dynamic state as numbers (empty when not configured).
    fn save(&self) -> Vec<f64>;
    /// Rebuilds the model from the parameters in `values` and restores what [`Model::save`]
    /// gave, without settling (empty `data`: unconfigured). Data that is not finite, or whose
    /// inputs differ from those in `values`, is refused; on error the model is as it was.
    fn load(&mut self, values: &[f64], data: &[f64]) -> Result<(), String>;
}

/// The model for a GUID, if it is one of this library's.
pub fn model_for_guid(guid: &str) -> Option<Box<dyn Model>> {
    if guid == crate::guids().0 {
        Some(Box::new(crate::quarter_car::QuarterCarFmu::default()))
    } else if guid == crate::guids().1 {
        Some(Box::new(crate::shock::ShockFmu::default()))
    } else {
        None
    }
}

/// The damper over a step with derivative `dc1`: it is held constant at its mid-step value and
/// the step ends on its final value. Returns (mid, end) after checking both are in the core's
/// damping domain.
pub fn damper_ramp(c1: f64, dc1: f64, h: f64) -> Result<(f64, f64), String> {
    let (c_mid, c_end) = (c1 + 0.5 * dc1 * h, c1 + dc1 * h);
    for c in [c_mid, c_end] {
        suspension::domain::Quantity::Damping
            .check("c1", c)
            .map_err(|e| format!("c1 extrapolated over the step: {e}"))?;
    }
    Ok((c_mid, c_end))
}
