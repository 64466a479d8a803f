//! `odg-geom`'s [`Solid`] as a [`SurfaceQuery`].

use crate::surface::{SurfaceQuery, SurfaceSample};
use odg_core::math::Point3;
use odg_geom::Solid;

impl SurfaceQuery for Solid {
    fn query(&self, p: &Point3) -> SurfaceSample {
        let q = Solid::query(self, p);
        SurfaceSample {
            signed_distance_m: q.signed_distance_m,
            gradient: q.outward_normal,
            closest_point: q.closest_point,
            normal: q.outward_normal,
            face: Some(q.face),
        }
    }
    fn bounds(&self) -> Option<(Point3, Point3)> {
        Some(self.aabb())
    }
}
