//! The real-robot objects of the paper that are categories of their own: rice paddle, dustpan,
//! bouquet, pitcher and small bucket. All are functional (the real-robot tasks are
//! task-oriented) and unseen: no model trains on them, they form a reserve evaluation split.

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, Group, ShapeCtx};
use crate::part::PartRole::{Avoid, Neutral, Use};
use crate::sdf::Sdf;
use odg_core::math::{Iso3, Real, UnitQuat, Vec3};
use std::f64::consts::PI;

const CREAM: [u8; 3] = [225, 215, 190];
const GREY: [u8; 3] = [140, 140, 145];
const BLUE: [u8; 3] = [60, 100, 200];
const RED: [u8; 3] = [200, 40, 40];
const PINK: [u8; 3] = [230, 120, 160];
const GREEN: [u8; 3] = [70, 150, 60];
const KRAFT: [u8; 3] = [190, 150, 100];
const YELLOW: [u8; 3] = [235, 200, 50];
const GLASS: [u8; 3] = [170, 205, 220];

/// Every category of this table: functional, unseen.
const GROUP: Group = Group {
    functionality: Functionality::Functional,
    exposure: Exposure::Unseen,
};

pub(super) fn categories() -> Vec<CategorySpec> {
    vec![
        GROUP.spec(
            "rice_paddle",
            &[
                part!(
                    "handle",
                    Use,
                    &[
                        "scoop rice with the paddle",
                        "serve rice",
                        "hold the rice paddle"
                    ],
                    CREAM
                ),
                part!("blade", Avoid, &["scoop rice", "flatten the rice"], CREAM),
            ],
            "lying flat, long axis along x, blade towards +x, handle towards -x, flat faces \
             along ±z (a cranked blade rises towards +z)",
            2,
            0.005,
            rice_paddle,
        ),
        GROUP.spec(
            "dustpan",
            &[
                part!(
                    "handle",
                    Use,
                    &[
                        "sweep dust into the dustpan",
                        "hold the dustpan",
                        "empty the dustpan"
                    ],
                    GREY
                ),
                part!("pan", Avoid, &["collect the dust"], BLUE),
                part!("lip", Avoid, &["rest the lip on the floor"], GREY),
            ],
            "z up, floor plate on the ground, open front with the lip towards +x, back wall and \
             handle towards -x",
            3,
            0.006,
            dustpan,
        ),
        GROUP.spec(
            "bouquet",
            &[
                part!("flowers", Avoid, &["smell the flowers"], PINK),
                part!(
                    "wrap",
                    Use,
                    &["hand over the bouquet", "hold the bouquet"],
                    KRAFT
                ),
                part!(
                    "stems",
                    Use,
                    &["put the flowers in a vase", "hold the bouquet by the stems"],
                    GREEN
                ),
            ],
            "lying on its side, long axis along x, flower heads towards +x, stem ends towards -x",
            3,
            0.006,
            bouquet,
        ),
        GROUP.spec(
            "pitcher",
            &[
                part!(
                    "body",
                    Neutral,
                    &["hold the pitcher body", "fill the pitcher"],
                    GLASS
                ),
                part!(
                    "handle",
                    Use,
                    &[
                        "pour water from the pitcher",
                        "lift the pitcher",
                        "hand over the pitcher"
                    ],
                    GLASS
                ),
                part!("spout", Avoid, &["pour water"], GLASS),
            ],
            "z up, opening on top, spout towards +x, handle towards -x",
            3,
            0.005,
            pitcher,
        ),
        GROUP.spec(
            "small_bucket",
            &[
                part!(
                    "body",
                    Neutral,
                    &["hold the bucket body", "fill the bucket"],
                    RED
                ),
                part!(
                    "handle",
                    Use,
                    &["carry the bucket", "hang up the bucket"],
                    YELLOW
                ),
                part!("rim", Neutral, &["pour out the bucket"], RED),
            ],
            "z up, opening on top, the bail handle pivots on ±y and leans towards +x (upright \
             to lying against the side)",
            3,
            0.006,
            small_bucket,
        ),
    ]
}

/// A placed sub-tree: `body` built in a local frame, moved by `rot` then to `at`.
fn placed(body: Sdf, at: Vec3, rot: UnitQuat) -> Sdf {
    Sdf::Transformed {
        object_from_local: Iso3::from_parts(at.into(), rot),
        body: Box::new(body),
    }
}

/// Superellipse outline centred at `(cx, 0)` with half axes `ax`, `ay` (exponent 2 = ellipse,
/// larger = squarer); its width scales by `1 + taper * u` along x (`u` in [-1, 1]).
fn blade_outline(cx: Real, ax: Real, ay: Real, expo: Real, taper: Real) -> Vec<[Real; 2]> {
    (0..48)
        .map(|i| 2.0 * PI * i as Real / 48.0)
        .map(|a| {
            let (u, v) = (a.cos(), a.sin());
            let su = u.signum() * u.abs().powf(2.0 / expo);
            let sv = v.signum() * v.abs().powf(2.0 / expo);
            [cx + ax * su, ay * sv * (1.0 + taper * su)]
        })
        .collect()
}

fn rice_paddle(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.185, 0.235);
    let bl = l * c.vary(0.32, 0.52);
    let bw = bl * c.vary(0.55, 0.95);
    let (x0, x1) = (-l * 0.5, l * 0.5);
    // Round (2) to spade-like (3.5) blades, wider at the tip or at the neck.
    let expo = c.vary(2.0, 3.5);
    let taper = c.vary(-0.12, 0.18);
    let crank = if c.coin() { c.vary(0.08, 0.28) } else { 0.0 };
    let bt = c.vary(0.0045, 0.006);
    let bx0 = x1 - bl;
    let blade = slab(
        blade_outline(bl * 0.5, bl * 0.5, bw * 0.5, expo, taper),
        bt,
        bt * 0.45,
        p(0.0, 0.0, 0.0),
        rot_z(0.0),
    );
    // The blade rises (cranks) about its root.
    let blade = placed(blade, Vec3::new(bx0, 0.0, 0.0), rot_y(-crank));
    let neck_w = c.vary(0.016, 0.028);
    let end_w = neck_w * c.vary(0.9, 1.6);
    let ht = c.vary(0.006, 0.012);
    let xe = x0 + end_w * 0.5;
    let mut poly = vec![[bx0 + bl * 0.12, -neck_w * 0.5]];
    // Rounded handle end.
    for i in 0..=8 {
        let a = -PI * 0.5 - PI * i as Real / 8.0;
        poly.push([xe + end_w * 0.5 * a.cos(), end_w * 0.5 * a.sin()]);
    }
    poly.push([bx0 + bl * 0.12, neck_w * 0.5]);
    poly.reverse();
    let mut handle = slab(poly, ht, ht * 0.45, p(0.0, 0.0, 0.0), rot_z(0.0));
    if c.coin() {
        // A hanging hole near the end.
        handle = handle.minus(
            cylinder(
                p(xe, 0.0, -0.01),
                p(xe, 0.0, 0.01),
                (end_w * 0.22).min(0.0055),
                0.0,
            ),
            0.001,
        );
    }
    Sdf::smooth_union(vec![handle.part(0), blade.part(1)], 0.008)
}

fn dustpan(c: &mut ShapeCtx<'_>) -> Sdf {
    let w = c.size(0.19, 0.31);
    let d = w * c.vary(0.62, 1.05);
    let hb = c.vary(0.04, 0.11);
    let hf = c.vary(0.006, 0.025);
    let wb = w * (1.0 - c.vary(0.0, 0.22));
    let expo = c.vary(0.8, 2.4);
    let t = 0.006;
    let (xb, xf) = (-d * 0.5, d * 0.5);
    let floor = slab(
        vec![
            [xb, -wb * 0.5],
            [xf, -w * 0.5],
            [xf, w * 0.5],
            [xb, wb * 0.5],
        ],
        t,
        0.002,
        p(0.0, 0.0, t * 0.5),
        rot_z(0.0),
    );
    let mut pan = vec![floor];
    let edge = Vec3::new(d, (w - wb) * 0.5, 0.0);
    let el = edge.norm();
    let ang = (edge.y / edge.x).atan();
    for s in [-1.0, 1.0] {
        // Side wall: its height falls from hb at the back to hf at the front.
        let mut poly = vec![[0.0, 0.0], [el, 0.0]];
        for i in 0..=8 {
            let u = el * (1.0 - i as Real / 8.0);
            poly.push([u, hf + (hb - hf) * (1.0 - u / el).powf(expo)]);
        }
        pan.push(slab(
            poly,
            t,
            0.002,
            p(xb, s * wb * 0.5, 0.0),
            rot_z(s * ang) * rot_x(PI / 2.0),
        ));
    }
    pan.push(rbox(
        p(xb, 0.0, hb * 0.5),
        Vec3::new(t * 0.5, wb * 0.5, hb * 0.5),
        0.002,
        rot_z(0.0),
    ));
    if c.vary(0.0, 1.0) < 0.6 {
        // A hood over the back.
        let hl = d * c.vary(0.2, 0.5);
        let drop = c.vary(0.0, 0.2);
        pan.push(rbox(
            p(xb + hl * 0.5, 0.0, hb - t * 0.5 - hl * 0.5 * drop.sin()),
            Vec3::new(hl * 0.5, wb * 0.5 + t * 0.3, t * 0.5),
            0.002,
            rot_y(drop),
        ));
    }
    let pan = Sdf::smooth_union(pan, 0.004);
    let lip = rbox(
        p(xf + 0.004, 0.0, 0.003),
        Vec3::new(0.01, w * 0.5 + 0.001, 0.003),
        0.0025,
        rot_z(0.0),
    );
    // Handle from the back wall, rising towards -x.
    let hl = c.vary(0.06, 0.2);
    let tilt = c.vary(0.0, 0.6);
    let zh = hb * c.vary(0.45, 0.95);
    let dir = Vec3::new(-tilt.cos(), 0.0, tilt.sin());
    let a = p(xb + 0.01, 0.0, zh);
    let b = a + dir * hl;
    let handle = if c.coin() {
        let hw = c.vary(0.012, 0.018);
        let hh = c.vary(0.006, 0.009);
        let mid = a + dir * (hl * 0.5);
        let bar = rbox(mid, Vec3::new(hl * 0.5, hw, hh), hh * 0.8, rot_y(tilt));
        let e = a + dir * (hl - 0.018);
        let n = Vec3::new(tilt.sin(), 0.0, tilt.cos());
        bar.minus(
            cylinder(e - n * 0.03, e + n * 0.03, (hw * 0.45).min(0.0065), 0.0),
            0.001,
        )
    } else {
        let r0 = c.vary(0.010, 0.014);
        capsule_chain(
            &[a, a + dir * (hl * 0.5), b],
            &[r0, r0 * 1.1, r0 * 1.2],
            0.004,
        )
    };
    Sdf::smooth_union(vec![handle.part(0), pan.part(1), lip.part(2)], 0.005)
}

fn bouquet(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.27, 0.45);
    let hr = l * c.vary(0.15, 0.28);
    let x0 = -l * 0.5;
    let xh = l * 0.5 - hr;
    let tie = x0 + l * c.vary(0.22, 0.35);
    // Flower heads on a dome around (xh, 0, 0), facing +x, around a filler core.
    let rf = hr * c.vary(0.28, 0.42);
    let spread = c.vary(0.9, 1.3);
    let n_ring = 5 + (c.vary(0.0, 4.0) as usize);
    let mut flowers = vec![ellipsoid(
        p(xh, 0.0, 0.0),
        Vec3::new(hr * 0.65, hr * 0.8, hr * 0.8),
        rot_z(0.0),
    )];
    flowers.push(sphere(p(xh + hr - rf, 0.0, 0.0), rf));
    let phase = c.vary(0.0, 2.0 * PI);
    let flat = c.coin();
    for ring in 0..2 {
        let n = if ring == 0 { n_ring } else { n_ring + 3 };
        let theta = (if ring == 0 { 0.55 } else { 1.05 }) * spread.min(1.2);
        for i in 0..n {
            let phi = phase + 2.0 * PI * (i as Real + 0.5 * ring as Real) / n as Real;
            let rr = rf * c.vary(0.8, 1.1);
            let dist = if flat { hr * 0.7 } else { hr - rr };
            let q = p(
                xh + dist * theta.cos(),
                dist * theta.sin() * phi.cos(),
                dist * theta.sin() * phi.sin(),
            );
            if flat {
                // Daisy-like discs facing outwards.
                let out = (q - p(xh, 0.0, 0.0)).normalize();
                flowers.push(ellipsoid(q, Vec3::new(rr, rr, rr * 0.5), z_to(out)));
            } else {
                flowers.push(sphere(q, rr));
            }
            // A short stalk into the core keeps every head attached.
            flowers.push(capsule(p(xh, 0.0, 0.0), q, 0.005));
        }
    }
    if c.coin() {
        // Leaves poking out between the heads and the wrap.
        for i in 0..4 {
            let phi = phase + PI * 0.25 + PI * 0.5 * i as Real;
            let dir = Vec3::new(-0.5, phi.cos(), phi.sin()).normalize();
            let q = p(xh - hr * 0.2, 0.0, 0.0) + dir * (hr * 0.5);
            flowers.push(capsule(p(xh - hr * 0.2, 0.0, 0.0), q, 0.006));
            flowers.push(ellipsoid(
                q,
                Vec3::new(hr * 0.12, hr * 0.1, hr * 0.45),
                z_to(dir),
            ));
        }
    }
    let flowers = Sdf::smooth_union(flowers, 0.006);
    // Stems: a bundle gathered at the tie, fanning into the heads and out at the cut ends.
    let n_st = 5 + (c.vary(0.0, 3.0) as usize);
    let rs = c.vary(0.0045, 0.0055);
    let fan = c.vary(1.6, 2.6);
    let mut stems = Vec::new();
    for i in 0..n_st {
        let a = 2.0 * PI * i as Real / n_st as Real;
        let (cy, cz) = (0.007 * a.cos(), 0.007 * a.sin());
        let end = p(x0 + c.vary(0.0, 0.012), cy * fan, cz * fan);
        let at_tie = p(tie, cy, cz);
        let top = p(xh, cy * 3.0, cz * 3.0);
        stems.push(capsule(end, at_tie, rs));
        stems.push(capsule(at_tie, top, rs));
    }
    let stems = Sdf::smooth_union(stems, 0.004);
    let wrap = if c.coin() {
        // A paper cone from the tie up around the heads.
        let r_tie = 0.007 + rs;
        let mouth = xh + hr * c.vary(-0.2, 0.15);
        let r_mouth = hr * c.vary(0.8, 0.98);
        // Solid: a hollow cone closed by the stems and the heads would hold a sealed void.
        let cl = mouth - tie;
        revolve_along(p(tie, 0.0, 0.0), Vec3::x(), cl, |t| {
            r_tie + (r_mouth - r_tie) * t / cl
        })
    } else {
        // A ribbon band round the stems with a bow.
        let bl = c.vary(0.025, 0.045);
        let band = cylinder(
            p(tie - bl * 0.5, 0.0, 0.0),
            p(tie + bl * 0.5, 0.0, 0.0),
            0.0175,
            0.004,
        );
        let lr = c.vary(0.015, 0.025);
        Sdf::smooth_union(
            vec![
                band,
                ellipsoid(
                    p(tie - lr * 0.5, 0.0, 0.022),
                    Vec3::new(lr, 0.006, 0.008),
                    rot_y(0.5),
                ),
                ellipsoid(
                    p(tie + lr * 0.5, 0.0, 0.022),
                    Vec3::new(lr, 0.006, 0.008),
                    rot_y(-0.5),
                ),
            ],
            0.004,
        )
    };
    Sdf::smooth_union(vec![flowers.part(0), wrap.part(1), stems.part(2)], 0.004)
}

fn pitcher(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.16, 0.25);
    let rb = h * c.vary(0.24, 0.38);
    let kind = (c.vary(0.0, 4.0) as usize).min(3);
    let a = c.vary(0.08, 0.22);
    let radius = move |z: Real| -> Real {
        let t = (z / h).clamp(0.0, 1.0);
        let r = match kind {
            // Straight, narrowing a little towards the top.
            0 => 1.0 - a * t,
            // Bellied jug with a narrower neck.
            1 => 0.82 + 0.28 * (PI * t * 0.85).sin() - 0.1 * t,
            // Waisted.
            2 => 1.0 - a * 1.3 * (PI * t).sin(),
            // Flaring towards the top.
            _ => 0.85 + a * t,
        };
        rb * r
    };
    let wall = 0.005;
    let outer = revolve(0.0, 0.0, 0.0, h, |z| {
        radius(z) - 0.004 * (1.0 - smoothstep(0.0, 0.006, z))
    });
    let cavity = revolve(0.0, 0.0, 0.007, h + 0.03, |z| radius(z.min(h)) - wall);
    let body = outer.minus(cavity, 0.002);
    let rt = radius(h);
    // Spout: a trough rising out of the rim at +x.
    let elev = c.vary(0.3, 0.7);
    let sl = c.vary(0.03, 0.055);
    let s0 = rt * c.vary(0.38, 0.6);
    let s1 = s0 * c.vary(0.45, 0.75);
    let trough = clip(
        shell(0.0, 0.0, vec![[s0, 0.0], [s1, sl]], wall),
        -Vec3::x(),
        0.0,
    );
    let spout = placed(
        trough,
        Vec3::new(rt - s0 * 0.6, 0.0, h - s0 * 0.3),
        rot_y(PI * 0.5 - elev),
    );
    let body = body.minus(
        capsule(
            p(rt - 0.004, 0.0, h - s0 * 0.3),
            p(rt + 0.004, 0.0, h + s0 * 0.1),
            s0 * 0.7,
        ),
        0.002,
    );
    // Handle on -x: a ring or an angular loop.
    let z_top = h * c.vary(0.78, 0.9);
    let z_bot = h * c.vary(0.25, 0.45);
    let hr = c.vary(0.0065, 0.009);
    let reach = c.vary(0.03, 0.045);
    let xt = -radius(z_top) + 0.004;
    let xb = -radius(z_bot) + 0.004;
    let xo = -radius(0.5 * (z_top + z_bot)) - reach;
    let pts: Vec<_> = if c.coin() {
        // A rounded C loop: half an ellipse from the upper to the lower root.
        (0..=8)
            .map(|i| PI * i as Real / 8.0)
            .map(|a| {
                let x_root = xt + (xb - xt) * (1.0 - a.cos()) * 0.5;
                let bulge = (x_root - xo) * a.sin();
                p(
                    x_root - bulge,
                    0.0,
                    0.5 * (z_top + z_bot) + 0.5 * (z_top - z_bot) * a.cos(),
                )
            })
            .collect()
    } else {
        // An angular loop: out near the top, down, back in low.
        vec![
            p(xt, 0.0, z_top),
            p(xo + 0.01, 0.0, z_top + 0.004),
            p(xo, 0.0, z_top - 0.015),
            p(xo + 0.006, 0.0, z_bot + 0.01),
            p(xb, 0.0, z_bot),
        ]
    };
    let radii = vec![hr; pts.len()];
    let handle = capsule_chain(&pts, &radii, 0.006);
    Sdf::smooth_union(vec![body.part(0), handle.part(1), spout.part(2)], 0.005)
}

fn small_bucket(c: &mut ShapeCtx<'_>) -> Sdf {
    let h = c.size(0.095, 0.165);
    let rt = h * c.vary(0.48, 0.62);
    let rb = rt * c.vary(0.68, 0.9);
    let belly = c.vary(-0.04, 0.06);
    let wall = 0.004;
    let mut line = vec![[0.0, 0.002]];
    for i in 0..=6 {
        let t = i as Real / 6.0;
        let r = rb + (rt - rb) * t + rt * belly * (PI * t).sin();
        line.push([r, 0.002 + (h - 0.002) * t]);
    }
    let radius = |z: Real| rb + (rt - rb) * (z / h) + rt * belly * (PI * z / h).sin();
    let mut body = vec![shell(0.0, 0.0, line, wall)];
    if c.coin() {
        // A moulded band round the middle.
        let zb = h * c.vary(0.3, 0.6);
        body.push(torus(p(0.0, 0.0, zb), Vec3::z(), radius(zb), 0.003));
    }
    // Ears carrying the bail pivots on ±y.
    let zp = h - c.vary(0.012, 0.022);
    let rp = radius(zp);
    let bail_r = rp + 0.012;
    for s in [-1.0, 1.0] {
        body.push(cylinder(
            p(0.0, s * (rp - 0.002), zp),
            p(0.0, s * (bail_r + 0.004), zp),
            0.0065,
            0.002,
        ));
    }
    let body = Sdf::smooth_union(body, 0.004);
    let rim = torus(p(0.0, 0.0, h), Vec3::z(), rt, c.vary(0.004, 0.006));
    // Bail: a half ring over the top in the yz plane, turned about the pivot axis (y).
    let br = c.vary(0.0032, 0.004);
    let mut bail = vec![clip(
        torus(p(0.0, 0.0, 0.0), Vec3::x(), bail_r, br),
        -Vec3::z(),
        0.0,
    )];
    if c.coin() {
        bail.push(cylinder(
            p(0.0, -c.vary(0.02, 0.03), bail_r),
            p(0.0, c.vary(0.02, 0.03), bail_r),
            c.vary(0.007, 0.009),
            0.003,
        ));
    }
    let lean = if c.coin() {
        c.vary(0.0, 0.3)
    } else {
        c.vary(0.8, 1.2)
    };
    let handle = placed(
        Sdf::smooth_union(bail, 0.003),
        Vec3::new(0.0, 0.0, zp),
        rot_y(lean),
    );
    Sdf::smooth_union(vec![body.part(0), handle.part(1), rim.part(2)], 0.003)
}
