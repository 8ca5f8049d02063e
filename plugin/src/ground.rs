//! Where a vehicle's tyres find the road: a function [`Terrain`] or the scene's colliders.
//!
//! With [`Ground::Colliders`] each wheel casts one ray per step along −up through rapier's
//! query pipeline (`QueryPipeline::cast_ray_and_get_normal`, any shape: cuboid, heightfield,
//! trimesh ...), from [`CAST_ABOVE`] wheel radii above its predicted end-of-step centre, with
//! the caller's query filter and, in addition, none of the vehicle's own bodies' colliders.
//! The road height is the hit point's height; the ray is solid, so a wheel centre inside a
//! collider reads the ray's origin. No hit within the ray's length reads the ray's far end
//! ([`CAST_BELOW`] radii below the centre): the tyre is then slack and the wheel flies.
//!
//! Rapier's query pipeline searches the broad phase's tree, which the first
//! `PhysicsPipeline::step` builds: a vehicle's first update (before any step) tests every
//! collider instead.

use crate::terrain::Terrain;
use rapier3d_f64::prelude::*;
use std::sync::Arc;

/// How far above the wheel centre the ray starts, in wheel radii (a kerb up to the top of
/// the tyre is still found under the wheel).
pub const CAST_ABOVE: f64 = 1.0;

/// How far below the wheel centre the ray reaches, in wheel radii.
pub const CAST_BELOW: f64 = 3.0;

/// The road under a vehicle.
#[derive(Clone)]
pub enum Ground {
    /// A height function of position and time (the plugin's [`Terrain`]s: a core `Road` in
    /// time, a height field function, flat).
    Terrain(Arc<dyn Terrain>),
    /// The scene's colliders, found by ray casts (module docs).
    Colliders,
}

/// What a ray cast found under a wheel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundHit {
    /// Road height along up (from the world origin) \[m\].
    pub height: f64,
    /// The surface normal at the hit (up where nothing was hit).
    pub normal: Vector,
    /// The collider hit, if any.
    pub collider: Option<ColliderHandle>,
}

/// Casts the ray of one wheel of radius `radius` centred at `centre`, excluding colliders
/// attached to `own` bodies; through the broad phase's tree if `indexed`, else against every
/// collider.
pub(crate) fn cast(
    queries: &QueryPipeline<'_>,
    own: &[RigidBodyHandle],
    centre: Vector,
    up: Vector,
    radius: f64,
    indexed: bool,
) -> GroundHit {
    let user = queries.filter.predicate;
    let predicate = |h: ColliderHandle, c: &Collider| {
        c.parent().is_none_or(|p| !own.contains(&p)) && user.is_none_or(|f| f(h, c))
    };
    let filter = QueryFilter {
        predicate: Some(&predicate),
        ..queries.filter
    };
    let q = QueryPipeline {
        dispatcher: queries.dispatcher,
        bvh: queries.bvh,
        bodies: queries.bodies,
        colliders: queries.colliders,
        filter,
    };
    let origin = centre + up * (CAST_ABOVE * radius);
    let reach = (CAST_ABOVE + CAST_BELOW) * radius;
    let ray = Ray::new(origin, -up);
    let hit = if indexed {
        q.cast_ray_and_get_normal(&ray, reach, true)
    } else {
        q.colliders
            .iter()
            .filter(|(h, c)| q.filter.test(q.bodies, *h, c))
            .filter_map(|(h, c)| {
                c.shape()
                    .cast_ray_and_get_normal(c.position(), &ray, reach, true)
                    .map(|hit| (h, hit))
            })
            .min_by(|a, b| a.1.time_of_impact.total_cmp(&b.1.time_of_impact))
    };
    match hit {
        Some((collider, hit)) => GroundHit {
            height: origin.dot(up) - hit.time_of_impact,
            normal: if hit.time_of_impact > 0.0 {
                hit.normal
            } else {
                up
            },
            collider: Some(collider),
        },
        None => GroundHit {
            height: origin.dot(up) - reach,
            normal: up,
            collider: None,
        },
    }
}
