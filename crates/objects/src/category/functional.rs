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
            3,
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
            "z up, spout towards +x, handle towards -x (a side loop, or arching over the lid \
             from the back shoulder to the front one)",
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

/// The solid `make(s)` builds, scaled (through `s`, a length factor) so that its maximum
/// diagonal is `target` metres: `make` is called twice, once at `s = 1` to measure. Shape
/// variety then does not blur the size classes, which the diagonal alone decides.
fn fit_diagonal(target: Real, make: impl Fn(Real) -> Sdf) -> Sdf {
    let d1 = crate::pool::max_diagonal_of_sdf(&make(1.0));
    make(target / d1)
}

/// A tube of radius `r` along the polyline `pts` (sharp union of capsules).
fn tube(pts: &[odg_core::math::Point3], r: Real) -> Sdf {
    Sdf::Union(pts.windows(2).map(|w| capsule(w[0], w[1], r)).collect())
}

fn bottle(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.18, 0.225);
    let r = c.vary(0.027, 0.038);
    let neck_r = c.vary(0.010, 0.016).min(r * 0.55);
    let cap_h = c.vary(0.015, 0.03);
    let cap_r = neck_r + c.vary(0.0015, 0.006);
    let shoulder_z = h * c.vary(0.42, 0.72);
    let neck_z = (shoulder_z + h * c.vary(0.07, 0.25)).min(h - cap_h - 0.01);
    // Body profile: straight, waisted grip, barrel, or tapering towards the shoulder.
    let kind = (c.vary(0.0, 4.0) as usize).min(3);
    let w = c.vary(0.06, 0.16);
    let body_r = move |z: Real| -> Real {
        let t = (z / shoulder_z).clamp(0.0, 1.0);
        let f = match kind {
            0 => 1.0,
            1 => 1.0 - w * (PI * t).sin(),
            2 => 1.0 - w * 0.7 + w * 0.7 * (PI * t).sin(),
            _ => 1.0 - w * 0.8 * t,
        };
        r * f
    };
    // Shoulder: round (quarter ellipse) to conical.
    let round = c.vary(0.0, 1.0);
    let rs = body_r(shoulder_z);
    let body = revolve(0.0, 0.0, 0.0, shoulder_z, |z| {
        body_r(z) - 0.004 * (1.0 - smoothstep(0.0, 0.006, z))
    });
    let neck = revolve(0.0, 0.0, shoulder_z - 0.004, h - cap_h + 0.002, |z| {
        let t = ((z - shoulder_z) / (neck_z - shoulder_z)).clamp(0.0, 1.0);
        let f = round * (1.0 - t * t).max(0.0).sqrt() + (1.0 - round) * (1.0 - t);
        neck_r + (rs - neck_r) * f
    });
    let cap = cylinder(p(0.0, 0.0, h - cap_h), p(0.0, 0.0, h), cap_r, 0.002);
    Sdf::smooth_union(vec![body.part(0), neck.part(1), cap.part(2)], 0.003)
}

/// `z` on the polyline `line` (ordered by increasing radius) at radius `r`.
fn polyline_z_at(line: &[[Real; 2]], r: Real) -> Real {
    for w in line.windows(2) {
        if r <= w[1][0] && w[1][0] > w[0][0] {
            let t = ((r - w[0][0]) / (w[1][0] - w[0][0])).clamp(0.0, 1.0);
            return w[0][1] + (w[1][1] - w[0][1]) * t;
        }
    }
    line[line.len() - 1][1]
}

fn bowl(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.10, 0.22);
    let rr = d * 0.5;
    let h = d * c.vary(0.24, 0.5);
    let z0 = 0.006;
    let rb = rr * c.vary(0.25, 0.5);
    // Profile: rounded (power curve), flared cone, or a round bottom with steep walls.
    let kind = (c.vary(0.0, 3.0) as usize).min(2);
    let expo = c.vary(1.6, 2.6);
    let curve: Vec<[Real; 2]> = match kind {
        0 => (0..=16)
            .map(|i| i as Real / 16.0)
            .map(|t| [rr * t, z0 + (h - z0) * t.powf(expo)])
            .collect(),
        1 => std::iter::once([0.0, z0])
            .chain(
                (0..=8)
                    .map(|i| i as Real / 8.0)
                    .map(|t| [rb + (rr - rb) * t, z0 + (h - z0) * t.powf(1.2)]),
            )
            .collect(),
        _ => std::iter::once([0.0, z0])
            .chain(
                (0..=12)
                    .map(|i| 0.5 * PI * i as Real / 12.0)
                    .map(|a| [rb + (rr - rb) * a.sin(), z0 + (h - z0) * (1.0 - a.cos())]),
            )
            .collect(),
    };
    let rf = rr * c.vary(0.28, 0.45);
    let base = if c.coin() {
        // A foot ring up to the underside of the bowl.
        let top = polyline_z_at(&curve, rf) + 0.001;
        shell(0.0, 0.0, vec![[rf, 0.0025], [rf, top]], 0.005)
    } else {
        cylinder(
            p(0.0, 0.0, 0.0),
            p(0.0, 0.0, 0.008),
            rf.min(rb + 0.01),
            0.002,
        )
    };
    let body = shell(0.0, 0.0, curve, 0.004);
    let rim = torus(p(0.0, 0.0, h), Vec3::z(), rr, c.vary(0.0025, 0.0045));
    Sdf::smooth_union(vec![body.part(0), base.part(1), rim.part(2)], 0.003)
}

fn brush(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.20, 0.225);
    let hl = l * c.vary(0.28, 0.5);
    let head_w = c.vary(0.02, 0.048);
    let xh = l * 0.5 - hl * 0.5;
    // Paddle (rounded rectangle) or oval cushion head.
    let outline = if c.coin() {
        rounded_rect(hl * 0.5, head_w, c.vary(0.006, head_w * 0.9))
    } else {
        (0..40)
            .map(|i| 2.0 * PI * i as Real / 40.0)
            .map(|a| [hl * 0.5 * a.cos(), head_w * a.sin()])
            .collect()
    };
    let head_t = c.vary(0.016, 0.024);
    let head = slab(outline.clone(), head_t, 0.005, p(xh, 0.0, 0.0), rot_z(0.0));
    let shrink = c.vary(0.8, 0.9);
    let bristle_h = c.vary(0.012, 0.022);
    let bristles = slab(
        outline
            .iter()
            .map(|q| [q[0] * shrink, q[1] * shrink])
            .collect(),
        bristle_h,
        0.003,
        p(xh, 0.0, head_t * 0.5 + bristle_h * 0.5 - 0.002),
        rot_z(0.0),
    );
    let x0 = -l * 0.5;
    let x1 = l * 0.5 - hl + 0.01;
    let handle = if c.coin() {
        // Round handle, swelling or tapering towards the end.
        let re = c.vary(0.008, 0.014);
        let rn = c.vary(0.007, 0.01);
        capsule_chain(
            &[
                p(x0 + re, 0.0, 0.0),
                p(0.5 * (x0 + x1), 0.0, 0.0),
                p(x1, 0.0, 0.0),
            ],
            &[re, 0.5 * (re + rn), rn],
            0.006,
        )
    } else {
        // Flat handle, wider at the end or at the neck.
        let we = c.vary(0.01, 0.018);
        let wn = c.vary(0.008, 0.014);
        slab(
            vec![[x0, -we], [x1, -wn], [x1, wn], [x0, we]],
            c.vary(0.014, 0.02),
            0.006,
            p(0.0, 0.0, 0.0),
            rot_z(0.0),
        )
    };
    Sdf::smooth_union(vec![handle.part(0), head.part(1), bristles.part(2)], 0.006)
}

fn can(c: &mut ShapeCtx<'_>) -> Sdf {
    // The diagonal carries the size; the aspect (slim tall can to squat food can) the shape.
    let diag = c.size(0.125, 0.17);
    let aspect = c.vary(1.2, 2.3);
    let r = diag / (2.0 * (aspect * aspect + 1.0).sqrt());
    let h = 2.0 * r * aspect;
    let necked = c.coin();
    let (body, r_top) = if necked {
        // Drinks can: necked in at the top, domed in at the bottom.
        let neck = c.vary(0.78, 0.88);
        let nz = c.vary(0.012, 0.02);
        let body = revolve(0.0, 0.0, 0.0, h, |z| {
            let top = 1.0 - (1.0 - neck) * smoothstep(h - nz, h, z);
            let bottom = 1.0 - 0.12 * (1.0 - smoothstep(0.0, 0.008, z));
            r * top * bottom
        });
        (body, r * neck)
    } else {
        // Food can: straight, rolled seams and a few beads round the side.
        let mut parts = vec![cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, h), r, 0.002)];
        parts.push(torus(p(0.0, 0.0, 0.003), Vec3::z(), r - 0.0005, 0.003));
        let beads = (c.vary(0.0, 4.0) as usize).min(3);
        for i in 0..beads {
            let z = h * (0.3 + 0.4 * (i as Real + 0.5) / beads as Real);
            parts.push(torus(p(0.0, 0.0, z), Vec3::z(), r - 0.001, 0.002));
        }
        (Sdf::smooth_union(parts, 0.002), r)
    };
    let top = Sdf::Union(vec![
        torus(p(0.0, 0.0, h), Vec3::z(), r_top - 0.0025, 0.0027),
        cylinder(
            p(0.0, 0.0, h - 0.003),
            p(0.0, 0.0, h + 0.001),
            r_top - 0.004,
            0.001,
        ),
    ]);
    Sdf::smooth_union(vec![body.part(0), top.part(1)], 0.002)
}

fn hammer(c: &mut ShapeCtx<'_>) -> Sdf {
    // Head shapes vary a lot; the handle length is fitted so the diagonal follows the size.
    let target = c.size(0.292, 0.312);
    let hr = c.vary(0.012, 0.016);
    let shaped = c.coin();
    let swell = c.vary(0.15, 0.35);
    let head_len = c.vary(0.036, 0.064);
    let hw = c.vary(0.010, 0.015);
    let hh = c.vary(0.012, 0.021);
    let xc = c.vary(0.0, 0.015);
    let face_r = c.vary(0.011, 0.018);
    let face_l = c.vary(0.01, 0.025);
    let claw_kind = c.coin();
    let len = c.vary(0.035, 0.058);
    let drop = c.vary(0.005, 0.045);
    let rc = c.vary(0.008, 0.011);
    let br = c.vary(0.011, 0.016);
    let nl = c.vary(0.008, 0.018);
    let make = |lh: Real| -> Sdf {
        let handle = if shaped {
            // Shaped grip: swelling towards the end, slimmer neck under the head.
            revolve(0.0, 0.0, 0.0, lh, |z| {
                let t = z / lh;
                let end = smoothstep(0.0, 0.015, z);
                hr * (1.0 + swell * (1.0 - smoothstep(0.1, 0.55, t))
                    - 0.15 * smoothstep(0.6, 0.95, t))
                    * (0.75 + 0.25 * end)
            })
        } else {
            capsule(p(0.0, 0.0, 0.0), p(0.0, 0.0, lh), hr)
        };
        let head = Sdf::Union(vec![
            rbox(
                p(xc, 0.0, lh),
                Vec3::new(head_len, hw, hh),
                0.004,
                rot_z(0.0),
            ),
            cylinder(
                p(xc + head_len - 0.004, 0.0, lh),
                p(xc + head_len + face_l, 0.0, lh),
                face_r,
                0.003,
            ),
        ]);
        let xb = xc - head_len;
        let claw = if claw_kind {
            // Claw: curved (nail pulling) or nearly straight (rip claw).
            capsule_chain(
                &[
                    p(xb + 0.004, 0.0, lh),
                    p(xb - len * 0.5, 0.0, lh - drop * 0.3),
                    p(xb - len, 0.0, lh - drop),
                ],
                &[rc, rc * 0.85, rc * 0.6],
                0.004,
            )
        } else {
            // Ball peen.
            Sdf::smooth_union(
                vec![
                    cylinder(
                        p(xb + 0.004, 0.0, lh),
                        p(xb - nl, 0.0, lh),
                        br * 0.75,
                        0.002,
                    ),
                    sphere(p(xb - nl - br * 0.5, 0.0, lh), br),
                ],
                0.004,
            )
        };
        Sdf::smooth_union(vec![handle.part(0), head.part(1), claw.part(2)], 0.005)
    };
    let lh0 = 0.27;
    let d0 = crate::pool::max_diagonal_of_sdf(&make(lh0));
    make(lh0 + (target - d0))
}

fn knife(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.205, 0.29);
    // Blade type follows the size loosely: paring, santoku, chef, bread.
    let draw = c.size_u + c.vary(-0.25, 0.25);
    let kind = if draw < 0.25 {
        0
    } else if draw < 0.5 {
        1
    } else if draw < 0.75 {
        2
    } else {
        3
    };
    let hl = l * match kind {
        0 => c.vary(0.44, 0.52),
        _ => c.vary(0.36, 0.44),
    };
    let x0 = -l * 0.5 + hl;
    let x1 = l * 0.5;
    let bl = x1 - x0;
    let hy = c.vary(0.007, 0.011);
    let hz = c.vary(0.009, 0.013);
    let mut handle = vec![rbox(
        p(-l * 0.5 + hl * 0.5, 0.0, 0.0),
        Vec3::new(hl * 0.5, hy, hz),
        (hy * 0.9).min(0.008),
        rot_z(0.0),
    )];
    if c.coin() {
        // A bolster where the blade meets the handle.
        handle.push(rbox(
            p(x0 - 0.006, 0.0, -0.002),
            Vec3::new(0.006, hy * 0.8, hz + 0.003),
            0.003,
            rot_z(0.0),
        ));
    }
    let handle = Sdf::smooth_union(handle, 0.004);
    // Spine (top) and edge (bottom) heights along the blade, s in [0, 1] from root to tip.
    let top = 0.010;
    let (bh, q, pe, tip) = match kind {
        0 => (
            c.vary(0.012, 0.022),
            c.vary(2.0, 4.0),
            c.vary(1.5, 2.5),
            0.004,
        ),
        1 => (c.vary(0.034, 0.042), c.vary(1.6, 2.4), 4.0, 0.0),
        2 => (
            c.vary(0.036, 0.052),
            c.vary(3.0, 6.0),
            c.vary(2.0, 3.5),
            0.003,
        ),
        _ => (c.vary(0.018, 0.026), 10.0, 10.0, 0.0),
    };
    let edge0 = top - bh;
    let tip_z = match kind {
        1 => edge0 + bh * 0.15,
        3 => 0.5 * (top + edge0),
        _ => tip,
    };
    let n = 14;
    let mut poly = vec![[x0 - 0.004, top]];
    for i in 1..=n {
        let s = i as Real / n as Real;
        poly.push([x0 + bl * s, top - (top - tip_z) * s.powf(q)]);
    }
    for i in (1..n).rev() {
        let s = i as Real / n as Real;
        poly.push([x0 + bl * s, edge0 + (tip_z - edge0) * s.powf(pe)]);
    }
    poly.push([x0 - 0.004, edge0]);
    // Local z (thickness) maps to -y, local y to +z.
    let blade = slab(poly, 0.003, 0.0012, p(0.0, 0.0, 0.0), rot_x(PI / 2.0));
    Sdf::smooth_union(vec![handle.part(0), blade.part(1)], 0.003)
}

fn mug(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.078, 0.112);
    let r = c.size(0.034, 0.042) + c.vary(-0.003, 0.003);
    // Body: straight, tapering (wider on top), barrel or tulip.
    let kind = (c.vary(0.0, 4.0) as usize).min(3);
    let a = c.vary(0.08, 0.16);
    let radius = move |z: Real| -> Real {
        let t = (z / h).clamp(0.0, 1.0);
        r * match kind {
            0 => 1.0,
            1 => 1.0 - a + 2.0 * a * t,
            2 => 1.0 - a + a * (PI * t).sin(),
            _ => 1.0 - a * (PI * t).sin() + 0.5 * a * t,
        }
    };
    let wall = c.vary(0.0042, 0.006);
    let outer = revolve(0.0, 0.0, 0.0, h, |z| {
        radius(z) - 0.003 * (1.0 - smoothstep(0.0, 0.005, z))
    });
    let cavity = revolve(0.0, 0.0, 0.007, h + 0.02, |z| radius(z.min(h)) - wall);
    let body = outer.minus(cavity, 0.002);
    // Handle: ring (C), D, square or ear-shaped loop between two roots on the +x side.
    let zt = h * c.vary(0.72, 0.88);
    let zb = h * c.vary(0.15, 0.42);
    let tr = c.vary(0.0048, 0.0065);
    let reach = c.vary(0.018, 0.03);
    let xt = radius(zt) - 0.003;
    let xb = radius(zb) - 0.003;
    let xo = radius(0.5 * (zt + zb)) + reach;
    let zm = 0.5 * (zt + zb);
    let style = (c.vary(0.0, 4.0) as usize).min(3);
    let pts: Vec<_> = match style {
        0 => (0..=10)
            .map(|i| PI * i as Real / 10.0)
            .map(|t| {
                let x_root = xt + (xb - xt) * (1.0 - t.cos()) * 0.5;
                p(
                    x_root + (xo - x_root) * t.sin(),
                    0.0,
                    zm + 0.5 * (zt - zb) * t.cos(),
                )
            })
            .collect(),
        1 => vec![
            p(xt, 0.0, zt),
            p(xo - 0.008, 0.0, zt),
            p(xo, 0.0, zt - 0.008),
            p(xo, 0.0, zb + 0.008),
            p(xo - 0.008, 0.0, zb),
            p(xb, 0.0, zb),
        ],
        2 => vec![
            p(xt, 0.0, zt),
            p(xo, 0.0, zt),
            p(xo, 0.0, zb),
            p(xb, 0.0, zb),
        ],
        _ => vec![
            p(xt, 0.0, zt),
            p(xo + 0.004, 0.0, zt + 0.004),
            p(xo + 0.002, 0.0, zm + 0.004),
            p(xo - 0.008, 0.0, zb + 0.004),
            p(xb, 0.0, zb),
        ],
    };
    let handle = tube(&pts, tr);
    Sdf::smooth_union(vec![body.part(0), handle.part(1)], 0.004)
}

/// A closed loop of tube radius `t` round the ellipse of half axes `rx`, `ry` centred at
/// `(cx, cy)` in the z = 0 plane.
fn ring_xy(cx: Real, cy: Real, rx: Real, ry: Real, t: Real) -> Sdf {
    let pts: Vec<_> = (0..=20)
        .map(|i| 2.0 * PI * i as Real / 20.0)
        .map(|a| p(cx + rx * a.cos(), cy + ry * a.sin(), 0.0))
        .collect();
    tube(&pts, t)
}

fn scissors(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.172, 0.195);
    let blade_len = l * c.vary(0.42, 0.62);
    let open = c.vary(0.0, 0.22);
    let bw = c.vary(0.0065, 0.011);
    let tip = if c.coin() {
        0.0008
    } else {
        c.vary(0.002, 0.0035)
    };
    let bulge = c.vary(0.0, 0.003);
    let mut blade_poly = vec![[0.0, -bw]];
    for i in 1..=6 {
        let s = i as Real / 6.0;
        blade_poly.push([blade_len * s, -bw + (bw - tip * 0.5) * s]);
    }
    for i in (0..=6).rev() {
        let s = i as Real / 6.0;
        blade_poly.push([blade_len * s, bw + (tip - bw) * s + bulge * (PI * s).sin()]);
    }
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
    // Finger rings: two alike, or a small thumb ring and a long finger loop.
    let back = -(l - blade_len);
    let t = 0.0042;
    let (ra, rb) = if c.coin() {
        let rx = c.vary(0.011, 0.018);
        let ry = rx * c.vary(0.85, 1.2);
        ((rx, ry), (rx, ry))
    } else {
        let rx = c.vary(0.011, 0.014);
        (
            (rx, rx * c.vary(0.9, 1.0)),
            (rx * c.vary(1.1, 1.5), rx * c.vary(1.2, 1.6)),
        )
    };
    let gap = c.vary(0.004, 0.009);
    let ya = ra.1 + gap;
    let yb = -(rb.1 + gap);
    let xa = back + ra.0 + t;
    let xb = back + rb.0 + t;
    let rings = Sdf::Union(vec![
        ring_xy(xa, ya, ra.0, ra.1, t),
        ring_xy(xb, yb, rb.0, rb.1, t),
        capsule(
            p(xa + ra.0 * 0.7, ya * 0.8, 0.0),
            p(-0.004, 0.004, 0.0),
            0.0045,
        ),
        capsule(
            p(xb + rb.0 * 0.7, yb * 0.8, 0.0),
            p(-0.004, -0.004, 0.0),
            0.0045,
        ),
    ]);
    let pivot = cylinder(p(0.0, 0.0, -0.0038), p(0.0, 0.0, 0.0038), 0.0055, 0.001);
    Sdf::smooth_union(vec![rings.part(0), blades.part(1), pivot.part(2)], 0.002)
}

fn teapot(c: &mut ShapeCtx<'_>) -> Sdf {
    // All lengths are drawn for a unit size and scaled so the diagonal follows the size.
    let target = c.size(0.215, 0.26);
    let hb_ratio = c.vary(1.1, 1.7);
    let kind = (c.vary(0.0, 3.0) as usize).min(2);
    let lid_h = c.vary(0.012, 0.022);
    let knob = c.vary(0.006, 0.011);
    let sl = c.vary(0.045, 0.075);
    let s_base = c.vary(0.2, 0.4);
    let s_tip = c.vary(0.78, 1.0);
    let s_bend = c.vary(-0.015, 0.015);
    let s_r0 = c.vary(0.013, 0.017);
    let top_handle = c.vary(0.0, 1.0) < 0.35;
    let h_clear = c.vary(0.035, 0.055);
    let h_reach = c.vary(0.025, 0.04);
    let h_zt = c.vary(0.7, 0.85);
    let h_zb = c.vary(0.25, 0.4);
    let make = |s: Real| -> Sdf {
        let rb = 0.066 * s;
        let hb = rb * hb_ratio;
        let radius = move |z: Real| -> Real {
            let t = (z / hb).clamp(0.0, 1.0);
            rb * match kind {
                // Globe.
                0 => 0.62 + 0.38 * (PI * t).sin(),
                // Pear: widest low down.
                1 => 0.6 + 0.4 * (PI * t.powf(0.7)).sin(),
                // Drum: straight sides, rounded shoulders.
                _ => 0.95 - 0.33 * smoothstep(0.7, 1.0, t) - 0.1 * (1.0 - smoothstep(0.0, 0.15, t)),
            }
        };
        let body = revolve(0.0, 0.0, 0.0, hb, radius);
        let lid_r = radius(hb) + 0.002;
        let lh = lid_h * s;
        let lid = Sdf::smooth_union(
            vec![
                revolve(0.0, 0.0, hb - 0.003, hb + lh, |z| {
                    lid_r
                        * (1.0 - ((z - hb + 0.003) / (lh + 0.003)).powi(2))
                            .max(0.0)
                            .sqrt()
                }),
                sphere(p(0.0, 0.0, hb + lh + knob * 0.6), knob),
            ],
            0.004,
        );
        let z0 = hb * s_base;
        let spout_pts = [
            p(radius(z0) - 0.01, 0.0, z0),
            p(
                radius(z0) + sl * s * 0.45,
                0.0,
                hb * 0.5 * (s_base + s_tip) + s_bend * s,
            ),
            p(radius(z0) + sl * s, 0.0, hb * s_tip),
        ];
        let spout = capsule_chain(&spout_pts, &[s_r0, s_r0 * 0.72, s_r0 * 0.5], 0.002);
        let tr = 0.0065 * s.sqrt();
        let pts: Vec<_> = if top_handle {
            // Arching over the lid from the back shoulder to the front one.
            let zs = hb * 0.82;
            let ax = radius(zs) - 0.004;
            let az = hb + lh + h_clear * s - zs;
            (0..=12)
                .map(|i| PI * i as Real / 12.0)
                .map(|a| p(-ax * a.cos(), 0.0, zs + az * a.sin()))
                .collect()
        } else {
            // A loop at the back.
            let (zt, zb) = (hb * h_zt, hb * h_zb);
            let (xt, xb) = (-radius(zt) + 0.004, -radius(zb) + 0.004);
            let xo = -radius(0.5 * (zt + zb)) - h_reach * s;
            (0..=10)
                .map(|i| PI * i as Real / 10.0)
                .map(|a| {
                    let x_root = xt + (xb - xt) * (1.0 - a.cos()) * 0.5;
                    p(
                        x_root + (xo - x_root) * a.sin(),
                        0.0,
                        0.5 * (zt + zb) + 0.5 * (zt - zb) * a.cos(),
                    )
                })
                .collect()
        };
        let handle = tube(&pts, tr);
        Sdf::smooth_union(
            vec![body.part(0), handle.part(1), spout.part(2), lid.part(3)],
            0.006,
        )
    };
    fit_diagonal(target, make)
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
