//! Non-functional categories: any stable grasp is acceptable (pick and place).

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, ShapeCtx};
use crate::part::PartRole::{Neutral, Use};
use crate::pool::max_diagonal_of_sdf;
use crate::sdf::{Primitive, Sdf};
use odg_core::math::{Iso3, Real, Vec3};
use std::f64::consts::PI;

const YELLOW: [u8; 3] = [235, 205, 60];
const BROWN: [u8; 3] = [110, 75, 40];
const GREEN: [u8; 3] = [70, 150, 60];
const ORANGE: [u8; 3] = [240, 140, 30];
const RED: [u8; 3] = [200, 40, 35];
const WHITE: [u8; 3] = [240, 238, 230];
const BLUE: [u8; 3] = [60, 100, 200];
const GREY: [u8; 3] = [140, 140, 145];
const BLACK: [u8; 3] = [35, 35, 40];
const PINK: [u8; 3] = [230, 140, 170];
const TAN: [u8; 3] = [210, 160, 100];

fn spec(
    name: &'static str,
    exposure: Exposure,
    parts: &'static [crate::part::PartDef],
    canonical_frame: &'static str,
    designed_size_classes: u8,
    min_feature_m: Real,
    build: fn(&mut ShapeCtx<'_>) -> Sdf,
) -> CategorySpec {
    CategorySpec {
        name,
        functionality: Functionality::NonFunctional,
        exposure,
        parts,
        canonical_frame,
        designed_size_classes,
        min_feature_m,
        build,
    }
}

pub(super) fn categories() -> Vec<CategorySpec> {
    use Exposure::{Seen, Unseen};
    vec![
        spec(
            "banana",
            Seen,
            &[
                part!(
                    "body",
                    Neutral,
                    &["peel the banana", "pick up the banana"],
                    YELLOW
                ),
                part!("stem", Neutral, &["snap off the stem"], BROWN),
            ],
            "lying on its side, long axis along x, curving up towards +z, stem towards +x",
            1,
            0.01,
            banana,
        ),
        spec(
            "ball",
            Seen,
            &[part!(
                "surface",
                Neutral,
                &["throw the ball", "pick up the ball"],
                ORANGE
            )],
            "centred sphere, any axis",
            3,
            0.03,
            ball,
        ),
        spec(
            "box",
            Seen,
            &[
                part!("body", Neutral, &["pick up the box", "carry the box"], TAN),
                part!("lid", Neutral, &["open the lid"], BROWN),
            ],
            "z up, lid on top, longest side along x",
            3,
            0.01,
            box_,
        ),
        spec(
            "egg",
            Seen,
            &[part!(
                "shell",
                Neutral,
                &["pick up the egg gently", "crack the egg"],
                WHITE
            )],
            "z up along the egg's axis, narrow end on top",
            1,
            0.03,
            egg,
        ),
        spec(
            "lemon",
            Seen,
            &[part!(
                "peel",
                Neutral,
                &["squeeze the lemon", "pick up the lemon"],
                YELLOW
            )],
            "long axis (tip to tip) along x",
            1,
            0.03,
            lemon,
        ),
        spec(
            "orange",
            Seen,
            &[
                part!(
                    "peel",
                    Neutral,
                    &["peel the orange", "pick up the orange"],
                    ORANGE
                ),
                part!("stem", Neutral, &["pick up the orange"], GREEN),
            ],
            "z up, stem on top",
            1,
            0.006,
            orange,
        ),
        spec(
            "pear",
            Seen,
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the pear", "eat the pear"],
                    GREEN
                ),
                part!("stem", Neutral, &["hold the pear by its stem"], BROWN),
            ],
            "z up, stem on top",
            1,
            0.005,
            pear,
        ),
        spec(
            "carrot",
            Seen,
            &[
                part!(
                    "root",
                    Neutral,
                    &["peel the carrot", "pick up the carrot"],
                    ORANGE
                ),
                part!("top", Neutral, &["pull the carrot by its top"], GREEN),
            ],
            "long axis along x, leafy top towards -x, tip towards +x",
            1,
            0.006,
            carrot,
        ),
        spec(
            "donut",
            Seen,
            &[
                part!("dough", Neutral, &["pick up the donut"], TAN),
                part!("icing", Neutral, &["eat the donut"], PINK),
            ],
            "z up, ring in the xy plane, icing on top",
            1,
            0.02,
            donut,
        ),
        spec(
            "book",
            Seen,
            &[
                part!(
                    "cover",
                    Neutral,
                    &["open the book", "pick up the book"],
                    BLUE
                ),
                part!("spine", Neutral, &["pull the book from a shelf"], BLACK),
            ],
            "lying flat (thickness along z), spine along y at -x",
            2,
            0.006,
            book,
        ),
        spec(
            "soap",
            Seen,
            &[part!(
                "bar",
                Neutral,
                &["wash hands", "pick up the soap"],
                PINK
            )],
            "lying flat, long axis along x",
            1,
            0.012,
            soap,
        ),
        spec(
            "tissue_box",
            Seen,
            &[
                part!("box", Neutral, &["pick up the tissue box"], BLUE),
                part!("tissue", Neutral, &["pull out a tissue"], WHITE),
            ],
            "z up, tissue opening on top",
            2,
            0.01,
            tissue_box,
        ),
        spec(
            "toy_car",
            Seen,
            &[
                part!(
                    "body",
                    Neutral,
                    &["push the toy car", "pick up the toy car"],
                    RED
                ),
                part!("cabin", Neutral, &["pick up the toy car"], BLUE),
                part!("wheels", Neutral, &["roll the toy car"], BLACK),
            ],
            "z up, front towards +x, wheels below",
            2,
            0.006,
            toy_car,
        ),
        spec(
            "tomato",
            Seen,
            &[
                part!(
                    "skin",
                    Neutral,
                    &["pick up the tomato", "slice the tomato"],
                    RED
                ),
                part!("stem", Neutral, &["pick up the tomato"], GREEN),
            ],
            "z up, stem on top",
            1,
            0.006,
            tomato,
        ),
        spec(
            "corn",
            Seen,
            &[
                part!(
                    "kernels",
                    Neutral,
                    &["eat the corn", "pick up the corn"],
                    YELLOW
                ),
                part!("stalk", Neutral, &["hold the corn by the stalk"], GREEN),
            ],
            "long axis along x, stalk towards -x",
            1,
            0.007,
            corn,
        ),
        spec(
            "chili",
            Unseen,
            &[
                part!(
                    "body",
                    Neutral,
                    &["chop the chili", "pick up the chili"],
                    RED
                ),
                part!("stem", Neutral, &["hold the chili by its stem"], GREEN),
            ],
            "lying on its side, long axis along x, stem towards -x, curving up towards +z",
            2,
            0.005,
            chili,
        ),
        spec(
            "umbrella",
            Unseen,
            &[
                part!("canopy", Neutral, &["open the umbrella"], BLUE),
                part!(
                    "handle",
                    Use,
                    &["carry the umbrella", "hold the umbrella"],
                    BLACK
                ),
                part!("tip", Neutral, &["point the umbrella"], GREY),
            ],
            "folded, z up along the shaft, tip on top, handle at the bottom (a hook handle curves towards +x)",
            1,
            0.008,
            umbrella,
        ),
        spec(
            "frisbee",
            Unseen,
            &[
                part!(
                    "disc",
                    Neutral,
                    &["throw the frisbee", "catch the frisbee"],
                    ORANGE
                ),
                part!("rim", Neutral, &["grip the frisbee rim"], ORANGE),
            ],
            "z up, dome on top; rotationally symmetric about z",
            1,
            0.005,
            frisbee,
        ),
        spec(
            "chicken_leg",
            Unseen,
            &[
                part!("meat", Neutral, &["eat the chicken leg"], TAN),
                part!("bone", Use, &["hold the chicken leg by the bone"], WHITE),
            ],
            "long axis along x, bone towards -x, meat towards +x",
            1,
            0.008,
            chicken_leg,
        ),
        spec(
            "toy_animal",
            Unseen,
            &[
                part!("body", Neutral, &["pick up the toy animal"], BROWN),
                part!("head", Neutral, &["pat the toy's head"], BROWN),
                part!("legs", Neutral, &["stand the toy up"], BROWN),
                part!("tail", Neutral, &["pick up the toy by its tail"], BLACK),
            ],
            "standing, z up, head towards +x",
            2,
            0.006,
            toy_animal,
        ),
    ]
}

/// Builds `shape(s)` at the scale `s` that makes its maximum diagonal `diameter_m`. The generators
/// draw their proportions first and size them afterwards, so the instances' diagonals (and with
/// them the size classes) follow `size_u` evenly whatever the proportions. `shape(1.0)` should be
/// near the wanted size already: every length in it scales with `s`.
fn sized(diameter_m: Real, shape: impl Fn(Real) -> Sdf) -> Sdf {
    let natural = max_diagonal_of_sdf(&shape(1.0));
    shape(diameter_m / natural)
}

/// One of `n` choices, uniformly.
fn pick(c: &mut ShapeCtx<'_>, n: usize) -> usize {
    (c.vary(0.0, n as Real) as usize).min(n - 1)
}

/// A side profile: `polygon` in the xz plane (`[x, z]`), extruded symmetrically along y to
/// `width` about `y`.
fn side_profile(polygon: Vec<[Real; 2]>, width: Real, rounding: Real, y: Real) -> Sdf {
    slab(polygon, width, rounding, p(0.0, y, 0.0), rot_x(PI / 2.0))
}

/// A superellipse outline `|x/a|^n + |y/b|^n = 1` in the xy plane (n = 2: ellipse; large n: a
/// rounded rectangle).
fn superellipse(a: Real, b: Real, n: Real, points: usize) -> Vec<[Real; 2]> {
    (0..points)
        .map(|i| 2.0 * PI * i as Real / points as Real)
        .map(|t| {
            let (c, s) = (t.cos(), t.sin());
            [
                a * c.signum() * c.abs().powf(2.0 / n),
                b * s.signum() * s.abs().powf(2.0 / n),
            ]
        })
        .collect()
}

/// Banana: a tapering capsule chain along a bent centre line (from barely curved to strongly
/// curved, the bend spread evenly or bunched at one end), slender or plump, fattest nearer the
/// blossom end or the stem, with a stem of varying length that may droop.
fn banana(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.168, 0.188);
    let bend = c.vary(0.3, 1.9);
    let skew = c.vary(-0.6, 0.6);
    let girth = c.vary(0.07, 0.12);
    let peak = c.vary(0.35, 0.6);
    let tip = c.vary(0.3, 0.5);
    let neck = c.vary(0.3, 0.45);
    let bow = c.vary(-0.05, 0.05);
    let stem_l = c.vary(0.09, 0.17);
    let stem_r = c.vary(0.022, 0.03);
    let droop = c.vary(-0.35, 0.15);
    sized(diameter, |s| {
        let l = 0.2 * s;
        let n = 12;
        let ds = l / n as Real;
        // Heading angle of the centre line (in the xz plane) integrated along its length: the
        // curvature is 1 + skew (2t - 1) times the mean, the ends both point up.
        let mut pts = vec![p(0.0, 0.0, 0.0)];
        for i in 0..n {
            let t = (i as Real + 0.5) / n as Real;
            let th = -0.5 * bend + bend * (t + skew * (t * t - t));
            let last = pts[i];
            pts.push(last + Vec3::new(th.cos(), 0.0, th.sin()) * ds);
        }
        for (i, q) in pts.iter_mut().enumerate() {
            q.y = bow * l * (PI * i as Real / n as Real).sin();
        }
        let rmax = girth * l;
        let radii: Vec<Real> = (0..=n)
            .map(|i| i as Real / n as Real)
            .map(|t| {
                let f = if t < peak {
                    tip + (1.0 - tip) * (0.5 * PI * t / peak).sin().powf(0.7)
                } else {
                    neck + (1.0 - neck)
                        * (0.5 * PI * (t - peak) / (1.0 - peak))
                            .cos()
                            .max(0.0)
                            .powf(0.8)
                };
                rmax * f
            })
            .collect();
        let body = capsule_chain(&pts, &radii, 0.003 * s);
        let end = pts[n];
        let th = 0.5 * bend + droop;
        let dir = Vec3::new(th.cos(), 0.0, th.sin());
        let stem = capsule(
            end - dir * (0.2 * stem_l * l),
            end + dir * (stem_l * l),
            stem_r * l,
        );
        Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.004 * s)
    })
}

/// Ball: a sphere from a squash ball to a small football, plain or with seams (one ring, two
/// crossing rings as on a basketball, or a tennis ball's curve).
fn ball(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.045, 0.15);
    let seams = pick(c, 4);
    let r = 0.5 * d;
    let surface = sphere(p(0.0, 0.0, 0.0), r);
    let g = (0.012 * d).max(0.0016);
    let o = p(0.0, 0.0, 0.0);
    let cut = match seams {
        0 => return surface.part(0),
        1 => torus(o, Vec3::z(), r, g),
        2 => Sdf::Union(vec![torus(o, Vec3::z(), r, g), torus(o, Vec3::x(), r, g)]),
        _ => {
            // The tennis-ball curve on the unit sphere (a + b = 1).
            let (a, b) = (0.72, 0.28);
            let k = 2.0 * (a * b as Real).sqrt();
            let pts: Vec<_> = (0..=24)
                .map(|i| 2.0 * PI * i as Real / 24.0)
                .map(|t| {
                    p(
                        r * (a * t.cos() + b * (3.0 * t).cos()),
                        r * (a * t.sin() - b * (3.0 * t).sin()),
                        r * k * (2.0 * t).sin(),
                    )
                })
                .collect();
            Sdf::Union(pts.windows(2).map(|w| capsule(w[0], w[1], g)).collect())
        }
    };
    surface.minus(cut, 0.5 * g).part(0)
}

/// Box: proportions from a flat gift box to a near cube or a long shoe box, with a shallow
/// telescoping lid, a deep one (shoe box) or a flush one, and sharp or rounded corners.
fn box_(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.09, 0.27);
    let ry = c.vary(0.4, 1.0);
    let rz = c.vary(0.15, 0.85);
    let lid_style = pick(c, 3);
    let lid_frac = match lid_style {
        0 => c.vary(0.08, 0.15),
        1 => c.vary(0.3, 0.5),
        _ => c.vary(0.15, 0.3),
    };
    let rounding = c.vary(0.0015, 0.012);
    let lx0 = diameter / (1.0 + ry * ry + rz * rz).sqrt();
    sized(diameter, |s| {
        let lx = lx0 * s;
        let ly = ry * lx;
        let lz = (rz * lx).max(0.025 * s);
        let lid_h = (lid_frac * lz).max(0.007 * s);
        let ov = if lid_style == 2 { 0.0 } else { 0.0025 * s };
        let round = rounding * s;
        let zb = lz - lid_h + 0.002 * s;
        let body = rbox(
            p(0.0, 0.0, 0.5 * zb),
            Vec3::new(0.5 * lx, 0.5 * ly, 0.5 * zb),
            round,
            rot_z(0.0),
        );
        let lid = rbox(
            p(0.0, 0.0, lz - 0.5 * lid_h),
            Vec3::new(0.5 * lx + ov, 0.5 * ly + ov, 0.5 * lid_h),
            round.min(0.45 * lid_h),
            rot_z(0.0),
        );
        Sdf::Union(vec![body.part(0), lid.part(1)])
    })
}

/// Egg: a solid of revolution, long or round, more or less pointed at the narrow end.
fn egg(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.052, 0.068);
    let r = h * c.vary(0.34, 0.42);
    let a = c.vary(0.04, 0.2);
    let e = c.vary(0.45, 0.6);
    revolve(0.0, 0.0, 0.0, h, |z| {
        let t = 2.0 * z / h - 1.0;
        r * (1.0 - t * t).max(0.0).powf(e) * (1.0 - a * t)
    })
    .part(0)
}

/// Lemon: a prolate solid of revolution, round or elongated, fatter towards one end or not, with
/// a nipple of varying size at the blossom end (+x) and a small stem knob at the other.
fn lemon(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.068, 0.09);
    let round = c.vary(0.3, 0.42);
    let e = c.vary(0.45, 0.8);
    let skew = c.vary(-0.25, 0.25);
    let nip_r = c.vary(0.14, 0.26);
    let nip_l = c.vary(0.03, 0.09);
    let knob = c.vary(0.1, 0.16);
    sized(diameter, |s| {
        let l = 0.08 * s;
        let r = round * l;
        let body = revolve_along(p(-0.5 * l, 0.0, 0.0), Vec3::x(), l, |t| {
            let u = (t / l).clamp(0.0, 1.0);
            let u = u + skew * u * (1.0 - u);
            r * (PI * u).sin().max(0.0).powf(e)
        });
        let nipple = capsule(
            p(0.5 * l - 0.1 * l, 0.0, 0.0),
            p(0.5 * l + nip_l * l, 0.0, 0.0),
            nip_r * r,
        );
        let stem = capsule(
            p(-0.5 * l + 0.08 * l, 0.0, 0.0),
            p(-0.5 * l - 0.01 * l, 0.0, 0.0),
            knob * r,
        );
        Sdf::smooth_union(vec![body, nipple, stem], 0.005 * s).part(0)
    })
}

/// Orange: a sphere squashed more or less, a little lopsided, with a dimple round the stem
/// button, the button short or with a stub of twig, and sometimes a navel at the bottom.
fn orange(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.066, 0.088);
    let squash = c.vary(0.8, 0.97);
    let tilt = c.vary(-0.12, 0.12);
    let dimple = c.vary(0.15, 0.3);
    let stem_h = c.vary(0.002, 0.012);
    let stem_r = c.vary(0.0035, 0.005);
    let stem_lean = c.vary(-0.5, 0.5);
    let navel = if c.coin() { c.vary(0.12, 0.22) } else { 0.0 };
    sized(diameter, |s| {
        let r = 0.04 * s;
        let hz = r * squash;
        let mut peel = ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(r, r, hz), rot_y(tilt));
        if navel > 0.0 {
            peel = Sdf::smooth_union(
                vec![peel, sphere(p(0.0, 0.0, -hz + 0.6 * navel * r), navel * r)],
                0.006 * s,
            );
        }
        let dr = dimple * r;
        let peel = peel.minus(sphere(p(0.0, 0.0, hz + 0.6 * dr), dr), 0.008 * s);
        let base = hz - 0.4 * dr - 0.003 * s;
        let stem = capsule(
            p(0.0, 0.0, base),
            p(stem_lean * stem_h, 0.0, hz - 0.4 * dr + stem_h + 0.003 * s),
            stem_r * s,
        );
        Sdf::smooth_union(vec![peel.part(0), stem.part(1)], 0.002 * s)
    })
}

/// Pear: a bulb and a neck blended, from a squat round Comice to a long-necked Bosc, the neck
/// leaning a little, with a straight or bent stem of varying length.
fn pear(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.095, 0.117);
    let bulb_h = c.vary(0.9, 1.1);
    let neck_r = c.vary(0.42, 0.66);
    let neck_up = c.vary(0.9, 1.6);
    let neck_h = c.vary(1.2, 1.8);
    let lean = c.vary(-0.18, 0.18);
    let stem_l = c.vary(0.012, 0.032);
    let stem_r = c.vary(0.0025, 0.0032);
    let stem_bend = c.vary(-0.6, 0.6);
    sized(diameter, |s| {
        let rb = 0.034 * s;
        let zb = rb * bulb_h;
        let rn = neck_r * rb;
        let zn = zb + neck_up * rb;
        let xn = lean * rb;
        let body = Sdf::smooth_union(
            vec![
                ellipsoid(p(0.0, 0.0, zb), Vec3::new(rb, rb, rb * bulb_h), rot_z(0.0)),
                ellipsoid(
                    p(xn, 0.0, zn),
                    Vec3::new(rn, rn, rn * neck_h),
                    rot_y(0.5 * lean),
                ),
            ],
            0.55 * rb,
        );
        let top = zn + rn * neck_h;
        let a = p(xn, 0.0, top - 0.005 * s);
        let mid = p(xn + 0.15 * lean * stem_l * s, 0.0, top + 0.5 * stem_l * s);
        let end = mid + Vec3::new(stem_bend.sin(), 0.0, stem_bend.cos()) * (0.5 * stem_l * s);
        let stem = Sdf::Union(vec![
            capsule(a, mid, stem_r * s),
            capsule(mid, end, stem_r * s * 0.9),
        ]);
        Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.003 * s)
    })
}

/// Carrot: a tapering root, stubby or slender, blunt-tipped or pointed, a little bent, with a
/// cut green stub or a few leaf stalks at the top (-x).
fn carrot(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.155, 0.178);
    let girth = c.vary(0.06, 0.14);
    let taper = c.vary(0.3, 1.3);
    let tip = c.vary(0.08, 0.25);
    let bend = c.vary(-0.18, 0.18);
    let sway = c.vary(-0.08, 0.08);
    let stub_r = c.vary(0.35, 0.55);
    let stub_l = c.vary(0.01, 0.025);
    let stalks: Vec<(Real, Real, Real)> = if c.coin() {
        let n = 3 + pick(c, 3);
        (0..n)
            .map(|_| (c.vary(0.03, 0.07), c.vary(-0.5, 0.5), c.vary(-0.5, 0.5)))
            .collect()
    } else {
        Vec::new()
    };
    sized(diameter, |s| {
        let l = 0.16 * s;
        let r = girth * l;
        let n = 10;
        let pts: Vec<_> = (0..=n)
            .map(|i| i as Real / n as Real)
            .map(|t| p(l * t, sway * l * (PI * t).sin(), bend * l * t * t))
            .collect();
        let radii: Vec<Real> = (0..=n)
            .map(|i| i as Real / n as Real)
            .map(|t| (r * (tip + (1.0 - tip) * (1.0 - t).powf(taper))).max(0.0028 * s))
            .collect();
        let root = capsule_chain(&pts, &radii, 0.003 * s);
        let sr = stub_r * r;
        let stub_end = p(-0.85 * r - stub_l * s, 0.0, 0.0);
        let mut top = vec![cylinder(p(0.3 * r, 0.0, 0.0), stub_end, sr, 0.3 * sr)];
        for (len, ay, az) in &stalks {
            let dir = Vec3::new(-1.0, *ay, *az).normalize();
            top.push(capsule(stub_end, stub_end + dir * (len * s), 0.003 * s));
        }
        Sdf::smooth_union(vec![root.part(0), Sdf::Union(top).part(1)], 0.004 * s)
    })
}

/// Donut: a ring whose cross-section runs from round to flat-topped (an elliptic end on each
/// side of a flat band), a small or large hole, and icing of varying thickness reaching further
/// down the sides or staying on top.
fn donut(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.078, 0.098);
    let hole = c.vary(0.15, 0.4);
    let flat = c.vary(0.0, 0.5);
    let top_h = c.vary(0.45, 0.95);
    let bottom_h = c.vary(0.7, 1.0);
    let ice_from = c.vary(0.1, 0.6);
    let ice_t = c.vary(0.002, 0.0035);
    sized(diameter, |s| {
        let ro = 0.044 * s;
        let ri = hole * ro;
        let w = 0.5 * (ro - ri);
        let big_r = 0.5 * (ro + ri);
        let d = flat * w;
        let a = w - d;
        let ht = top_h * w;
        let hb = ht * bottom_h;
        // The ring grown by `e`: its (r, z) cross-section revolved about z (an elliptic end on
        // each side of a flat band of half width `d`).
        let ring = |e: Real| {
            let profile: Vec<[Real; 2]> = (0..48)
                .map(|i| 2.0 * PI * i as Real / 48.0)
                .map(|phi| {
                    let side = if phi.cos() >= 0.0 { d } else { -d };
                    let h = if phi.sin() >= 0.0 { ht } else { hb } + e;
                    [big_r + side + (a + e) * phi.cos(), h * phi.sin()]
                })
                .collect();
            Sdf::placed(Primitive::Revolved { profile }, Iso3::identity())
        };
        let dough = ring(0.0);
        let icing = clip(ring(ice_t * s), -Vec3::z(), -ice_from * ht);
        Sdf::smooth_union(vec![dough.part(0), icing.part(1)], 0.002 * s)
    })
}

/// Book: lying flat, from a thin pocket paperback to a thick hardcover; paperbacks are one block
/// with a flat spine, hardcovers have boards overhanging the page block and a rounded spine.
fn book(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.205, 0.25);
    let aspect = c.vary(1.05, 1.65);
    let thick = c.vary(0.05, 0.35);
    let hard = c.coin();
    let rounding = c.vary(0.001, 0.003);
    sized(diameter, |s| {
        let w = 0.14 * s;
        let h = aspect * w;
        let o = p(0.0, 0.0, 0.0);
        if hard {
            let t = (thick * w).max(0.018 * s);
            let bt = 0.0035 * s;
            let ov = 0.003 * s;
            let rs = 0.5 * t;
            let xs = -0.5 * w + rs;
            let board = |z: Real| {
                rbox(
                    p(0.5 * (xs + 0.5 * w), 0.0, z),
                    Vec3::new(0.5 * (0.5 * w - xs), 0.5 * h, 0.5 * bt),
                    0.0012 * s,
                    rot_z(0.0),
                )
            };
            let x1 = 0.5 * w - ov;
            let pages = rbox(
                p(0.5 * (xs + x1), 0.0, 0.0),
                Vec3::new(0.5 * (x1 - xs), 0.5 * h - ov, 0.5 * t - bt + 0.0005 * s),
                0.0005 * s,
                rot_z(0.0),
            );
            let cover = Sdf::Union(vec![
                board(0.5 * t - 0.5 * bt),
                board(-0.5 * t + 0.5 * bt),
                pages,
            ]);
            let spine = cylinder(p(xs, -0.5 * h, 0.0), p(xs, 0.5 * h, 0.0), rs, 0.0012 * s);
            Sdf::Union(vec![cover.part(0), spine.part(1)])
        } else {
            let t = (thick * w).max(0.009 * s);
            let cover = rbox(
                o,
                Vec3::new(0.5 * w, 0.5 * h, 0.5 * t),
                rounding * s,
                rot_z(0.0),
            );
            let spine = rbox(
                p(-0.5 * w + 0.0015 * s, 0.0, 0.0),
                Vec3::new(0.0025 * s, 0.5 * h, 0.5 * t),
                rounding * s,
                rot_z(0.0),
            );
            Sdf::Union(vec![cover.part(0), spine.part(1)])
        }
    })
}

/// Soap: a bar whose outline runs from an oval to a rounded rectangle, thick or worn thin,
/// with soft or crisp edges, flat or domed faces.
fn soap(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.092, 0.114);
    let aspect = c.vary(0.5, 0.75);
    let thick = c.vary(0.15, 0.38);
    let n = c.vary(2.0, 6.0);
    let edge = c.vary(0.2, 0.48);
    let dome = if c.coin() { c.vary(0.1, 0.25) } else { 0.0 };
    sized(diameter, |s| {
        let l = 0.095 * s;
        let (a, b, t) = (0.5 * l, 0.5 * aspect * l, thick * l);
        let o = p(0.0, 0.0, 0.0);
        let bar = slab(superellipse(a, b, n, 48), t, edge * t, o, rot_z(0.0));
        if dome > 0.0 {
            let faces = ellipsoid(o, Vec3::new(0.8 * a, 0.8 * b, (0.5 + dome) * t), rot_z(0.0));
            Sdf::smooth_union(vec![bar, faces], 0.25 * t).part(0)
        } else {
            bar.part(0)
        }
    })
}

/// Tissue box: the smaller ones cube-shaped (boutique) with a round-oval opening, the larger
/// long and flat (family size) with a slot; a tissue puffs up from the opening, tall or low,
/// leaning and folded differently each time.
fn tissue_box(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.205, 0.255);
    let cube = c.size_u < 0.5;
    let (rx, rz) = if cube {
        (c.vary(1.0, 1.1), c.vary(1.05, 1.3))
    } else {
        (c.vary(1.8, 2.2), c.vary(0.65, 0.9))
    };
    let (open_x, open_y) = if cube {
        (c.vary(0.28, 0.36), c.vary(0.2, 0.3))
    } else {
        (c.vary(0.26, 0.34), c.vary(0.12, 0.2))
    };
    let round = c.vary(0.002, 0.008);
    let puff_h = c.vary(0.03, 0.065);
    let puff_w = c.vary(0.6, 0.95);
    let lean = c.vary(-0.45, 0.45);
    let twist = c.vary(-0.35, 0.35);
    let fold = c.vary(-0.6, 0.6);
    let unit0 = 0.11 * diameter / 0.225;
    sized(diameter, |s| {
        let u = unit0 * s;
        let (lx, ly, lz) = (rx * u, u, rz * u);
        let body = rbox(
            p(0.0, 0.0, 0.5 * lz),
            Vec3::new(0.5 * lx, 0.5 * ly, 0.5 * lz),
            round * s,
            rot_z(0.0),
        );
        let (ax, ay) = (open_x * lx, open_y * ly);
        let depth = 0.012 * s;
        let opening = slab(
            superellipse(ax, ay, 2.5, 32),
            2.0 * depth,
            0.002 * s,
            p(0.0, 0.0, lz),
            rot_z(0.0),
        );
        let body = body.minus(opening, 0.002 * s);
        let floor = lz - depth;
        let ph = puff_h * s;
        let sheet = ellipsoid(
            p(0.0, 0.0, floor + 0.45 * ph),
            Vec3::new(puff_w * ax, 0.01 * s, 0.6 * ph),
            rot_z(twist) * rot_x(lean),
        );
        let second = ellipsoid(
            p(0.25 * ax * fold, 0.0, floor + 0.35 * ph),
            Vec3::new(0.5 * puff_w * ax, 0.007 * s, 0.45 * ph),
            rot_z(twist + fold) * rot_x(-0.6 * lean),
        );
        let tissue = Sdf::smooth_union(vec![sheet, second], 0.006 * s);
        Sdf::smooth_union(vec![body.part(0), tissue.part(1)], 0.004 * s)
    })
}

/// Toy car: a sedan, hatchback, van, sports car, SUV or pickup, each from a side profile
/// (lower body and cabin extruded across the width) with its own wheel size, ride height and
/// cabin placement, jittered.
fn toy_car(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.09, 0.135);
    let kind = pick(c, 6);
    // Per kind: wheel radius, ride height (body bottom / wheel radius), body height, nose height
    // (fraction of body height), cabin rear/front at the base, rear/front of the roof, cabin
    // height (all but the two ratios in car lengths).
    let (wr, ride, bh, nose, cab) = match kind {
        0 => (0.11, 0.75, 0.15, 0.7, [-0.3, 0.22, -0.2, 0.06, 0.13]),
        1 => (0.11, 0.75, 0.16, 0.7, [-0.46, 0.2, -0.43, 0.02, 0.14]),
        2 => (0.10, 0.7, 0.17, 0.8, [-0.48, 0.38, -0.47, 0.2, 0.2]),
        3 => (0.10, 0.6, 0.11, 0.45, [-0.2, 0.16, -0.1, 0.0, 0.08]),
        4 => (0.15, 1.0, 0.19, 0.85, [-0.46, 0.18, -0.45, 0.08, 0.15]),
        _ => (0.13, 0.9, 0.17, 0.8, [-0.12, 0.2, -0.11, 0.08, 0.15]),
    };
    let wr = wr * c.vary(0.9, 1.1);
    let bh = bh * c.vary(0.88, 1.12);
    let width = if kind == 3 {
        c.vary(0.46, 0.52)
    } else {
        c.vary(0.4, 0.48)
    };
    let cab_h = cab[4] * c.vary(0.85, 1.15);
    let jit: Vec<Real> = (0..4).map(|_| c.vary(-0.03, 0.03)).collect();
    let overhang_f = c.vary(0.14, 0.22);
    let overhang_r = c.vary(0.14, 0.22);
    let cab_w = c.vary(0.78, 0.9);
    let rear_h = c.vary(0.85, 1.0);
    sized(diameter, |s| {
        let l = 0.1 * s;
        let w = width * l;
        let wr = wr * l;
        let zb = ride * wr;
        let bh = bh * l;
        let zt = zb + bh;
        let body_profile = vec![
            [-0.5 * l, zb],
            [0.5 * l, zb],
            [0.5 * l, zb + nose * bh],
            [0.42 * l, zt],
            [-0.47 * l, zt],
            [-0.5 * l, zb + rear_h * bh],
        ];
        let mut body = side_profile(body_profile, w, 0.03 * l, 0.0);
        if kind == 5 {
            // The pickup's open bed behind the cabin.
            let x0 = -0.5 * l + 0.03 * l;
            let x1 = (cab[0] + jit[0]) * l - 0.01 * l;
            body = body.minus(
                rbox(
                    p(0.5 * (x0 + x1), 0.0, zt),
                    Vec3::new(0.5 * (x1 - x0), 0.5 * w - 0.045 * l, 0.55 * bh),
                    0.01 * l,
                    rot_z(0.0),
                ),
                0.0,
            );
        }
        let z0 = zt - 0.01 * l;
        let cab_profile = vec![
            [(cab[0] + jit[0]) * l, z0],
            [(cab[1] + jit[1]) * l, z0],
            [(cab[3] + jit[3]) * l, zt + cab_h * l],
            [(cab[2] + jit[2]) * l, zt + cab_h * l],
        ];
        let cabin = side_profile(cab_profile, cab_w * w, 0.025 * l, 0.0);
        let xf = (0.5 - overhang_f) * l;
        let xr = (-0.5 + overhang_r) * l;
        let mut wheels = Vec::new();
        for x in [xr, xf] {
            for y in [-1.0, 1.0] {
                wheels.push(cylinder(
                    p(x, y * (0.5 * w - 0.06 * l), wr),
                    p(x, y * (0.5 * w + 0.02 * l), wr),
                    wr,
                    0.02 * l,
                ));
            }
        }
        Sdf::smooth_union(
            vec![body.part(0), cabin.part(1), Sdf::Union(wheels).part(2)],
            0.002 * s,
        )
    })
}

/// Tomato: round, flat and lobed (beefsteak) or tall (plum), with a calyx of 5 or 6 sepals of
/// varying length and a short stem, straight or leaning.
fn tomato(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.06, 0.082);
    let kind = pick(c, 3);
    let squash = match kind {
        0 => c.vary(0.75, 0.95),
        1 => c.vary(0.58, 0.72),
        _ => c.vary(1.15, 1.4),
    };
    let lobes = 5 + pick(c, 3);
    let lobe_phase = c.vary(0.0, 2.0 * PI);
    let sepals = 5 + pick(c, 2);
    let sepal_l = c.vary(0.3, 0.5);
    let sepal_phase = c.vary(0.0, 2.0 * PI);
    let stem_h = c.vary(0.004, 0.012);
    let stem_lean = c.vary(-0.5, 0.5);
    sized(diameter, |s| {
        let r = 0.036 * s;
        let hz = r * squash;
        let o = p(0.0, 0.0, 0.0);
        // `rr`: the radius of an ellipsoid the top is sure to cover (for placing the sepals).
        let (skin, rr) = match kind {
            0 => (ellipsoid(o, Vec3::new(r, r, hz), rot_z(0.0)), r),
            1 => {
                let mut v = vec![ellipsoid(o, Vec3::new(0.8 * r, 0.8 * r, hz), rot_z(0.0))];
                for i in 0..lobes {
                    let a = lobe_phase + 2.0 * PI * i as Real / lobes as Real;
                    v.push(ellipsoid(
                        p(0.3 * r * a.cos(), 0.3 * r * a.sin(), 0.0),
                        Vec3::new(0.7 * r, 0.6 * r, 0.95 * hz),
                        rot_z(a),
                    ));
                }
                (Sdf::smooth_union(v, 0.2 * r), 0.8 * r)
            }
            _ => (
                revolve(0.0, 0.0, -hz, hz, |z| {
                    let t = z / hz;
                    r * (1.0 - t * t).max(0.0).sqrt() * (1.0 + 0.12 * t)
                }),
                0.9 * r,
            ),
        };
        let surface_z = |rho: Real| hz * (1.0 - (rho / rr).powi(2)).max(0.0).sqrt();
        let mut stem = vec![capsule(
            p(0.0, 0.0, hz - 0.004 * s),
            p(stem_lean * stem_h * s, 0.0, hz + stem_h * s),
            0.003 * s,
        )];
        let re = sepal_l * r;
        for i in 0..sepals {
            let a = sepal_phase + 2.0 * PI * i as Real / sepals as Real;
            stem.push(capsule(
                p(0.0, 0.0, hz),
                p(re * a.cos(), re * a.sin(), surface_z(re) - 0.001 * s),
                0.0028 * s,
            ));
        }
        Sdf::smooth_union(vec![skin.part(0), Sdf::Union(stem).part(1)], 0.002 * s)
    })
}

/// Corn: an ear tapering more or less, blunt or pointed at the tip, on a stalk of varying
/// length, sometimes with the husk leaves pulled back along the stalk.
fn corn(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.17, 0.192);
    let girth = c.vary(0.1, 0.17);
    let taper = c.vary(0.1, 0.5);
    let cap = c.vary(0.06, 0.16);
    let stalk_l = c.vary(0.1, 0.22);
    let stalk_r = c.vary(0.35, 0.55);
    let husk: Vec<(Real, Real)> = if c.coin() {
        let n = 2 + pick(c, 3);
        let phase = c.vary(0.0, 2.0 * PI);
        (0..n)
            .map(|i| {
                (
                    phase + 2.0 * PI * i as Real / n as Real + c.vary(-0.3, 0.3),
                    c.vary(0.35, 0.65),
                )
            })
            .collect()
    } else {
        Vec::new()
    };
    sized(diameter, |s| {
        let l = 0.18 * s;
        let cob_l = l * (1.0 - stalk_l);
        let r = girth * cob_l;
        let x0 = -0.5 * l + stalk_l * l;
        let u0 = 1.0 - cap;
        let kernels = revolve_along(p(x0, 0.0, 0.0), Vec3::x(), cob_l, |t| {
            let u = t / cob_l;
            let end = if u > u0 {
                (1.0 - ((u - u0) / cap).powi(2)).max(0.0).sqrt().max(0.15)
            } else {
                1.0
            };
            r * (1.0 - taper * u * u) * smoothstep(-0.1, 0.08, u).max(0.6) * end
        });
        let sr = stalk_r * r;
        let mut stalk = vec![cylinder(
            p(-0.5 * l, 0.0, 0.0),
            p(x0 + 0.01 * s, 0.0, 0.0),
            sr,
            0.003 * s,
        )];
        for (a, len) in &husk {
            let hl = len * l;
            let rot = rot_x(*a) * rot_y(0.22);
            let centre = rot_x(*a) * Vec3::new(x0 - 0.45 * hl, 0.0, 0.9 * sr);
            stalk.push(ellipsoid(
                centre.into(),
                Vec3::new(0.5 * hl, 0.5 * r, 0.0035 * s),
                rot,
            ));
        }
        Sdf::smooth_union(
            vec![kernels.part(0), Sdf::smooth_union(stalk, 0.004 * s).part(1)],
            0.004 * s,
        )
    })
}

/// Chili: from a long thin cayenne (curved, the tip curling) to a short fat jalapeño (nearly
/// straight, blunt), on a calyx with a stem bent up or down.
fn chili(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.085, 0.13);
    let girth = c.vary(0.05, 0.2);
    let slender = 1.0 - (girth - 0.05) / 0.15;
    let bend = c.vary(0.0, 0.5) * (0.3 + 0.7 * slender);
    let curl = c.vary(0.0, 0.8) * slender;
    let taper = c.vary(0.45, 1.2);
    let tip = c.vary(0.12, 0.3);
    let sway = c.vary(-0.08, 0.08);
    let stem_l = c.vary(0.12, 0.28);
    let stem_up = c.vary(-0.4, 0.7);
    sized(diameter, |s| {
        let l = 0.11 * s;
        let r = girth * l;
        let n = 10;
        let pts: Vec<_> = (0..=n)
            .map(|i| i as Real / n as Real)
            .map(|t| {
                let z = 0.5 * bend * l * t * t + curl * l * (t - 0.6).max(0.0).powi(2);
                p(-0.5 * l + l * t, sway * l * (PI * t).sin(), z)
            })
            .collect();
        let radii: Vec<Real> = (0..=n)
            .map(|i| i as Real / n as Real)
            .map(|t| {
                let shoulder = 0.8 + 0.2 * smoothstep(0.0, 0.15, t);
                (r * shoulder * (tip + (1.0 - tip) * (1.0 - t).powf(taper))).max(0.0025 * s)
            })
            .collect();
        let body = capsule_chain(&pts, &radii, 0.002 * s);
        let cap_r = (0.7 * r).max(0.0045 * s);
        let cap_c = p(-0.5 * l - 0.5 * cap_r, 0.0, 0.0);
        let sl = stem_l * l;
        let mid = cap_c + Vec3::new(-0.5 * sl, 0.0, 0.1 * stem_up * sl);
        let end = mid + Vec3::new(-0.5 * sl, 0.0, 0.5 * stem_up * sl);
        let stem = Sdf::smooth_union(
            vec![
                sphere(cap_c, cap_r),
                capsule(cap_c, mid, 0.003 * s),
                capsule(mid, end, 0.0028 * s),
            ],
            0.004 * s,
        );
        Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.003 * s)
    })
}

/// Umbrella, folded: a J hook, a straight grip or a straight grip with a knob; a fabric bundle
/// slim or fat, fattest low or high, sometimes held by a strap with a snap tab; a short or long
/// ferrule on top and more or less bare shaft between bundle and handle.
fn umbrella(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.255, 0.278);
    let handle_kind = if c.coin() { 0 } else { 1 + pick(c, 2) };
    let strap = c.coin();
    let canopy_frac = c.vary(0.5, 0.64);
    let cr = c.vary(0.02, 0.03);
    let bulge = c.vary(0.2, 0.5);
    let top_r = c.vary(0.15, 0.35);
    let tip_l = c.vary(0.012, 0.03);
    let tip_r = c.vary(0.0035, 0.005);
    let shaft_l = c.vary(0.008, 0.035);
    let hook_r = c.vary(0.024, 0.032);
    let hook_minor = c.vary(0.008, 0.0105);
    let grip_l = c.vary(0.075, 0.1);
    let grip_r = c.vary(0.011, 0.016);
    let flare = c.vary(0.0, 0.3);
    sized(diameter, |s| {
        let big_l = 0.265 * s;
        let z_top = big_l;
        let rs = 0.005 * s;
        let zc1 = z_top - tip_l * s;
        let zc0 = zc1 - canopy_frac * big_l;
        let cr = cr * s;
        let canopy_r = move |z: Real| {
            let u = ((z - zc0) / (zc1 - zc0)).clamp(0.0, 1.0);
            let f = if u < bulge {
                1.0
            } else {
                top_r + (1.0 - top_r) * (1.0 - (u - bulge) / (1.0 - bulge)).powf(0.9)
            };
            rs + (cr - rs) * smoothstep(0.0, 0.1, u) * f
        };
        let mut canopy = vec![revolve(0.0, 0.0, zc0, zc1, canopy_r)];
        if strap {
            let zs = zc0 + 0.5 * bulge * (zc1 - zc0) + 0.05 * (zc1 - zc0);
            let band = canopy_r(zs);
            canopy.push(torus(p(0.0, 0.0, zs), Vec3::z(), band, 0.0035 * s));
            canopy.push(rbox(
                p(band + 0.002 * s, 0.0, zs),
                Vec3::new(0.003 * s, 0.007 * s, 0.009 * s),
                0.0025 * s,
                rot_z(0.0),
            ));
        }
        let canopy = Sdf::smooth_union(canopy, 0.002 * s);
        let tip = cylinder(
            p(0.0, 0.0, zc1 - 0.006 * s),
            p(0.0, 0.0, z_top),
            tip_r * s,
            0.0015 * s,
        );
        let zs0 = zc0 - shaft_l * s;
        let mut handle = vec![cylinder(
            p(0.0, 0.0, zs0 - 0.005 * s),
            p(0.0, 0.0, zc0 + 0.01 * s),
            rs,
            0.0,
        )];
        match handle_kind {
            0 => {
                let (hr, hm) = (hook_r * s, hook_minor * s);
                let zh = zs0 - 0.03 * s;
                handle.push(cylinder(
                    p(0.0, 0.0, zh),
                    p(0.0, 0.0, zs0 + 0.002 * s),
                    hm,
                    0.0,
                ));
                handle.push(clip(
                    torus(p(hr, 0.0, zh), Vec3::y(), hr, hm),
                    Vec3::z(),
                    zh,
                ));
                handle.push(sphere(p(2.0 * hr, 0.0, zh), hm));
            }
            _ => {
                let (gl, gr) = (grip_l * s, grip_r * s);
                handle.push(revolve(0.0, 0.0, zs0 - gl, zs0 + 0.002 * s, move |z| {
                    let u = (z - (zs0 - gl)) / gl;
                    let end = (1.0 - ((0.08 - u).max(0.0) / 0.08).powi(2)).max(0.0).sqrt();
                    gr * (1.0 + flare * (1.0 - smoothstep(0.0, 0.5, u)))
                        * end.max(0.3)
                        * (1.0 - 0.3 * smoothstep(0.9, 1.0, u))
                }));
                if handle_kind == 2 {
                    handle.push(sphere(p(0.0, 0.0, zs0 - gl), 1.2 * gr));
                }
            }
        }
        let handle = Sdf::smooth_union(handle, 0.003 * s);
        Sdf::smooth_union(vec![canopy.part(0), handle.part(1), tip.part(2)], 0.003 * s)
    })
}

/// Frisbee: a shell of revolution, its top from nearly flat to high-domed (with a flat
/// plateau or not), the rim shallow or deep, its lip turned in or not, sometimes with flight
/// rings on top.
fn frisbee(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.205, 0.228);
    let dome = c.vary(0.006, 0.03);
    let plateau = c.vary(0.0, 0.55);
    let rim_depth = c.vary(0.012, 0.036);
    let lip = c.vary(0.0, 0.008);
    let shoulder = c.vary(0.3, 0.55);
    let t = c.vary(0.005, 0.0065);
    let rings = pick(c, 3);
    let ring_at = c.vary(0.55, 0.72);
    sized(diameter, |s| {
        let r = 0.108 * s;
        let edge = 0.86 * r;
        let top_z = |rho: Real| {
            let u = ((rho - plateau * edge) / ((1.0 - plateau) * edge)).max(0.0);
            dome * s * (1.0 - u * u)
        };
        let top: Vec<[Real; 2]> = (0..=12)
            .map(|i| edge * i as Real / 12.0)
            .map(|rho| [rho, top_z(rho)])
            .collect();
        let drop = shoulder * rim_depth * s;
        let mut rim: Vec<[Real; 2]> = (0..=4)
            .map(|k| 0.5 * PI * k as Real / 4.0)
            .map(|a| [edge + (r - edge) * a.sin(), -drop * (1.0 - a.cos())])
            .collect();
        rim.push([r - lip * s, -rim_depth * s]);
        let mut disc = vec![shell(0.0, 0.0, top, t * s)];
        for k in 0..rings {
            let rho = (ring_at + 0.08 * k as Real) * edge;
            disc.push(torus(p(0.0, 0.0, top_z(rho)), Vec3::z(), rho, 0.0025 * s));
        }
        let disc = Sdf::smooth_union(disc, 0.002 * s);
        let rim = shell(0.0, 0.0, rim, t * s);
        Sdf::smooth_union(vec![disc.part(0), rim.part(1)], 0.002 * s)
    })
}

/// Chicken leg (drumstick): a meat bulb fat or slim, fattest nearer the bone or the end,
/// lopsided, sometimes crumbed (fried), on a bone of varying thickness and angle with a double
/// knob.
fn chicken_leg(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.125, 0.148);
    let meat_frac = c.vary(0.5, 0.75);
    let girth = c.vary(0.14, 0.23);
    let peak = c.vary(0.45, 0.72);
    let neck = c.vary(0.3, 0.42);
    let end_round = c.vary(0.4, 0.9);
    let lump = c.vary(0.0, 0.3);
    let lump_dir = c.vary(0.0, 2.0 * PI);
    let bone_r = c.vary(0.005, 0.0065);
    let knob = c.vary(1.2, 1.6);
    let tilt = c.vary(-0.15, 0.15);
    let crumbs: Vec<(Real, Real, Real)> = if c.coin() {
        (0..9)
            .map(|_| (c.vary(0.2, 0.9), c.vary(0.0, 2.0 * PI), c.vary(0.22, 0.32)))
            .collect()
    } else {
        Vec::new()
    };
    sized(diameter, |s| {
        let l = 0.137 * s;
        let meat_l = meat_frac * l;
        let mr = girth * l;
        let x0 = 0.5 * l - meat_l;
        let f = move |u: Real| {
            if u < peak {
                neck + (1.0 - neck) * (0.5 * PI * u / peak).sin().max(0.0).powf(0.8)
            } else {
                (0.5 * PI * (u - peak) / (1.0 - peak))
                    .cos()
                    .max(0.0)
                    .powf(end_round)
            }
        };
        let mut meat = vec![revolve_along(
            p(x0, 0.0, 0.0),
            Vec3::x(),
            meat_l,
            move |t| mr * f(t / meat_l),
        )];
        if lump > 0.02 {
            meat.push(ellipsoid(
                p(
                    x0 + peak * meat_l,
                    lump * mr * lump_dir.cos(),
                    lump * mr * lump_dir.sin(),
                ),
                Vec3::new(0.4 * meat_l, 0.7 * mr, 0.7 * mr),
                rot_z(0.0),
            ));
        }
        for (u, a, size) in &crumbs {
            let rho = 0.9 * mr * f(*u);
            meat.push(sphere(
                p(x0 + u * meat_l, rho * a.cos(), rho * a.sin()),
                (size * mr).max(0.004 * s),
            ));
        }
        let meat = Sdf::smooth_union(meat, 0.25 * mr);
        let br = bone_r * s;
        let dir = Vec3::new(tilt.cos(), tilt.sin(), 0.0);
        let inner = p(x0 + 0.3 * meat_l, 0.0, 0.0);
        let end = inner - dir * (0.3 * meat_l + x0 + 0.5 * l - knob * br);
        let side = Vec3::new(-tilt.sin(), tilt.cos(), 0.0) * (0.8 * br);
        let bone = Sdf::smooth_union(
            vec![
                cylinder(end, inner, br, 0.0),
                sphere(end + side, knob * br),
                sphere(end - side, knob * br),
            ],
            0.004 * s,
        );
        Sdf::smooth_union(vec![meat.part(0), bone.part(1)], 0.006 * s)
    })
}

/// The proportions of one toy animal, in body lengths: body half extents, leg length and
/// radius, neck length, angle from vertical and radius, head radius, snout length, radius and
/// droop, ear style and size, tail length, radius and angle above the horizontal, and whether it
/// has a trunk.
struct Animal {
    body: [Real; 3],
    leg: [Real; 2],
    neck: [Real; 3],
    head: Real,
    snout: [Real; 3],
    ears: (u8, Real),
    tail: [Real; 3],
    trunk: bool,
}

/// Toy animal: a dog, cat, horse, giraffe, elephant or pig, each with its own proportions of
/// body, legs, neck, head, snout, ears and tail, jittered, the tail wagging.
fn toy_animal(c: &mut ShapeCtx<'_>) -> Sdf {
    let diameter = c.size(0.09, 0.135);
    let a = match pick(c, 6) {
        0 => Animal {
            body: [0.5, 0.2, 0.2],
            leg: [0.32, 0.07],
            neck: [0.15, 0.8, 0.1],
            head: 0.15,
            snout: [0.14, 0.07, 0.3],
            ears: (2, 0.08),
            tail: [0.28, 0.04, 0.7],
            trunk: false,
        },
        1 => Animal {
            body: [0.45, 0.17, 0.17],
            leg: [0.3, 0.055],
            neck: [0.08, 0.6, 0.09],
            head: 0.14,
            snout: [0.05, 0.06, 0.2],
            ears: (1, 0.07),
            tail: [0.42, 0.035, 1.2],
            trunk: false,
        },
        2 => Animal {
            body: [0.5, 0.17, 0.21],
            leg: [0.55, 0.06],
            neck: [0.38, 0.6, 0.09],
            head: 0.1,
            snout: [0.22, 0.07, 0.8],
            ears: (1, 0.06),
            tail: [0.32, 0.05, -1.0],
            trunk: false,
        },
        3 => Animal {
            body: [0.4, 0.15, 0.19],
            leg: [0.7, 0.05],
            neck: [0.85, 0.35, 0.07],
            head: 0.08,
            snout: [0.12, 0.055, 0.5],
            ears: (1, 0.05),
            tail: [0.28, 0.035, -1.1],
            trunk: false,
        },
        4 => Animal {
            body: [0.55, 0.32, 0.32],
            leg: [0.32, 0.12],
            neck: [0.04, 1.0, 0.2],
            head: 0.24,
            snout: [0.08, 0.1, 0.5],
            ears: (3, 0.22),
            tail: [0.22, 0.035, -1.1],
            trunk: true,
        },
        _ => Animal {
            body: [0.5, 0.3, 0.28],
            leg: [0.16, 0.08],
            neck: [0.03, 1.2, 0.2],
            head: 0.2,
            snout: [0.1, 0.09, 0.1],
            ears: (1, 0.08),
            tail: [0.12, 0.035, 0.6],
            trunk: false,
        },
    };
    let mut j = || c.vary(0.87, 1.15);
    let body = [a.body[0] * j(), a.body[1] * j(), a.body[2] * j()];
    let leg = [a.leg[0] * j(), a.leg[1] * j()];
    let neck = [a.neck[0] * j(), a.neck[1] * j(), a.neck[2] * j()];
    let head = a.head * j();
    let snout = [a.snout[0] * j(), a.snout[1] * j(), a.snout[2]];
    let ears = (a.ears.0, a.ears.1 * j());
    let tail = [a.tail[0] * j(), a.tail[1] * j(), a.tail[2]];
    let trunk = a.trunk;
    let wag = c.vary(-0.5, 0.5);
    let head_turn = c.vary(-0.3, 0.3);
    sized(diameter, |s| {
        let u = 0.1 * s;
        let [hx, hy, hz] = body.map(|v| v * u);
        let (leg_l, leg_r) = (leg[0] * u, leg[1] * u);
        let zb = leg_l + 0.6 * hz;
        let body_sdf = ellipsoid(p(0.0, 0.0, zb), Vec3::new(hx, hy, hz), rot_z(0.0));
        let mut legs = Vec::new();
        for x in [-0.62 * hx, 0.62 * hx] {
            for y in [-0.55 * hy, 0.55 * hy] {
                legs.push(capsule(p(x, y, zb - 0.2 * hz), p(x, y, leg_r), leg_r));
            }
        }
        let neck_dir = Vec3::new(neck[1].sin(), 0.0, neck[1].cos());
        let neck_base = p(0.78 * hx, 0.0, zb + 0.35 * hz);
        let hr = head * u;
        let head_c = neck_base + neck_dir * (neck[0] * u + 0.6 * hr);
        let neck_sdf = capsule(neck_base, head_c, neck[2] * u);
        let look = rot_z(head_turn);
        let snout_dir = look * Vec3::new(snout[2].cos(), 0.0, -snout[2].sin());
        let snout_end = head_c + snout_dir * (0.7 * hr + snout[0] * u);
        let mut head_parts = vec![
            sphere(head_c, hr),
            capsule(head_c + snout_dir * (0.3 * hr), snout_end, snout[1] * u),
        ];
        if trunk {
            let down = snout_end + Vec3::new(0.1 * hr, 0.0, -1.1 * hr);
            let curl = down + Vec3::new(0.35 * hr, 0.0, -0.25 * hr);
            head_parts.push(capsule(snout_end, down, 0.8 * snout[1] * u));
            head_parts.push(capsule(down, curl, 0.65 * snout[1] * u));
        }
        let er = ears.1 * u;
        for side in [-1.0, 1.0] {
            let ear = match ears.0 {
                // Pointed, upright.
                1 => capsule(
                    head_c + look * Vec3::new(-0.1 * hr, side * 0.5 * hr, 0.6 * hr),
                    head_c + look * Vec3::new(-0.15 * hr, side * 0.6 * hr, 0.85 * hr + er),
                    (0.4 * er).max(0.035 * u),
                ),
                // Floppy, hanging at the sides.
                2 => ellipsoid(
                    head_c + look * Vec3::new(-0.2 * hr, side * 0.85 * hr, 0.1 * hr),
                    Vec3::new(0.5 * er, 0.04 * u, er),
                    look,
                ),
                // Big, flat, spread (elephant).
                _ => ellipsoid(
                    head_c + look * Vec3::new(-0.45 * hr, side * 0.8 * hr, 0.1 * hr),
                    Vec3::new(0.5 * er, 0.045 * u, 0.8 * er),
                    look * rot_z(side * 0.5),
                ),
            };
            head_parts.push(ear);
        }
        let tail_base = p(-0.9 * hx, 0.0, zb + 0.3 * hz);
        let tail_dir = rot_z(wag) * Vec3::new(-tail[2].cos(), 0.0, tail[2].sin());
        let tail_sdf = capsule(
            tail_base,
            tail_base + tail_dir * (tail[0] * u + 0.1 * hx),
            (tail[1] * u).max(0.035 * u),
        );
        Sdf::smooth_union(
            vec![
                Sdf::smooth_union(vec![body_sdf, neck_sdf], 0.05 * u).part(0),
                Sdf::smooth_union(head_parts, 0.03 * u).part(1),
                Sdf::Union(legs).part(2),
                tail_sdf.part(3),
            ],
            0.04 * u,
        )
    })
}
