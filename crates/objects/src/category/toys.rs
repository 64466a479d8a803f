//! Toy vehicles added for the paper's full test set: boats, locomotives, buses, trucks,
//! motorcycles and planes. Toy-sized (8–25 cm), chunky proportions, wheels as short fat
//! cylinders and windows suggested by shallow insets. All are non-functional (pick and place)
//! and seen; see `toy_car` in `nonfunctional.rs` for the original of this style.

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, Group, ShapeCtx};
use crate::part::PartRole::Neutral;
use crate::sdf::Sdf;
use odg_core::math::{Real, Vec3};
use std::f64::consts::PI;

const RED: [u8; 3] = [200, 40, 35];
const BLUE: [u8; 3] = [60, 100, 200];
const YELLOW: [u8; 3] = [235, 205, 60];
const GREEN: [u8; 3] = [70, 150, 60];
const WHITE: [u8; 3] = [240, 238, 230];
const BLACK: [u8; 3] = [35, 35, 40];
const GREY: [u8; 3] = [140, 140, 145];
const ORANGE: [u8; 3] = [240, 140, 30];
const SKY: [u8; 3] = [150, 200, 235];

/// Every category of this table: nonfunctional, seen.
const GROUP: Group = Group {
    functionality: Functionality::NonFunctional,
    exposure: Exposure::Seen,
};

pub(super) fn categories() -> Vec<CategorySpec> {
    vec![
        GROUP.spec(
            "toy_boat",
            &[
                part!(
                    "hull",
                    Neutral,
                    &["pick up the toy boat", "float the toy boat"],
                    RED
                ),
                part!("cabin", Neutral, &["pick up the toy boat"], WHITE),
                part!("funnel", Neutral, &["pick up the toy boat"], YELLOW),
            ],
            "upright, z up, bow towards +x, cabin and funnel on the deck",
            3,
            0.006,
            toy_boat,
        ),
        GROUP.spec(
            "toy_train",
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the toy train", "push the toy train"],
                    GREEN
                ),
                part!("cab", Neutral, &["pick up the toy train"], RED),
                part!("wheels", Neutral, &["roll the toy train"], BLACK),
            ],
            "upright on its wheels, z up, front (chimney or nose) towards +x, cab at the rear",
            3,
            0.006,
            toy_train,
        ),
        GROUP.spec(
            "toy_bus",
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the toy bus", "push the toy bus"],
                    YELLOW
                ),
                part!("windows", Neutral, &["pick up the toy bus"], SKY),
                part!("wheels", Neutral, &["roll the toy bus"], BLACK),
            ],
            "upright on its wheels, z up, front (windscreen) towards +x",
            3,
            0.006,
            toy_bus,
        ),
        GROUP.spec(
            "toy_truck",
            &[
                part!(
                    "cab",
                    Neutral,
                    &["pick up the toy truck", "push the toy truck"],
                    RED
                ),
                part!("cargo", Neutral, &["load the toy truck"], BLUE),
                part!("wheels", Neutral, &["roll the toy truck"], BLACK),
            ],
            "upright on its wheels, z up, cab at the front towards +x, cargo behind it",
            3,
            0.006,
            toy_truck,
        ),
        GROUP.spec(
            "toy_motorcycle",
            &[
                part!(
                    "body",
                    Neutral,
                    &["pick up the toy motorcycle", "push the toy motorcycle"],
                    ORANGE
                ),
                part!("seat", Neutral, &["pick up the toy motorcycle"], BLACK),
                part!("wheels", Neutral, &["roll the toy motorcycle"], GREY),
                part!("handlebar", Neutral, &["pick up the toy motorcycle"], GREY),
            ],
            "upright on its wheels, z up, front wheel towards +x, handlebar across y",
            3,
            0.006,
            toy_motorcycle,
        ),
        GROUP.spec(
            "toy_plane",
            &[
                part!(
                    "fuselage",
                    Neutral,
                    &["pick up the toy plane", "fly the toy plane"],
                    WHITE
                ),
                part!(
                    "wings",
                    Neutral,
                    &["pick up the toy plane by its wing"],
                    BLUE
                ),
                part!("tail", Neutral, &["pick up the toy plane"], RED),
                part!("cockpit", Neutral, &["pick up the toy plane"], SKY),
            ],
            "level flight attitude, z up, nose towards +x, wings along y, fin on top at the rear",
            3,
            0.006,
            toy_plane,
        ),
    ]
}

/// A toy wheel: a short fat cylinder along y centred at `(x, y, z)`.
fn wheel(x: Real, y: Real, z: Real, r: Real, width: Real) -> Sdf {
    cylinder(
        p(x, y - width * 0.5, z),
        p(x, y + width * 0.5, z),
        r,
        width * 0.3,
    )
}

/// A pair of wheels on an axle at `x`, their inner faces `inset` inside the half width `hw`.
fn axle(x: Real, hw: Real, z: Real, r: Real, width: Real, inset: Real) -> Vec<Sdf> {
    [-1.0, 1.0]
        .iter()
        .map(|&s| wheel(x, s * (hw - inset + width * 0.5), z, r, width))
        .collect()
}

/// Window insets (boxes to subtract) along both long sides (y = ±`hw`) between `x0` and `x1`,
/// centred at height `z`.
fn side_windows(
    x0: Real,
    x1: Real,
    hw: Real,
    z: Real,
    wh: Real,
    n: usize,
    depth: Real,
) -> Vec<Sdf> {
    let pitch = (x1 - x0) / n as Real;
    let ww = pitch * 0.78;
    let mut out = Vec::new();
    for i in 0..n {
        let x = x0 + pitch * (i as Real + 0.5);
        for s in [-1.0, 1.0] {
            out.push(rbox(
                p(x, s * hw, z),
                Vec3::new(ww * 0.5, depth, wh * 0.5),
                0.0015,
                rot_z(0.0),
            ));
        }
    }
    out
}

/// A toy boat 10–24 cm long: a chunky hull with a pointed bow rising at the front, a cabin of
/// one or two decks with window insets and one or two funnels.
fn toy_boat(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.1, 0.24);
    let w = l * c.vary(0.3, 0.42);
    let hh = l * c.vary(0.13, 0.2);
    let bow = l * c.vary(0.22, 0.4);
    let stern = w * c.vary(0.75, 1.0);
    let mut outline = vec![[-l * 0.5, -stern * 0.5]];
    let bow_x0 = l * 0.5 - bow;
    for i in 0..=8 {
        let s = i as Real / 8.0;
        outline.push([bow_x0 + bow * s, -w * 0.5 * (1.0 - s * s).max(0.0).sqrt()]);
    }
    for i in (0..8).rev() {
        let s = i as Real / 8.0;
        outline.push([bow_x0 + bow * s, w * 0.5 * (1.0 - s * s).max(0.0).sqrt()]);
    }
    outline.push([-l * 0.5, stern * 0.5]);
    let hull = slab(outline, hh, hh * 0.3, p(0.0, 0.0, hh * 0.5), rot_z(0.0));
    // The bow's keel line rises towards the front.
    let xa = bow_x0 - bow * 0.3;
    let k = hh * c.vary(0.35, 0.6) / (l * 0.5 - xa);
    let nrm = (k * k + 1.0).sqrt();
    let hull = clip(hull, Vec3::new(k, 0.0, -1.0), k * xa / nrm);

    let cl = l * c.vary(0.25, 0.42);
    let cx = l * c.vary(-0.22, 0.05);
    let cw = w * c.vary(0.55, 0.75);
    let ch = l * c.vary(0.09, 0.14);
    let z_deck = hh;
    let mut cabin = vec![rbox(
        p(cx, 0.0, z_deck + ch * 0.5 - 0.002),
        Vec3::new(cl * 0.5, cw * 0.5, ch * 0.5),
        l * 0.012,
        rot_z(0.0),
    )];
    let n_win = ((cl / (ch * 0.9)).round() as usize).max(1);
    let mut windows = side_windows(
        cx - cl * 0.45,
        cx + cl * 0.45,
        cw * 0.5,
        z_deck + ch * 0.55,
        ch * 0.38,
        n_win,
        0.0025,
    );
    let mut z_top = z_deck + ch - 0.002;
    let mut top_l = cl;
    let mut top_x = cx;
    if c.coin() {
        // An upper deck (bridge).
        let ul = cl * c.vary(0.45, 0.7);
        let ux = cx + (cl - ul) * 0.5 * c.vary(-1.0, 1.0);
        let uh = ch * c.vary(0.7, 0.9);
        cabin.push(rbox(
            p(ux, 0.0, z_top + uh * 0.5 - 0.002),
            Vec3::new(ul * 0.5, cw * 0.42, uh * 0.5),
            l * 0.01,
            rot_z(0.0),
        ));
        windows.push(rbox(
            p(ux + ul * 0.5, 0.0, z_top + uh * 0.5),
            Vec3::new(0.0025, cw * 0.3, uh * 0.22),
            0.0015,
            rot_z(0.0),
        ));
        z_top += uh - 0.002;
        top_l = ul;
        top_x = ux;
    }
    let cabin = Sdf::Union(cabin).minus(Sdf::Union(windows), 0.0);
    let n_funnel = if c.coin() { 1 } else { 2 };
    let fr = l * c.vary(0.03, 0.045);
    let fh = l * c.vary(0.08, 0.13);
    let lean = c.vary(0.0, 0.25);
    let mut funnels = Vec::new();
    for i in 0..n_funnel {
        let fx = if n_funnel == 1 {
            top_x - top_l * 0.15
        } else {
            top_x - top_l * 0.3 + top_l * 0.4 * i as Real
        };
        let base = p(fx, 0.0, z_top - 0.004);
        let tip = p(fx - fh * lean, 0.0, z_top + fh);
        funnels.push(cylinder(base, tip, fr, fr * 0.3));
        funnels.push(cylinder(
            tip + Vec3::new(0.0, 0.0, -fh * 0.22),
            tip,
            fr * 1.12,
            fr * 0.3,
        ));
    }
    Sdf::smooth_union(
        vec![hull.part(0), cabin.part(1), Sdf::Union(funnels).part(2)],
        0.002,
    )
}

/// A toy locomotive 10–22 cm long: either a steam engine (boiler, chimney, optional dome,
/// cowcatcher, 2–3 axles) or a diesel (long hood, front or rear cab, 2 axles), on a chassis,
/// with cab window insets.
fn toy_train(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.1, 0.22);
    let w = l * c.vary(0.3, 0.38);
    let wr = l * c.vary(0.075, 0.1);
    let wt = (l * 0.06).max(0.007);
    let z_d = wr * 1.35;
    let chassis = rbox(
        p(0.0, 0.0, (wr * 0.7 + z_d) * 0.5),
        Vec3::new(l * 0.47, w * 0.45, (z_d - wr * 0.7) * 0.5),
        l * 0.01,
        rot_z(0.0),
    );
    let steam = c.vary(0.0, 1.0) < 0.6;
    let mut body = vec![chassis];
    let cab_l = l * c.vary(0.24, 0.32);
    let cab_h = w * c.vary(1.0, 1.35);
    let front_cab = !steam && c.coin();
    let cab_x = if front_cab {
        l * 0.5 - cab_l * 0.5 - l * 0.02
    } else {
        -l * 0.5 + cab_l * 0.5 + l * 0.02
    };
    let n_axles = if steam && c.coin() { 3 } else { 2 };
    if steam {
        let rb = w * c.vary(0.34, 0.44);
        let bx0 = cab_x + cab_l * 0.4;
        let bx1 = l * 0.5 - l * 0.03;
        let bz = z_d + rb * 0.95;
        body.push(cylinder(p(bx0, 0.0, bz), p(bx1, 0.0, bz), rb, rb * 0.15));
        let chim_x = bx1 - (bx1 - bx0) * c.vary(0.12, 0.22);
        let chim_h = l * c.vary(0.08, 0.13);
        let chim_r = rb * c.vary(0.3, 0.42);
        let flare = c.coin();
        body.push(cylinder(
            p(chim_x, 0.0, bz),
            p(chim_x, 0.0, bz + rb + chim_h),
            chim_r,
            chim_r * 0.2,
        ));
        if flare {
            body.push(cylinder(
                p(chim_x, 0.0, bz + rb + chim_h * 0.7),
                p(chim_x, 0.0, bz + rb + chim_h),
                chim_r * 1.4,
                chim_r * 0.3,
            ));
        }
        if c.coin() {
            body.push(sphere(
                p((chim_x + bx0) * 0.5, 0.0, bz + rb * 0.85),
                rb * 0.45,
            ));
        }
        // Cowcatcher: a wedge under the front.
        let cc = l * c.vary(0.06, 0.09);
        body.push(slab(
            vec![
                [l * 0.45, wr * 0.15],
                [l * 0.45 + cc, wr * 0.15],
                [l * 0.45, z_d],
            ],
            w * 0.8,
            0.002,
            p(0.0, 0.0, 0.0),
            rot_x(PI * 0.5),
        ));
    } else {
        let hood_h = w * c.vary(0.6, 0.85);
        let (hx0, hx1) = if front_cab {
            (-l * 0.46, cab_x - cab_l * 0.4)
        } else {
            (cab_x + cab_l * 0.4, l * 0.46)
        };
        body.push(rbox(
            p((hx0 + hx1) * 0.5, 0.0, z_d + hood_h * 0.5 - 0.002),
            Vec3::new((hx1 - hx0) * 0.5, w * 0.38, hood_h * 0.5),
            w * 0.12,
            rot_z(0.0),
        ));
        for i in 0..2 {
            let x = hx0 + (hx1 - hx0) * (0.3 + 0.3 * i as Real);
            body.push(cylinder(
                p(x, 0.0, z_d + hood_h - 0.004),
                p(x, 0.0, z_d + hood_h + 0.006),
                w * 0.08,
                0.002,
            ));
        }
    }
    // Buffers at both ends.
    for s in [-1.0, 1.0] {
        for y in [-w * 0.3, w * 0.3] {
            body.push(cylinder(
                p(s * l * 0.45, y, z_d - 0.004),
                p(s * l * 0.5, y, z_d - 0.004),
                0.0035 + l * 0.012,
                0.0015,
            ));
        }
    }
    let cab_w = w * 0.48;
    let roof_t = (l * 0.025).max(0.005);
    let cab = Sdf::Union(vec![
        rbox(
            p(cab_x, 0.0, z_d + cab_h * 0.5 - 0.002),
            Vec3::new(cab_l * 0.5, cab_w, cab_h * 0.5),
            l * 0.008,
            rot_z(0.0),
        ),
        rbox(
            p(cab_x, 0.0, z_d + cab_h - 0.002 + roof_t * 0.3),
            Vec3::new(cab_l * 0.5 + l * 0.02, cab_w + l * 0.015, roof_t * 0.5),
            roof_t * 0.4,
            rot_z(0.0),
        ),
    ])
    .minus(
        Sdf::Union(side_windows(
            cab_x - cab_l * 0.4,
            cab_x + cab_l * 0.4,
            cab_w,
            z_d + cab_h * 0.68,
            cab_h * 0.3,
            if cab_l > 0.045 { 2 } else { 1 },
            0.0025,
        )),
        0.0,
    );
    let mut wheels = Vec::new();
    let (ax0, ax1) = (-l * 0.32, l * 0.3);
    for i in 0..n_axles {
        let x = ax0 + (ax1 - ax0) * i as Real / (n_axles - 1) as Real;
        wheels.extend(axle(x, w * 0.45, wr, wr, wt, wt * 0.3));
    }
    Sdf::smooth_union(
        vec![
            Sdf::Union(body).part(0),
            cab.part(1),
            Sdf::Union(wheels).part(2),
        ],
        0.002,
    )
}

/// A toy bus 12–25 cm long: a rounded box body (single or double deck) with a band of window
/// insets on each side, a windscreen inset at the front, and two or three axles.
fn toy_bus(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.12, 0.25);
    let w = l * c.vary(0.3, 0.37);
    let double = c.vary(0.0, 1.0) < 0.35;
    let h = l * if double {
        c.vary(0.45, 0.55)
    } else {
        c.vary(0.3, 0.4)
    };
    let wr = l * c.vary(0.065, 0.085);
    let wt = (l * 0.07).max(0.008);
    let z0 = wr * 0.75;
    let round = l * c.vary(0.02, 0.05);
    let body = rbox(
        p(0.0, 0.0, z0 + h * 0.5),
        Vec3::new(l * 0.5, w * 0.5, h * 0.5),
        round,
        rot_z(0.0),
    );
    let decks = if double { 2 } else { 1 };
    let deck_h = h / decks as Real;
    let wh = deck_h * c.vary(0.32, 0.45);
    let pitch = l * c.vary(0.1, 0.14);
    let depth = 0.0025;
    let mut windows = Vec::new();
    for d in 0..decks {
        let zc = z0 + deck_h * (d as Real + 0.66);
        let x0 = -l * 0.5 + l * 0.06;
        let x1 = l * 0.5 - l * if d == 0 { 0.14 } else { 0.06 };
        let n = (((x1 - x0) / pitch).round() as usize).max(2);
        windows.extend(side_windows(x0, x1, w * 0.5, zc, wh, n, depth));
        // Windscreen (front) and a rear window.
        windows.push(rbox(
            p(l * 0.5, 0.0, zc - if d == 0 { wh * 0.15 } else { 0.0 }),
            Vec3::new(
                depth,
                w * 0.5 - round - 0.002,
                wh * if d == 0 { 0.65 } else { 0.5 },
            ),
            0.0015,
            rot_z(0.0),
        ));
        if c.coin() {
            windows.push(rbox(
                p(-l * 0.5, 0.0, zc),
                Vec3::new(depth, w * 0.3, wh * 0.4),
                0.0015,
                rot_z(0.0),
            ));
        }
    }
    // A door on the -y side: a tall inset near the front (body, not window).
    let door = rbox(
        p(l * 0.5 - l * 0.09, -w * 0.5, z0 + deck_h * 0.5),
        Vec3::new(l * 0.035, depth, deck_h * 0.36),
        0.0015,
        rot_z(0.0),
    );
    let body = body
        .part(0)
        .minus(Sdf::Union(windows).part(1), 0.0)
        .minus(door, 0.0);
    let mut wheels = Vec::new();
    let front = l * 0.5 - l * c.vary(0.15, 0.22);
    let rear = -l * 0.5 + l * c.vary(0.15, 0.24);
    wheels.extend(axle(front, w * 0.5, wr, wr, wt, wt * 0.75));
    wheels.extend(axle(rear, w * 0.5, wr, wr, wt, wt * 0.75));
    if l > 0.17 && c.coin() {
        wheels.extend(axle(rear + wr * 2.3, w * 0.5, wr, wr, wt, wt * 0.75));
    }
    Sdf::smooth_union(vec![body, Sdf::Union(wheels).part(2)], 0.002)
}

/// A toy truck 10–25 cm long: a cab at the front (flat-nosed or with a bonnet) with window
/// insets, a chassis, and a box, open dump bed or tank behind it, on two or three axles.
fn toy_truck(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.1, 0.25);
    let w = l * c.vary(0.32, 0.4);
    let wr = l * c.vary(0.075, 0.1);
    let wt = (l * 0.075).max(0.008);
    let z_c0 = wr * 0.8;
    let z_c1 = wr * 1.45;
    let chassis = rbox(
        p(0.0, 0.0, (z_c0 + z_c1) * 0.5),
        Vec3::new(l * 0.48, w * 0.42, (z_c1 - z_c0) * 0.5),
        0.002,
        rot_z(0.0),
    );
    let cab_l = l * c.vary(0.2, 0.28);
    let cab_h = l * c.vary(0.22, 0.3);
    let bonnet = c.coin();
    let bonnet_l = if bonnet { l * c.vary(0.1, 0.16) } else { 0.0 };
    let cab_x1 = l * 0.5 - bonnet_l;
    let cab_x = cab_x1 - cab_l * 0.5;
    let mut cab = vec![
        chassis,
        rbox(
            p(cab_x, 0.0, z_c1 + cab_h * 0.5 - 0.002),
            Vec3::new(cab_l * 0.5, w * 0.5, cab_h * 0.5),
            l * 0.02,
            rot_z(0.0),
        ),
    ];
    if bonnet {
        let bh = cab_h * c.vary(0.4, 0.55);
        cab.push(rbox(
            p(
                cab_x1 + bonnet_l * 0.5 - 0.004,
                0.0,
                z_c1 + bh * 0.5 - 0.002,
            ),
            Vec3::new(bonnet_l * 0.5 + 0.004, w * 0.44, bh * 0.5),
            l * 0.015,
            rot_z(0.0),
        ));
    }
    let wz = z_c1 + cab_h * 0.68;
    let mut windows = side_windows(
        cab_x - cab_l * 0.3,
        cab_x + cab_l * 0.3,
        w * 0.5,
        wz,
        cab_h * 0.3,
        1,
        0.0025,
    );
    windows.push(rbox(
        p(cab_x1, 0.0, wz),
        Vec3::new(0.0025, w * 0.38, cab_h * 0.17),
        0.0015,
        rot_z(0.0),
    ));
    let cab = Sdf::Union(cab).minus(Sdf::Union(windows), 0.0);
    let gap = l * 0.02;
    let bx1 = cab_x - cab_l * 0.5 - gap;
    let bx0 = -l * 0.5;
    let blen = bx1 - bx0;
    let bxc = (bx0 + bx1) * 0.5;
    let kind = (c.vary(0.0, 3.0) as usize).min(2);
    let cargo = match kind {
        0 => {
            // Box van body.
            let bh = cab_h * c.vary(1.0, 1.35);
            rbox(
                p(bxc, 0.0, z_c1 + bh * 0.5 - 0.002),
                Vec3::new(blen * 0.5, w * 0.5 + 0.002, bh * 0.5),
                l * 0.01,
                rot_z(0.0),
            )
        }
        1 => {
            // Open dump bed.
            let bh = cab_h * c.vary(0.45, 0.7);
            let wall = (l * 0.03).max(0.005);
            let zc = z_c1 + bh * 0.5 - 0.002;
            rbox(
                p(bxc, 0.0, zc),
                Vec3::new(blen * 0.5, w * 0.5, bh * 0.5),
                0.003,
                rot_z(0.0),
            )
            .minus(
                rbox(
                    p(bxc, 0.0, zc + wall),
                    Vec3::new(blen * 0.5 - wall, w * 0.5 - wall, bh * 0.5),
                    0.002,
                    rot_z(0.0),
                ),
                0.0,
            )
        }
        _ => {
            // Tank.
            let tr = w * c.vary(0.42, 0.5);
            let tz = z_c1 + tr - 0.002;
            Sdf::smooth_union(
                vec![
                    cylinder(p(bx0 + 0.002, 0.0, tz), p(bx1, 0.0, tz), tr, tr * 0.4),
                    cylinder(
                        p(bxc, 0.0, tz + tr - 0.004),
                        p(bxc, 0.0, tz + tr + 0.005),
                        tr * 0.35,
                        0.002,
                    ),
                ],
                0.002,
            )
        }
    };
    let mut wheels = axle(cab_x, w * 0.42, wr, wr, wt, wt * 0.35);
    let three = c.coin();
    let rear = -l * 0.5 + blen * if three { 0.22 } else { 0.3 };
    wheels.extend(axle(rear, w * 0.42, wr, wr, wt, wt * 0.35));
    if three {
        wheels.extend(axle(rear + wr * 2.25, w * 0.42, wr, wr, wt, wt * 0.35));
    }
    Sdf::smooth_union(
        vec![cab.part(0), cargo.part(1), Sdf::Union(wheels).part(2)],
        0.002,
    )
}

/// A toy motorcycle 8–18 cm long: two fat wheels, an engine block, tank and body, a seat, a
/// front fork with a handlebar across it; street, sport (front fairing) or chopper (raked
/// fork, high bars) styles.
fn toy_motorcycle(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.08, 0.18);
    let style = (c.vary(0.0, 3.0) as usize).min(2);
    let wr = l * c.vary(0.14, 0.18);
    let wt = (l * c.vary(0.07, 0.11)).max(0.0065);
    let wb = l - 2.0 * wr;
    let (xf, xr) = (wb * 0.5, -wb * 0.5);
    let wheels = Sdf::Union(vec![
        wheel(xf, 0.0, wr, wr, wt),
        wheel(xr, 0.0, wr, wr * c.vary(1.0, 1.1), wt * c.vary(1.0, 1.3)),
        // Hubs.
        cylinder(p(xf, -wt * 0.7, wr), p(xf, wt * 0.7, wr), wr * 0.35, 0.001),
        cylinder(p(xr, -wt * 0.7, wr), p(xr, wt * 0.7, wr), wr * 0.35, 0.001),
    ]);
    let bw = wt * c.vary(0.8, 1.1);
    let z_top = wr * c.vary(2.0, 2.4);
    let mut body = vec![
        // Engine block between the wheels.
        rbox(
            p(-wb * 0.02, 0.0, wr * 1.15),
            Vec3::new(wb * 0.17, bw * 0.7, wr * 0.5),
            wr * 0.15,
            rot_z(0.0),
        ),
        // Tank and frame.
        ellipsoid(
            p(wb * 0.12, 0.0, z_top),
            Vec3::new(wb * 0.26, bw * 0.75, wr * 0.38),
            rot_z(0.0),
        ),
        capsule(
            p(wb * 0.1, 0.0, z_top - wr * 0.1),
            p(0.0, 0.0, wr * 1.1),
            wr * 0.18,
        ),
        // Swingarm and rear fender.
        capsule(p(xr, 0.0, wr), p(-wb * 0.1, 0.0, wr * 1.05), wr * 0.16),
        capsule(
            p(xr - wr * 0.3, 0.0, wr * 1.75),
            p(-wb * 0.2, 0.0, z_top - wr * 0.1),
            wr * 0.2,
        ),
    ];
    let rake = match style {
        2 => c.vary(0.55, 0.75),
        _ => c.vary(0.3, 0.45),
    };
    let fork_len = z_top + wr * if style == 2 { 0.9 } else { 0.5 } - wr;
    let top = p(xf - fork_len * rake.sin(), 0.0, wr + fork_len * rake.cos());
    body.push(capsule(p(xf, 0.0, wr), top, wr * 0.12));
    body.push(capsule(top, p(wb * 0.25, 0.0, z_top), wr * 0.14));
    if style == 1 {
        // Sport fairing over the front.
        body.push(ellipsoid(
            p(xf - wr * 0.6, 0.0, z_top + wr * 0.05),
            Vec3::new(wr * 0.75, bw * 0.9, wr * 0.5),
            rot_y(-0.5),
        ));
    } else {
        body.push(sphere(
            top + Vec3::new(wr * 0.22, 0.0, -wr * 0.15),
            wr * 0.22,
        ));
    }
    let seat_l = wb * c.vary(0.3, 0.45);
    let seat = capsule(
        p(-wb * 0.05 - seat_l, 0.0, z_top + wr * 0.05),
        p(-wb * 0.05, 0.0, z_top + wr * 0.12),
        wr * c.vary(0.18, 0.25),
    );
    let bar_hw = wt * c.vary(1.6, 2.3);
    let bar_r = (wr * 0.09).max(0.0032);
    let rise = if style == 2 { wr * 0.5 } else { wr * 0.12 };
    let back = if style == 2 { wr * 0.35 } else { wr * 0.1 };
    let bar = Sdf::smooth_union(
        vec![
            capsule(top, top + Vec3::new(-back, 0.0, rise), bar_r),
            capsule(
                top + Vec3::new(-back, -bar_hw, rise),
                top + Vec3::new(-back, bar_hw, rise),
                bar_r,
            ),
        ],
        0.002,
    );
    Sdf::smooth_union(
        vec![
            Sdf::smooth_union(body, wr * 0.08).part(0),
            seat.part(1),
            wheels.part(2),
            bar.part(3),
        ],
        0.002,
    )
}

/// A toy plane 12–25 cm long: a tapered fuselage with a cockpit canopy, straight or swept
/// high, mid or low wings, a fin and tailplane, and either a nose propeller or two jet
/// engines under the wings; sometimes fixed wheels.
fn toy_plane(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.12, 0.25);
    let span = l * c.vary(0.75, 1.25);
    let r = l * c.vary(0.06, 0.1);
    let nose = 0.16;
    let fuselage_body = revolve_along(p(-l * 0.5, 0.0, 0.0), Vec3::x(), l, |t| {
        let s = t / l;
        let tail = 0.3 + 0.7 * smoothstep(0.0, 0.55, s);
        let n = ((1.0 - s) / nose).min(1.0);
        r * tail * (1.0 - (1.0 - n) * (1.0 - n)).max(0.0).sqrt()
    });
    let prop = c.coin();
    let mut fuselage = vec![fuselage_body];
    let t_wing = (l * 0.045).max(0.0065);
    let cr = l * c.vary(0.22, 0.32);
    let ct = cr * c.vary(0.45, 0.9);
    let sweep = span
        * 0.5
        * if prop {
            c.vary(0.0, 0.15)
        } else {
            c.vary(0.2, 0.5)
        };
    let x_le = l * c.vary(0.08, 0.2) + cr * 0.5;
    let sp = span * 0.5;
    let wz = r * match (c.vary(0.0, 3.0) as usize).min(2) {
        0 => -0.55,
        1 => 0.0,
        _ => 0.55,
    };
    let wing_poly = vec![
        [x_le, 0.0],
        [x_le - sweep, sp],
        [x_le - sweep - ct, sp],
        [x_le - cr, 0.0],
        [x_le - sweep - ct, -sp],
        [x_le - sweep, -sp],
    ];
    let mut wings = vec![slab(
        wing_poly,
        t_wing,
        t_wing * 0.45,
        p(0.0, 0.0, wz),
        rot_z(0.0),
    )];
    if prop {
        let hub = p(l * 0.5, 0.0, 0.0);
        fuselage.push(sphere(hub, r * 0.45));
        let blade = l * c.vary(0.14, 0.2);
        let a = c.vary(0.0, PI);
        for s in [-1.0, 1.0] {
            let dir = Vec3::new(0.0, a.cos(), a.sin()) * s;
            fuselage.push(capsule(
                hub + Vec3::new(r * 0.2, 0.0, 0.0),
                hub + Vec3::new(r * 0.2, 0.0, 0.0) + dir * blade,
                (l * 0.02).max(0.0035),
            ));
        }
    } else {
        let er = r * c.vary(0.45, 0.6);
        for s in [-1.0, 1.0] {
            let y = s * sp * 0.45;
            let x = x_le - sweep * 0.45 - cr * 0.2;
            let z = wz - t_wing * 0.5 - er * 0.8;
            wings.push(cylinder(
                p(x - cr * 0.5, y, z),
                p(x + cr * 0.15, y, z),
                er,
                er * 0.3,
            ));
        }
    }
    if c.coin() {
        // Fixed landing gear.
        let gr = r * 0.45;
        for s in [-1.0, 1.0] {
            let y = s * r * 1.1;
            let x = x_le - cr * 0.3;
            fuselage.push(capsule(
                p(x, s * r * 0.4, -r * 0.5),
                p(x, y, -r * 1.3),
                (l * 0.016).max(0.0035),
            ));
            fuselage.push(wheel(x, y, -r * 1.3 - gr * 0.5, gr, (l * 0.035).max(0.006)));
        }
    }
    let x_tail = -l * 0.5;
    let fin_h = r * c.vary(1.6, 2.4);
    let fin_l = l * c.vary(0.16, 0.24);
    let ht_sp = sp * c.vary(0.3, 0.45);
    let ht_c = fin_l * c.vary(0.7, 1.0);
    let tail = Sdf::Union(vec![
        slab(
            vec![
                [x_tail, 0.0],
                [x_tail + fin_l, 0.0],
                [x_tail + fin_l * 0.35, fin_h],
                [x_tail + 0.002, fin_h],
            ],
            t_wing,
            t_wing * 0.45,
            p(0.0, 0.0, 0.0),
            rot_x(PI * 0.5),
        ),
        slab(
            vec![
                [x_tail + ht_c, 0.0],
                [x_tail + ht_c * 0.4, ht_sp],
                [x_tail, ht_sp],
                [x_tail, -ht_sp],
                [x_tail + ht_c * 0.4, -ht_sp],
            ],
            t_wing,
            t_wing * 0.45,
            p(0.0, 0.0, r * 0.1),
            rot_z(0.0),
        ),
    ]);
    let cockpit = ellipsoid(
        p(l * c.vary(0.18, 0.28), 0.0, r * 0.55),
        Vec3::new(l * c.vary(0.08, 0.13), r * 0.6, r * 0.6),
        rot_z(0.0),
    );
    Sdf::smooth_union(
        vec![
            Sdf::Union(fuselage).part(0),
            Sdf::Union(wings).part(1),
            tail.part(2),
            cockpit.part(3),
        ],
        0.002,
    )
}
