//! Functional categories: the grasp must support a task (hold a knife by its handle to cut).

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, ShapeCtx};
use crate::part::PartRole::{Avoid, Neutral, Use};
use crate::sdf::Sdf;
use odg_core::math::{Real, Vec3};
use std::f64::consts::PI;

const GREY: [u8; 3] = [150, 150, 155];
const STEEL: [u8; 3] = [190, 195, 200];
const RED: [u8; 3] = [200, 40, 40];
const BLACK: [u8; 3] = [40, 40, 45];
const WHITE: [u8; 3] = [235, 235, 230];
const BLUE: [u8; 3] = [50, 90, 200];
const WOOD: [u8; 3] = [160, 110, 60];
const GREEN: [u8; 3] = [60, 160, 80];
const YELLOW: [u8; 3] = [230, 200, 50];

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
        functionality: Functionality::Functional,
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
            "bottle",
            Seen,
            &[
                part!(
                    "body",
                    Use,
                    &[
                        "hold the bottle",
                        "pour from the bottle",
                        "shake the bottle"
                    ],
                    BLUE
                ),
                part!("neck", Neutral, &["pour from the bottle"], BLUE),
                part!("cap", Neutral, &["twist the cap open"], WHITE),
            ],
            "z up along the bottle axis, cap on top; rotationally symmetric about z",
            2,
            0.006,
            bottle,
        ),
        spec(
            "bowl",
            Seen,
            &[
                part!(
                    "body",
                    Use,
                    &["hold the bowl", "carry soup", "pour out the contents"],
                    WHITE
                ),
                part!("base", Neutral, &["set the bowl down"], WHITE),
                part!("rim", Neutral, &["drink from the bowl"], GREY),
            ],
            "z up, opening on top; rotationally symmetric about z",
            3,
            0.004,
            bowl,
        ),
        spec(
            "brush",
            Seen,
            &[
                part!("handle", Use, &["brush hair", "hold the brush"], WOOD),
                part!("head", Neutral, &["hold the brush head"], WOOD),
                part!("bristles", Avoid, &["comb hair"], BLACK),
            ],
            "long axis along x, bristles towards +z, handle towards -x",
            1,
            0.008,
            brush,
        ),
        spec(
            "can",
            Seen,
            &[
                part!(
                    "body",
                    Use,
                    &["hold the can", "drink from the can", "shake the can"],
                    RED
                ),
                part!("top", Neutral, &["open the can"], STEEL),
            ],
            "z up along the can axis, lid on top; rotationally symmetric about z",
            2,
            0.005,
            can,
        ),
        spec(
            "hammer",
            Seen,
            &[
                part!("handle", Use, &["hammer a nail", "hold the hammer"], WOOD),
                part!("head", Avoid, &["strike a nail"], STEEL),
                part!("claw", Avoid, &["pull out a nail"], STEEL),
            ],
            "handle along z with the head on top, striking face towards +x, claw towards -x",
            1,
            0.012,
            hammer,
        ),
        spec(
            "knife",
            Seen,
            &[
                part!(
                    "handle",
                    Use,
                    &["cut vegetables", "slice bread", "hold the knife"],
                    BLACK
                ),
                part!("blade", Avoid, &["cut"], STEEL),
            ],
            "long axis along x, blade towards +x, cutting edge towards -z, flat faces along ±y",
            1,
            0.003,
            knife,
        ),
        spec(
            "mug",
            Seen,
            &[
                part!(
                    "body",
                    Neutral,
                    &["hold the mug body", "carry the mug"],
                    WHITE
                ),
                part!(
                    "handle",
                    Use,
                    &[
                        "drink coffee",
                        "hold the mug by its handle",
                        "hand over the mug"
                    ],
                    WHITE
                ),
            ],
            "z up along the body axis, opening on top, handle towards +x",
            2,
            0.005,
            mug,
        ),
        spec(
            "scissors",
            Seen,
            &[
                part!("handles", Use, &["cut paper", "hold the scissors"], RED),
                part!("blades", Avoid, &["cut"], STEEL),
                part!("pivot", Neutral, &["hand over the scissors"], STEEL),
            ],
            "lying flat (thickness along z), blades towards +x, finger rings towards -x",
            1,
            0.003,
            scissors,
        ),
        spec(
            "teapot",
            Seen,
            &[
                part!("body", Neutral, &["hold the teapot body"], WHITE),
                part!("handle", Use, &["pour tea", "serve tea"], WHITE),
                part!("spout", Avoid, &["pour tea"], WHITE),
                part!("lid", Neutral, &["open the lid"], GREY),
            ],
            "z up, spout towards +x, handle towards -x",
            2,
            0.008,
            teapot,
        ),
        spec(
            "toothbrush",
            Seen,
            &[
                part!("handle", Use, &["brush teeth", "hold the toothbrush"], BLUE),
                part!("head", Neutral, &["hold the toothbrush head"], BLUE),
                part!("bristles", Avoid, &["brush teeth"], WHITE),
            ],
            "long axis along x, head towards +x, bristles towards +z",
            1,
            0.006,
            toothbrush,
        ),
        spec(
            "screwdriver",
            Seen,
            &[
                part!(
                    "handle",
                    Use,
                    &["turn a screw", "hold the screwdriver"],
                    RED
                ),
                part!("shaft", Neutral, &["steady the shaft"], STEEL),
                part!("tip", Avoid, &["drive a screw"], STEEL),
            ],
            "long axis along x, tip towards +x, handle towards -x",
            1,
            0.006,
            screwdriver,
        ),
        spec(
            "spatula",
            Seen,
            &[
                part!(
                    "handle",
                    Use,
                    &["flip a pancake", "stir food", "hold the spatula"],
                    BLACK
                ),
                part!("neck", Neutral, &["hold the spatula neck"], BLACK),
                part!("head", Avoid, &["flip food"], BLACK),
            ],
            "long axis along x, head towards +x, flat head face along ±z",
            1,
            0.004,
            spatula,
        ),
        spec(
            "frying_pan",
            Seen,
            &[
                part!("pan", Avoid, &["fry an egg"], BLACK),
                part!(
                    "handle",
                    Use,
                    &["cook", "toss food in the pan", "hold the pan"],
                    BLACK
                ),
            ],
            "z up, opening on top, handle towards +x",
            2,
            0.004,
            frying_pan,
        ),
        spec(
            "kettle",
            Seen,
            &[
                part!("body", Avoid, &["boil water"], STEEL),
                part!("handle", Use, &["pour water", "lift the kettle"], BLACK),
                part!("spout", Avoid, &["pour water"], STEEL),
                part!("lid", Neutral, &["open the lid"], BLACK),
            ],
            "z up, spout towards +x, handle towards -x",
            2,
            0.01,
            kettle,
        ),
        spec(
            "spray_bottle",
            Seen,
            &[
                part!("body", Neutral, &["hold the spray bottle"], BLUE),
                part!("head", Neutral, &["hold the spray head"], WHITE),
                part!("trigger", Use, &["spray water", "press the trigger"], WHITE),
                part!("nozzle", Avoid, &["spray"], WHITE),
            ],
            "z up, nozzle towards +x, trigger below the nozzle",
            1,
            0.008,
            spray_bottle,
        ),
        spec(
            "remote_control",
            Seen,
            &[
                part!(
                    "body",
                    Use,
                    &["hold the remote", "change the channel"],
                    BLACK
                ),
                part!("buttons", Use, &["press a button"], GREY),
            ],
            "lying flat, long axis along x, buttons towards +z, front end towards +x",
            1,
            0.006,
            remote_control,
        ),
        spec(
            "table_tennis_bat",
            Seen,
            &[
                part!("blade", Avoid, &["hit the ball"], RED),
                part!("handle", Use, &["play table tennis", "hit a ball"], WOOD),
            ],
            "handle down along -z, blade up, faces along ±y",
            1,
            0.006,
            table_tennis_bat,
        ),
        spec(
            "lipstick",
            Seen,
            &[
                part!("case", Use, &["hold the lipstick", "apply lipstick"], BLACK),
                part!("bullet", Avoid, &["apply lipstick"], RED),
            ],
            "z up along the tube axis, bullet on top",
            1,
            0.008,
            lipstick,
        ),
        spec(
            "toothpaste",
            Seen,
            &[
                part!("tube", Use, &["squeeze toothpaste", "hold the tube"], WHITE),
                part!("cap", Neutral, &["unscrew the cap"], BLUE),
                part!("crimp", Neutral, &["roll up the tube"], WHITE),
            ],
            "lying flat, long axis along x, cap towards +x, crimped end towards -x",
            1,
            0.006,
            toothpaste,
        ),
        spec(
            "spoon",
            Unseen,
            &[
                part!(
                    "handle",
                    Use,
                    &["stir soup", "scoop food", "eat with the spoon"],
                    STEEL
                ),
                part!("bowl", Avoid, &["scoop"], STEEL),
            ],
            "lying flat, long axis along x, bowl towards +x opening towards +z",
            1,
            0.003,
            spoon,
        ),
        spec(
            "cup",
            Unseen,
            &[
                part!("body", Use, &["drink water", "hold the cup"], WHITE),
                part!("rim", Avoid, &["drink from the cup"], WHITE),
            ],
            "z up, opening on top; rotationally symmetric about z",
            2,
            0.003,
            cup,
        ),
        spec(
            "dumbbell",
            Unseen,
            &[
                part!("handle", Use, &["lift the dumbbell", "do a curl"], BLACK),
                part!("weights", Neutral, &["set the dumbbell down"], GREY),
            ],
            "long axis along x, symmetric about the origin",
            2,
            0.01,
            dumbbell,
        ),
        spec(
            "spanner",
            Unseen,
            &[
                part!("handle", Use, &["turn a bolt", "tighten a nut"], STEEL),
                part!("open_jaw", Avoid, &["grip a nut"], STEEL),
                part!("ring_end", Avoid, &["loosen a bolt"], STEEL),
            ],
            "lying flat (thickness along z), open jaw towards +x, ring end towards -x",
            1,
            0.006,
            spanner,
        ),
        spec(
            "whistle",
            Unseen,
            &[
                part!("barrel", Use, &["hold the whistle"], YELLOW),
                part!("mouthpiece", Avoid, &["blow the whistle"], YELLOW),
                part!("ring", Neutral, &["hang the whistle on a lanyard"], GREEN),
            ],
            "barrel axis along y, mouthpiece towards +x, ring towards -x",
            1,
            0.005,
            whistle,
        ),
    ]
}

fn bottle(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.18, 0.225);
    let r = c.vary(0.030, 0.036);
    let neck_r = c.vary(0.011, 0.014);
    let shoulder_z = h * c.vary(0.55, 0.68);
    let neck_z = shoulder_z + c.vary(0.03, 0.05);
    let cap_h = c.vary(0.018, 0.025);
    let body = revolve(0.0, 0.0, 0.0, shoulder_z, |z| {
        r - 0.004 * (1.0 - smoothstep(0.0, 0.006, z))
    });
    let neck = revolve(0.0, 0.0, shoulder_z - 0.004, h - cap_h + 0.002, |z| {
        neck_r + (r - neck_r) * (1.0 - smoothstep(shoulder_z, neck_z, z))
    });
    let cap = cylinder(
        p(0.0, 0.0, h - cap_h),
        p(0.0, 0.0, h),
        neck_r + 0.002,
        0.002,
    );
    Sdf::smooth_union(vec![body.part(0), neck.part(1), cap.part(2)], 0.003)
}

fn bowl(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.10, 0.22);
    let rr = d * 0.5;
    let h = d * c.vary(0.32, 0.42);
    let expo = c.vary(1.6, 2.4);
    let curve: Vec<[Real; 2]> = (0..=16)
        .map(|i| i as Real / 16.0)
        .map(|t| [rr * t, 0.006 + (h - 0.006) * t.powf(expo)])
        .collect();
    let body = shell(0.0, 0.0, curve, 0.004);
    let base = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, 0.008), rr * 0.38, 0.002);
    let rim = torus(p(0.0, 0.0, h), Vec3::z(), rr, 0.003);
    Sdf::smooth_union(vec![body.part(0), base.part(1), rim.part(2)], 0.003)
}

fn brush(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.20, 0.225);
    let head_w = c.vary(0.030, 0.038);
    let handle = rbox(
        p(-l * 0.2, 0.0, 0.0),
        Vec3::new(l * 0.3, 0.013, 0.010),
        0.008,
        rot_z(0.0),
    );
    let head = rbox(
        p(l * 0.3, 0.0, 0.0),
        Vec3::new(l * 0.2, head_w, 0.011),
        0.009,
        rot_z(0.0),
    );
    let bristles = rbox(
        p(l * 0.3, 0.0, 0.017),
        Vec3::new(l * 0.18, head_w - 0.004, 0.009),
        0.004,
        rot_z(0.0),
    );
    Sdf::smooth_union(vec![handle.part(0), head.part(1), bristles.part(2)], 0.006)
}

fn can(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.095, 0.135);
    let r = c.vary(0.032, 0.038);
    let body = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, h), r, 0.005);
    let top = Sdf::Union(vec![
        torus(p(0.0, 0.0, h), Vec3::z(), r - 0.003, 0.0025),
        cylinder(
            p(0.0, 0.0, h - 0.003),
            p(0.0, 0.0, h + 0.001),
            r - 0.004,
            0.001,
        ),
    ]);
    Sdf::smooth_union(vec![body.part(0), top.part(1)], 0.002)
}

fn hammer(c: &mut ShapeCtx<'_>) -> Sdf {
    let lh = c.size(0.262, 0.285);
    let hr = c.vary(0.013, 0.016);
    let handle = capsule(p(0.0, 0.0, 0.0), p(0.0, 0.0, lh), hr);
    let head_len = c.vary(0.05, 0.06);
    let head = Sdf::Union(vec![
        rbox(
            p(0.01, 0.0, lh),
            Vec3::new(head_len, 0.013, 0.016),
            0.004,
            rot_z(0.0),
        ),
        cylinder(
            p(0.01 + head_len - 0.004, 0.0, lh),
            p(0.01 + head_len + 0.018, 0.0, lh),
            0.015,
            0.003,
        ),
    ]);
    let claw = capsule(
        p(0.01 - head_len, 0.0, lh),
        p(0.01 - head_len - 0.045, 0.0, lh - 0.025),
        0.009,
    );
    Sdf::smooth_union(vec![handle.part(0), head.part(1), claw.part(2)], 0.005)
}

fn knife(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.212, 0.235);
    let hl = l * c.vary(0.40, 0.45);
    let x0 = -l * 0.5 + hl;
    let x1 = l * 0.5;
    let bh = c.vary(0.024, 0.034);
    let handle = rbox(
        p(-l * 0.5 + hl * 0.5, 0.0, 0.0),
        Vec3::new(hl * 0.5, 0.009, 0.012),
        0.007,
        rot_z(0.0),
    );
    let blade_poly = vec![
        [x0 - 0.004, 0.010],
        [x1 - 0.012, 0.009],
        [x1, 0.005],
        [x1 - 0.05, -bh * 0.55],
        [x0 + 0.012, bh * 0.35 - bh],
        [x0 - 0.004, bh * 0.35 - bh],
    ];
    // Local z (thickness) maps to -y, local y to +z.
    let blade = slab(blade_poly, 0.003, 0.0012, p(0.0, 0.0, 0.0), rot_x(PI / 2.0));
    Sdf::smooth_union(vec![handle.part(0), blade.part(1)], 0.003)
}

fn mug(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.075, 0.115);
    let r = c.size(0.034, 0.045) + c.vary(-0.002, 0.002);
    let outer = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, h), r, 0.004);
    let cavity = cylinder(p(0.0, 0.0, 0.007), p(0.0, 0.0, h + 0.02), r - 0.0045, 0.003);
    let body = outer.minus(cavity, 0.002);
    let ring_r = c.vary(0.024, 0.030).min(h * 0.5 - 0.012);
    let handle = clip(
        torus(p(r, 0.0, h * 0.5), Vec3::y(), ring_r, 0.0055),
        -Vec3::x(),
        -(r - 0.004),
    );
    Sdf::smooth_union(vec![body.part(0), handle.part(1)], 0.004)
}

fn scissors(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.172, 0.195);
    let blade_len = l * 0.55;
    let open = c.vary(0.02, 0.07);
    let blade_poly = vec![
        [0.0, -0.007],
        [blade_len, -0.0008],
        [blade_len, 0.0015],
        [0.0, 0.008],
    ];
    let blades = Sdf::Union(vec![
        slab(
            blade_poly.clone(),
            0.003,
            0.001,
            p(0.0, 0.0, 0.0015),
            rot_z(open),
        ),
        slab(
            blade_poly.iter().map(|q| [q[0], -q[1]]).collect(),
            0.003,
            0.001,
            p(0.0, 0.0, -0.0015),
            rot_z(-open),
        ),
    ]);
    let ring_x = -(l - blade_len) + 0.02;
    let rings = Sdf::Union(vec![
        torus(p(ring_x, 0.022, 0.0), Vec3::z(), 0.015, 0.0042),
        torus(p(ring_x, -0.022, 0.0), Vec3::z(), 0.015, 0.0042),
        capsule(p(ring_x + 0.012, 0.018, 0.0), p(-0.004, 0.004, 0.0), 0.0045),
        capsule(
            p(ring_x + 0.012, -0.018, 0.0),
            p(-0.004, -0.004, 0.0),
            0.0045,
        ),
    ]);
    let pivot = cylinder(p(0.0, 0.0, -0.0038), p(0.0, 0.0, 0.0038), 0.0055, 0.001);
    Sdf::smooth_union(vec![rings.part(0), blades.part(1), pivot.part(2)], 0.002)
}

fn teapot(c: &mut ShapeCtx<'_>) -> Sdf {
    let rb = c.size(0.058, 0.074);
    let hb = rb * c.vary(1.3, 1.5);
    let body = revolve(0.0, 0.0, 0.0, hb, |z| {
        rb * (0.62 + 0.38 * (PI * z / hb).sin())
    });
    let lid_r = rb * 0.62;
    let lid = Sdf::smooth_union(
        vec![
            revolve(0.0, 0.0, hb - 0.003, hb + 0.014, |z| {
                lid_r * (1.0 - ((z - hb + 0.003) / 0.017).powi(2)).max(0.0).sqrt()
            }),
            sphere(p(0.0, 0.0, hb + 0.018), 0.009),
        ],
        0.004,
    );
    let sl = c.vary(0.05, 0.07);
    let spout_pts = [
        p(rb * 0.75, 0.0, hb * 0.3),
        p(rb + sl * 0.45, 0.0, hb * 0.55),
        p(rb + sl, 0.0, hb * 0.88),
    ];
    let spout = capsule_chain(&spout_pts, &[0.014, 0.010, 0.007], 0.002);
    let ring_r = hb * 0.30;
    let handle = clip(
        torus(p(-rb * 0.85, 0.0, hb * 0.55), Vec3::y(), ring_r, 0.0075),
        Vec3::x(),
        -rb * 0.7,
    );
    Sdf::smooth_union(
        vec![body.part(0), handle.part(1), spout.part(2), lid.part(3)],
        0.006,
    )
}

fn toothbrush(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.17, 0.19);
    let handle = Sdf::smooth_union(
        vec![
            capsule(p(-l * 0.5 + 0.008, 0.0, 0.0), p(l * 0.15, 0.0, 0.0), 0.0075),
            capsule(p(l * 0.15, 0.0, 0.0), p(l * 0.5 - 0.03, 0.0, 0.0), 0.0045),
        ],
        0.01,
    );
    let hx = l * 0.5 - 0.016;
    let head = rbox(
        p(hx, 0.0, 0.0),
        Vec3::new(0.015, 0.0058, 0.0042),
        0.003,
        rot_z(0.0),
    );
    let bristles = rbox(
        p(hx, 0.0, 0.0095),
        Vec3::new(0.013, 0.0052, 0.0058),
        0.002,
        rot_z(0.0),
    );
    let tilt = c.vary(-0.08, 0.08);
    Sdf::Transformed {
        object_from_local: odg_core::math::Iso3::from_parts(Vec3::zeros().into(), rot_y(tilt)),
        body: Box::new(Sdf::smooth_union(
            vec![handle.part(0), head.part(1), bristles.part(2)],
            0.002,
        )),
    }
}

fn screwdriver(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.183, 0.205);
    let hl = c.vary(0.09, 0.11);
    let hr = c.vary(0.013, 0.016);
    let x0 = -l * 0.5;
    let handle = revolve_along(p(x0, 0.0, 0.0), Vec3::x(), hl, |t| {
        let end = smoothstep(0.0, 0.01, t) * smoothstep(hl, hl - 0.015, t);
        (hr * (0.85 + 0.15 * (PI * t / hl).sin())) * (0.6 + 0.4 * end)
    });
    let shaft = cylinder(
        p(x0 + hl - 0.002, 0.0, 0.0),
        p(l * 0.5 - 0.012, 0.0, 0.0),
        0.0035,
        0.0,
    );
    let tip = rbox(
        p(l * 0.5 - 0.008, 0.0, 0.0),
        Vec3::new(0.008, 0.0035, 0.0031),
        0.0012,
        rot_z(0.0),
    );
    Sdf::smooth_union(vec![handle.part(0), shaft.part(1), tip.part(2)], 0.002)
}

fn spatula(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.283, 0.305);
    let head_l = c.vary(0.08, 0.1);
    let head_w = c.vary(0.055, 0.07);
    let x0 = -l * 0.5;
    let handle = rbox(
        p(x0 + 0.07, 0.0, 0.012),
        Vec3::new(0.07, 0.012, 0.008),
        0.006,
        rot_z(0.0),
    );
    let neck = capsule(
        p(x0 + 0.13, 0.0, 0.012),
        p(l * 0.5 - head_l, 0.0, 0.002),
        0.005,
    );
    let head = slab(
        rounded_rect(head_l * 0.5, head_w * 0.5, 0.012),
        0.004,
        0.0015,
        p(l * 0.5 - head_l * 0.5, 0.0, 0.0),
        rot_z(0.0),
    );
    Sdf::smooth_union(vec![handle.part(0), neck.part(1), head.part(2)], 0.004)
}

fn frying_pan(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.16, 0.205);
    let r = d * 0.5;
    let h = c.vary(0.035, 0.045);
    let pan = shell(
        0.0,
        0.0,
        vec![
            [0.0, 0.002],
            [r - 0.012, 0.002],
            [r - 0.002, 0.012],
            [r + 0.004, h],
        ],
        0.004,
    );
    let hl = c.vary(0.13, 0.16);
    let handle = Sdf::smooth_union(
        vec![
            capsule(
                p(r - 0.004, 0.0, h * 0.6),
                p(r + 0.03, 0.0, h * 0.75),
                0.008,
            ),
            rbox(
                p(r + 0.03 + hl * 0.5, 0.0, h * 0.75 + 0.01),
                Vec3::new(hl * 0.5, 0.012, 0.009),
                0.007,
                rot_y(-0.12),
            ),
        ],
        0.006,
    );
    Sdf::smooth_union(vec![pan.part(0), handle.part(1)], 0.004)
}

fn kettle(c: &mut ShapeCtx<'_>) -> Sdf {
    let rb = c.size(0.065, 0.080);
    let hb = rb * c.vary(2.0, 2.3);
    let body = revolve(0.0, 0.0, 0.0, hb, |z| {
        rb * (1.0 - 0.25 * (z / hb).powi(2)) - 0.005 * (1.0 - smoothstep(0.0, 0.008, z))
    });
    let lid_r = rb * 0.75 - 0.006;
    let lid = Sdf::smooth_union(
        vec![
            cylinder(
                p(0.0, 0.0, hb - 0.004),
                p(0.0, 0.0, hb + 0.008),
                lid_r,
                0.004,
            ),
            cylinder(p(0.0, 0.0, hb), p(0.0, 0.0, hb + 0.022), 0.01, 0.004),
        ],
        0.004,
    );
    let spout_pts = [
        p(rb * 0.85, 0.0, hb * 0.6),
        p(rb + 0.025, 0.0, hb * 0.82),
        p(rb + 0.04, 0.0, hb * 0.9),
    ];
    let spout = capsule_chain(&spout_pts, &[0.016, 0.011, 0.008], 0.002);
    let handle = clip(
        torus(p(-rb * 0.9, 0.0, hb * 0.55), Vec3::y(), hb * 0.33, 0.0095),
        Vec3::x(),
        -rb * 0.78,
    );
    Sdf::smooth_union(
        vec![body.part(0), handle.part(1), spout.part(2), lid.part(3)],
        0.008,
    )
}

fn spray_bottle(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.22, 0.245);
    let r = c.vary(0.032, 0.038);
    let bz = h * 0.66;
    let body = revolve(0.0, 0.0, 0.0, bz, |z| {
        let neck = 1.0 - 0.55 * smoothstep(bz - 0.03, bz, z);
        r * neck - 0.004 * (1.0 - smoothstep(0.0, 0.006, z))
    });
    let head = Sdf::smooth_union(
        vec![
            cylinder(
                p(0.0, 0.0, bz - 0.006),
                p(0.0, 0.0, h * 0.74),
                r * 0.45,
                0.002,
            ),
            rbox(
                p(0.008, 0.0, h * 0.86),
                Vec3::new(0.03, 0.016, h * 0.14),
                0.009,
                rot_z(0.0),
            ),
        ],
        0.004,
    );
    let trigger = rbox(
        p(0.036, 0.0, h * 0.76),
        Vec3::new(0.006, 0.009, 0.022),
        0.004,
        rot_y(0.25),
    );
    let nozzle = cylinder(
        p(0.034, 0.0, h * 0.93),
        p(0.05, 0.0, h * 0.93),
        0.0065,
        0.002,
    );
    Sdf::smooth_union(
        vec![body.part(0), head.part(1), trigger.part(2), nozzle.part(3)],
        0.004,
    )
}

fn remote_control(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.16, 0.185);
    let w = c.vary(0.022, 0.026);
    let body = rbox(
        p(0.0, 0.0, 0.0),
        Vec3::new(l * 0.5, w, 0.011),
        0.008,
        rot_z(0.0),
    );
    let mut buttons = Vec::new();
    for i in 0..4 {
        for j in [-1.0, 1.0] {
            buttons.push(sphere(
                p(l * 0.3 - 0.018 * i as Real, j * w * 0.45, 0.009),
                0.0042,
            ));
        }
    }
    buttons.push(cylinder(
        p(l * 0.42, 0.0, 0.008),
        p(l * 0.42, 0.0, 0.0135),
        0.006,
        0.002,
    ));
    Sdf::smooth_union(vec![body.part(0), Sdf::Union(buttons).part(1)], 0.002)
}

fn table_tennis_bat(c: &mut ShapeCtx<'_>) -> Sdf {
    let br = c.size(0.074, 0.080);
    let ellipse: Vec<[Real; 2]> = (0..48)
        .map(|i| 2.0 * PI * i as Real / 48.0)
        .map(|a| [br * 0.96 * a.cos(), br * a.sin()])
        .collect();
    // Local z (thickness) to world y.
    let blade = slab(
        ellipse,
        0.008,
        0.003,
        p(0.0, 0.0, br * 0.6),
        rot_x(PI / 2.0),
    );
    let hl = c.vary(0.095, 0.105);
    let handle = rbox(
        p(0.0, 0.0, br * 0.6 - br - hl * 0.5 + 0.012),
        Vec3::new(0.014, 0.012, hl * 0.5),
        0.009,
        rot_z(0.0),
    );
    Sdf::smooth_union(vec![blade.part(0), handle.part(1)], 0.006)
}

fn lipstick(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.075, 0.085);
    let r = c.vary(0.009, 0.0105);
    let case = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, h * 0.62), r, 0.0015);
    let bullet = clip(
        cylinder(p(0.0, 0.0, h * 0.6), p(0.0, 0.0, h), r * 0.72, 0.0015),
        Vec3::new(0.55, 0.0, 1.0),
        h * 0.9,
    );
    Sdf::smooth_union(vec![case.part(0), bullet.part(1)], 0.0015)
}

fn toothpaste(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.16, 0.185);
    let w = c.vary(0.021, 0.025);
    let x0 = -l * 0.5;
    let tube = revolve_along(p(x0 + 0.012, 0.0, 0.0), Vec3::x(), l - 0.03, |t| {
        let s = smoothstep(0.0, (l - 0.03) * 0.6, t);
        (0.006 + (w * 0.62 - 0.006) * s.sqrt()).min(w * 0.62)
    });
    let tube = Sdf::smooth_union(
        vec![
            tube,
            rbox(
                p(x0 + 0.04, 0.0, 0.0),
                Vec3::new(0.03, w, 0.006),
                0.005,
                rot_z(0.0),
            ),
        ],
        0.012,
    );
    let crimp = rbox(
        p(x0 + 0.007, 0.0, 0.0),
        Vec3::new(0.007, w + 0.002, 0.003),
        0.0029,
        rot_z(0.0),
    );
    let cap = cylinder(
        p(l * 0.5 - 0.02, 0.0, 0.0),
        p(l * 0.5, 0.0, 0.0),
        0.0115,
        0.003,
    );
    Sdf::smooth_union(vec![tube.part(0), cap.part(1), crimp.part(2)], 0.003)
}

fn spoon(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.15, 0.175);
    let bl = c.vary(0.022, 0.027);
    let bw = bl * c.vary(0.65, 0.75);
    let x0 = -l * 0.5;
    let bx = l * 0.5 - bl;
    let handle_poly = vec![
        [x0, -0.006],
        [bx - bl * 0.6, -0.0028],
        [bx - bl * 0.6, 0.0028],
        [x0, 0.006],
    ];
    let handle = slab(handle_poly, 0.003, 0.0012, p(0.0, 0.0, 0.004), rot_z(0.0));
    let bowl = ellipsoid(p(bx, 0.0, 0.004), Vec3::new(bl, bw, 0.008), rot_z(0.0)).minus(
        ellipsoid(
            p(bx, 0.0, 0.0085),
            Vec3::new(bl - 0.0025, bw - 0.0025, 0.008),
            rot_z(0.0),
        ),
        0.001,
    );
    let bowl = clip(bowl, Vec3::z(), 0.0065);
    Sdf::smooth_union(vec![handle.part(0), bowl.part(1)], 0.003)
}

fn cup(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.085, 0.12);
    let rt = c.vary(0.035, 0.042);
    let rb = rt * c.vary(0.7, 0.8);
    let body = shell(0.0, 0.0, vec![[0.0, 0.0015], [rb, 0.0015], [rt, h]], 0.003);
    let rim = torus(p(0.0, 0.0, h), Vec3::z(), rt, 0.0025);
    Sdf::smooth_union(vec![body.part(0), rim.part(1)], 0.002)
}

fn dumbbell(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.19, 0.235);
    let hl = c.vary(0.10, 0.12).min(l - 0.06);
    let wr = c.vary(0.035, 0.045);
    let handle = cylinder(
        p(-hl * 0.5 - 0.004, 0.0, 0.0),
        p(hl * 0.5 + 0.004, 0.0, 0.0),
        0.016,
        0.0,
    );
    let wl = (l - hl) * 0.5;
    let weights = Sdf::Union(vec![
        cylinder(p(-l * 0.5, 0.0, 0.0), p(-l * 0.5 + wl, 0.0, 0.0), wr, 0.006),
        cylinder(p(l * 0.5 - wl, 0.0, 0.0), p(l * 0.5, 0.0, 0.0), wr, 0.006),
    ]);
    Sdf::smooth_union(vec![handle.part(0), weights.part(1)], 0.004)
}

fn spanner(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.17, 0.195);
    let hw = c.vary(0.008, 0.010);
    let x_head = l * 0.5 - 0.02;
    let x_ring = -l * 0.5 + 0.016;
    let handle = rbox(
        p((x_head + x_ring) * 0.5, 0.0, 0.0),
        Vec3::new((x_head - x_ring) * 0.5 - 0.014, hw, 0.003),
        0.0029,
        rot_z(0.0),
    );
    let jaw = cylinder(
        p(x_head, 0.0, -0.0035),
        p(x_head, 0.0, 0.0035),
        0.02,
        0.0015,
    )
    .minus(
        rbox(
            p(x_head + 0.015, 0.0, 0.0),
            Vec3::new(0.02, 0.0085, 0.01),
            0.001,
            rot_z(0.0),
        ),
        0.0,
    );
    let ring = torus(p(x_ring, 0.0, 0.0), Vec3::z(), 0.0115, 0.0042);
    Sdf::smooth_union(vec![handle.part(0), jaw.part(1), ring.part(2)], 0.004)
}

fn whistle(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.95, 1.1);
    let barrel = cylinder(
        p(0.0, -0.011 * s, 0.0),
        p(0.0, 0.011 * s, 0.0),
        0.0135 * s,
        0.003,
    );
    let mouth = rbox(
        p(0.024 * s, 0.0, 0.006 * s),
        Vec3::new(0.02 * s, 0.0095 * s, 0.0065 * s),
        0.003,
        rot_y(0.08),
    );
    let ring = torus(p(-0.019 * s, 0.0, 0.0), Vec3::y(), 0.0065 * s, 0.0022);
    Sdf::smooth_union(vec![barrel.part(0), mouth.part(1), ring.part(2)], 0.003)
}
