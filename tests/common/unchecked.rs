//! A quarter car whose parameters skip the domain check, for the tests of a diverging run
//! (`tests/batch.rs`, `tests/grid_steps.rs`, `tests/mutants_batch.rs`, `tests/mutants_solver.rs`):
//! included by path.
//!
//! Every solver checks its model ([`QuarterCarModel::validate`]), and within the documented
//! domain (positive masses, springs and dampers) a car is stable and cannot diverge. A negative
//! spring makes it unstable; this wrapper lets such a car through, the way a user's own model
//! with its own domain would be, so that the solver's divergence checks (the state bound) can
//! be reached.

use nalgebra::SVector;
use suspension::state_space::LinearModel;
use suspension::{Outputs, ParamError, QuarterCarModel};

/// `M` with [`QuarterCarModel::validate`] accepting anything.
#[derive(Debug, Clone, Copy)]
pub struct Unchecked<M>(pub M);

impl<M: QuarterCarModel<N>, const N: usize> QuarterCarModel<N> for Unchecked<M> {
    fn name(&self) -> &'static str {
        self.0.name()
    }
    fn validate(&self) -> Result<(), ParamError> {
        Ok(())
    }
    fn linear_model(&self, damper: f64) -> LinearModel<N> {
        self.0.linear_model(damper)
    }
    fn outputs(&self, damper: f64, s: &SVector<f64, N>, x: f64, x_dot: f64) -> Outputs {
        self.0.outputs(damper, s, x, x_dot)
    }
    fn static_tire_load(&self) -> f64 {
        self.0.static_tire_load()
    }
    fn nominal_damper(&self) -> f64 {
        self.0.nominal_damper()
    }
    fn with_damper(&self, damper: f64) -> Self {
        Self(self.0.with_damper(damper))
    }
    fn energy(&self, s: &SVector<f64, N>, x: f64) -> f64 {
        self.0.energy(s, x)
    }
    fn airborne_model(&self, damper: f64) -> LinearModel<N> {
        self.0.airborne_model(damper)
    }
    fn tire_spring_force(&self, s: &SVector<f64, N>, x: f64) -> f64 {
        self.0.tire_spring_force(s, x)
    }
}
