//! What a tyre rolls on: a road height under the wheel, as a function of position and time.

use rapier3d_f64::prelude::Vector;
use suspension::road::Road;

/// Road height along the tyre's up axis under the contact point `position` at time `t` \[m\].
pub trait Terrain: Send + Sync {
    /// Height at `position` and time `t` (right-continuous at a jump).
    fn height(&self, position: Vector, t: f64) -> f64;
    /// Height just before `t` (differs from [`Terrain::height`] only at a jump in time).
    fn height_before(&self, position: Vector, t: f64) -> f64 {
        self.height(position, t)
    }
    /// The surface normal at `position` (world, unit), if the terrain has a slope there; `None`
    /// is level (the tyre's up). A [`crate::Vehicle`] turns its road-plane forces into the plane
    /// normal to it and adds the downhill part of the normal reaction.
    fn normal(&self, _position: Vector, _t: f64) -> Option<Vector> {
        None
    }
}

/// A core [`Road`] profile x(t) under the wheel wherever the wheel is (a rig on a shaker, or a
/// car whose road is given in time).
#[derive(Debug, Clone)]
pub struct RoadProfile<R: Road>(pub R);

impl<R: Road> Terrain for RoadProfile<R> {
    fn height(&self, _position: Vector, t: f64) -> f64 {
        self.0.x(t)
    }
    fn height_before(&self, _position: Vector, t: f64) -> f64 {
        self.0.x_left(t)
    }
}

/// A fixed height field h(x, z) in world coordinates (y up), for a car driving over it; its
/// slope gives a [`crate::Vehicle`] the ground normal.
pub struct HeightField<F: Fn(f64, f64) -> f64 + Send + Sync>(pub F);

/// Half the step of the central differences of [`HeightField`]'s slope \[m\].
pub const SLOPE_STEP: f64 = 1e-4;

impl<F: Fn(f64, f64) -> f64 + Send + Sync> Terrain for HeightField<F> {
    fn height(&self, position: Vector, _t: f64) -> f64 {
        (self.0)(position.x, position.z)
    }
    /// From central differences over ±[`SLOPE_STEP`] (a jump in the function reads as a
    /// steep face there: give a kerb or a box as a collider, or as a terrain without normals).
    fn normal(&self, position: Vector, _t: f64) -> Option<Vector> {
        let (x, z, d) = (position.x, position.z, SLOPE_STEP);
        let h_x = ((self.0)(x + d, z) - (self.0)(x - d, z)) / (2.0 * d);
        let h_z = ((self.0)(x, z + d) - (self.0)(x, z - d)) / (2.0 * d);
        Some(Vector::new(-h_x, 1.0, -h_z).normalize())
    }
}

/// A flat road at height 0.
#[derive(Debug, Clone, Copy, Default)]
pub struct Flat;

impl Terrain for Flat {
    fn height(&self, _position: Vector, _t: f64) -> f64 {
        0.0
    }
}
