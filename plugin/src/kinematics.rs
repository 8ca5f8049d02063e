//! Reading an anchor's world position and velocity along an axis from rapier bodies.

use rapier3d_f64::prelude::*;

/// World position and velocity of a point fixed in a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointState {
    /// World position \[m\].
    pub position: Vector,
    /// World velocity [m/s].
    pub velocity: Vector,
}

/// The state of the point `local` (in the body's frame) of `body`.
pub fn point_state(body: &RigidBody, local: Vector) -> PointState {
    let position = body.position().transform_point(local);
    PointState {
        position,
        velocity: body.velocity_at_point(position),
    }
}
