//! Everyday functional objects of the paper's seen test set that the original tables lacked:
//! dish, facial cream jar, camera, hair dryer, hand cream tube, Rubik's cube, computer mouse,
//! shampoo bottle, shoe, tape measure and wallet.
//!
//! Sizes follow typical real objects (side to dinner plates 16–28 cm across, 15–50 ml cream
//! jars 5–7.6 cm across, EU 32–46 shoes 21–30 cm long, 3–8 m tape measures). Each generator draws
//! its shape variety (styles, proportions, optional features) from the [`ShapeCtx`] rng only, and
//! sizes from [`ShapeCtx::size`]. Where a part is a region of one smooth body (a mouse's buttons,
//! a cube's faces, a shoe's heel counter) the body is cut by half-spaces into labelled pieces
//! whose sharp union is the body again.

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, Group, ShapeCtx};
use crate::part::PartRole::{Avoid, Neutral, Use};
use crate::sdf::Sdf;
use odg_core::math::{Iso3, Point3, Real, UnitQuat, Vec3};
use std::f64::consts::PI;

const WHITE: [u8; 3] = [235, 235, 230];
const GREY: [u8; 3] = [150, 150, 155];
const STEEL: [u8; 3] = [190, 195, 200];
const BLACK: [u8; 3] = [40, 40, 45];
const RED: [u8; 3] = [200, 40, 40];
const BLUE: [u8; 3] = [50, 90, 200];
const GREEN: [u8; 3] = [40, 150, 70];
const YELLOW: [u8; 3] = [235, 205, 50];
const ORANGE: [u8; 3] = [240, 130, 30];
const BROWN: [u8; 3] = [120, 80, 45];
const TAN: [u8; 3] = [205, 165, 120];
const PINK: [u8; 3] = [235, 170, 185];
const CREAM: [u8; 3] = [245, 235, 215];

/// Every category of this table: functional, seen.
const GROUP: Group = Group {
    functionality: Functionality::Functional,
    exposure: Exposure::Seen,
};

pub(super) fn categories() -> Vec<CategorySpec> {
    vec![
        GROUP.spec(
            "dish",
            &[
                part!(
                    "rim",
                    Use,
                    &[
                        "serve food on the dish",
                        "hand over the dish",
                        "hold the dish by its rim"
                    ],
                    WHITE
                ),
                part!("well", Neutral, &["put food on the dish"], CREAM),
                part!("foot_ring", Neutral, &["set the dish down"], GREY),
            ],
            "z up, eating face on top, foot ring underneath; rotationally symmetric about z",
            3,
            0.0045,
            dish,
        ),
        GROUP.spec(
            "facial_cream",
            &[
                part!(
                    "jar",
                    Use,
                    &["hold the facial cream jar", "scoop out some cream"],
                    PINK
                ),
                part!(
                    "lid",
                    Use,
                    &["unscrew the lid of the facial cream", "open the jar"],
                    WHITE
                ),
            ],
            "z up along the jar axis, screw lid on top; rotationally symmetric about z",
            2,
            0.006,
            facial_cream,
        ),
        GROUP.spec(
            "camera",
            &[
                part!("body", Neutral, &["hold the camera body"], BLACK),
                part!(
                    "grip",
                    Use,
                    &["take a photo", "hold the camera by its grip"],
                    GREY
                ),
                part!("lens", Avoid, &["zoom the lens"], STEEL),
                part!("shutter_button", Use, &["press the shutter button"], RED),
            ],
            "lens axis towards +x, body width along y, top (shutter button) towards +z; the grip \
             is on the -y end (the photographer's right hand)",
            3,
            0.004,
            camera,
        ),
        GROUP.spec(
            "hair_dryer",
            &[
                part!(
                    "handle",
                    Use,
                    &[
                        "dry hair with the hair dryer",
                        "hold the hair dryer by its handle"
                    ],
                    BLACK
                ),
                part!("body", Neutral, &["hold the hair dryer body"], PINK),
                part!("nozzle", Avoid, &["blow hot air"], GREY),
                part!("intake", Avoid, &["draw in air"], GREY),
            ],
            "barrel along x, nozzle towards +x, air intake towards -x, handle pointing down (-z) \
             and slightly back",
            3,
            0.005,
            hair_dryer,
        ),
        GROUP.spec(
            "hand_cream",
            &[
                part!(
                    "tube",
                    Use,
                    &["apply hand cream", "squeeze the hand cream tube"],
                    WHITE
                ),
                part!("cap", Neutral, &["open the cap"], BLUE),
                part!(
                    "crimp",
                    Neutral,
                    &["hold the tube by its crimped end"],
                    WHITE
                ),
            ],
            "standing on its cap: tube axis along z, cap at the bottom, crimped end on top; the \
             crimp runs along x, flat faces along ±y",
            2,
            0.004,
            hand_cream,
        ),
        GROUP.spec(
            "rubik_cube",
            &[
                part!(
                    "top_face",
                    Use,
                    &[
                        "twist the top layer of the rubik's cube",
                        "solve the rubik's cube"
                    ],
                    WHITE
                ),
                part!("bottom_face", Neutral, &["hold the rubik's cube"], YELLOW),
                part!(
                    "front_face",
                    Use,
                    &["turn the front face of the rubik's cube"],
                    GREEN
                ),
                part!("back_face", Neutral, &["hold the rubik's cube"], BLUE),
                part!("right_face", Neutral, &["hold the rubik's cube"], RED),
                part!("left_face", Neutral, &["hold the rubik's cube"], ORANGE),
            ],
            "a cube with faces normal to the axes: top face towards +z, front face towards +x, \
             right face towards +y; a turned instance has its top (about z) or front (about x) \
             layer twisted",
            2,
            0.006,
            rubik_cube,
        ),
        GROUP.spec(
            "mouse",
            &[
                part!(
                    "shell",
                    Use,
                    &["move the computer mouse", "hold the mouse"],
                    GREY
                ),
                part!(
                    "left_button",
                    Use,
                    &["click the left mouse button"],
                    [75, 75, 80]
                ),
                part!("right_button", Use, &["right-click with the mouse"], BLACK),
                part!("scroll_wheel", Use, &["scroll with the mouse wheel"], STEEL),
            ],
            "lying on its flat bottom, long axis along x, buttons and scroll wheel towards +x, \
             left button on the +y side",
            2,
            0.006,
            mouse,
        ),
        GROUP.spec(
            "shampoo",
            &[
                part!(
                    "body",
                    Use,
                    &[
                        "wash hair with the shampoo",
                        "squeeze out some shampoo",
                        "hold the shampoo bottle"
                    ],
                    BLUE
                ),
                part!("cap", Neutral, &["open the cap", "press the pump"], WHITE),
            ],
            "z up along the bottle axis, flip cap or pump on top, wide faces along ±y, pump \
             nozzle towards +x",
            3,
            0.006,
            shampoo,
        ),
        GROUP.spec(
            "shoe",
            &[
                part!("sole", Neutral, &["set the shoe down"], GREY),
                part!(
                    "upper",
                    Neutral,
                    &["pick up the shoe", "hand over the shoe"],
                    BLUE
                ),
                part!(
                    "heel_counter",
                    Use,
                    &["hold the shoe by its heel", "put the shoe on the rack"],
                    BROWN
                ),
                part!(
                    "collar",
                    Use,
                    &["put on the shoe", "pull the shoe on by its collar"],
                    TAN
                ),
            ],
            "sole down (z up), toe towards +x, heel towards -x, opening on top over the heel",
            3,
            0.005,
            shoe,
        ),
        GROUP.spec(
            "tape_measure",
            &[
                part!(
                    "case",
                    Use,
                    &[
                        "measure a length with the tape measure",
                        "hold the tape measure"
                    ],
                    YELLOW
                ),
                part!("hook", Neutral, &["pull out the tape by its hook"], STEEL),
                part!("lock_button", Use, &["lock the tape"], BLACK),
                part!(
                    "belt_clip",
                    Neutral,
                    &["clip the tape measure onto a belt"],
                    BLACK
                ),
            ],
            "case standing on its flat bottom, tape exit and end hook at the bottom front \
             towards +x, flat faces along ±y, belt clip on the -y face, lock button on top or \
             front",
            2,
            0.0035,
            tape_measure,
        ),
        GROUP.spec(
            "wallet",
            &[
                part!(
                    "cover",
                    Use,
                    &[
                        "open the wallet",
                        "take a card out of the wallet",
                        "hand over the wallet"
                    ],
                    BROWN
                ),
                part!(
                    "fold",
                    Neutral,
                    &["hold the wallet by its fold"],
                    [90, 60, 35]
                ),
            ],
            "folded bifold lying flat (thickness along z), fold along y at -x, opening edge \
             towards +x; a slightly opened instance lifts its top leaf about the fold",
            1,
            0.004,
            wallet,
        ),
    ]
}

/// `s` moved rigidly by `rot` about the point `pivot`.
fn turned(s: Sdf, pivot: Point3, rot: UnitQuat) -> Sdf {
    let t = pivot.coords - rot * pivot.coords;
    Sdf::Transformed {
        object_from_local: Iso3::from_parts(t.into(), rot),
        body: Box::new(s),
    }
}

/// `s` cut by every half-space `n · p <= offset` of `planes`.
fn clip_all(s: Sdf, planes: &[(Vec3, Real)]) -> Sdf {
    planes.iter().fold(s, |acc, &(n, off)| clip(acc, n, off))
}

/// The axis-aligned box `lo..hi`: for cutting a body where a half-space would leave its
/// support (and so its bounds and maximum diagonal) untouched.
fn keep_box(lo: Point3, hi: Point3) -> Sdf {
    rbox(
        Point3::from((lo.coords + hi.coords) * 0.5),
        (hi - lo) * 0.5,
        0.0,
        UnitQuat::identity(),
    )
}

/// The rotation taking local x to y, local y to z and local z to x (a slab drawn in the yz
/// plane and extruded along x).
fn yz_plane() -> UnitQuat {
    rot_z(PI / 2.0) * rot_x(PI / 2.0)
}

/// A body along z whose cross-section at height `z` spans `±a(z)` in x and `±b(z)` in y: the
/// front and side silhouettes intersected, their corners trimmed by a solid of revolution.
fn oval_sweep(
    z0: Real,
    z1: Real,
    a: impl Fn(Real) -> Real,
    b: impl Fn(Real) -> Real,
    rounding: Real,
) -> Sdf {
    let n = 24;
    let zs: Vec<Real> = (0..=n)
        .map(|i| z0 + (z1 - z0) * i as Real / n as Real)
        .collect();
    let amax = zs.iter().map(|&z| a(z)).fold(0.0, Real::max);
    let bmax = zs.iter().map(|&z| b(z)).fold(0.0, Real::max);
    let outline = |f: &dyn Fn(Real) -> Real| -> Vec<[Real; 2]> {
        let mut v: Vec<[Real; 2]> = zs.iter().map(|&z| [f(z), z]).collect();
        v.extend(zs.iter().rev().map(|&z| [-f(z), z]));
        v
    };
    let front = slab(
        outline(&a),
        2.0 * bmax + 0.002,
        rounding,
        p(0.0, 0.0, 0.0),
        rot_x(PI / 2.0),
    );
    let side = slab(
        outline(&b),
        2.0 * amax + 0.002,
        rounding,
        p(0.0, 0.0, 0.0),
        yz_plane(),
    );
    let round = revolve(0.0, 0.0, z0 - 0.001, z1 + 0.001, |z| {
        let (az, bz) = (a(z), b(z));
        (az * az + 0.12 * bz * bz).sqrt()
    });
    Sdf::Intersect(vec![front, side, round])
}

fn dish(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.08, 0.14);
    let t = c.vary(0.0045, 0.006);
    let style = (c.vary(0.0, 3.0) as usize).min(2);
    let foot_h = c.vary(0.004, 0.008);
    let foot_r = r * c.vary(0.32, 0.48);
    // 0: rimmed plate, 1: coupe plate (no marked rim step), 2: deep dish with a wide rim.
    let (well_r, depth, rim_rise, expo) = match style {
        0 => (
            r * c.vary(0.62, 0.74),
            c.vary(0.010, 0.016),
            c.vary(0.003, 0.009),
            1.2,
        ),
        1 => (
            r * c.vary(0.78, 0.88),
            c.vary(0.008, 0.014),
            c.vary(0.008, 0.016),
            1.8,
        ),
        _ => (
            r * c.vary(0.5, 0.68),
            c.vary(0.024, 0.045),
            c.vary(0.003, 0.008),
            1.2,
        ),
    };
    let z0 = foot_h + 0.5 * t;
    let amax: Real = 0.4 * PI;
    let mut well = vec![[0.0, z0]];
    for i in 0..=8 {
        let a = amax * i as Real / 8.0;
        well.push([
            well_r * (0.55 + 0.45 * a.sin() / amax.sin()),
            z0 + depth * (1.0 - a.cos()) / (1.0 - amax.cos()),
        ]);
    }
    let zw = z0 + depth;
    let rim_pts: Vec<[Real; 2]> = (0..=5)
        .map(|i| i as Real / 5.0)
        .map(|f| [well_r + (r - well_r) * f, zw + rim_rise * f.powf(expo)])
        .collect();
    let mut rim = vec![shell(0.0, 0.0, rim_pts, t)];
    if c.coin() {
        rim.push(torus(
            p(0.0, 0.0, zw + rim_rise),
            Vec3::z(),
            r - 0.001,
            0.5 * t + 0.0012,
        ));
    }
    if c.vary(0.0, 1.0) < 0.35 {
        // Lug handles of a serving dish.
        let ll = c.vary(0.015, 0.028);
        let lw = c.vary(0.022, 0.035);
        for sx in [-1.0, 1.0] {
            rim.push(slab(
                rounded_rect(0.5 * ll + 0.01, lw, 0.012),
                t,
                0.002,
                p(sx * (r + 0.5 * ll - 0.01), 0.0, zw + rim_rise),
                UnitQuat::identity(),
            ));
        }
    }
    let foot = shell(
        0.0,
        0.0,
        vec![[foot_r, z0], [foot_r + 0.002, 0.0025]],
        0.005,
    );
    Sdf::smooth_union(
        vec![
            Sdf::Union(rim).part(0),
            shell(0.0, 0.0, well, t).part(1),
            foot.part(2),
        ],
        0.003,
    )
}

fn facial_cream(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.023, 0.04);
    let hb = 2.0 * r * c.vary(0.40, 0.58);
    let taper = c.vary(-0.06, 0.1);
    let rb = c.vary(0.003, 0.008);
    let body = revolve(0.0, 0.0, 0.0, hb, move |z| {
        let base = r * (1.0 - taper * z / hb);
        base - rb * (1.0 - smoothstep(0.0, 1.5 * rb, z)) - 0.002 * smoothstep(hb - 0.003, hb, z)
    });
    let r_top = r * (1.0 - taper);
    let gap = c.vary(0.002, 0.004);
    let neck = cylinder(
        p(0.0, 0.0, hb - 0.003),
        p(0.0, 0.0, hb + gap + 0.003),
        r_top * 0.9 - 0.001,
        0.0,
    );
    let lr = r_top * c.vary(1.0, 1.07);
    let hl = 2.0 * r * c.vary(0.22, 0.34);
    let z_lid = hb + gap;
    let mut lid = vec![cylinder(
        p(0.0, 0.0, z_lid),
        p(0.0, 0.0, z_lid + hl),
        lr,
        c.vary(0.002, 0.006),
    )];
    if c.coin() {
        // Domed lid.
        lid.push(ellipsoid(
            p(0.0, 0.0, z_lid + hl - 0.002),
            Vec3::new(lr * 0.85, lr * 0.85, c.vary(0.004, 0.008)),
            UnitQuat::identity(),
        ));
    } else {
        // Stepped lid with a raised centre disc.
        lid.push(cylinder(
            p(0.0, 0.0, z_lid + hl - 0.002),
            p(0.0, 0.0, z_lid + hl + 0.003),
            lr * c.vary(0.6, 0.8),
            0.0015,
        ));
    }
    Sdf::smooth_union(
        vec![
            Sdf::Union(vec![body, neck]).part(0),
            Sdf::smooth_union(lid, 0.003).part(1),
        ],
        0.0015,
    )
}

fn camera(c: &mut ShapeCtx<'_>) -> Sdf {
    // Smaller instances are compacts with a short retracted zoom, larger ones mirrorless
    // bodies with a deep grip and a prime or zoom lens.
    let mirrorless = c.size_u > 0.45;
    let w = c.size(0.088, 0.14);
    let h = w * if mirrorless {
        c.vary(0.6, 0.7)
    } else {
        c.vary(0.56, 0.64)
    };
    let dep = if mirrorless {
        c.vary(0.030, 0.040)
    } else {
        c.vary(0.022, 0.030)
    };
    let round = c.vary(0.003, 0.008).min(dep * 0.3);
    let mut body = vec![rbox(
        p(0.0, 0.0, 0.5 * h),
        Vec3::new(0.5 * dep, 0.5 * w, 0.5 * h),
        round,
        UnitQuat::identity(),
    )];
    let g = if mirrorless {
        c.vary(0.012, 0.022)
    } else {
        c.vary(0.005, 0.009)
    };
    let gw = c.vary(0.022, 0.030);
    let gh = 0.5 * h * c.vary(0.8, 0.95);
    let grip = rbox(
        p(0.5 * dep + 0.5 * g - 0.004, -0.5 * w + 0.5 * gw, gh),
        Vec3::new(0.5 * g + 0.004, 0.5 * gw, gh),
        (0.5 * g + 0.004) * 0.9,
        UnitQuat::identity(),
    );
    let (rl, ll) = if mirrorless {
        let u = (c.size_u - 0.45) / 0.55;
        (c.vary(0.026, 0.033), 0.025 + 0.07 * u + c.vary(0.0, 0.01))
    } else {
        (c.vary(0.014, 0.02), c.vary(0.008, 0.022))
    };
    let zl = if mirrorless { 0.45 * h } else { 0.5 * h };
    let rl = rl.min(zl - 0.006);
    let yl = (w * if mirrorless {
        c.vary(0.04, 0.12)
    } else {
        c.vary(0.05, 0.2)
    })
    .max(-0.5 * w + gw + rl + 0.006);
    let xf = 0.5 * dep;
    let mut lens = vec![
        cylinder(
            p(xf - 0.002, yl, zl),
            p(xf + 0.005, yl, zl),
            rl + 0.003,
            0.001,
        ),
        cylinder(p(xf, yl, zl), p(xf + ll, yl, zl), rl, 0.002),
    ];
    if mirrorless && c.coin() {
        // Focus ring.
        lens.push(cylinder(
            p(xf + ll * 0.45, yl, zl),
            p(xf + ll * 0.45 + 0.012, yl, zl),
            rl + 0.0018,
            0.001,
        ));
    }
    let lens = Sdf::Union(lens).minus(
        cylinder(
            p(xf + ll - 0.003, yl, zl),
            p(xf + ll + 0.01, yl, zl),
            rl - 0.0045,
            0.0,
        ),
        0.001,
    );
    let xs = xf - round.max(0.006) - 0.002;
    let ys = -0.5 * w + 0.5 * gw;
    let shutter = cylinder(
        p(xs, ys, h - 0.002),
        p(xs, ys, h + 0.0035),
        c.vary(0.004, 0.0055),
        0.001,
    );
    if c.coin() {
        // Mode dial.
        body.push(cylinder(
            p(-0.1 * dep, ys + 0.5 * gw + 0.014, h - 0.002),
            p(-0.1 * dep, ys + 0.5 * gw + 0.014, h + 0.005),
            c.vary(0.009, 0.012),
            0.001,
        ));
    }
    if mirrorless && c.vary(0.0, 1.0) < 0.7 {
        // Viewfinder hump above the lens.
        let wb = c.vary(0.018, 0.026);
        let hh = c.vary(0.010, 0.016);
        body.push(slab(
            vec![[-wb, -0.003], [wb, -0.003], [0.6 * wb, hh], [-0.6 * wb, hh]],
            dep * 0.85,
            0.003,
            p(-0.05 * dep, yl, h),
            yz_plane(),
        ));
    }
    Sdf::smooth_union(
        vec![
            Sdf::smooth_union(body, 0.003).part(0),
            grip.part(1),
            lens.part(2),
            shutter.part(3),
        ],
        0.003,
    )
}

fn hair_dryer(c: &mut ShapeCtx<'_>) -> Sdf {
    let bl = c.size(0.15, 0.23);
    let br = c.size(0.030, 0.040) + c.vary(-0.005, 0.006);
    let taper = c.vary(0.0, 0.25);
    let bulge = if c.coin() {
        c.vary(0.15, 0.4)
    } else {
        c.vary(0.0, 0.1)
    };
    let x0 = -0.5 * bl;
    let x1 = 0.5 * bl;
    let body = revolve_along(p(x0, 0.0, 0.0), Vec3::x(), bl, move |t| {
        let u = t / bl;
        br * (1.0 + bulge * (1.0 - u).powi(3) - taper * u) * (0.8 + 0.2 * smoothstep(0.0, 0.012, t))
    });
    // Rear air intake: a flat grille disc with a rim, or a domed grille.
    let ri = br * (1.0 + bulge) * 0.78;
    let dx = c.vary(0.006, 0.014);
    let intake = if c.coin() {
        Sdf::Union(vec![
            cylinder(p(x0 - dx, 0.0, 0.0), p(x0 + 0.004, 0.0, 0.0), ri, 0.002),
            torus(p(x0 - dx + 0.002, 0.0, 0.0), Vec3::x(), ri - 0.003, 0.003),
        ])
    } else {
        clip(
            ellipsoid(
                p(x0 + 0.004, 0.0, 0.0),
                Vec3::new(dx + 0.004, ri, ri),
                UnitQuat::identity(),
            ),
            Vec3::x(),
            x0 + 0.004,
        )
    };
    let rf = br * (1.0 - taper);
    let nl = c.vary(0.025, 0.07);
    let nozzle = if c.coin() {
        // Flat concentrator.
        let nw = rf * c.vary(0.9, 1.2);
        let nt = c.vary(0.008, 0.010);
        Sdf::smooth_union(
            vec![
                revolve_along(p(x1 - 0.004, 0.0, 0.0), Vec3::x(), 0.5 * nl, move |t| {
                    rf * (0.95 - 0.25 * t / (0.5 * nl))
                }),
                rbox(
                    p(x1 + 0.6 * nl, 0.0, 0.0),
                    Vec3::new(0.4 * nl, nw, nt),
                    nt * 0.8,
                    UnitQuat::identity(),
                ),
            ],
            0.012,
        )
        .minus(
            rbox(
                p(x1 + nl, 0.0, 0.0),
                Vec3::new(0.006, nw - 0.005, nt - 0.005),
                0.001,
                UnitQuat::identity(),
            ),
            0.001,
        )
    } else {
        let rn = rf * c.vary(0.6, 0.8);
        revolve_along(p(x1 - 0.004, 0.0, 0.0), Vec3::x(), nl, move |t| {
            rf * 0.97 + (rn - rf * 0.97) * smoothstep(0.0, nl * 0.8, t)
        })
        .minus(
            cylinder(
                p(x1 + nl - 0.008, 0.0, 0.0),
                p(x1 + nl + 0.01, 0.0, 0.0),
                rn - 0.005,
                0.0,
            ),
            0.001,
        )
    };
    let xh = x0 + bl * c.vary(0.25, 0.55);
    let tilt = c.vary(0.05, 0.45);
    let hl = c.size(0.085, 0.115) + c.vary(-0.015, 0.015);
    let top = p(xh, 0.0, -0.4 * br);
    let dir = Vec3::new(-tilt.sin(), 0.0, -tilt.cos());
    let bot = top + dir * hl;
    let mut handle = vec![if c.coin() {
        capsule(top, bot, c.vary(0.014, 0.018))
    } else {
        rbox(
            top + dir * (0.5 * hl),
            Vec3::new(c.vary(0.016, 0.02), c.vary(0.012, 0.015), 0.5 * hl + 0.008),
            0.01,
            z_to(dir),
        )
    }];
    // Cord strain relief.
    handle.push(cylinder(
        bot,
        bot + dir * 0.022,
        c.vary(0.006, 0.008),
        0.002,
    ));
    if c.coin() {
        // Switch on the front of the handle.
        let front = Vec3::new(tilt.cos(), 0.0, -tilt.sin());
        handle.push(rbox(
            top + dir * (0.35 * hl) + front * 0.013,
            Vec3::new(0.004, 0.006, 0.011),
            0.002,
            z_to(dir),
        ));
    }
    Sdf::smooth_union(
        vec![
            Sdf::smooth_union(handle, 0.004).part(0),
            body.part(1),
            nozzle.part(2),
            intake.part(3),
        ],
        0.008,
    )
}

fn hand_cream(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.09, 0.13);
    let hw = 0.5 * l * c.vary(0.3, 0.5) - 0.001;
    let flip = c.coin();
    let rt = c.vary(0.010, 0.018).min(hw - 0.002);
    let (cap_h, cap_r, rn) = if flip {
        let cr = rt * c.vary(1.0, 1.15);
        (c.vary(0.014, 0.02), cr, rt * 0.85)
    } else {
        // A short screw cap or a tall one.
        let cr = c.vary(0.008, 0.013).min(rt);
        let ch = if c.coin() {
            c.vary(0.011, 0.016)
        } else {
            c.vary(0.02, 0.03)
        };
        (ch, cr, cr * 0.8)
    };
    let crimp_h = c.vary(0.006, 0.016);
    let zs = cap_h + if flip { 0.0015 } else { 0.004 };
    let zc = l - crimp_h * 0.6;
    let sh = 0.006;
    let bc = 0.0022;
    let round_part = move |z: Real| rn + (rt - rn) * smoothstep(0.0, sh, z - zs);
    let a = move |z: Real| {
        let s = ((z - zs) / (zc - zs)).clamp(0.0, 1.0);
        round_part(z) + (hw - rt) * smoothstep(0.05, 0.8, s)
    };
    let b = move |z: Real| {
        let s = ((z - zs) / (zc - zs)).clamp(0.0, 1.0);
        let f = ((s - 0.1) / 0.9).clamp(0.0, 1.0).powf(1.2);
        round_part(z) * (1.0 - f) + bc * f
    };
    let tube = oval_sweep(zs, zc, a, b, 0.0015);
    let crimp = rbox(
        p(0.0, 0.0, l - 0.5 * crimp_h),
        Vec3::new(hw + 0.0015, bc, 0.5 * crimp_h),
        0.0015,
        UnitQuat::identity(),
    );
    let cap = if flip {
        if c.coin() {
            cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, cap_h + 0.002), cap_r, 0.003)
        } else {
            // Oval flip cap.
            rbox(
                p(0.0, 0.0, 0.5 * (cap_h + 0.002)),
                Vec3::new(cap_r * 1.2, cap_r * 0.85, 0.5 * (cap_h + 0.002)),
                0.004,
                UnitQuat::identity(),
            )
        }
    } else {
        Sdf::Union(vec![
            cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, cap_h), cap_r, 0.0015),
            cylinder(
                p(0.0, 0.0, cap_h - 0.001),
                p(0.0, 0.0, zs + 0.003),
                cap_r * 0.75,
                0.0,
            ),
        ])
    };
    Sdf::smooth_union(vec![tube.part(0), cap.part(1), crimp.part(2)], 0.002)
}

fn rubik_cube(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.046, 0.068);
    let h = 0.5 * s;
    let round = c.vary(0.002, 0.006);
    let g = c.vary(0.0024, 0.0032);
    let depth = c.vary(0.0025, 0.0035);
    let id = UnitQuat::identity();
    let cube = rbox(p(0.0, 0.0, 0.0), Vec3::repeat(h), round, id);
    let mut cuts = Vec::new();
    for k in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut c0 = p(0.0, 0.0, 0.0);
            c0[k] = sign * s / 6.0;
            let mut he = Vec3::repeat(h + 0.01);
            he[k] = 0.5 * g;
            cuts.push(rbox(c0, he, 0.0, id));
        }
    }
    let grooves = Sdf::Union(cuts).minus(
        rbox(p(0.0, 0.0, 0.0), Vec3::repeat(h - depth), 0.0, id),
        0.0,
    );
    let solved = cube.minus(grooves, 0.0);
    // Some instances have a layer turned part of the way (top about z or front about x).
    let twist = if c.vary(0.0, 1.0) < 0.6 {
        c.vary(0.1, 0.45) * if c.coin() { 1.0 } else { -1.0 }
    } else {
        0.0
    };
    let k = if c.coin() { 2 } else { 0 };
    let axis_unit = if k == 2 {
        Vec3::z_axis()
    } else {
        Vec3::x_axis()
    };
    let axis = axis_unit.into_inner();
    let rot = UnitQuat::from_axis_angle(&axis_unit, twist);
    let normals = [
        Vec3::z(),
        -Vec3::z(),
        Vec3::x(),
        -Vec3::x(),
        Vec3::y(),
        -Vec3::y(),
    ];
    let mut faces = Vec::new();
    for (i, n) in normals.iter().enumerate() {
        // The pyramid over face `n`: n · p >= |e · p| for the four other axis directions.
        let planes: Vec<(Vec3, Real)> = normals
            .iter()
            .filter(|e| e.dot(n).abs() < 0.5)
            .map(|e| (e - n, 0.0))
            .collect();
        let face = if twist == 0.0 {
            clip_all(solved.clone(), &planes)
        } else {
            let (lo, hi) = (-Vec3::repeat(s), Vec3::repeat(s));
            let fixed = Sdf::Intersect(vec![
                solved.clone(),
                keep_box(lo.into(), (hi - axis * (s - s / 6.0)).into()),
            ]);
            let layer = Sdf::Intersect(vec![
                solved.clone(),
                keep_box((lo + axis * (s + s / 6.0 - 0.001)).into(), hi.into()),
            ]);
            Sdf::Union(vec![
                clip_all(fixed, &planes),
                Sdf::Transformed {
                    object_from_local: Iso3::from_parts(Vec3::zeros().into(), rot),
                    body: Box::new(clip_all(layer, &planes)),
                },
            ])
        };
        faces.push(face.part(i as u16));
    }
    Sdf::Union(faces)
}

fn mouse(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.094, 0.13);
    let w = l * c.vary(0.48, 0.64);
    let h = l * c.vary(0.26, 0.38);
    let hump = c.vary(0.0, 0.2);
    let zc = -0.15 * h;
    let rz = h - zc;
    let (xr, rxr) = (-l * hump, l * (0.5 - hump));
    let (xf, rxf) = (0.1 * l, 0.4 * l);
    let rzf = rz * c.vary(0.75, 0.9);
    let id = UnitQuat::identity();
    let mut shell_parts = vec![
        ellipsoid(p(xr, 0.0, zc), Vec3::new(rxr, 0.5 * w, rz), id),
        ellipsoid(
            p(xf, 0.0, zc),
            Vec3::new(rxf, 0.5 * w * c.vary(0.78, 0.95), rzf),
            id,
        ),
    ];
    if c.coin() {
        // Thumb flare on the left (+y) side: an ergonomic right-handed mouse.
        shell_parts.push(ellipsoid(
            p(-0.05 * l, 0.38 * w, zc + 0.3 * rz),
            Vec3::new(0.22 * l, 0.18 * w, 0.35 * rz),
            id,
        ));
    }
    let body = Sdf::Intersect(vec![
        Sdf::smooth_union(shell_parts, 0.01),
        keep_box(p(-l, -l, 0.0), p(l, l, 2.0 * h)),
    ]);
    let top_at = |x: Real| {
        let e = |xe: Real, rx: Real, rzz: Real| {
            let q = (x - xe) / rx;
            zc + rzz * (1.0 - q * q).max(0.0).sqrt()
        };
        e(xr, rxr, rz).max(e(xf, rxf, rzf))
    };
    let x_split = l * c.vary(-0.02, 0.1);
    let zb = 0.5 * h;
    let xw = x_split + (0.5 * l - x_split) * c.vary(0.3, 0.45);
    let rw = c.vary(0.009, 0.011);
    let zw = top_at(xw) - rw + 0.0035;
    let ww = c.vary(0.0035, 0.0045);
    let wheel = cylinder(p(xw, -ww, zw), p(xw, ww, zw), rw, 0.0015);
    let shell = Sdf::Union(vec![
        clip(body.clone(), Vec3::x(), x_split),
        clip(body.clone(), Vec3::z(), zb),
    ]);
    let button = |side: Real| {
        clip_all(
            body.clone(),
            &[
                (-Vec3::x(), -x_split),
                (-Vec3::z(), -zb),
                (Vec3::y() * -side, 0.0),
            ],
        )
    };
    Sdf::smooth_union(
        vec![
            Sdf::Union(vec![
                shell.part(0),
                button(1.0).part(1),
                button(-1.0).part(2),
            ]),
            wheel.part(3),
        ],
        0.002,
    )
}

fn shampoo(c: &mut ShapeCtx<'_>) -> Sdf {
    let ht = c.size(0.16, 0.26);
    let pump = c.coin();
    let top_h = if pump {
        c.vary(0.055, 0.075)
    } else {
        c.vary(0.025, 0.035)
    };
    let hb = ht - top_h;
    let w = c.size(0.055, 0.08) * c.vary(0.8, 1.2);
    let d = w * if c.coin() {
        c.vary(0.42, 0.7)
    } else {
        c.vary(0.85, 1.0)
    };
    let corner = 0.5 * d * c.vary(0.5, 0.98);
    let prism = slab(
        rounded_rect(0.5 * w, 0.5 * d, corner),
        hb,
        c.vary(0.004, 0.01),
        p(0.0, 0.0, 0.5 * hb),
        UnitQuat::identity(),
    );
    let rn = c.vary(0.011, 0.016);
    let zsh = hb * c.vary(0.55, 0.9);
    let big = 0.5 * (w * w + d * d).sqrt() + 0.002;
    let waist = if c.coin() { c.vary(0.08, 0.25) } else { 0.0 };
    let shoulder = revolve(0.0, 0.0, -0.001, hb + 0.001, move |z| {
        let body_r = big * (1.0 - waist * (PI * (z / zsh).min(1.0)).sin());
        let s = smoothstep(zsh, hb, z);
        body_r * (1.0 - s) + rn * s
    });
    let body = Sdf::Union(vec![
        Sdf::Intersect(vec![prism, shoulder]),
        cylinder(p(0.0, 0.0, hb - 0.01), p(0.0, 0.0, hb + 0.004), rn, 0.001),
    ]);
    let cap = if pump {
        let collar_r = rn + c.vary(0.003, 0.006);
        let collar_h = c.vary(0.012, 0.018);
        let head_h = c.vary(0.012, 0.016);
        let zn = ht - 0.5 * head_h;
        let nl = c.vary(0.02, 0.035);
        Sdf::smooth_union(
            vec![
                cylinder(
                    p(0.0, 0.0, hb - 0.001),
                    p(0.0, 0.0, hb + collar_h),
                    collar_r,
                    0.002,
                ),
                cylinder(
                    p(0.0, 0.0, hb + collar_h - 0.002),
                    p(0.0, 0.0, ht - head_h + 0.002),
                    c.vary(0.0045, 0.006),
                    0.0,
                ),
                rbox(
                    p(0.004, 0.0, zn),
                    Vec3::new(c.vary(0.014, 0.02), c.vary(0.01, 0.014), 0.5 * head_h),
                    0.004,
                    UnitQuat::identity(),
                ),
                capsule(p(0.01, 0.0, zn), p(0.01 + nl, 0.0, zn - 0.004), 0.0045),
            ],
            0.002,
        )
    } else {
        let rc = rn + c.vary(0.002, 0.008);
        let cyl = cylinder(p(0.0, 0.0, hb), p(0.0, 0.0, ht), rc, c.vary(0.002, 0.005));
        let cyl = if c.coin() {
            let a: Real = c.vary(0.2, 0.35);
            clip(
                cyl,
                Vec3::new(a.sin(), 0.0, a.cos()),
                a.cos() * (hb + top_h * 0.8),
            )
        } else {
            cyl
        };
        Sdf::Union(vec![
            cyl,
            rbox(
                p(rc, 0.0, hb + top_h * 0.55),
                Vec3::new(0.003, 0.006, 0.003),
                0.0015,
                UnitQuat::identity(),
            ),
        ])
    };
    Sdf::smooth_union(vec![body.part(0), cap.part(1)], 0.003)
}

fn shoe(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.21, 0.30);
    let leather = c.vary(0.0, 1.0) < 0.4;
    let w = l * c.vary(0.34, 0.39);
    let toe_len = w * if leather {
        c.vary(0.6, 0.85)
    } else {
        c.vary(0.42, 0.55)
    };
    // Footprint half width along x (heel at -l/2, toe at +l/2); the arch (+y) side is
    // narrower at the waist.
    let hh = 0.33 * w;
    let half_width = move |x: Real, arch: bool| -> Real {
        let u = (x + 0.5 * l) / l;
        let knots = [
            (0.0, hh),
            (0.4, if arch { 0.27 * w } else { 0.31 * w }),
            (0.72, 0.5 * w),
            (1.0, 0.4 * w),
        ];
        let mut base = knots[3].1;
        for win in knots.windows(2) {
            let ((u0, v0), (u1, v1)) = (win[0], win[1]);
            if u <= u1 {
                let t = ((u - u0) / (u1 - u0)).clamp(0.0, 1.0);
                base = v0 + (v1 - v0) * (0.5 - 0.5 * (PI * t).cos());
                break;
            }
        }
        let from_heel = x + 0.5 * l;
        let from_toe = 0.5 * l - x;
        let mut f = 1.0;
        if from_heel < hh {
            let q = (hh - from_heel) / hh;
            f *= (1.0 - q * q).max(0.0).sqrt();
        }
        if from_toe < toe_len {
            let q = (toe_len - from_toe) / toe_len;
            f *= (1.0 - q * q).max(0.0).sqrt();
        }
        base * f
    };
    let n = 32;
    let xs: Vec<Real> = (0..=n)
        .map(|i| -0.5 * l + l * 0.5 * (1.0 - (PI * i as Real / n as Real).cos()))
        .collect();
    let mut outline: Vec<[Real; 2]> = xs.iter().map(|&x| [x, half_width(x, true)]).collect();
    outline.extend(xs[1..n].iter().rev().map(|&x| [x, -half_width(x, false)]));
    // Side profile of the sole: top and bottom heights along x.
    let sole_t = if leather {
        c.vary(0.008, 0.012)
    } else {
        c.vary(0.02, 0.032)
    };
    let heel_h = if leather { c.vary(0.018, 0.028) } else { 0.0 };
    let spring = c.vary(0.006, 0.014);
    let sole_top = move |x: Real| -> Real {
        let u = (x + 0.5 * l) / l;
        let lift = spring * smoothstep(0.75, 1.0, u).powf(1.5);
        if leather {
            sole_t + (heel_h + 0.004 - sole_t) * (1.0 - smoothstep(0.25, 0.62, u)) + lift
        } else {
            sole_t * (1.2 - 0.4 * u) + lift
        }
    };
    let sole_bottom = move |x: Real| -> Real {
        let u = (x + 0.5 * l) / l;
        let lift = spring * smoothstep(0.75, 1.0, u).powf(1.5);
        if leather && u > 0.22 {
            let shank = (sole_top(x) - sole_t).max(0.0);
            shank * smoothstep(0.22, 0.24, u) + lift
        } else {
            0.004 * (1.0 - smoothstep(0.0, 0.06, u)) + lift
        }
    };
    let m = 48;
    let px: Vec<Real> = (0..=m)
        .map(|i| -0.5 * l - 0.01 + (l + 0.02) * i as Real / m as Real)
        .collect();
    let mut side: Vec<[Real; 2]> = px.iter().map(|&x| [x, sole_top(x)]).collect();
    side.extend(px.iter().rev().map(|&x| [x, sole_bottom(x)]));
    // Upper: toe box, vamp and heel ellipsoids above the sole's top.
    let id = UnitQuat::identity();
    let (h_toe, h_vamp) = if leather {
        (c.vary(0.03, 0.038), c.vary(0.05, 0.06))
    } else {
        (c.vary(0.035, 0.048), c.vary(0.058, 0.072))
    };
    let xu = |u: Real| -0.5 * l + u * l;
    let collar_front = if leather {
        c.vary(0.055, 0.065)
    } else if c.vary(0.0, 1.0) < 0.3 {
        c.vary(0.09, 0.12)
    } else {
        c.vary(0.065, 0.08)
    };
    let slope: Real = c.vary(0.05, 0.2);
    let xh = xu(0.26);
    let zh = sole_top(xh);
    let col_n = Vec3::new(slope.sin(), 0.0, slope.cos());
    let col_off = col_n.dot(&Vec3::new(xh, 0.0, zh + collar_front));
    // The footprint prism also caps the height (a half-space cut would not bound the support).
    let z_back = (col_off + 0.5 * l * slope.sin()) / slope.cos();
    let zmax = (z_back + 0.004)
        .max(zh + collar_front + 0.02)
        .max(sole_top(xu(0.52)) + h_vamp);
    let footprint = slab(
        outline,
        zmax + 0.002,
        0.002,
        p(0.0, 0.0, 0.5 * (zmax - 0.002)),
        UnitQuat::identity(),
    );
    let sole = Sdf::Intersect(vec![
        footprint.clone(),
        slab(side, 1.2 * w, 0.0, p(0.0, 0.0, 0.0), rot_x(PI / 2.0)),
    ]);
    let heel_big = clip(
        ellipsoid(
            p(xh, 0.0, zh),
            Vec3::new(0.25 * l, 0.345 * w, 1.6 * collar_front),
            id,
        ),
        col_n,
        col_off,
    );
    let toe = ellipsoid(
        p(xu(0.72), 0.0, sole_top(xu(0.72)) + 0.3 * h_toe),
        Vec3::new(0.25 * l, 0.95 * half_width(xu(0.72), true), h_toe),
        id,
    );
    let vamp = ellipsoid(
        p(xu(0.52), 0.0, sole_top(xu(0.52)) - 0.004),
        Vec3::new(0.3 * l, 0.44 * w, h_vamp),
        id,
    );
    let mut above: Vec<[Real; 2]> = px.iter().map(|&x| [x, sole_top(x) - 0.004]).collect();
    above.extend([[px[m], 0.4], [px[0], 0.4]]);
    let above = slab(above, 1.2 * w, 0.0, p(0.0, 0.0, 0.0), rot_x(PI / 2.0));
    let outer = Sdf::Intersect(vec![
        Sdf::smooth_union(vec![heel_big, vamp, toe], 0.02),
        above,
        footprint,
    ]);
    // The opening: a shrunken, lifted copy of the heel shape.
    let scale_top = (1.0 - (1.0 / 1.6_f64).powi(2)).sqrt();
    let rx_o = 0.25 * l * scale_top - 0.008;
    let ry_o = 0.345 * w * scale_top - 0.007;
    let x_o = xh + 0.006;
    let cavity = ellipsoid(
        p(x_o, 0.0, zh + collar_front + 0.01),
        Vec3::new(rx_o, ry_o, collar_front * 0.75 + 0.01),
        id,
    );
    let mut upper = vec![outer.minus(cavity, 0.003)];
    if !leather && c.coin() {
        // Tongue leaning back out of the opening.
        upper.push(rbox(
            p(x_o + rx_o - 0.008, 0.0, zh + collar_front - 0.004),
            Vec3::new(0.004, ry_o * 0.7, 0.022),
            0.0035,
            rot_y(-0.45),
        ));
    }
    let u = Sdf::smooth_union(upper, 0.004);
    let band = 0.014;
    let x_cf = x_o + rx_o + 0.004;
    let x_hc = xu(0.24);
    let collar = clip_all(u.clone(), &[(-col_n, -(col_off - band)), (Vec3::x(), x_cf)]);
    let heel = clip_all(u.clone(), &[(col_n, col_off - band), (Vec3::x(), x_hc)]);
    let rest = Sdf::Union(vec![
        clip(u.clone(), -Vec3::x(), -x_cf),
        clip_all(u, &[(col_n, col_off - band), (-Vec3::x(), -x_hc)]),
    ]);
    Sdf::smooth_union(
        vec![
            sole.part(0),
            Sdf::Union(vec![rest.part(1), heel.part(2), collar.part(3)]),
        ],
        0.004,
    )
}

fn tape_measure(c: &mut ShapeCtx<'_>) -> Sdf {
    let a = c.size(0.052, 0.08);
    let la = a * c.vary(0.95, 1.12);
    let t = a * c.vary(0.42, 0.55);
    let id = UnitQuat::identity();
    let xc = -0.5 * la + 0.5 * a;
    let mut case = if c.coin() {
        // D-shaped: round back, square front.
        let round = c.vary(0.004, 0.008);
        vec![
            cylinder(
                p(xc, -0.5 * t, 0.5 * a),
                p(xc, 0.5 * t, 0.5 * a),
                0.5 * a,
                round,
            ),
            rbox(
                p(0.5 * (xc + 0.5 * la), 0.0, 0.5 * a),
                Vec3::new(0.5 * (0.5 * la - xc), 0.5 * t, 0.5 * a),
                round,
                id,
            ),
        ]
    } else {
        vec![rbox(
            p(0.0, 0.0, 0.5 * a),
            Vec3::new(0.5 * la, 0.5 * t, 0.5 * a),
            c.vary(0.01, 0.018),
            id,
        )]
    };
    if c.coin() {
        // Raised hubs on both faces.
        let hr = a * c.vary(0.22, 0.32);
        case.push(cylinder(
            p(xc.max(-0.5 * la + hr + 0.006), -0.5 * t - 0.003, 0.5 * a),
            p(xc.max(-0.5 * la + hr + 0.006), 0.5 * t + 0.003, 0.5 * a),
            hr,
            0.0015,
        ));
    }
    let xf = 0.5 * la;
    let tw = c.vary(0.016, 0.026).min(t - 0.008);
    let ext = if c.coin() {
        c.vary(0.002, 0.006)
    } else {
        c.vary(0.012, 0.03)
    };
    let hook_th = 0.0035;
    let hook = Sdf::Union(vec![
        rbox(
            p(xf + 0.5 * ext - 0.002, 0.0, 0.0045),
            Vec3::new(0.5 * ext + 0.003, 0.5 * tw, 0.0018),
            0.0008,
            id,
        ),
        rbox(
            p(xf + ext + 0.5 * hook_th, 0.0, 0.007),
            Vec3::new(0.5 * hook_th, 0.5 * tw + 0.0015, 0.007),
            0.001,
            id,
        ),
    ]);
    let lock = if c.coin() {
        rbox(
            p(xf - 0.3 * a, 0.0, a + 0.002),
            Vec3::new(c.vary(0.009, 0.014), 0.22 * t, 0.004),
            0.002,
            id,
        )
    } else {
        rbox(
            p(xf + 0.002, 0.0, 0.62 * a),
            Vec3::new(0.004, 0.22 * t, c.vary(0.008, 0.012)),
            0.002,
            id,
        )
    };
    let gap = 0.003;
    let cth = c.vary(0.003, 0.004);
    let cw = c.vary(0.014, 0.022);
    let cl = a * c.vary(0.55, 0.75);
    let cx = 0.5 * (xc + 0.5 * la) * c.vary(0.0, 1.0);
    let ztop = 0.92 * a;
    let clip_plate = rbox(
        p(cx, -0.5 * t - gap - 0.5 * cth, ztop - 0.5 * cl),
        Vec3::new(0.5 * cw, 0.5 * cth, 0.5 * cl),
        0.0014,
        rot_x(-c.vary(0.03, 0.09)),
    );
    let bridge = rbox(
        p(cx, -0.5 * t - 0.5 * gap - 0.001, ztop - 0.006),
        Vec3::new(0.5 * cw, 0.5 * gap + 0.002, 0.006),
        0.001,
        id,
    );
    Sdf::smooth_union(
        vec![
            Sdf::Union(case).part(0),
            hook.part(1),
            lock.part(2),
            Sdf::Union(vec![clip_plate, bridge]).part(3),
        ],
        0.0015,
    )
}

fn wallet(c: &mut ShapeCtx<'_>) -> Sdf {
    let lx = c.size(0.102, 0.116);
    let ly = lx * c.vary(0.76, 0.86);
    let tl = 0.5 * c.vary(0.014, 0.024);
    let open = if c.coin() { 0.0 } else { c.vary(0.06, 0.22) };
    let puff = tl * c.vary(0.35, 0.48);
    let id = UnitQuat::identity();
    let x0 = -0.5 * lx;
    let leaf = |zc: Real| {
        rbox(
            p(0.0, 0.0, zc),
            Vec3::new(0.5 * lx, 0.5 * ly, 0.5 * tl),
            puff,
            id,
        )
    };
    let pivot = p(x0 + tl, 0.0, tl);
    let mut cover = vec![leaf(0.5 * tl), turned(leaf(1.5 * tl), pivot, rot_y(-open))];
    if open == 0.0 {
        if c.coin() {
            // Snap strap over the opening edge.
            cover.push(rbox(
                p(0.5 * lx - 0.012, 0.0, 2.0 * tl + 0.0005),
                Vec3::new(0.014, 0.011, 0.002),
                0.0015,
                id,
            ));
            cover.push(rbox(
                p(0.5 * lx + 0.0005, 0.0, 1.2 * tl),
                Vec3::new(0.002, 0.011, 0.9 * tl + 0.002),
                0.0015,
                id,
            ));
            cover.push(cylinder(
                p(0.5 * lx - 0.016, 0.0, 2.0 * tl),
                p(0.5 * lx - 0.016, 0.0, 2.0 * tl + 0.0045),
                0.005,
                0.001,
            ));
        } else {
            // Zip around the three open edges, with its pull.
            let i = 0.0015;
            let pts = [
                p(x0 + 2.0 * tl, 0.5 * ly - i, tl),
                p(0.5 * lx - i, 0.5 * ly - i, tl),
                p(0.5 * lx - i, -0.5 * ly + i, tl),
                p(x0 + 2.0 * tl, -0.5 * ly + i, tl),
            ];
            for w in pts.windows(2) {
                cover.push(capsule(w[0], w[1], 0.003));
            }
            cover.push(rbox(
                p(0.5 * lx + 0.006, 0.5 * ly - 0.014, tl),
                Vec3::new(0.007, 0.004, 0.002),
                0.0015,
                id,
            ));
        }
    }
    let fold = cylinder(
        p(x0 + tl, -0.5 * ly + 0.5 * puff, tl),
        p(x0 + tl, 0.5 * ly - 0.5 * puff, tl),
        tl,
        0.4 * tl,
    );
    Sdf::smooth_union(
        vec![Sdf::smooth_union(cover, 0.002).part(0), fold.part(1)],
        0.002,
    )
}
