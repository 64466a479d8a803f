//! Signed distance functions composed of primitives, the shape language of the procedural pool.
//!
//! Sign convention: negative inside, positive outside, metres. Every primitive here is an exact
//! Euclidean distance except [`Primitive::Ellipsoid`], which is a lower bound (a 1-Lipschitz
//! under-estimate). Smooth unions and subtractions (polynomial smooth min, Quilez) keep the
//! 1-Lipschitz property but are not exact Euclidean distances inside the blend region (they
//! under-estimate by at most `k / 4`). The mesher relies only on the 1-Lipschitz property to skip
//! empty blocks; see [`crate::mesher`].
//!
//! Part labels: [`Sdf::Part`] wraps a sub-tree; a surface point belongs to the part whose
//! sub-tree has the smallest absolute distance there ([`Sdf::nearest_part`]).

mod primitive;
pub mod profile;

pub use primitive::Primitive;

use odg_core::math::{Iso3, Point3, Real, Vec3};

/// A composed signed distance function (metres, negative inside).
#[derive(Clone, Debug, PartialEq)]
pub enum Sdf {
    /// A primitive placed by `object_from_local` (a rigid transform into the object frame).
    Prim {
        prim: Primitive,
        object_from_local: Iso3,
    },
    /// Sharp union (minimum).
    Union(Vec<Sdf>),
    /// Smooth union with blend radius `k_m` (metres); `k_m = 0` is the sharp union.
    SmoothUnion { children: Vec<Sdf>, k_m: Real },
    /// `base` minus `cut`, smooth with blend radius `k_m` (0 = sharp).
    Subtract {
        base: Box<Sdf>,
        cut: Box<Sdf>,
        k_m: Real,
    },
    /// Sharp intersection (maximum).
    Intersect(Vec<Sdf>),
    /// A labelled sub-tree: surface near it gets part index `part`.
    Part { part: u16, body: Box<Sdf> },
    /// A sub-tree moved rigidly by `object_from_local`.
    Transformed {
        object_from_local: Iso3,
        body: Box<Sdf>,
    },
}

/// Polynomial smooth minimum (Quilez); equals `min(a, b)` when `|a - b| >= k`.
pub fn smooth_min(a: Real, b: Real, k: Real) -> Real {
    if k <= 0.0 {
        return a.min(b);
    }
    let h = (k - (a - b).abs()).max(0.0) / k;
    a.min(b) - h * h * k * 0.25
}

impl Sdf {
    /// A primitive at the identity pose.
    pub fn prim(prim: Primitive) -> Sdf {
        Sdf::Prim {
            prim,
            object_from_local: Iso3::identity(),
        }
    }

    /// A primitive placed by `object_from_local`.
    pub fn placed(prim: Primitive, object_from_local: Iso3) -> Sdf {
        Sdf::Prim {
            prim,
            object_from_local,
        }
    }

    /// Wraps `self` as part `part`.
    pub fn part(self, part: u16) -> Sdf {
        Sdf::Part {
            part,
            body: Box::new(self),
        }
    }

    /// Smooth union of `children` with blend radius `k_m`.
    pub fn smooth_union(children: Vec<Sdf>, k_m: Real) -> Sdf {
        Sdf::SmoothUnion { children, k_m }
    }

    /// `self` minus `cut` with blend radius `k_m`.
    pub fn minus(self, cut: Sdf, k_m: Real) -> Sdf {
        Sdf::Subtract {
            base: Box::new(self),
            cut: Box::new(cut),
            k_m,
        }
    }

    /// Signed distance at `p_in_object` (metres, negative inside).
    pub fn distance(&self, p_in_object: &Point3) -> Real {
        match self {
            Sdf::Prim {
                prim,
                object_from_local,
            } => prim.distance(&object_from_local.inverse_transform_point(p_in_object)),
            Sdf::Union(c) => c
                .iter()
                .map(|s| s.distance(p_in_object))
                .fold(Real::INFINITY, Real::min),
            Sdf::SmoothUnion { children, k_m } => {
                let mut it = children.iter();
                let Some(first) = it.next() else {
                    return Real::INFINITY;
                };
                it.fold(first.distance(p_in_object), |acc, s| {
                    smooth_min(acc, s.distance(p_in_object), *k_m)
                })
            }
            Sdf::Subtract { base, cut, k_m } => {
                let a = base.distance(p_in_object);
                let b = cut.distance(p_in_object);
                -smooth_min(-a, b, *k_m)
            }
            Sdf::Intersect(c) => c
                .iter()
                .map(|s| s.distance(p_in_object))
                .fold(Real::NEG_INFINITY, Real::max),
            Sdf::Part { body, .. } => body.distance(p_in_object),
            Sdf::Transformed {
                object_from_local,
                body,
            } => body.distance(&object_from_local.inverse_transform_point(p_in_object)),
        }
    }

    /// Support function `max_{x in solid} x · u` for a unit direction `u` in the object frame:
    /// exact for every primitive (the half-space is treated as unbounded and ignored inside an
    /// intersection), an upper bound through subtractions and intersections, and ignoring the
    /// at most `k / 4` bulge of smooth unions in concave creases. Used for tight bounds and the
    /// maximum diagonal without meshing.
    pub fn support(&self, u: &Vec3) -> Real {
        match self {
            Sdf::Prim {
                prim,
                object_from_local,
            } => {
                let u_local = object_from_local.rotation.inverse_transform_vector(u);
                prim.support(&u_local) + object_from_local.translation.vector.dot(u)
            }
            Sdf::Union(c) | Sdf::SmoothUnion { children: c, .. } => c
                .iter()
                .map(|s| s.support(u))
                .fold(Real::NEG_INFINITY, Real::max),
            Sdf::Subtract { base, .. } => base.support(u),
            Sdf::Intersect(c) => c
                .iter()
                .map(|s| s.support(u))
                .fold(Real::INFINITY, Real::min),
            Sdf::Part { body, .. } => body.support(u),
            Sdf::Transformed {
                object_from_local,
                body,
            } => {
                let u_local = object_from_local.rotation.inverse_transform_vector(u);
                body.support(&u_local) + object_from_local.translation.vector.dot(u)
            }
        }
    }

    /// Tight axis-aligned bounds from [`Sdf::support`] along ±x, ±y, ±z.
    pub fn support_bounds(&self) -> (Point3, Point3) {
        let mut lo = Point3::origin();
        let mut hi = Point3::origin();
        for k in 0..3 {
            let mut e = Vec3::zeros();
            e[k] = 1.0;
            hi[k] = self.support(&e);
            lo[k] = -self.support(&-e);
        }
        (lo, hi)
    }

    /// Outward unit normal at `p_in_object` by central differences (step 0.1 mm); zero where the
    /// gradient vanishes.
    pub fn normal(&self, p_in_object: &Point3) -> Vec3 {
        let h = 1e-4;
        let mut g = Vec3::zeros();
        for k in 0..3 {
            let mut e = Vec3::zeros();
            e[k] = h;
            g[k] = self.distance(&(p_in_object + e)) - self.distance(&(p_in_object - e));
        }
        let n = g.norm();
        if n > 0.0 { g / n } else { Vec3::zeros() }
    }

    /// Conservative axis-aligned bounds `(min, max)` of the solid in the object frame.
    pub fn bounds(&self) -> (Point3, Point3) {
        match self {
            Sdf::Prim {
                prim,
                object_from_local,
            } => {
                let (lo, hi) = prim.local_bounds();
                let mut out_lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
                let mut out_hi = -out_lo;
                for corner in 0..8 {
                    let c = Point3::new(
                        if corner & 1 == 0 { lo.x } else { hi.x },
                        if corner & 2 == 0 { lo.y } else { hi.y },
                        if corner & 4 == 0 { lo.z } else { hi.z },
                    );
                    let w = object_from_local.transform_point(&c);
                    for k in 0..3 {
                        out_lo[k] = out_lo[k].min(w[k]);
                        out_hi[k] = out_hi[k].max(w[k]);
                    }
                }
                (out_lo, out_hi)
            }
            Sdf::Union(c) | Sdf::SmoothUnion { children: c, .. } => {
                let mut lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
                let mut hi = -lo;
                for s in c {
                    let (a, b) = s.bounds();
                    for k in 0..3 {
                        lo[k] = lo[k].min(a[k]);
                        hi[k] = hi[k].max(b[k]);
                    }
                }
                // A smooth union can bulge by at most k/4 beyond the sharp union.
                if let Sdf::SmoothUnion { k_m, .. } = self {
                    let pad = Vec3::repeat(k_m * 0.25);
                    lo -= pad;
                    hi += pad;
                }
                (lo, hi)
            }
            Sdf::Subtract { base, .. } => base.bounds(),
            Sdf::Intersect(c) => {
                let mut lo =
                    Point3::new(Real::NEG_INFINITY, Real::NEG_INFINITY, Real::NEG_INFINITY);
                let mut hi = -lo;
                for s in c {
                    let (a, b) = s.bounds();
                    for k in 0..3 {
                        lo[k] = lo[k].max(a[k]);
                        hi[k] = hi[k].min(b[k]);
                    }
                }
                (lo, hi)
            }
            Sdf::Part { body, .. } => body.bounds(),
            Sdf::Transformed {
                object_from_local,
                body,
            } => {
                let (lo, hi) = body.bounds();
                let mut out_lo = Point3::new(Real::INFINITY, Real::INFINITY, Real::INFINITY);
                let mut out_hi = -out_lo;
                for corner in 0..8 {
                    let c = Point3::new(
                        if corner & 1 == 0 { lo.x } else { hi.x },
                        if corner & 2 == 0 { lo.y } else { hi.y },
                        if corner & 4 == 0 { lo.z } else { hi.z },
                    );
                    let w = object_from_local.transform_point(&c);
                    for k in 0..3 {
                        out_lo[k] = out_lo[k].min(w[k]);
                        out_hi[k] = out_hi[k].max(w[k]);
                    }
                }
                (out_lo, out_hi)
            }
        }
    }

    /// All labelled sub-trees in depth-first order, each with the transform above it.
    pub fn parts(&self) -> Vec<LabelledPart<'_>> {
        let mut out = Vec::new();
        self.collect_parts(Iso3::identity(), &mut out);
        out
    }

    fn collect_parts<'a>(&'a self, object_from_here: Iso3, out: &mut Vec<LabelledPart<'a>>) {
        match self {
            Sdf::Prim { .. } => {}
            Sdf::Union(c) | Sdf::SmoothUnion { children: c, .. } | Sdf::Intersect(c) => c
                .iter()
                .for_each(|s| s.collect_parts(object_from_here, out)),
            Sdf::Subtract { base, cut, .. } => {
                base.collect_parts(object_from_here, out);
                cut.collect_parts(object_from_here, out);
            }
            Sdf::Part { part, body } => {
                out.push(LabelledPart {
                    part: *part,
                    object_from_local: object_from_here,
                    body,
                });
                body.collect_parts(object_from_here, out);
            }
            Sdf::Transformed {
                object_from_local,
                body,
            } => {
                body.collect_parts(object_from_here * object_from_local, out);
            }
        }
    }

    /// The part whose labelled sub-tree is closest (smallest `|distance|`) to `p_in_object`;
    /// `None` when the tree has no [`Sdf::Part`] node.
    pub fn nearest_part(&self, p_in_object: &Point3) -> Option<u16> {
        nearest_of(&self.parts(), p_in_object)
    }
}

/// A labelled sub-tree of an [`Sdf`] and the transform from its frame to the object frame.
#[derive(Clone, Debug)]
pub struct LabelledPart<'a> {
    /// Part index.
    pub part: u16,
    /// Transform from the sub-tree's frame to the object frame.
    pub object_from_local: Iso3,
    /// The labelled sub-tree.
    pub body: &'a Sdf,
}

impl LabelledPart<'_> {
    /// Signed distance of this part alone at `p_in_object`.
    pub fn distance(&self, p_in_object: &Point3) -> Real {
        self.body
            .distance(&self.object_from_local.inverse_transform_point(p_in_object))
    }
}

/// The part in `parts` (from [`Sdf::parts`]) nearest to `p` by absolute distance; ties go to the
/// first listed.
pub fn nearest_of(parts: &[LabelledPart<'_>], p: &Point3) -> Option<u16> {
    let mut best: Option<(u16, Real)> = None;
    for lp in parts {
        let d = lp.distance(p).abs();
        if best.is_none_or(|(_, bd)| d < bd) {
            best = Some((lp.part, d));
        }
    }
    best.map(|(p, _)| p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn smooth_min_matches_min_far_apart_and_is_below_near() {
        assert_relative_eq!(smooth_min(0.1, 0.5, 0.02), 0.1, epsilon = 1e-15);
        assert!(smooth_min(0.1, 0.1, 0.02) < 0.1 - 0.004);
    }

    #[test]
    fn subtraction_removes_inside_of_cut() {
        let s = Sdf::prim(Primitive::Sphere { radius_m: 0.05 })
            .minus(Sdf::prim(Primitive::Sphere { radius_m: 0.03 }), 0.0);
        assert!(s.distance(&Point3::origin()) > 0.0, "centre is carved out");
        assert!(
            s.distance(&Point3::new(0.04, 0.0, 0.0)) < 0.0,
            "shell is solid"
        );
    }

    #[test]
    fn nearest_part_picks_closer_primitive() {
        let s = Sdf::Union(vec![
            Sdf::placed(
                Primitive::Sphere { radius_m: 0.01 },
                Iso3::translation(-0.05, 0.0, 0.0),
            )
            .part(0),
            Sdf::placed(
                Primitive::Sphere { radius_m: 0.01 },
                Iso3::translation(0.05, 0.0, 0.0),
            )
            .part(1),
        ]);
        assert_eq!(s.nearest_part(&Point3::new(0.06, 0.0, 0.0)), Some(1));
        assert_eq!(s.nearest_part(&Point3::new(-0.06, 0.0, 0.0)), Some(0));
    }

    #[test]
    fn bounds_contain_placed_primitive() {
        let s = Sdf::placed(
            Primitive::Sphere { radius_m: 0.02 },
            Iso3::translation(0.1, 0.0, 0.0),
        );
        let (lo, hi) = s.bounds();
        assert!(lo.x <= 0.08 + 1e-12 && hi.x >= 0.12 - 1e-12);
    }
}
