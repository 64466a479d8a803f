//! Household categories added for the paper's full test set: everyday objects found around a
//! home or office (belts, calculators, flower pots, glasses cases, handbags, keyboards, pill
//! bottles, kitchen timers, power strips, pocket tissue packets). All are non-functional (any
//! stable grasp is acceptable: pick and place) and seen.
//!
//! Sizes follow typical real objects; each generator's comment gives the dimensions it aims at.

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, Group, ShapeCtx};
use crate::part::PartRole::Neutral;
use crate::sdf::Sdf;
use odg_core::math::{Real, Vec3};
use std::f64::consts::PI;

const BROWN: [u8; 3] = [110, 75, 40];
const TAN: [u8; 3] = [200, 150, 95];
const TERRACOTTA: [u8; 3] = [190, 95, 60];
const GREEN: [u8; 3] = [70, 150, 60];
const WHITE: [u8; 3] = [240, 238, 230];
const BLUE: [u8; 3] = [60, 100, 200];
const GREY: [u8; 3] = [140, 140, 145];
const SILVER: [u8; 3] = [195, 195, 200];
const BLACK: [u8; 3] = [35, 35, 40];
const DARK: [u8; 3] = [70, 75, 80];
const RED: [u8; 3] = [200, 40, 35];
const AMBER: [u8; 3] = [200, 120, 30];

/// Every category of this table: nonfunctional, seen.
const GROUP: Group = Group {
    functionality: Functionality::NonFunctional,
    exposure: Exposure::Seen,
};

pub(super) fn categories() -> Vec<CategorySpec> {
    vec![
        GROUP.spec(
            "belt",
            &[
                part!(
                    "strap",
                    Neutral,
                    &["pick up the belt", "pick up the rolled belt"],
                    BROWN
                ),
                part!(
                    "buckle",
                    Neutral,
                    &["pick up the belt by the buckle"],
                    SILVER
                ),
            ],
            "rolled up lying flat: coil axis along z, strap width along z, the coil spirals \
             outwards counter-clockwise seen from +z and the buckle sits on the free outer end",
            1,
            0.0042,
            belt,
        ),
        GROUP.spec(
            "calculator",
            &[
                part!(
                    "case",
                    Neutral,
                    &["pick up the calculator", "hand over the calculator"],
                    DARK
                ),
                part!("display", Neutral, &["pick up the calculator"], GREY),
                part!("keys", Neutral, &["pick up the calculator"], SILVER),
            ],
            "lying flat, keys and display on top (+z), display end towards +x, width along y",
            3,
            0.004,
            calculator,
        ),
        GROUP.spec(
            "flower_pot",
            &[
                part!(
                    "pot",
                    Neutral,
                    &["pick up the flower pot", "move the flower pot"],
                    TERRACOTTA
                ),
                part!("rim", Neutral, &["pick up the flower pot by its rim"], TAN),
            ],
            "upright, z up along the pot's axis, open top; rotationally symmetric about z",
            3,
            0.006,
            flower_pot,
        ),
        GROUP.spec(
            "glasses_case",
            &[
                part!(
                    "base",
                    Neutral,
                    &["pick up the glasses case", "put away the glasses case"],
                    BLACK
                ),
                part!("lid", Neutral, &["pick up the glasses case"], BLUE),
                part!("hinge", Neutral, &["pick up the glasses case"], GREY),
            ],
            "closed, lying flat, long axis along x, lid on top (+z), hinge at the back (-y)",
            1,
            0.004,
            glasses_case,
        ),
        GROUP.spec(
            "handbag",
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the handbag", "move the handbag"],
                    RED
                ),
                part!(
                    "handle",
                    Neutral,
                    &["carry the handbag by its handle"],
                    BROWN
                ),
                part!("flap", Neutral, &["pick up the handbag"], BROWN),
            ],
            "standing upright, width along x, handles on top (+z), flap on the front (-y)",
            3,
            0.008,
            handbag,
        ),
        GROUP.spec(
            "keyboard",
            &[
                part!(
                    "case",
                    Neutral,
                    &["pick up the keyboard", "move the keyboard"],
                    DARK
                ),
                part!("keys", Neutral, &["pick up the keyboard"], SILVER),
            ],
            "lying flat, keys on top (+z), rows along x, space bar at the front (-y), the back \
             (+y) raised",
            3,
            0.005,
            keyboard,
        ),
        GROUP.spec(
            "medicine_bottle",
            &[
                part!(
                    "bottle",
                    Neutral,
                    &["pick up the medicine bottle", "shake the pill bottle"],
                    AMBER
                ),
                part!("cap", Neutral, &["pick up the medicine bottle"], WHITE),
                part!("label", Neutral, &["read the label"], WHITE),
            ],
            "upright, z up along the bottle's axis, cap on top",
            2,
            0.004,
            medicine_bottle,
        ),
        GROUP.spec(
            "timer",
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the kitchen timer", "put down the timer"],
                    WHITE
                ),
                part!("dial", Neutral, &["pick up the timer"], RED),
            ],
            "standing on its base, z up, dial on top or around the upper half, pointer towards +x",
            1,
            0.004,
            timer,
        ),
        GROUP.spec(
            "power_strip",
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the power strip", "move the power strip"],
                    WHITE
                ),
                part!("sockets", Neutral, &["pick up the power strip"], GREY),
                part!(
                    "cable",
                    Neutral,
                    &["pick up the power strip by its cable"],
                    BLACK
                ),
            ],
            "lying flat, long axis along x, sockets on top (+z), cable leaving the -x end",
            3,
            0.005,
            power_strip,
        ),
        GROUP.spec(
            "tissue",
            &[
                part!(
                    "packet",
                    Neutral,
                    &["pick up the tissue packet", "put the tissues in a pocket"],
                    WHITE
                ),
                part!("flap", Neutral, &["pick up the tissue packet"], GREEN),
            ],
            "pocket packet lying flat, long axis along x, opening flap on top (+z)",
            1,
            0.004,
            tissue,
        ),
    ]
}

/// A rolled leather belt, 2.8–4 cm wide and 4–5.5 mm thick, coiled to 8–10 cm across, its
/// frame buckle on the outer end.
fn belt(c: &mut ShapeCtx<'_>) -> Sdf {
    let width = c.vary(0.028, 0.04);
    let t = c.vary(0.0042, 0.0055);
    let pitch = t + c.vary(0.0012, 0.0035);
    let r_out = c.size(0.04, 0.05);
    let turns = c.vary(1.8, 3.0);
    let r_in = (r_out - turns * pitch).max(0.016);
    let turns = (r_out - r_in) / pitch;
    let n = (turns * 36.0).ceil() as usize;
    let th_end = turns * 2.0 * PI;
    let radius = |th: Real| r_in + pitch * th / (2.0 * PI);
    let mut outer = Vec::with_capacity(n + 1);
    let mut inner = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let th = th_end * i as Real / n as Real;
        let r = radius(th);
        outer.push([(r + t * 0.5) * th.cos(), (r + t * 0.5) * th.sin()]);
        inner.push([(r - t * 0.5) * th.cos(), (r - t * 0.5) * th.sin()]);
    }
    // A short straight tail leaving the coil tangentially, then the buckle.
    let tail = c.vary(0.008, 0.02);
    let (r_end, tang) = (radius(th_end), Vec3::new(-th_end.sin(), th_end.cos(), 0.0));
    let radial = Vec3::new(th_end.cos(), th_end.sin(), 0.0);
    let end = radial * r_end;
    let tail_end = end + tang * tail;
    outer.push([
        tail_end.x + radial.x * t * 0.5,
        tail_end.y + radial.y * t * 0.5,
    ]);
    inner.push([
        tail_end.x - radial.x * t * 0.5,
        tail_end.y - radial.y * t * 0.5,
    ]);
    inner.reverse();
    outer.extend(inner);
    let strap = slab(outer, width, 0.0015, p(0.0, 0.0, 0.0), rot_z(0.0));

    // Buckle: a frame in the plane spanned by the tangent and z.
    let bar = c.vary(0.0045, 0.006);
    let bl = c.vary(0.03, 0.045);
    let bh = width + 2.0 * bar + c.vary(0.002, 0.006);
    let corner = if c.coin() { bh * 0.45 } else { 0.004 };
    let phi = tang.y.atan2(tang.x);
    let rot = rot_z(phi) * rot_x(PI * 0.5);
    let centre = tail_end + tang * (bl * 0.5 - bar * 0.5);
    let frame = slab(
        rounded_rect(bl * 0.5, bh * 0.5, corner),
        bar,
        0.0015,
        p(centre.x, centre.y, 0.0),
        rot,
    )
    .minus(
        slab(
            rounded_rect(bl * 0.5 - bar, bh * 0.5 - bar, (corner - bar).max(0.001)),
            bar * 3.0,
            0.0,
            p(centre.x, centre.y, 0.0),
            rot,
        ),
        0.0,
    );
    let prong_a = tail_end + tang * (bar * 0.5);
    let prong_b = tail_end + tang * (bl - bar * 1.5);
    let prong = capsule(
        p(prong_a.x, prong_a.y, 0.0) + radial * 0.0015,
        p(prong_b.x, prong_b.y, 0.0) + radial * 0.0025,
        0.002,
    );
    Sdf::smooth_union(
        vec![
            strap.part(0),
            Sdf::smooth_union(vec![frame, prong], 0.002).part(1),
        ],
        0.002,
    )
}

/// A pocket (11 cm) to desk (19 cm) calculator: a flat or wedge case with rounded corners, a
/// display window at the top end and a grid of 4–5 columns by 5–8 rows of keys.
fn calculator(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.11, 0.19);
    let w = l * c.vary(0.48, 0.7);
    let t0 = c.vary(0.008, 0.014);
    // Desk calculators rise towards the display end.
    let t1 = if c.coin() {
        t0 + c.vary(0.006, 0.022)
    } else {
        t0
    };
    let slope = (t1 - t0) / l;
    let top = |x: Real| t0 + (x + l * 0.5) * slope;
    let profile = slab(
        vec![
            [-l * 0.5, 0.0],
            [l * 0.5, 0.0],
            [l * 0.5, t1],
            [-l * 0.5, t0],
        ],
        w,
        0.003,
        p(0.0, 0.0, 0.0),
        rot_x(PI * 0.5),
    );
    let corner = c.vary(0.003, 0.016);
    let case = Sdf::Intersect(vec![
        profile,
        slab(
            rounded_rect(l * 0.5, w * 0.5, corner),
            t1 * 2.0 + 0.01,
            0.0,
            p(0.0, 0.0, 0.0),
            rot_z(0.0),
        ),
    ]);
    let tilt = rot_y(-slope.atan());
    let margin = w * c.vary(0.07, 0.11);
    let disp_l = l * c.vary(0.13, 0.26);
    let disp_x = l * 0.5 - margin - disp_l * 0.5;
    let disp_w = w - 2.0 * margin;
    let mut display = vec![rbox(
        p(disp_x, 0.0, top(disp_x) + 0.0003),
        Vec3::new(disp_l * 0.5, disp_w * 0.5, 0.0015),
        0.001,
        tilt,
    )];
    if c.coin() {
        // A solar cell strip above the display.
        let sx = l * 0.5 - margin * 0.5;
        display.push(rbox(
            p(sx, disp_w * 0.2, top(sx) + 0.0003),
            Vec3::new(margin * 0.3, disp_w * 0.28, 0.0013),
            0.0008,
            tilt,
        ));
    }
    let cols = if c.coin() { 4 } else { 5 };
    // Four-function (5–6 rows) or scientific (7–8 rows of smaller keys).
    let rows = 5 + (c.vary(0.0, 4.0) as usize).min(3);
    let kx0 = -l * 0.5 + margin;
    let kx1 = disp_x - disp_l * 0.5 - margin * 0.8;
    let px = (kx1 - kx0) / rows as Real;
    let py = disp_w / cols as Real;
    let fill = c.vary(0.68, 0.8);
    let key_h = c.vary(0.0022, 0.0035);
    let round = c.vary(0.001, 0.0035);
    let mut keys = Vec::new();
    for i in 0..rows {
        let x = kx0 + px * (i as Real + 0.5);
        for j in 0..cols {
            let y = -disp_w * 0.5 + py * (j as Real + 0.5);
            keys.push(rbox(
                p(x, y, top(x) + key_h * 0.5),
                Vec3::new(px * fill * 0.5, py * fill * 0.5, key_h * 0.5 + 0.001),
                round,
                tilt,
            ));
        }
    }
    Sdf::Union(vec![
        case.part(0),
        Sdf::Union(display).part(1),
        Sdf::Union(keys).part(2),
    ])
}

/// A tapered plant pot, 7.5–19 cm tall, open at the top (walls 6.5–9 mm), with a band or rolled
/// rim and sometimes a saucer under it.
fn flower_pot(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.075, 0.19);
    let rt = h * c.vary(0.45, 0.62);
    let rb = rt * c.vary(0.62, 0.8);
    let t = 0.005 + 0.02 * h;
    let bulge = c.vary(-0.04, 0.06) * rt;
    let z0 = 0.0;
    let mut wall = vec![[0.0, z0], [rb, z0]];
    for i in 1..=6 {
        let s = i as Real / 6.0;
        wall.push([rb + (rt - rb) * s + bulge * (PI * s).sin(), z0 + h * s]);
    }
    let pot = shell(0.0, 0.0, wall, t);
    let rim_h = h * c.vary(0.12, 0.2);
    let rim_out = c.vary(0.004, 0.008) + 0.02 * h;
    let rim = if c.coin() {
        // A band rim: a thick short collar.
        shell(
            0.0,
            0.0,
            vec![[rt + rim_out * 0.5, h - rim_h], [rt + rim_out * 0.5, h]],
            t + rim_out,
        )
    } else {
        torus(
            p(0.0, 0.0, h),
            Vec3::z(),
            rt + rim_out * 0.3,
            t * 0.5 + rim_out * 0.6,
        )
    };
    let mut pot_parts = vec![pot];
    if c.coin() {
        let rs = rb + c.vary(0.012, 0.022) + 0.05 * h;
        let sh = c.vary(0.012, 0.02);
        let ts = 0.004;
        let zs = z0 - t * 0.5 - ts * 0.5 + 0.0008;
        pot_parts.push(shell(
            0.0,
            0.0,
            vec![[0.0, zs], [rs, zs], [rs + sh * 0.4, zs + sh]],
            ts,
        ));
    }
    Sdf::smooth_union(
        vec![Sdf::smooth_union(pot_parts, 0.004).part(0), rim.part(1)],
        0.002,
    )
}

/// A hard clamshell glasses case, 15–17 cm long, 4.8–7.2 cm wide and 2.8–5 cm tall: a
/// rounded-box or stadium outline seen from above, a box, trapezoid or domed cross-section,
/// the lid overlapping the base at the seam and a hinge along the back.
fn glasses_case(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.15, 0.168);
    let w = c.vary(0.048, 0.072);
    let h = c.vary(0.028, 0.05);
    let corner = c.vary(0.01, w * 0.5);
    let round = h * c.vary(0.3, 0.49);
    let seam = h * c.vary(-0.1, 0.15);
    let lip = 0.0015;
    // Cross-section (y, z): a box, a trapezoid narrowing upwards or a domed lid.
    let top_ratio = if c.coin() { 1.0 } else { c.vary(0.55, 0.9) };
    let dome = h * c.vary(0.0, 0.35);
    let body = |inset: Real| {
        let (hw, hh) = (w * 0.5 - inset, h * 0.5 - inset);
        let mut section = vec![[hh, -hw], [hh, hw]];
        for i in 0..=8 {
            let s = i as Real / 8.0;
            let y = hw * top_ratio * (1.0 - 2.0 * s);
            section.push([-(hh - dome * (2.0 * s - 1.0).powi(2)), y]);
        }
        Sdf::Intersect(vec![
            slab(
                rounded_rect(l * 0.5 - inset, hw, corner - inset),
                h - 2.0 * inset,
                round - inset,
                p(0.0, 0.0, 0.0),
                rot_z(0.0),
            ),
            // Local x is -z, local y is y.
            slab(
                section,
                l - 2.0 * inset,
                round - inset,
                p(0.0, 0.0, 0.0),
                rot_y(PI * 0.5),
            ),
        ])
    };
    let lid = clip(body(0.0), -Vec3::z(), -seam);
    let base = clip(body(lip), Vec3::z(), seam + 0.0005);
    // The section's half width at the seam (the trapezoid narrows upwards).
    let side = w * 0.5 * (1.0 - (1.0 - top_ratio) * (seam + h * 0.5) / h);
    let hinge_l = l * c.vary(0.25, 0.5);
    let hinge = cylinder(
        p(-hinge_l * 0.5, -side + 0.0015, seam),
        p(hinge_l * 0.5, -side + 0.0015, seam),
        0.0035,
        0.001,
    );
    let mut lid_parts = vec![lid];
    if c.coin() {
        // A press clasp at the front.
        lid_parts.push(rbox(
            p(0.0, side - 0.001, seam + 0.002),
            Vec3::new(0.008, 0.003, 0.005),
            0.0015,
            rot_z(0.0),
        ));
    }
    Sdf::smooth_union(
        vec![base.part(0), Sdf::Union(lid_parts).part(1), hinge.part(2)],
        0.001,
    )
}

/// A handbag, 22–34 cm wide: a trapezoid pillow body, one or two loop handles on top and a
/// flap over the front.
fn handbag(c: &mut ShapeCtx<'_>) -> Sdf {
    let bw = c.size(0.22, 0.34);
    let bh = bw * c.vary(0.6, 0.82);
    let bd = bw * c.vary(0.3, 0.45);
    let taper = c.vary(0.7, 1.0);
    let round = bd * c.vary(0.2, 0.4);
    let body = slab(
        vec![
            [-bw * 0.5, 0.0],
            [bw * 0.5, 0.0],
            [bw * 0.5 * taper, bh],
            [-bw * 0.5 * taper, bh],
        ],
        bd,
        round,
        p(0.0, 0.0, 0.0),
        rot_x(PI * 0.5),
    );
    let top_w = bw * taper;
    let hr = c.vary(0.006, 0.009);
    let hh = bw * c.vary(0.22, 0.4);
    let two = c.coin();
    let span = top_w
        * if two {
            c.vary(0.4, 0.6)
        } else {
            c.vary(0.5, 0.75)
        };
    // A circle through both handle feet (at the top corners of the span) and the apex.
    let a = span * 0.5;
    let big_r = (a * a + hh * hh) / (2.0 * hh);
    let zc = bh + hh - big_r;
    let ys: Vec<Real> = if two {
        vec![-bd * 0.28, bd * 0.28]
    } else {
        vec![0.0]
    };
    let handles: Vec<Sdf> = ys
        .iter()
        .map(|&y| {
            clip(
                torus(p(0.0, y, zc), Vec3::y(), big_r, hr),
                -Vec3::z(),
                -(bh - round),
            )
        })
        .collect();
    // Flap: a rounded or pointed panel hanging from the top edge down the front.
    let fl = bh * c.vary(0.35, 0.6);
    let fw = top_w * c.vary(0.8, 0.96) * 0.5;
    let mut outline = vec![[-fw, bh + 0.003], [fw, bh + 0.003]];
    let pointed = c.coin();
    for i in 0..=12 {
        let s = i as Real / 12.0;
        let x = fw * (1.0 - 2.0 * s);
        let drop = if pointed {
            (1.0 - (2.0 * s - 1.0).abs()) * fl * 0.35
        } else {
            fw * 0.25 * (1.0 - (2.0 * s - 1.0).powi(2)).sqrt()
        };
        outline.push([x, bh - fl - drop]);
    }
    let flap_t = 0.005;
    let flap = slab(
        outline,
        flap_t,
        0.002,
        p(0.0, -bd * 0.5 - flap_t * 0.3, 0.0),
        rot_x(PI * 0.5),
    );
    let clasp_z = bh - fl - if pointed { fl * 0.35 } else { fw * 0.25 } + 0.012;
    let clasp = cylinder(
        p(0.0, -bd * 0.5 - flap_t * 0.3, clasp_z),
        p(0.0, -bd * 0.5 - flap_t - 0.004, clasp_z),
        0.008,
        0.002,
    );
    Sdf::smooth_union(
        vec![
            body.part(0),
            Sdf::Union(handles).part(1),
            Sdf::Union(vec![flap, clasp]).part(2),
        ],
        0.004,
    )
}

/// A compact keyboard (60 % to tenkeyless-narrow, 30–39 cm wide, 10–13 cm deep): a wedge case
/// and five or six rows of keycaps on a 19 mm pitch with the usual wide keys.
fn keyboard(c: &mut ShapeCtx<'_>) -> Sdf {
    let units = c.size(15.0, 19.5);
    let pitch = 0.019;
    let fn_row = c.coin();
    let margin_x = c.vary(0.008, 0.016);
    let margin_y = c.vary(0.008, 0.016);
    let bezel_top = c.vary(0.0, 0.02);
    let rows = if fn_row { 6 } else { 5 };
    let deep = rows as Real * pitch + if fn_row { 0.005 } else { 0.0 };
    let l = units * pitch + 2.0 * margin_x;
    let d = deep + 2.0 * margin_y + bezel_top;
    let z_front = c.vary(0.01, 0.015);
    let z_back = z_front + c.vary(0.002, 0.012);
    let slope = (z_back - z_front) / d;
    let top = |y: Real| z_front + (y + d * 0.5) * slope;
    // Case profile in the yz plane, extruded along x.
    let case = slab(
        vec![
            [0.0, -d * 0.5],
            [0.0, d * 0.5],
            [-z_back, d * 0.5],
            [-z_front, -d * 0.5],
        ],
        l,
        0.003,
        p(0.0, 0.0, 0.0),
        rot_y(PI * 0.5),
    );
    let tilt = rot_x(slope.atan());
    // Row layouts in key units for the main 15-unit block, front row first.
    let layouts: [&[Real]; 5] = [
        &[1.25, 1.25, 1.25, 6.25, 1.25, 1.25, 1.25, 1.25],
        &[2.25, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.75],
        &[
            1.75, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.25,
        ],
        &[
            1.5, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.5,
        ],
        &[
            1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0,
        ],
    ];
    let extra = (units - 15.0 - 0.25).floor().max(0.0) as usize;
    let gap = c.vary(0.004, 0.0055);
    let key_h = c.vary(0.005, 0.008);
    let round = c.vary(0.0015, 0.003);
    let x0 = -l * 0.5 + margin_x;
    let y0 = -d * 0.5 + margin_y;
    let mut keys = Vec::new();
    let mut key = |x_u: Real, w_u: Real, y: Real| {
        let x = x0 + (x_u + w_u * 0.5) * pitch;
        keys.push(rbox(
            p(x, y, top(y) + key_h * 0.5),
            Vec3::new(
                (w_u * pitch - gap) * 0.5,
                (pitch - gap) * 0.5,
                key_h * 0.5 + 0.0015,
            ),
            round,
            tilt,
        ));
    };
    for (r, layout) in layouts.iter().enumerate() {
        let y = y0 + (r as Real + 0.5) * pitch;
        let mut xu = 0.0;
        for &w_u in layout.iter() {
            key(xu, w_u, y);
            xu += w_u;
        }
        // Navigation / arrow column(s) to the right of the main block.
        for k in 0..extra {
            if r == 0 || r >= 3 || k + 1 < extra {
                key(15.25 + k as Real, 1.0, y);
            }
        }
    }
    if fn_row {
        let y = y0 + 5.5 * pitch + 0.005;
        let mut xu = 0.0;
        for g in 0..4 {
            let n = if g == 0 { 1 } else { 4 };
            for _ in 0..n {
                key(xu, 1.0, y);
                xu += 1.0;
            }
            xu += 0.5;
        }
    }
    Sdf::Union(vec![case.part(0), Sdf::Union(keys).part(1)])
}

/// A pill bottle, 6.8–10.5 cm tall: either a straight prescription vial under a wider ribbed
/// child-proof cap, or a shouldered bottle with a neck and a ribbed cap; a label band around
/// the body.
fn medicine_bottle(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.068, 0.105);
    let vial = c.coin();
    let r = h * if vial {
        c.vary(0.24, 0.32)
    } else {
        c.vary(0.27, 0.34)
    };
    let cap_h = c.vary(0.014, 0.02);
    let body_top = h - cap_h;
    let (bottle, cap_r, cap_z0) = if vial {
        let lip = body_top - 0.004;
        let b = revolve(0.0, 0.0, 0.0, lip, |z| {
            r * (0.93 + 0.07 * smoothstep(0.0, 0.006, z))
        });
        (b, r + c.vary(0.002, 0.004), lip - 0.002)
    } else {
        let shoulder = body_top - h * c.vary(0.12, 0.2);
        let neck_r = r * c.vary(0.55, 0.72);
        let b = revolve(0.0, 0.0, 0.0, body_top - 0.002, |z| {
            let s = smoothstep(shoulder, body_top - 0.006, z);
            (r + (neck_r - r) * s) * (0.93 + 0.07 * smoothstep(0.0, 0.006, z))
        });
        (b, neck_r + 0.003, body_top - 0.004)
    };
    let cap_top = h;
    let mut cap = vec![cylinder(
        p(0.0, 0.0, cap_z0),
        p(0.0, 0.0, cap_top),
        cap_r,
        0.0015,
    )];
    let ribs = 14 + (c.vary(0.0, 8.0) as usize);
    for i in 0..ribs {
        let a = 2.0 * PI * i as Real / ribs as Real;
        let (x, y) = (cap_r * a.cos(), cap_r * a.sin());
        cap.push(capsule(
            p(x, y, cap_z0 + 0.003),
            p(x, y, cap_top - 0.003),
            0.0014,
        ));
    }
    if c.coin() {
        // The push-down-and-turn ring on the cap's top.
        cap.push(torus(p(0.0, 0.0, cap_top), Vec3::z(), cap_r * 0.6, 0.0015));
    }
    let label_z0 = body_top * c.vary(0.12, 0.22);
    let label_z1 = if vial {
        body_top - 0.008
    } else {
        body_top - h * 0.22
    };
    let label = cylinder(
        p(0.0, 0.0, label_z0),
        p(0.0, 0.0, label_z1),
        r + 0.001,
        0.0005,
    );
    Sdf::smooth_union(
        vec![
            bottle.part(0),
            Sdf::smooth_union(cap, 0.0015).part(1),
            label.part(2),
        ],
        0.001,
    )
}

/// A kitchen timer, 6–8 cm across: a round twist timer (a base with a turning dial on top and
/// a grip bar), an egg timer whose upper half turns, or a dome timer with a dial band.
fn timer(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.062, 0.078);
    let r = d * 0.5;
    // Styles cycle over the size strata so that every style appears at every size.
    let style = ((c.size_u * 12.0) as usize) % 3;
    let (body, dial) = match style {
        0 => {
            let hb = r * c.vary(0.5, 0.8);
            let hd = r * c.vary(0.35, 0.55);
            let body = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, hb), r, r * 0.15);
            let rd = r * c.vary(0.8, 0.95);
            let grip = rbox(
                p(0.0, 0.0, hb + hd),
                Vec3::new(rd * 0.85, r * 0.12, r * 0.22),
                r * 0.08,
                rot_z(c.vary(-0.6, 0.6)),
            );
            let pointer = rbox(
                p(r * 0.95, 0.0, hb * 0.6),
                Vec3::new(r * 0.12, r * 0.1, hb * 0.25),
                0.002,
                rot_z(0.0),
            );
            (
                Sdf::smooth_union(vec![body, pointer], 0.002),
                Sdf::smooth_union(
                    vec![
                        cylinder(p(0.0, 0.0, hb - 0.002), p(0.0, 0.0, hb + hd), rd, rd * 0.2),
                        grip,
                    ],
                    0.003,
                ),
            )
        }
        1 => {
            let h = d * c.vary(1.1, 1.3);
            let egg = move |z: Real, grow: Real| {
                let t = 2.0 * z / h - 1.0;
                (r * (1.0 - t * t).max(0.0).sqrt() * (1.0 - 0.12 * t) + grow).max(0.0)
            };
            let flat = h * 0.08;
            let split = h * c.vary(0.48, 0.58);
            let body = revolve(0.0, 0.0, flat, split, move |z| egg(z, 0.0));
            let dial = revolve(0.0, 0.0, split - 0.001, h, move |z| egg(z, 0.0008));
            let pointer = capsule(
                p(egg(split, 0.0) - 0.002, 0.0, split - 0.004),
                p(egg(split, 0.0) + 0.0015, 0.0, split - 0.004),
                0.002,
            );
            (Sdf::smooth_union(vec![body, pointer], 0.002), dial)
        }
        _ => {
            let h = r * c.vary(1.0, 1.3);
            let body = revolve(0.0, 0.0, 0.0, h, move |z| {
                let s = z / h;
                r * (1.0 - s * s).max(0.0).sqrt().max(0.25)
            });
            let band_z = h * c.vary(0.15, 0.35);
            let band_r = r * (1.0 - (band_z / h).powi(2)).sqrt();
            let dial = Sdf::smooth_union(
                vec![
                    cylinder(
                        p(0.0, 0.0, band_z - 0.006),
                        p(0.0, 0.0, band_z + 0.006),
                        band_r + 0.002,
                        0.002,
                    ),
                    cylinder(
                        p(0.0, 0.0, h - 0.004),
                        p(0.0, 0.0, h + 0.008),
                        r * 0.22,
                        0.003,
                    ),
                ],
                0.002,
            );
            (body, dial)
        }
    };
    Sdf::smooth_union(vec![body.part(0), dial.part(1)], 0.002)
}

/// A power strip, 22–40 cm long, 4.2–6.8 cm wide: a rounded bar with a row of 3–8 round
/// (recessed, two-pin) sockets on top, an optional switch at the +x end and a cable stub with
/// a strain relief at the -x end.
fn power_strip(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.22, 0.40);
    let w = c.vary(0.042, 0.068);
    let h = c.vary(0.028, 0.045);
    let switch = c.coin();
    let end_x = if switch { 0.04 } else { 0.015 };
    let pitch = c.vary(0.042, 0.052).max(w * 0.85);
    let n = (((l - end_x - 0.02) / pitch).floor() as usize).max(2);
    let body = rbox(
        p(0.0, 0.0, 0.0),
        Vec3::new(l * 0.5, w * 0.5, h * 0.5),
        h * c.vary(0.2, 0.45),
        rot_z(0.0),
    );
    let sr = (w * 0.5 - 0.005).min(0.019);
    let depth = c.vary(0.004, 0.008);
    let turn = if c.coin() { PI * 0.25 } else { 0.0 };
    let raised = c.coin();
    let row_l = n as Real * pitch;
    let row_x0 = -l * 0.5 + 0.01 + (l - end_x - 0.01 - row_l) * 0.5;
    let mut cuts = Vec::new();
    let mut pads = Vec::new();
    for i in 0..n {
        let x = row_x0 + pitch * (i as Real + 0.5);
        let top = h * 0.5 + if raised { 0.002 } else { 0.0 };
        cuts.push(cylinder(
            p(x, 0.0, top - depth),
            p(x, 0.0, top + 0.01),
            sr,
            0.0,
        ));
        let (dx, dy) = (0.0095 * turn.sin(), 0.0095 * turn.cos());
        for s in [-1.0, 1.0] {
            cuts.push(cylinder(
                p(x + s * dx, s * dy, top - depth - 0.009),
                p(x + s * dx, s * dy, top - depth + 0.001),
                0.0026,
                0.0,
            ));
        }
        if raised {
            pads.push(rbox(
                p(x, 0.0, h * 0.5),
                Vec3::new(sr + 0.003, sr + 0.003, 0.002),
                0.004,
                rot_z(turn),
            ));
        }
    }
    let mut body_parts = vec![body];
    if switch {
        body_parts.push(rbox(
            p(l * 0.5 - end_x * 0.5, 0.0, h * 0.5),
            Vec3::new(0.01, 0.007, 0.004),
            0.002,
            rot_x(0.0) * rot_y(0.2),
        ));
    }
    let body = Sdf::Union(body_parts);
    let sockets_solid = if raised {
        Sdf::smooth_union(vec![body, Sdf::Union(pads)], 0.002)
    } else {
        body
    };
    // The cut is labelled on its own (not inside the body's label) so that the recess faces,
    // nearer to the cut than to the uncut body, become sockets.
    let with_sockets = sockets_solid.part(0).minus(Sdf::Union(cuts).part(1), 0.0);
    // Cable stub with a strain relief, bending a little in the xy plane.
    let cr = c.vary(0.0035, 0.0045);
    let cl = c.vary(0.04, 0.12);
    let bend = c.vary(-1.0, 1.0);
    let x_end = -l * 0.5;
    let relief = revolve_along(p(x_end + 0.004, 0.0, 0.0), -Vec3::x(), 0.018, |t| {
        cr * (2.0 - t / 0.018)
    });
    let pts: Vec<_> = (0..=4)
        .map(|i| i as Real / 4.0)
        .map(|s| {
            let a = bend * s;
            p(
                x_end - 0.016 - cl * s * (1.0 - 0.3 * a.abs() * s),
                cl * 0.5 * a * s,
                0.0,
            )
        })
        .collect();
    let cable = Sdf::smooth_union(vec![relief, capsule_chain(&pts, &[cr; 5], 0.002)], 0.003);
    Sdf::smooth_union(vec![with_sockets, cable.part(2)], 0.003)
}

/// A pocket packet of tissues, 10–11.5 cm long, 5–7.5 cm wide, 1.6–3.5 cm thick: a soft,
/// puffy pouch with a peel-back opening flap on top and sometimes sealed fins at the ends.
fn tissue(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.1, 0.112);
    let w = c.vary(0.05, 0.075);
    let t = c.vary(0.016, 0.034);
    let puff = c.vary(0.0, 0.35);
    let pouch = |grow: Real| {
        Sdf::smooth_union(
            vec![
                rbox(
                    p(0.0, 0.0, 0.0),
                    Vec3::new(
                        l * 0.5 + grow,
                        w * 0.5 + grow,
                        t * (0.5 - puff * 0.4) + grow,
                    ),
                    t * 0.3 + grow,
                    rot_z(0.0),
                ),
                ellipsoid(
                    p(0.0, 0.0, 0.0),
                    Vec3::new(l * 0.46 + grow, w * 0.46 + grow, t * 0.5 + grow),
                    rot_z(0.0),
                ),
            ],
            t * 0.2,
        )
    };
    let mut packet = vec![pouch(0.0)];
    if c.coin() {
        // Sealed end fins.
        for s in [-1.0, 1.0] {
            packet.push(rbox(
                p(s * l * 0.5, 0.0, 0.0),
                Vec3::new(0.004, w * 0.42, 0.0025),
                0.0015,
                rot_z(0.0),
            ));
        }
    }
    let fl = l * c.vary(0.45, 0.7);
    let fw = w * c.vary(0.35, 0.6);
    let outline = if c.coin() {
        rounded_rect(fl * 0.5, fw * 0.5, fw * c.vary(0.15, 0.5))
    } else {
        (0..24)
            .map(|i| 2.0 * PI * i as Real / 24.0)
            .map(|a| [fl * 0.5 * a.cos(), fw * 0.5 * a.sin()])
            .collect()
    };
    let fx = c.vary(-0.08, 0.08) * l;
    let flap = Sdf::Intersect(vec![
        pouch(0.0018),
        slab(outline, t * 2.0, 0.0, p(fx, 0.0, t * 1.0), rot_z(0.0)),
    ]);
    Sdf::smooth_union(vec![Sdf::Union(packet).part(0), flap.part(1)], 0.001)
}
