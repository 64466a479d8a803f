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
            2,
            0.004,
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
            2,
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
            2,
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
    let x0 = -l * 0.5;
    let head_hl = c.vary(0.011, 0.016);
    let head_hw = c.vary(0.005, 0.0072);
    let hx = l * 0.5 - head_hl - 0.001;
    // Angled necks raise the head above the grip; a few dip it.
    let lift = c.vary(-0.003, 0.009);
    let grip_r = c.vary(0.0055, 0.0095);
    let neck_r = c.vary(0.0036, 0.0048);
    let grip_end = x0 + l * c.vary(0.45, 0.62);
    let ub = c.vary(0.25, 0.6);
    let glen = grip_end - x0;
    let grip = revolve_along(p(x0, 0.0, 0.0), Vec3::x(), glen, move |t| {
        let u = t / glen;
        let r = grip_r * (0.8 + 0.2 * (-((u - ub) / 0.3).powi(2)).exp());
        (r + (neck_r - r) * smoothstep(0.7, 1.0, u)) * (0.55 + 0.45 * smoothstep(0.0, 0.006, t))
    });
    let neck_mid = 0.5 * (grip_end + hx - head_hl);
    let chain = Sdf::smooth_union(
        vec![
            grip,
            capsule_chain(
                &[
                    p(grip_end - 0.004, 0.0, 0.0),
                    p(neck_mid, 0.0, lift * 0.6),
                    p(hx - head_hl * 0.5, 0.0, lift),
                ],
                &[neck_r, neck_r, neck_r],
                0.004,
            ),
        ],
        0.004,
    );
    let bulge = 0.5 * (x0 + grip_end);
    let handle = if c.coin() {
        // A flat, wide ergonomic grip.
        Sdf::smooth_union(
            vec![
                chain,
                ellipsoid(
                    p(bulge, 0.0, 0.0),
                    Vec3::new(
                        (grip_end - x0) * 0.48,
                        grip_r * c.vary(1.2, 1.45),
                        grip_r * 0.8,
                    ),
                    rot_z(0.0),
                ),
            ],
            0.006,
        )
    } else {
        chain
    };
    let head_t = c.vary(0.0036, 0.0046);
    let head = if c.coin() {
        rbox(
            p(hx, 0.0, lift),
            Vec3::new(head_hl, head_hw, head_t),
            0.003,
            rot_z(0.0),
        )
    } else {
        ellipsoid(
            p(hx, 0.0, lift),
            Vec3::new(head_hl * 1.1, head_hw * 1.1, head_t),
            rot_z(0.0),
        )
    };
    let bh = c.vary(0.004, 0.0068);
    let bristles = rbox(
        p(hx, 0.0, lift + head_t * 0.7 + bh),
        Vec3::new(head_hl - 0.002, head_hw - 0.0006, bh),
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
    let l = c.size(0.15, 0.195);
    let x0 = -l * 0.5;
    let hl = l * c.vary(0.4, 0.56);
    let hr = c.vary(0.011, 0.018);
    let style = pick_style(c, 3);
    let handle = revolve_along(p(x0, 0.0, 0.0), Vec3::x(), hl, move |t| {
        let u = t / hl;
        let shape = match style {
            // Barrel.
            0 => 0.85 + 0.15 * (PI * u).sin(),
            // Thick at the back, tapering to the shaft.
            1 => 1.0 - 0.3 * smoothstep(0.2, 1.0, u),
            // Ergonomic: a waist between two bulges.
            _ => 0.88 + 0.12 * (2.0 * PI * u).cos(),
        };
        let end = smoothstep(0.0, 0.01, t) * smoothstep(hl, hl - 0.015, t);
        hr * shape * (0.6 + 0.4 * end)
    });
    let handle = if c.coin() {
        // A collar (bolster) where the shaft enters.
        Sdf::smooth_union(
            vec![
                handle,
                cylinder(
                    p(x0 + hl - 0.012, 0.0, 0.0),
                    p(x0 + hl - 0.004, 0.0, 0.0),
                    hr * 0.72,
                    0.002,
                ),
            ],
            0.002,
        )
    } else {
        handle
    };
    let sr = c.vary(0.0025, 0.004);
    let tl = c.vary(0.008, 0.013);
    let tip_x = l * 0.5 - tl;
    let shaft = cylinder(
        p(x0 + hl - 0.004, 0.0, 0.0),
        p(tip_x + 0.001, 0.0, 0.0),
        sr,
        0.0,
    );
    let tip = if c.coin() {
        // Flat blade: widens in y, thin in z.
        let tw = sr * c.vary(1.1, 1.5);
        slab(
            vec![[0.0, -sr], [tl, -tw], [tl, tw], [0.0, sr]],
            0.0035,
            0.001,
            p(tip_x, 0.0, 0.0),
            rot_z(0.0),
        )
    } else {
        // Cross (Phillips) tip: a blunt cone.
        revolve_along(
            p(tip_x - 0.001, 0.0, 0.0),
            Vec3::x(),
            tl + 0.001,
            move |t| sr - (sr - 0.0016) * smoothstep(0.0, tl + 0.001, t),
        )
    };
    Sdf::smooth_union(vec![handle.part(0), shaft.part(1), tip.part(2)], 0.002)
}

fn spatula(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.283, 0.305);
    let x0 = -l * 0.5;
    let head_l = c.vary(0.07, 0.12);
    let head_w = c.vary(0.05, 0.09);
    // Offset (cranked) turners hold the handle above the head.
    let rise = if c.coin() {
        c.vary(0.012, 0.03)
    } else {
        c.vary(0.0, 0.006)
    };
    let handle_l = c.vary(0.10, 0.15);
    let ht = c.vary(0.0065, 0.011);
    let hx1 = x0 + handle_l;
    let handle = if c.coin() {
        rbox(
            p(x0 + handle_l * 0.5, 0.0, rise),
            Vec3::new(handle_l * 0.5, ht * c.vary(1.2, 1.6), ht * 0.75),
            ht * 0.6,
            rot_z(0.0),
        )
    } else {
        capsule_chain(
            &[
                p(x0 + ht, 0.0, rise),
                p(x0 + handle_l * 0.4, 0.0, rise),
                p(hx1, 0.0, rise),
            ],
            &[ht, ht, ht * 0.75],
            0.004,
        )
    };
    let head_x0 = l * 0.5 - head_l;
    let neck = capsule(
        p(hx1 - 0.004, 0.0, rise),
        p(head_x0 + 0.006, 0.0, 0.001),
        c.vary(0.0045, 0.006),
    );
    let (a, w) = (head_l * 0.5, head_w * 0.5);
    let poly = match pick_style(c, 3) {
        0 => rounded_rect(a, w, c.vary(0.006, 0.02)),
        // Wider towards the front edge.
        1 => vec![[-a, -w * 0.75], [a, -w], [a, w], [-a, w * 0.75]],
        // Fish slice: a slanted front edge.
        _ => {
            let s = head_l * c.vary(0.15, 0.3);
            vec![[-a, -w * 0.8], [a - s, -w], [a, w], [-a, w * 0.8]]
        }
    };
    let mut head = slab(poly, 0.004, 0.0015, p(head_x0 + a, 0.0, 0.0), rot_z(0.0));
    if c.coin() {
        let slots: Vec<Sdf> = (0..3)
            .map(|i| {
                rbox(
                    p(
                        head_x0 + a + head_l * 0.05,
                        (i as Real - 1.0) * w * 0.5,
                        0.0,
                    ),
                    Vec3::new(head_l * 0.25, 0.003, 0.01),
                    0.0025,
                    rot_z(0.0),
                )
            })
            .collect();
        head = head.minus(Sdf::Union(slots), 0.0);
    }
    Sdf::smooth_union(vec![handle.part(0), neck.part(1), head.part(2)], 0.004)
}

fn frying_pan(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.17, 0.195);
    let r = d * 0.5;
    let h = c.vary(0.028, 0.058);
    // Flat-floor radius: a sloped skillet wall vs an upright saute wall.
    let floor = r * c.vary(0.62, 0.88);
    let knee = [floor + (r - floor) * 0.4, h * 0.3];
    let pan = shell(
        0.0,
        0.0,
        vec![[0.0, 0.002], [floor, 0.002], knee, [r, h]],
        0.004,
    );
    // The wall's radius at height z (upper segment).
    let wall_r = |z: Real| knee[0] + (r - knee[0]) * ((z - knee[1]) / (h - knee[1]));
    let za = h * 0.72;
    let start = p(wall_r(za) - 0.002, 0.0, za);
    let rise = c.vary(0.06, 0.38);
    let dir = Vec3::new(rise.cos(), 0.0, rise.sin());
    let hl = c.size(0.13, 0.145) + c.vary(-0.008, 0.008);
    let b0 = start + dir * 0.03;
    let b1 = b0 + dir * hl;
    let handle = match pick_style(c, 3) {
        // Flat riveted bar.
        0 => Sdf::smooth_union(
            vec![
                capsule(start, b0, 0.008),
                flat_bar(b0, b1, c.vary(0.011, 0.015), 0.008, 0.006),
            ],
            0.006,
        ),
        // Round tube, thicker towards the end.
        1 => capsule_chain(
            &[start, b0, b0 + dir * (hl * 0.5), b1],
            &[0.008, 0.009, 0.011, 0.012],
            0.006,
        ),
        // Steel strap ending in a hanging loop.
        _ => {
            let loop_c = b1 - dir * 0.012;
            Sdf::smooth_union(
                vec![
                    capsule(start, b0, 0.0075),
                    flat_bar(b0, loop_c - dir * 0.008, 0.01, 0.006, 0.005),
                    torus(
                        loop_c,
                        Vec3::new(-rise.sin(), 0.0, rise.cos()),
                        0.011,
                        0.0055,
                    ),
                ],
                0.005,
            )
        }
    };
    Sdf::smooth_union(vec![pan.part(0), handle.part(1)], 0.004)
}

fn kettle(c: &mut ShapeCtx<'_>) -> Sdf {
    // Total height to the lid knob (the tested z extent is 15-25 cm).
    let top = c.size(0.17, 0.2);
    // Widths scale with the height.
    let k = top / 0.185;
    let style = pick_style(c, 3);
    let knob = c.vary(0.014, 0.022);
    let (body, hb, r_at): (Sdf, Real, Box<dyn Fn(Real) -> Real>) = match style {
        // Electric jug: a tall straight or tapering cylinder.
        0 => {
            let rb = c.vary(0.06, 0.075) * k;
            let taper = c.vary(0.0, 0.16);
            let hb = top - knob - 0.006;
            let f = move |z: Real| {
                rb * (1.0 - taper * z / hb) - 0.005 * (1.0 - smoothstep(0.0, 0.008, z))
            };
            (
                revolve(0.0, 0.0, 0.0, hb, f),
                hb,
                Box::new(f) as Box<dyn Fn(Real) -> Real>,
            )
        }
        // Stovetop dome: wide, low, narrowing to the lid.
        1 => {
            let rb = c.vary(0.08, 0.095) * k;
            let hb = top * c.vary(0.55, 0.62);
            let f = move |z: Real| {
                let u = z / hb;
                rb * (1.0 - 0.45 * u * u) - 0.006 * (1.0 - smoothstep(0.0, 0.009, z))
            };
            (
                revolve(0.0, 0.0, 0.0, hb, f),
                hb,
                Box::new(f) as Box<dyn Fn(Real) -> Real>,
            )
        }
        // Gooseneck pour-over: straight squat cylinder.
        _ => {
            let rb = c.vary(0.056, 0.068) * k;
            let hb = top - knob - 0.006;
            let f = move |z: Real| {
                let u = z / hb;
                rb * (1.0 - 0.12 * smoothstep(0.75, 1.0, u))
                    - 0.005 * (1.0 - smoothstep(0.0, 0.008, z))
            };
            (
                revolve(0.0, 0.0, 0.0, hb, f),
                hb,
                Box::new(f) as Box<dyn Fn(Real) -> Real>,
            )
        }
    };
    let rt = r_at(hb);
    let lid_r = rt * if style == 1 { 0.5 } else { 0.72 };
    let lid = Sdf::smooth_union(
        vec![
            cylinder(
                p(0.0, 0.0, hb - 0.004),
                p(0.0, 0.0, hb + 0.006),
                lid_r,
                0.003,
            ),
            cylinder(
                p(0.0, 0.0, hb),
                p(0.0, 0.0, hb + 0.006 + knob),
                c.vary(0.008, 0.012),
                0.004,
            ),
        ],
        0.004,
    );
    let spout = match style {
        0 => {
            // A short pouring lip near the top.
            let r0 = r_at(hb * 0.8);
            capsule_chain(
                &[
                    p(r0 * 0.8, 0.0, hb * 0.8),
                    p(r0 + 0.018, 0.0, hb * 0.9),
                    p(r0 + 0.03, 0.0, hb * 0.95),
                ],
                &[0.016, 0.012, 0.009],
                0.002,
            )
        }
        1 => {
            let r0 = r_at(hb * 0.3);
            let sl = c.vary(0.05, 0.07) * k;
            capsule_chain(
                &[
                    p(r0 * 0.8, 0.0, hb * 0.3),
                    p(r0 + sl * 0.5, 0.0, hb * 0.6),
                    p(r0 + sl, 0.0, hb * 0.95),
                ],
                &[0.016, 0.012, 0.009],
                0.002,
            )
        }
        _ => {
            // Long thin gooseneck from the bottom.
            let r0 = r_at(0.03);
            let reach = c.vary(0.055, 0.075) * k;
            capsule_chain(
                &[
                    p(r0 * 0.8, 0.0, 0.03),
                    p(r0 + reach * 0.3, 0.0, hb * 0.4),
                    p(r0 + reach * 0.6, 0.0, hb * 0.85),
                    p(r0 + reach * 0.85, 0.0, hb * 1.0),
                    p(r0 + reach, 0.0, hb * 0.96),
                ],
                &[0.0095, 0.0075, 0.0065, 0.006, 0.006],
                0.004,
            )
        }
    };
    let hr = c.vary(0.0095, 0.0115);
    let handle = if style == 1 {
        // A bridge over the top, set towards the back.
        let xf = rt * 0.82;
        let xb = -rt * 0.85;
        let zt = hb + knob + c.vary(0.035, 0.05);
        capsule_chain(
            &[
                p(xf, 0.0, hb - 0.012),
                p(xf - 0.006, 0.0, zt),
                p(xb + 0.006, 0.0, zt),
                p(xb, 0.0, hb - 0.012),
            ],
            &[hr, hr, hr, hr],
            0.012,
        )
    } else if c.coin() {
        // D-shaped side handle.
        let (z0, z1) = (hb * c.vary(0.15, 0.3), hb * c.vary(0.78, 0.9));
        let off = c.vary(0.03, 0.04);
        let (ra, rb2) = (r_at(z0), r_at(z1));
        let xg = -(ra.max(rb2) + off);
        capsule_chain(
            &[
                p(-ra + 0.004, 0.0, z0),
                p(xg, 0.0, z0 + 0.01),
                p(xg, 0.0, z1 - 0.01),
                p(-rb2 + 0.004, 0.0, z1),
            ],
            &[hr, hr, hr, hr],
            0.012,
        )
    } else {
        // C-shaped loop.
        let zc = hb * c.vary(0.5, 0.6);
        let rc = r_at(zc);
        clip(
            torus(p(-rc * 0.9, 0.0, zc), Vec3::y(), hb * c.vary(0.3, 0.36), hr),
            Vec3::x(),
            -rc * 0.78,
        )
    };
    Sdf::smooth_union(
        vec![body.part(0), handle.part(1), spout.part(2), lid.part(3)],
        0.008,
    )
}

fn spray_bottle(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.215, 0.235);
    let r = c.vary(0.03, 0.042);
    let bz = h * c.vary(0.6, 0.68);
    let collar_r = c.vary(0.013, 0.017);
    let body = match pick_style(c, 3) {
        // Round with a neck.
        0 => revolve(0.0, 0.0, 0.0, bz, |z| {
            let neck = 1.0 - (1.0 - collar_r / r) * smoothstep(bz - 0.03, bz, z);
            r * neck - 0.004 * (1.0 - smoothstep(0.0, 0.006, z))
        }),
        // Waisted grip.
        1 => revolve(0.0, 0.0, 0.0, bz, |z| {
            let u = z / bz;
            let waist = 1.0 - 0.16 * (-((u - 0.5) / 0.18).powi(2)).exp();
            let neck = 1.0 - (1.0 - collar_r / r) * smoothstep(bz - 0.03, bz, z);
            r * waist * neck - 0.004 * (1.0 - smoothstep(0.0, 0.006, z))
        }),
        // Flat oval bottle with a short neck.
        _ => Sdf::smooth_union(
            vec![
                rbox(
                    p(0.0, 0.0, (bz - 0.015) * 0.5),
                    Vec3::new(r * 1.05, r * 0.62, (bz - 0.015) * 0.5),
                    r * 0.5,
                    rot_z(0.0),
                ),
                cylinder(p(0.0, 0.0, bz - 0.03), p(0.0, 0.0, bz), collar_r, 0.0),
            ],
            0.01,
        ),
    };
    let zb = bz + c.vary(0.02, 0.035);
    let hz = (h - zb) * 0.5;
    let hlx = c.vary(0.024, 0.036);
    let hcx = c.vary(0.0, 0.012);
    let hy = c.vary(0.013, 0.018);
    let head = Sdf::smooth_union(
        vec![
            cylinder(
                p(0.0, 0.0, bz - 0.006),
                p(0.0, 0.0, zb + 0.006),
                collar_r,
                0.002,
            ),
            rbox(
                p(hcx, 0.0, zb + hz),
                Vec3::new(hlx, hy, hz),
                c.vary(0.006, 0.012),
                rot_z(0.0),
            ),
        ],
        0.004,
    );
    let xf = hcx + hlx;
    let tl = c.vary(0.014, 0.021);
    let th = c.vary(-0.4, 0.05);
    let attach = p(xf - 0.008, 0.0, zb + 0.004);
    let axis = Vec3::new(th.sin(), 0.0, th.cos());
    let trigger = rbox(
        attach - axis * tl,
        Vec3::new(0.0055, 0.008, tl),
        0.004,
        rot_y(th),
    );
    let nl = c.vary(0.008, 0.02);
    let nz = zb + hz * c.vary(1.0, 1.4);
    let nozzle = cylinder(
        p(xf - 0.004, 0.0, nz),
        p(xf + nl, 0.0, nz),
        c.vary(0.0055, 0.0075),
        0.002,
    );
    Sdf::smooth_union(
        vec![body.part(0), head.part(1), trigger.part(2), nozzle.part(3)],
        0.004,
    )
}

fn remote_control(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.16, 0.185);
    let w = c.vary(0.019, 0.03);
    let t = c.vary(0.0075, 0.012);
    let a = l * 0.5;
    let plan = match pick_style(c, 3) {
        0 => rounded_rect(a, w, c.vary(0.004, 0.012)),
        // Narrower at the back.
        1 => {
            let wb = w * c.vary(0.6, 0.8);
            vec![
                [-a, -wb],
                [a - 0.01, -w],
                [a, -w + 0.01],
                [a, w - 0.01],
                [a - 0.01, w],
                [-a, wb],
            ]
        }
        // Long rounded ends (streaming remotes).
        _ => rounded_rect(a, w, w * 0.95),
    };
    let mut body = vec![slab(plan, 2.0 * t, t * 0.8, p(0.0, 0.0, 0.0), rot_z(0.0))];
    if c.coin() {
        // A battery bulge under the back.
        body.push(rbox(
            p(-a * 0.45, 0.0, -t * 0.5),
            Vec3::new(a * 0.4, w * 0.7, t * 0.9),
            t * 0.8,
            rot_z(0.0),
        ));
    }
    let br = c.vary(0.0033, 0.0045);
    let rows = 3 + pick_style(c, 4);
    let cols = 2 + usize::from(w > 0.024 && c.coin());
    let pitch = c.vary(0.012, 0.018);
    let front = a - c.vary(0.012, 0.02);
    let mut buttons = Vec::new();
    let pad = c.coin();
    let first = if pad {
        // A direction pad: a ring round a centre button.
        let pr = (w * 0.6).min(0.014);
        buttons.push(torus(p(front - pr, 0.0, t - 0.001), Vec3::z(), pr, 0.003));
        buttons.push(cylinder(
            p(front - pr, 0.0, t - 0.002),
            p(front - pr, 0.0, t + 0.0025),
            pr * 0.45,
            0.0015,
        ));
        front - 2.0 * pr - pitch
    } else {
        buttons.push(cylinder(
            p(front, 0.0, t - 0.002),
            p(front, 0.0, t + 0.0025),
            0.006,
            0.002,
        ));
        front - pitch
    };
    let rows = rows.min(((first + a * 0.2) / pitch) as usize + 1);
    let col_pitch = if cols == 3 { w * 0.6 } else { w * 0.8 };
    for i in 0..rows {
        for j in 0..cols {
            let y = (j as Real - (cols as Real - 1.0) * 0.5) * col_pitch;
            buttons.push(sphere(p(first - pitch * i as Real, y, t - 0.0012), br));
        }
    }
    Sdf::smooth_union(
        vec![
            Sdf::smooth_union(body, 0.006).part(0),
            Sdf::Union(buttons).part(1),
        ],
        0.002,
    )
}

fn table_tennis_bat(c: &mut ShapeCtx<'_>) -> Sdf {
    let br = c.size(0.073, 0.079);
    let ax = c.vary(0.9, 1.02);
    // Superellipse exponent: rounder vs squarer blades.
    let e = c.vary(2.0, 2.7);
    let ellipse: Vec<[Real; 2]> = (0..48)
        .map(|i| 2.0 * PI * i as Real / 48.0)
        .map(|a| {
            let (ca, sa) = (a.cos(), a.sin());
            [
                br * ax * ca.signum() * ca.abs().powf(2.0 / e),
                br * sa.signum() * sa.abs().powf(2.0 / e),
            ]
        })
        .collect();
    let bt = c.vary(0.0065, 0.01);
    let bz = br * 0.6;
    // Local z (thickness) to world y.
    let blade = slab(ellipse, bt, 0.003, p(0.0, 0.0, bz), rot_x(PI / 2.0));
    let hl = c.vary(0.09, 0.105);
    let hw = c.vary(0.012, 0.016);
    let hy = c.vary(0.0105, 0.013);
    let z1 = bz - br + 0.014;
    let z0 = z1 - hl;
    let mut handle = vec![rbox(
        p(0.0, 0.0, 0.5 * (z0 + z1)),
        Vec3::new(hw, hy, hl * 0.5),
        0.009,
        rot_z(0.0),
    )];
    match pick_style(c, 3) {
        // Flared end.
        0 => handle.push(rbox(
            p(0.0, 0.0, z0 + hl * 0.15),
            Vec3::new(hw * c.vary(1.2, 1.4), hy * 1.05, hl * 0.15),
            0.009,
            rot_z(0.0),
        )),
        // Anatomic bulge in the middle.
        1 => handle.push(ellipsoid(
            p(0.0, 0.0, z0 + hl * 0.45),
            Vec3::new(hw * c.vary(1.2, 1.4), hy * 1.1, hl * 0.3),
            rot_z(0.0),
        )),
        // Straight.
        _ => {}
    }
    Sdf::smooth_union(
        vec![blade.part(0), Sdf::smooth_union(handle, 0.01).part(1)],
        0.006,
    )
}

fn lipstick(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.074, 0.086);
    let r = c.vary(0.008, 0.0115);
    let hc = h * c.vary(0.5, 0.68);
    let case = match pick_style(c, 3) {
        0 => cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, hc), r, 0.0015),
        // Square case.
        1 => rbox(
            p(0.0, 0.0, hc * 0.5),
            Vec3::new(r * 0.92, r * 0.92, hc * 0.5),
            0.002,
            rot_z(0.0),
        ),
        // Tapered case, wider at the base.
        _ => revolve(0.0, 0.0, 0.0, hc, move |z| {
            r * (1.1 - 0.2 * z / hc) - 0.0015 * (1.0 - smoothstep(0.0, 0.002, z))
        }),
    };
    let mut case_parts = vec![case];
    let rb = r * c.vary(0.62, 0.78);
    let mut z_b = hc - 0.002;
    if c.coin() {
        // The inner sleeve, twisted up above the case.
        let sl = c.vary(0.006, 0.014);
        case_parts.push(cylinder(
            p(0.0, 0.0, hc - 0.003),
            p(0.0, 0.0, hc + sl),
            rb + 0.0012,
            0.001,
        ));
        z_b = hc + sl - 0.002;
    }
    let sx = c.vary(0.35, 0.9);
    let bl = (h - z_b).max(2.0 * sx * rb + 0.008);
    let bullet = clip(
        cylinder(p(0.0, 0.0, z_b), p(0.0, 0.0, z_b + bl), rb, 0.0015),
        Vec3::new(sx, 0.0, 1.0),
        z_b + bl - sx * rb,
    );
    Sdf::smooth_union(vec![Sdf::Union(case_parts).part(0), bullet.part(1)], 0.0015)
}

fn toothpaste(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.16, 0.185);
    let w = c.vary(0.019, 0.029);
    let x0 = -l * 0.5;
    let flip = c.coin();
    let cap_l = if flip {
        c.vary(0.018, 0.026)
    } else {
        c.vary(0.012, 0.02)
    };
    let tl = l - cap_l - 0.01;
    let fullness = c.vary(0.5, 0.7);
    let ramp = c.vary(0.4, 0.7);
    let tube = revolve_along(p(x0 + 0.012, 0.0, 0.0), Vec3::x(), tl, move |t| {
        let s = smoothstep(0.0, tl * ramp, t);
        let nose = 1.0 - 0.35 * smoothstep(tl - 0.015, tl, t);
        (0.006 + (w * fullness - 0.006) * s.sqrt()).min(w * fullness) * nose
    });
    // The tube flattens gradually towards the crimp.
    let flat_l = c.vary(0.05, 0.09);
    let tube = Sdf::smooth_union(
        vec![
            tube,
            slab(
                vec![
                    [x0 + 0.004, -w],
                    [x0 + flat_l, -w * fullness * 0.9],
                    [x0 + flat_l, w * fullness * 0.9],
                    [x0 + 0.004, w],
                ],
                0.011,
                0.005,
                p(0.0, 0.0, 0.0),
                rot_z(0.0),
            ),
        ],
        0.012,
    );
    let crimp_l = c.vary(0.006, 0.01);
    let crimp = rbox(
        p(x0 + crimp_l, 0.0, 0.0),
        Vec3::new(crimp_l, w + 0.002, 0.003),
        0.0029,
        rot_z(0.0),
    );
    let cx0 = l * 0.5 - cap_l;
    let cap = if flip {
        // A wide flip-top cap the tube stands on.
        rbox(
            p(cx0 + cap_l * 0.5, 0.0, 0.0),
            Vec3::new(cap_l * 0.5, w * c.vary(0.6, 0.8), w * c.vary(0.4, 0.55)),
            0.004,
            rot_z(0.0),
        )
    } else {
        cylinder(
            p(cx0, 0.0, 0.0),
            p(l * 0.5, 0.0, 0.0),
            c.vary(0.008, 0.012),
            0.003,
        )
    };
    Sdf::smooth_union(vec![tube.part(0), cap.part(1), crimp.part(2)], 0.003)
}

fn spoon(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.14, 0.185);
    let bl = c.vary(0.02, 0.033);
    // Oval dessert spoons vs round soup spoons.
    let bw = bl * c.vary(0.58, 0.88);
    let bd = c.vary(0.0065, 0.01);
    let x0 = -l * 0.5;
    let bx = l * 0.5 - bl;
    let xn = bx - bl * 0.92;
    let w_end = c.vary(0.005, 0.0115);
    let w_neck = c.vary(0.0026, 0.0036);
    let w_mid = w_neck + (w_end - w_neck) * c.vary(0.3, 0.9);
    let xm = x0 + (xn - x0) * 0.35;
    let handle_poly = vec![
        [x0, -w_end * 0.8],
        [x0 + 0.01, -w_end],
        [xm, -w_mid],
        [xn, -w_neck],
        [xn + 0.003, -w_neck],
        [xn + 0.003, w_neck],
        [xn, w_neck],
        [xm, w_mid],
        [x0 + 0.01, w_end],
        [x0, w_end * 0.8],
    ];
    let handle = slab(handle_poly, 0.003, 0.0012, p(0.0, 0.0, 0.004), rot_z(0.0));
    // The handle rises towards its end (turned about the neck).
    let lift = c.vary(0.0, 0.2);
    let handle = turned_about(handle, p(xn, 0.0, 0.004), rot_y(lift), Vec3::zeros());
    let bowl = ellipsoid(p(bx, 0.0, 0.004), Vec3::new(bl, bw, bd), rot_z(0.0)).minus(
        ellipsoid(
            p(bx, 0.0, 0.0045 + bd * 0.5),
            Vec3::new(bl - 0.0025, bw - 0.0025, bd),
            rot_z(0.0),
        ),
        0.001,
    );
    let bowl = clip(bowl, Vec3::z(), 0.0065);
    Sdf::smooth_union(vec![handle.part(0), bowl.part(1)], 0.003)
}

fn cup(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.085, 0.12);
    let rt = c.size(0.034, 0.041) + c.vary(-0.003, 0.003);
    let style = pick_style(c, 3);
    let taper = match style {
        0 => c.vary(0.88, 1.0),
        1 => c.vary(0.6, 0.75),
        _ => c.vary(0.68, 0.8),
    };
    let belly = c.vary(1.12, 1.25);
    let rb = rt * taper;
    let radius = move |u: Real| match style {
        // Stemless glass: bulging belly, narrower mouth.
        2 => {
            let rm = rt * belly;
            if u < 0.4 {
                rb + (rm - rb) * (1.0 - (1.0 - u / 0.4).powi(2))
            } else {
                rm + (rt - rm) * ((u - 0.4) / 0.6).powi(2)
            }
        }
        _ => rb + (rt - rb) * u,
    };
    let mut curve = vec![[0.0, 0.0015], [rb - 0.004, 0.0015]];
    for i in 0..=10 {
        let u = i as Real / 10.0;
        curve.push([radius(u), 0.0055 + (h - 0.0055) * u]);
    }
    let mut body = vec![shell(0.0, 0.0, curve, 0.003)];
    if style != 2 && c.coin() {
        // A heavy base.
        body.push(cylinder(
            p(0.0, 0.0, 0.0),
            p(0.0, 0.0, c.vary(0.006, 0.012)),
            rb - 0.002,
            0.002,
        ));
    }
    let rim = torus(p(0.0, 0.0, h), Vec3::z(), rt, 0.0025);
    Sdf::smooth_union(
        vec![Sdf::smooth_union(body, 0.002).part(0), rim.part(1)],
        0.002,
    )
}

fn dumbbell(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.19, 0.235);
    let hl = c.vary(0.095, 0.125).min(l - 0.06);
    let hr = c.vary(0.013, 0.018);
    let wr = c.size(0.035, 0.044) + c.vary(-0.003, 0.003);
    let handle = cylinder(
        p(-hl * 0.5 - 0.004, 0.0, 0.0),
        p(hl * 0.5 + 0.004, 0.0, 0.0),
        hr,
        0.0,
    );
    let wl = (l - hl) * 0.5;
    let style = pick_style(c, 4);
    let hex_rot = c.vary(0.0, PI / 3.0);
    let mut weights = Vec::new();
    for s in [-1.0, 1.0] {
        let xi = s * hl * 0.5;
        let xo = s * l * 0.5;
        let xm = 0.5 * (xi + xo);
        match style {
            // Hexagonal rubber heads.
            0 => {
                let hex: Vec<[Real; 2]> = (0..6)
                    .map(|k| hex_rot + PI / 3.0 * k as Real)
                    .map(|a| [wr * a.cos(), wr * a.sin()])
                    .collect();
                weights.push(slab(hex, wl, 0.004, p(xm, 0.0, 0.0), rot_y(PI / 2.0)));
            }
            // Round heads.
            1 => weights.push(cylinder(p(xi, 0.0, 0.0), p(xo, 0.0, 0.0), wr, 0.006)),
            // Stacked plates, largest inside, and a collar.
            2 => {
                let n = 3;
                let pl = (wl - 0.012) / n as Real;
                for k in 0..n {
                    let a = xi + s * pl * k as Real;
                    let rk = wr * (1.0 - 0.16 * k as Real);
                    weights.push(cylinder(p(a, 0.0, 0.0), p(a + s * pl, 0.0, 0.0), rk, 0.002));
                }
                weights.push(cylinder(
                    p(xo - s * 0.013, 0.0, 0.0),
                    p(xo, 0.0, 0.0),
                    hr + 0.006,
                    0.002,
                ));
            }
            // Soft rounded (neoprene) heads.
            _ => weights.push(cylinder(p(xi, 0.0, 0.0), p(xo, 0.0, 0.0), wr, wr * 0.5)),
        }
    }
    Sdf::smooth_union(vec![handle.part(0), Sdf::Union(weights).part(1)], 0.004)
}

fn spanner(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.15, 0.195);
    // Half the nut size the ends fit (larger spanners fit larger nuts).
    let s = c.size(0.0045, 0.0072) + c.vary(-0.0008, 0.0008);
    let jr = s + c.vary(0.008, 0.011);
    let t = c.vary(0.0025, 0.0035);
    let hw = c.vary(0.006, 0.0105);
    let x_head = l * 0.5 - jr;
    let rr_major = s + c.vary(0.0025, 0.0045);
    let rr_minor = c.vary(0.0038, 0.005);
    let x_ring = -l * 0.5 + rr_major + rr_minor;
    // The jaw is set at 15 degrees to the handle on many spanners.
    let jaw_angle = if c.coin() { 0.26 } else { 0.0 };
    let jaw_local = cylinder(
        p(0.0, 0.0, -t - 0.0005),
        p(0.0, 0.0, t + 0.0005),
        jr,
        0.0015,
    )
    .minus(
        rbox(
            p(jr * 0.5 + 0.006 - s * 0.2, 0.0, 0.0),
            Vec3::new(jr * 0.5 + 0.006, s, 0.01),
            0.001,
            rot_z(0.0),
        ),
        0.0,
    );
    let jaw = turned_about(
        jaw_local,
        p(0.0, 0.0, 0.0),
        rot_z(jaw_angle),
        Vec3::new(x_head, 0.0, 0.0),
    );
    // Offset (cranked) ring ends sit above the handle plane.
    let dz = if c.coin() { c.vary(0.006, 0.012) } else { 0.0 };
    let ring = if c.coin() {
        torus(p(x_ring, 0.0, dz), Vec3::z(), rr_major, rr_minor)
    } else {
        cylinder(
            p(x_ring, 0.0, dz - t - 0.0005),
            p(x_ring, 0.0, dz + t + 0.0005),
            rr_major + rr_minor,
            0.0012,
        )
        .minus(
            cylinder(
                p(x_ring, 0.0, dz - 0.01),
                p(x_ring, 0.0, dz + 0.01),
                rr_major - rr_minor,
                0.0,
            ),
            0.0,
        )
    };
    let taper = c.vary(0.75, 1.0);
    let xa = x_ring + rr_major;
    let xb = x_head - jr * 0.6;
    let xk = xa + (xb - xa) * 0.22;
    let mut handle = vec![slab(
        vec![[xk, -hw * taper], [xb, -hw], [xb, hw], [xk, hw * taper]],
        2.0 * t,
        0.0024,
        p(0.0, 0.0, 0.0),
        rot_z(0.0),
    )];
    handle.push(flat_bar(
        p(xa, 0.0, dz),
        p(xk + 0.004, 0.0, 0.0),
        hw * taper,
        t,
        0.0024,
    ));
    Sdf::smooth_union(
        vec![
            Sdf::smooth_union(handle, 0.004).part(0),
            jaw.part(1),
            ring.part(2),
        ],
        0.004,
    )
}

fn whistle(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.95, 1.1);
    let br = c.vary(0.012, 0.0155) * s;
    let bw = c.vary(0.009, 0.013) * s;
    let barrel = match pick_style(c, 3) {
        0 => cylinder(p(0.0, -bw, 0.0), p(0.0, bw, 0.0), br, 0.003),
        // Pea-shaped, rounded all over.
        1 => ellipsoid(
            p(0.0, 0.0, 0.0),
            Vec3::new(br * 1.05, bw * 1.15, br),
            rot_z(0.0),
        ),
        // Boxy plastic barrel.
        _ => rbox(
            p(0.0, 0.0, 0.0),
            Vec3::new(br, bw, br * 0.9),
            0.005,
            rot_z(0.0),
        ),
    };
    let ml = c.vary(0.016, 0.024) * s;
    let mh = c.vary(0.005, 0.0075) * s;
    let mw = bw * c.vary(0.7, 0.9);
    let tilt = c.vary(0.0, 0.2);
    let mouth = rbox(
        p(br * 0.15 + ml, 0.0, br * 0.85 - mh),
        Vec3::new(ml, mw, mh),
        0.003,
        rot_y(tilt),
    );
    let ring_r = c.vary(0.0055, 0.008) * s;
    let psi = c.vary(0.0, 0.9);
    let dc = br + ring_r * 0.7;
    let ring = torus(
        p(-dc * psi.cos(), 0.0, dc * psi.sin()),
        Vec3::y(),
        ring_r,
        0.0022,
    );
    Sdf::smooth_union(vec![barrel.part(0), mouth.part(1), ring.part(2)], 0.003)
}

/// A flat bar from `a` to `b` (local x along `b - a`, local y kept along world y when `b - a`
/// lies in the xz plane) of half width `hw` (y) and half thickness `ht` (z).
fn flat_bar(
    a: odg_core::math::Point3,
    b: odg_core::math::Point3,
    hw: Real,
    ht: Real,
    rounding: Real,
) -> Sdf {
    let d = b - a;
    let rot = odg_core::math::UnitQuat::rotation_between(&Vec3::x(), &d)
        .unwrap_or_else(odg_core::math::UnitQuat::identity);
    rbox(
        odg_core::math::Point3::from((a.coords + b.coords) * 0.5),
        Vec3::new(d.norm() * 0.5, hw, ht),
        rounding,
        rot,
    )
}

/// `s` moved rigidly: rotated by `rot` about `pivot`, then shifted by `shift`.
fn turned_about(
    s: Sdf,
    pivot: odg_core::math::Point3,
    rot: odg_core::math::UnitQuat,
    shift: Vec3,
) -> Sdf {
    let t = pivot.coords - (rot * pivot.coords) + shift;
    Sdf::Transformed {
        object_from_local: odg_core::math::Iso3::from_parts(t.into(), rot),
        body: Box::new(s),
    }
}

/// One of `n` styles, uniformly.
fn pick_style(c: &mut ShapeCtx<'_>, n: usize) -> usize {
    (c.vary(0.0, n as Real) as usize).min(n - 1)
}
