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
