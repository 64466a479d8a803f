//! `odg-geom`'s [`Solid`] as a [`SurfaceQuery`], exactly ([`Solid`]) or through a precomputed
//! signed-distance grid ([`GriddedSolid`]).

use crate::surface::{SurfaceQuery, SurfaceSample};
use odg_core::math::Point3;
use odg_geom::Solid;
use odg_geom::sdf_grid::SdfGrid;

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

/// A solid answered by its signed-distance grid inside the grid's band and exactly outside it.
///
/// Inside the band: the trilinear signed distance, its exact gradient (so the energies'
/// finite-difference checks hold), the normal as the unit gradient and the closest point as
/// `p − sd · n` (no face index). This is what the optimiser's energies use; the final depth,
/// contacts and filters use the exact [`Solid`].
#[derive(Clone, Copy, Debug)]
pub struct GriddedSolid<'a> {
    pub grid: &'a SdfGrid,
    pub solid: &'a Solid,
}

impl SurfaceQuery for GriddedSolid<'_> {
    #[inline]
    fn query(&self, p: &Point3) -> SurfaceSample {
        match self.grid.sample(p) {
            Some((sd, gradient)) => {
                let len = gradient.norm();
                // A vanishing gradient only happens on the medial axis deep inside; any unit
                // vector is then a valid normal of the (kinked) field.
                let normal = if len > 1e-9 {
                    gradient / len
                } else {
                    odg_core::math::Vec3::z()
                };
                SurfaceSample {
                    signed_distance_m: sd,
                    gradient,
                    closest_point: p - normal * sd,
                    normal,
                    face: None,
                }
            }
            None => SurfaceQuery::query(self.solid, p),
        }
    }
    fn bounds(&self) -> Option<(Point3, Point3)> {
        Some(self.solid.aabb())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_geom::sdf_grid::SdfGridConfig;

    #[test]
    fn gridded_solid_agrees_with_the_exact_solid_near_the_surface_and_falls_back_outside() {
        let solid = odg_geom::try_solid(&odg_geom::primitives::icosphere(0.035, 3), "s").unwrap();
        let grid = SdfGrid::try_build(&solid, &SdfGridConfig::default()).unwrap();
        let g = GriddedSolid {
            grid: &grid,
            solid: &solid,
        };
        for p in [
            Point3::new(0.04, 0.0, 0.0),
            Point3::new(0.0, 0.03, 0.01),
            Point3::new(0.02, -0.02, 0.02),
        ] {
            let a = g.query(&p);
            let e = SurfaceQuery::query(&solid, &p);
            assert!(
                (a.signed_distance_m - e.signed_distance_m).abs() < 2e-4,
                "{p:?}"
            );
            assert!(a.normal.dot(&e.normal) > 0.99, "{p:?}");
            assert!((a.closest_point - e.closest_point).norm() < 1e-3, "{p:?}");
        }
        // Far outside the 3 cm band: the exact answer, with its face.
        let far = Point3::new(0.3, 0.0, 0.0);
        let a = g.query(&far);
        assert_eq!(a, SurfaceQuery::query(&solid, &far));
        assert!(a.face.is_some());
    }
}
