//! Non-functional categories: any stable grasp is acceptable (pick and place).

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, ShapeCtx};
use crate::part::PartRole::{Neutral, Use};
use crate::sdf::Sdf;
use odg_core::math::{Real, UnitQuat, Vec3};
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
            0.008,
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
            0.015,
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
            0.02,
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
            1,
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
            0.008,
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
            0.02,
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
            1,
            0.006,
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
            "folded, z up along the shaft, tip on top, hook handle at the bottom curving towards +x",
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
            0.008,
            toy_animal,
        ),
    ]
}

fn banana(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.17, 0.195);
    let rc = c.vary(0.12, 0.18);
    let rmax = c.vary(0.016, 0.019);
    let phi = l / (2.0 * rc);
    let n = 10;
    let pts: Vec<_> = (0..=n)
        .map(|i| -phi + 2.0 * phi * i as Real / n as Real)
        .map(|th| p(rc * th.sin(), 0.0, rc * (1.0 - th.cos())))
        .collect();
    let radii: Vec<Real> = (0..=n)
        .map(|i| i as Real / n as Real)
        .map(|t| rmax * (0.45 + 0.55 * (PI * t).sin().powf(0.6)))
        .collect();
    let body = capsule_chain(&pts, &radii, 0.002);
    let end = pts[n];
    let dir = (pts[n] - pts[n - 1]).normalize();
    let stem = capsule(end, end + dir * 0.022, 0.0055);
    Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.004)
}

fn ball(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.045, 0.15);
    sphere(p(0.0, 0.0, 0.0), d * 0.5).part(0)
}

fn box_(c: &mut ShapeCtx<'_>) -> Sdf {
    let lx = c.size(0.06, 0.20);
    let ly = lx * c.vary(0.45, 0.8);
    let lz = (lx * c.vary(0.3, 0.6)).max(0.03);
    let lid_t = 0.012f64.min(lz * 0.3);
    let body = rbox(
        p(0.0, 0.0, 0.0),
        Vec3::new(lx * 0.5, ly * 0.5, lz * 0.5 - lid_t * 0.5),
        0.003,
        rot_z(0.0),
    );
    let lid = rbox(
        p(0.0, 0.0, lz * 0.5 - lid_t * 0.5),
        Vec3::new(lx * 0.5 + 0.0015, ly * 0.5 + 0.0015, lid_t * 0.5),
        0.002,
        rot_z(0.0),
    );
    Sdf::Union(vec![body.part(0), lid.part(1)])
}

fn egg(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.055, 0.062);
    let r = h * c.vary(0.37, 0.40);
    revolve(0.0, 0.0, 0.0, h, |z| {
        let t = 2.0 * z / h - 1.0;
        r * (1.0 - t * t).max(0.0).sqrt() * (1.0 - 0.12 * t)
    })
    .part(0)
}

fn lemon(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.075, 0.085);
    let r = l * c.vary(0.34, 0.38);
    revolve_along(p(-l * 0.5, 0.0, 0.0), Vec3::x(), l, |t| {
        r * (PI * t / l).sin().max(0.0).powf(0.65)
    })
    .part(0)
}

fn orange(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.036, 0.042);
    let squash = c.vary(0.88, 0.95);
    let peel = ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(r, r, r * squash), rot_z(0.0));
    let stem = cylinder(
        p(0.0, 0.0, r * squash - 0.003),
        p(0.0, 0.0, r * squash + 0.003),
        0.004,
        0.0015,
    );
    Sdf::smooth_union(vec![peel.part(0), stem.part(1)], 0.002)
}

fn pear(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.92, 1.08);
    let h = 0.1 * s;
    let body = Sdf::smooth_union(
        vec![
            ellipsoid(
                p(0.0, 0.0, 0.36 * h),
                Vec3::new(0.034, 0.034, 0.036) * s,
                rot_z(0.0),
            ),
            ellipsoid(
                p(0.0, 0.0, 0.70 * h),
                Vec3::new(0.021, 0.021, 0.03) * s,
                rot_z(0.0),
            ),
        ],
        0.03 * s,
    );
    let top = 0.7 * h + 0.03 * s;
    let lean = c.vary(-0.3, 0.3);
    let stem = capsule(
        p(0.0, 0.0, top - 0.004),
        p(0.015 * lean, 0.0, top + 0.018),
        0.0028,
    );
    Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.003)
}

fn carrot(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.16, 0.185);
    let r = c.vary(0.014, 0.018);
    let root = revolve_along(p(-l * 0.5 + 0.015, 0.0, 0.0), Vec3::x(), l - 0.015, |t| {
        let s = t / (l - 0.015);
        r * (1.0 - s).powf(0.75).max(0.12) * smoothstep(-0.05, 0.06, s).max(0.5)
    });
    let top = Sdf::Union(vec![
        capsule(
            p(-l * 0.5 + 0.018, 0.0, 0.0),
            p(-l * 0.5, 0.004, 0.003),
            0.005,
        ),
        capsule(
            p(-l * 0.5 + 0.018, 0.0, 0.0),
            p(-l * 0.5 + 0.002, -0.005, -0.002),
            0.0045,
        ),
    ]);
    Sdf::smooth_union(vec![root.part(0), top.part(1)], 0.004)
}

fn donut(c: &mut ShapeCtx<'_>) -> Sdf {
    let big_r = c.size(0.036, 0.041);
    let small_r = big_r * c.vary(0.42, 0.48);
    let dough = torus(p(0.0, 0.0, 0.0), Vec3::z(), big_r, small_r);
    let icing = clip(
        torus(p(0.0, 0.0, 0.0), Vec3::z(), big_r, small_r + 0.0025),
        -Vec3::z(),
        -small_r * 0.35,
    );
    Sdf::smooth_union(vec![dough.part(0), icing.part(1)], 0.002)
}

fn book(c: &mut ShapeCtx<'_>) -> Sdf {
    let w = c.size(0.13, 0.155);
    let h = w * c.vary(1.35, 1.45);
    let t = c.vary(0.015, 0.035);
    let cover = rbox(
        p(0.0, 0.0, 0.0),
        Vec3::new(w * 0.5, h * 0.5, t * 0.5),
        0.002,
        rot_z(0.0),
    );
    let spine = cylinder(
        p(-w * 0.5 + t * 0.3, -h * 0.5, 0.0),
        p(-w * 0.5 + t * 0.3, h * 0.5, 0.0),
        t * 0.5 + 0.0005,
        0.002,
    );
    Sdf::smooth_union(vec![cover.part(0), spine.part(1)], 0.002)
}

fn soap(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.085, 0.095);
    let w = l * c.vary(0.6, 0.7);
    let t = c.vary(0.025, 0.032);
    rbox(
        p(0.0, 0.0, 0.0),
        Vec3::new(l * 0.5, w * 0.5, t * 0.5),
        t * 0.42,
        rot_z(0.0),
    )
    .part(0)
}

fn tissue_box(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.108, 0.118);
    let h = s * c.vary(1.1, 1.25);
    let box_ = rbox(
        p(0.0, 0.0, 0.0),
        Vec3::new(s * 0.5, s * 0.5, h * 0.5),
        0.004,
        rot_z(0.0),
    );
    let tissue = ellipsoid(
        p(0.0, 0.0, h * 0.5),
        Vec3::new(0.03, 0.018, 0.022),
        rot_z(c.vary(-0.5, 0.5)),
    );
    Sdf::smooth_union(vec![box_.part(0), tissue.part(1)], 0.004)
}

fn toy_car(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.08, 0.12);
    let w = l * c.vary(0.42, 0.5);
    let wheel_r = l * 0.12;
    let body_h = l * 0.16;
    let body = rbox(
        p(0.0, 0.0, wheel_r + body_h * 0.5),
        Vec3::new(l * 0.5, w * 0.5, body_h * 0.5),
        l * 0.04,
        rot_z(0.0),
    );
    let cabin = rbox(
        p(-l * 0.06, 0.0, wheel_r + body_h + l * 0.08),
        Vec3::new(l * 0.24, w * 0.44, l * 0.09),
        l * 0.04,
        rot_z(0.0),
    );
    let mut wheels = Vec::new();
    for x in [-l * 0.32, l * 0.32] {
        for y in [-1.0, 1.0] {
            wheels.push(cylinder(
                p(x, y * (w * 0.5 - l * 0.03), wheel_r),
                p(x, y * (w * 0.5 + l * 0.03), wheel_r),
                wheel_r,
                l * 0.02,
            ));
        }
    }
    Sdf::smooth_union(
        vec![body.part(0), cabin.part(1), Sdf::Union(wheels).part(2)],
        0.002,
    )
}

fn tomato(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.032, 0.038);
    let squash = c.vary(0.72, 0.82);
    let skin = ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(r, r, r * squash), rot_z(0.0));
    let top = r * squash;
    let mut stem = vec![cylinder(
        p(0.0, 0.0, top - 0.004),
        p(0.0, 0.0, top + 0.008),
        0.0032,
        0.001,
    )];
    for i in 0..5 {
        let a = 2.0 * PI * i as Real / 5.0;
        stem.push(capsule(
            p(0.0, 0.0, top),
            p(0.011 * a.cos(), 0.011 * a.sin(), top - 0.002),
            0.0028,
        ));
    }
    Sdf::smooth_union(vec![skin.part(0), Sdf::Union(stem).part(1)], 0.002)
}

fn corn(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.17, 0.195);
    let r = c.vary(0.022, 0.026);
    let cob_l = l - 0.03;
    let kernels = revolve_along(p(-l * 0.5 + 0.03, 0.0, 0.0), Vec3::x(), cob_l, |t| {
        let s = t / cob_l;
        r * (1.0 - 0.35 * s * s)
            * smoothstep(-0.1, 0.08, s).max(0.6)
            * (1.0 - smoothstep(0.9, 1.0, s) * 0.6)
    });
    let stalk = cylinder(
        p(-l * 0.5, 0.0, 0.0),
        p(-l * 0.5 + 0.035, 0.0, 0.0),
        r * 0.55,
        0.003,
    );
    Sdf::smooth_union(vec![kernels.part(0), stalk.part(1)], 0.004)
}

fn chili(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.11, 0.13);
    let bend = c.vary(0.15, 0.4);
    let r = c.vary(0.009, 0.012);
    let n = 8;
    let pts: Vec<_> = (0..=n)
        .map(|i| i as Real / n as Real)
        .map(|t| p(-l * 0.5 + l * t, 0.0, bend * l * t * t * 0.5))
        .collect();
    let radii: Vec<Real> = (0..=n)
        .map(|i| i as Real / n as Real)
        .map(|t| r * (1.0 - t).powf(0.7).max(0.18))
        .collect();
    let body = capsule_chain(&pts, &radii, 0.002);
    let stem = Sdf::smooth_union(
        vec![
            sphere(p(-l * 0.5 - 0.002, 0.0, 0.0), r * 0.85),
            capsule(
                p(-l * 0.5 - 0.004, 0.0, 0.0),
                p(-l * 0.5 - 0.025, 0.0, 0.008),
                0.0028,
            ),
        ],
        0.004,
    );
    Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.003)
}

fn umbrella(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.255, 0.272);
    let canopy_l = l * 0.62;
    let z_top = l * 0.5;
    let z_canopy0 = z_top - canopy_l - 0.01;
    let cr = c.vary(0.022, 0.028);
    let canopy = revolve(0.0, 0.0, z_canopy0, z_top - 0.01, |z| {
        let s = (z - z_canopy0) / canopy_l;
        cr * (1.0 - s).powf(0.8).max(0.2) * smoothstep(-0.1, 0.12, s).max(0.35)
    });
    let tip = cylinder(
        p(0.0, 0.0, z_top - 0.015),
        p(0.0, 0.0, z_top),
        0.004,
        0.0015,
    );
    let shaft_bottom = -l * 0.5 + 0.05;
    let hook_r = c.vary(0.025, 0.03);
    let handle = Sdf::Union(vec![
        cylinder(
            p(0.0, 0.0, shaft_bottom),
            p(0.0, 0.0, z_canopy0 + 0.01),
            0.0075,
            0.0,
        ),
        clip(
            torus(p(hook_r, 0.0, shaft_bottom), Vec3::y(), hook_r, 0.009),
            Vec3::z(),
            shaft_bottom,
        ),
    ]);
    Sdf::smooth_union(vec![canopy.part(0), handle.part(1), tip.part(2)], 0.003)
}

fn frisbee(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.095, 0.105);
    let dome = c.vary(0.012, 0.018);
    let curve: Vec<[Real; 2]> = (0..=10)
        .map(|i| i as Real / 10.0)
        .map(|t| [r * 0.88 * t, dome * (1.0 - t * t)])
        .collect();
    let mut curve = curve;
    curve.push([r, -0.004]);
    curve.push([r - 0.004, -0.014]);
    let split = curve.len() - 3;
    let disc = shell(0.0, 0.0, curve[..=split].to_vec(), 0.005);
    let rim = shell(0.0, 0.0, curve[split..].to_vec(), 0.005);
    Sdf::smooth_union(vec![disc.part(0), rim.part(1)], 0.002)
}

fn chicken_leg(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.13, 0.15);
    let mr = c.vary(0.022, 0.027);
    let meat_l = l * 0.62;
    let x0 = l * 0.5 - meat_l;
    let meat = revolve_along(p(x0, 0.0, 0.0), Vec3::x(), meat_l, |t| {
        let s = t / meat_l;
        mr * (0.3 + 0.7 * (PI * s.powf(0.7)).sin().max(0.0))
    });
    let bone = Sdf::smooth_union(
        vec![
            cylinder(
                p(-l * 0.5 + 0.008, 0.0, 0.0),
                p(x0 + 0.02, 0.0, 0.0),
                0.0055,
                0.0,
            ),
            sphere(p(-l * 0.5 + 0.008, 0.005, 0.0), 0.0075),
            sphere(p(-l * 0.5 + 0.008, -0.005, 0.0), 0.0075),
        ],
        0.004,
    );
    Sdf::smooth_union(vec![meat.part(0), bone.part(1)], 0.006)
}

fn toy_animal(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.085, 0.13);
    let body_z = l * 0.45;
    let body = ellipsoid(
        p(0.0, 0.0, body_z),
        Vec3::new(l * 0.3, l * 0.16, l * 0.15),
        rot_z(0.0),
    );
    let head = sphere(p(l * 0.34, 0.0, body_z + l * 0.16), l * 0.13);
    let leg_r = l * 0.055;
    let mut legs = Vec::new();
    for x in [-l * 0.18, l * 0.18] {
        for y in [-l * 0.08, l * 0.08] {
            legs.push(capsule(p(x, y, body_z - l * 0.05), p(x, y, leg_r), leg_r));
        }
    }
    let wag: UnitQuat = rot_z(c.vary(-0.4, 0.4));
    let tail_end = wag * Vec3::new(-l * 0.45, 0.0, body_z + l * 0.14);
    let tail = capsule(
        p(-l * 0.26, 0.0, body_z + l * 0.04),
        tail_end.into(),
        l * 0.03,
    );
    Sdf::smooth_union(
        vec![
            body.part(0),
            head.part(1),
            Sdf::Union(legs).part(2),
            tail.part(3),
        ],
        l * 0.04,
    )
}
