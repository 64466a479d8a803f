//! Food categories: the paper's non-functional seen test categories that are food (breads,
//! cakes and pastries, sweets, fast food, fruit and vegetables). Any stable grasp is acceptable
//! (pick and place), so every part is `Neutral`.
//!
//! Each generator builds its object resting on z = 0 (the pool centres the bounding box
//! afterwards); sizes are real-world ones, and the size-driven value ([`ShapeCtx::size`]) sets
//! the overall scale while [`ShapeCtx::vary`] / [`ShapeCtx::coin`] choose proportions, profiles
//! and varieties (a loaf or a baguette, a whole pie or a slice).

use super::shapes::*;
use super::{CategorySpec, Exposure, Functionality, Group, ShapeCtx};
use crate::part::PartRole::Neutral;
use crate::sdf::Sdf;
use odg_core::math::{Point3, Real, UnitQuat, Vec3};
use std::f64::consts::PI;

const CRUST: [u8; 3] = [190, 130, 60];
const PALE_CRUST: [u8; 3] = [225, 185, 120];
const SPONGE: [u8; 3] = [240, 215, 160];
const CREAM: [u8; 3] = [250, 245, 235];
const PINK: [u8; 3] = [235, 130, 170];
const RED: [u8; 3] = [200, 40, 35];
const DARK_RED: [u8; 3] = [150, 25, 40];
const MEAT: [u8; 3] = [105, 60, 35];
const CHEESE: [u8; 3] = [250, 195, 40];
const GREEN: [u8; 3] = [80, 160, 60];
const DARK_GREEN: [u8; 3] = [60, 100, 45];
const CUSTARD: [u8; 3] = [250, 205, 70];
const SAUSAGE: [u8; 3] = [185, 85, 55];
const ONION: [u8; 3] = [200, 140, 80];
const DRY_BROWN: [u8; 3] = [140, 100, 60];
const MANGO: [u8; 3] = [245, 170, 40];
const PEACH: [u8; 3] = [245, 160, 110];
const PURPLE: [u8; 3] = [85, 35, 70];
const MAGENTA: [u8; 3] = [215, 40, 120];
const TOMATO_SAUCE: [u8; 3] = [210, 70, 40];
const SWEET_POTATO: [u8; 3] = [165, 80, 70];
const BLUE: [u8; 3] = [60, 110, 210];

/// Every category of this table: nonfunctional, seen.
const GROUP: Group = Group {
    functionality: Functionality::NonFunctional,
    exposure: Exposure::Seen,
};

pub(super) fn categories() -> Vec<CategorySpec> {
    vec![
        GROUP.spec(
            "bread",
            &[
                part!(
                    "crust",
                    Neutral,
                    &["pick up the bread", "slice the bread"],
                    CRUST
                ),
                part!("base", Neutral, &["put the bread down"], PALE_CRUST),
            ],
            "lying on its flat base, long axis along x, scored crust on top",
            3,
            0.008,
            bread,
        ),
        GROUP.spec(
            "cake",
            &[
                part!("layers", Neutral, &["pick up the cake"], SPONGE),
                part!("icing", Neutral, &["carry the cake level"], CREAM),
            ],
            "z up, icing on top; a slice points its tip towards -x",
            3,
            0.005,
            cake,
        ),
        GROUP.spec(
            "candy",
            &[
                part!("sweet", Neutral, &["pick up the candy"], PINK),
                part!(
                    "twist_or_stick",
                    Neutral,
                    &["hold the candy by its end"],
                    BLUE
                ),
            ],
            "long axis along x: wrapper twists at ±x, or a lollipop's stick towards -x",
            3,
            0.004,
            candy,
        ),
        GROUP.spec(
            "hamburger",
            &[
                part!("bun_top", Neutral, &["pick up the hamburger"], CRUST),
                part!("patty", Neutral, &["pick up the hamburger"], MEAT),
                part!("filling", Neutral, &["pick up the hamburger"], CHEESE),
                part!(
                    "bun_bottom",
                    Neutral,
                    &["put the hamburger down"],
                    PALE_CRUST
                ),
            ],
            "z up, bun top on top, round about z",
            2,
            0.004,
            hamburger,
        ),
        GROUP.spec(
            "egg_tart",
            &[
                part!("pastry", Neutral, &["pick up the egg tart"], PALE_CRUST),
                part!("custard", Neutral, &["pick up the egg tart"], CUSTARD),
            ],
            "z up, custard on top, round about z",
            1,
            0.005,
            egg_tart,
        ),
        GROUP.spec(
            "hot_dog",
            &[
                part!("bun", Neutral, &["pick up the hot dog"], PALE_CRUST),
                part!("sausage", Neutral, &["pick up the hot dog"], SAUSAGE),
            ],
            "long axis along x, z up, the bun's opening and the sausage on top",
            3,
            0.006,
            hot_dog,
        ),
        GROUP.spec(
            "onion",
            &[
                part!(
                    "bulb",
                    Neutral,
                    &["pick up the onion", "peel the onion"],
                    ONION
                ),
                part!("neck", Neutral, &["pick up the onion"], DRY_BROWN),
                part!("roots", Neutral, &["pick up the onion"], DRY_BROWN),
            ],
            "z up, pointed neck on top, root tuft at the bottom",
            2,
            0.004,
            onion,
        ),
        GROUP.spec(
            "mango",
            &[
                part!(
                    "skin",
                    Neutral,
                    &["pick up the mango", "peel the mango"],
                    MANGO
                ),
                part!("stem", Neutral, &["pick up the mango"], DRY_BROWN),
            ],
            "lying on its flat side (thinnest axis along z), long axis along x, stem end towards \
             +x, the belly curving towards -y",
            2,
            0.006,
            mango,
        ),
        GROUP.spec(
            "peach",
            &[
                part!(
                    "skin",
                    Neutral,
                    &["pick up the peach", "eat the peach"],
                    PEACH
                ),
                part!("stem", Neutral, &["pick up the peach"], DRY_BROWN),
            ],
            "z up, stem cavity on top, the crease running down the +x side",
            1,
            0.006,
            peach,
        ),
        GROUP.spec(
            "mangosteen",
            &[
                part!(
                    "rind",
                    Neutral,
                    &["pick up the mangosteen", "open the mangosteen"],
                    PURPLE
                ),
                part!("calyx", Neutral, &["pick up the mangosteen"], DARK_GREEN),
            ],
            "z up, green calyx crown and stem on top",
            1,
            0.005,
            mangosteen,
        ),
        GROUP.spec(
            "pie",
            &[
                part!("crust", Neutral, &["pick up the pie"], CRUST),
                part!("top", Neutral, &["carry the pie level"], DARK_RED),
            ],
            "z up, filling or top crust on top; round about z, or a slice with its tip towards -x",
            3,
            0.006,
            pie,
        ),
        GROUP.spec(
            "pitaya",
            &[
                part!(
                    "skin",
                    Neutral,
                    &["pick up the dragon fruit", "cut the dragon fruit"],
                    MAGENTA
                ),
                part!("bracts", Neutral, &["pick up the dragon fruit"], GREEN),
            ],
            "z up along the fruit's long axis, bract tips pointing up; stem end at the bottom",
            1,
            0.005,
            pitaya,
        ),
        GROUP.spec(
            "pizza",
            &[
                part!("crust", Neutral, &["pick up the pizza"], PALE_CRUST),
                part!("topping", Neutral, &["carry the pizza level"], TOMATO_SAUCE),
            ],
            "lying flat, z up, topping on top; a slice points its tip towards -x, crust towards +x",
            3,
            0.008,
            pizza,
        ),
        GROUP.spec(
            "sweet_potato",
            &[
                part!(
                    "skin",
                    Neutral,
                    &["pick up the sweet potato", "peel the sweet potato"],
                    SWEET_POTATO
                ),
                part!(
                    "root_tips",
                    Neutral,
                    &["pick up the sweet potato"],
                    DRY_BROWN
                ),
            ],
            "lying, long axis along x, root tips at both ends",
            3,
            0.006,
            sweet_potato,
        ),
        GROUP.spec(
            "pomegranate",
            &[
                part!(
                    "rind",
                    Neutral,
                    &["pick up the pomegranate", "cut the pomegranate"],
                    RED
                ),
                part!("crown", Neutral, &["pick up the pomegranate"], DARK_RED),
            ],
            "z up, crown on top",
            2,
            0.005,
            pomegranate,
        ),
        GROUP.spec(
            "sausage",
            &[
                part!(
                    "casing",
                    Neutral,
                    &["pick up the sausage", "slice the sausage"],
                    SAUSAGE
                ),
                part!("tied_ends", Neutral, &["pick up the sausage"], MEAT),
            ],
            "lying, long axis along x, curving towards +y, tied ends at ±x",
            3,
            0.006,
            sausage,
        ),
    ]
}

/// No rotation.
fn id() -> UnitQuat {
    UnitQuat::identity()
}

/// `body` split at height `z` into the piece above and the piece below, overlapping by
/// `overlap` so that their union has no internal surface at the cut.
fn split_z(body: Sdf, z: Real, overlap: Real) -> (Sdf, Sdf) {
    let upper = clip(body.clone(), -Vec3::z(), -(z - overlap));
    let lower = clip(body, Vec3::z(), z + overlap);
    (upper, lower)
}

/// A wedge (pie or pizza slice) outline in the xy plane: apex at `(apex_x, 0)`, outer arc of
/// radius `r` about the origin spanning `angle` symmetric about +x.
fn wedge(r: Real, angle: Real, apex_x: Real) -> Vec<[Real; 2]> {
    let mut v = vec![[apex_x, 0.0]];
    for i in 0..=12 {
        let a = -angle * 0.5 + angle * i as Real / 12.0;
        v.push([r * a.cos(), r * a.sin()]);
    }
    v
}

/// The rotation that lays a local frame's x along `along` and its z as close to `up` as is
/// orthogonal to it: for flat slabs lying on a surface (`up` the surface normal).
fn frame_xz(along: Vec3, up: Vec3) -> UnitQuat {
    let x = along.normalize();
    let z = (up - x * up.dot(&x)).normalize();
    let y = z.cross(&x);
    UnitQuat::from_basis_unchecked(&[x, y, z])
}

/// The rotation that lays a local frame's z along `tangent` and its x along `normal` (the two
/// orthogonal): for leaf-like ellipsoids lying on a surface.
fn frame_nz(normal: Vec3, tangent: Vec3) -> UnitQuat {
    let x = normal.normalize();
    let z = (tangent - x * tangent.dot(&x)).normalize();
    let y = z.cross(&x);
    UnitQuat::from_basis_unchecked(&[x, y, z])
}

fn bread(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.13, 0.32);
    let kind = (c.vary(0.0, 3.0) as usize).min(2);
    let slash_r = c.vary(0.004, 0.0055);
    // Each variety: the body, the height of the base's top, the width, and the top surface
    // z(x, y).
    type Top = Box<dyn Fn(Real, Real) -> Real>;
    let (body, z_base, w, top): (Sdf, Real, Real, Top) = match kind {
        0 => {
            // Tin loaf: straight sides, a dome that overhangs a little.
            let w = l * c.vary(0.45, 0.6);
            let hb = w * c.vary(0.5, 0.65);
            let dome = w * c.vary(0.3, 0.45);
            let (ax, ay) = (l * 0.51, w * 0.54);
            let body = Sdf::smooth_union(
                vec![
                    rbox(
                        p(0.0, 0.0, hb * 0.5),
                        Vec3::new(l * 0.5, w * 0.5, hb * 0.5),
                        0.012,
                        id(),
                    ),
                    ellipsoid(p(0.0, 0.0, hb), Vec3::new(ax, ay, dome), id()),
                ],
                0.01,
            );
            let top = move |x: Real, y: Real| {
                hb + dome * (1.0 - (x / ax).powi(2) - (y / ay).powi(2)).max(0.0).sqrt()
            };
            (body, hb * 0.3, w, Box::new(top))
        }
        1 => {
            // Bâtard (oval) or boule (round): an ellipsoid cut flat below its equator.
            let w = l * if c.coin() {
                c.vary(0.85, 1.0)
            } else {
                c.vary(0.45, 0.6)
            };
            let hz = w * c.vary(0.42, 0.55);
            let z0 = -hz * 0.3;
            let body = clip(
                ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(l * 0.5, w * 0.5, hz), id()),
                -Vec3::z(),
                -z0,
            );
            let (ax, ay) = (l * 0.5, w * 0.5);
            let top = move |x: Real, y: Real| {
                hz * (1.0 - (x / ax).powi(2) - (y / ay).powi(2)).max(0.0).sqrt()
            };
            (body, z0 + hz * 0.3, w, Box::new(top))
        }
        _ => {
            // Baguette: a long round body with pointed-ish ends and a flat underside.
            let r = l * c.vary(0.075, 0.1);
            let body = clip(
                revolve_along(p(-l * 0.5, 0.0, 0.0), Vec3::x(), l, move |t| {
                    r * (PI * t / l).sin().max(0.0).powf(0.35).max(0.25)
                }),
                -Vec3::z(),
                r * 0.45,
            );
            let top = move |x: Real, y: Real| {
                let rx = r * (PI * (x / l + 0.5)).sin().max(0.0).powf(0.35);
                (rx * rx - y * y).max(0.0).sqrt()
            };
            (body, -r * 0.45 + r * 0.4, 2.0 * r, Box::new(top))
        }
    };
    // Scoring: one long slash along the top, or several diagonal ones.
    let mut slashes = Vec::new();
    if kind == 0 && c.coin() {
        let pts: Vec<Point3> = (0..=6)
            .map(|i| -0.33 * l + 0.66 * l * i as Real / 6.0)
            .map(|x| p(x, 0.0, top(x, 0.0)))
            .collect();
        slashes.push(capsule_chain(&pts, &[slash_r; 7], 0.0));
    } else {
        let n = if kind == 2 {
            4 + (c.vary(0.0, 3.0) as usize)
        } else {
            2 + (c.vary(0.0, 3.0) as usize)
        };
        let ang = c.vary(0.35, 0.8);
        let pitch = 0.7 * l / n as Real;
        let half = (pitch * 0.75).min(w * 0.3 / ang.sin().max(0.3));
        for i in 0..n {
            let xc = -0.35 * l + pitch * (i as Real + 0.5);
            let pts: Vec<Point3> = [-1.0, -0.5, 0.0, 0.5, 1.0]
                .iter()
                .map(|s| {
                    let (x, y) = (xc + s * half * ang.cos(), s * half * ang.sin());
                    p(x, y, top(x, y))
                })
                .collect();
            slashes.push(capsule_chain(&pts, &[slash_r; 5], 0.0));
        }
    }
    let body = body.minus(Sdf::Union(slashes), 0.002);
    let (crust, base) = split_z(body, z_base, 0.002);
    Sdf::Union(vec![crust.part(0), base.part(1)])
}

fn cake(c: &mut ShapeCtx<'_>) -> Sdf {
    let d = c.size(0.10, 0.15);
    let kind = (c.vary(0.0, 3.0) as usize).min(2);
    let angle = c.vary(0.55, 0.9);
    let r_slice = d * c.vary(0.8, 0.95);
    // A prism of the cake's footprint between z0 and z1, shrunk by `inset`.
    let prism = move |z0: Real, z1: Real, inset: Real, rounding: Real| -> Sdf {
        match kind {
            0 => cylinder(p(0.0, 0.0, z0), p(0.0, 0.0, z1), d * 0.5 - inset, rounding),
            1 => rbox(
                p(0.0, 0.0, 0.5 * (z0 + z1)),
                Vec3::new(d * 0.5 - inset, d * 0.5 - inset, 0.5 * (z1 - z0)),
                rounding.max(0.004),
                id(),
            ),
            _ => slab(
                wedge(r_slice - inset, angle, inset / (angle * 0.5).sin()),
                z1 - z0,
                rounding,
                p(0.0, 0.0, 0.5 * (z0 + z1)),
                id(),
            ),
        }
    };
    let n_layers = if c.coin() { 2 } else { 3 };
    let layer_h = c.vary(0.016, 0.024) * if n_layers == 2 { 1.2 } else { 1.0 };
    let fill_h = c.vary(0.005, 0.008);
    let icing_t = c.vary(0.006, 0.01);
    let mut sponge = Vec::new();
    let mut z = 0.0;
    for i in 0..n_layers {
        sponge.push(prism(z, z + layer_h, 0.0, 0.003));
        z += layer_h;
        if i + 1 < n_layers {
            sponge.push(prism(z - 0.001, z + fill_h + 0.001, 0.003, 0.0015));
            z += fill_h;
        }
    }
    let mut icing = vec![prism(z - 0.001, z + icing_t, -0.0015, 0.004)];
    let top = z + icing_t;
    // Decoration: piped dollops along the edge, or a berry in the middle.
    let dollop = c.vary(0.006, 0.008);
    let mut spots: Vec<(Real, Real)> = Vec::new();
    if c.coin() {
        match kind {
            0 => {
                let n = 8 + (c.vary(0.0, 5.0) as usize);
                let rr = d * 0.5 - dollop - 0.004;
                for i in 0..n {
                    let a = 2.0 * PI * i as Real / n as Real;
                    spots.push((rr * a.cos(), rr * a.sin()));
                }
            }
            1 => {
                let h = d * 0.5 - dollop - 0.004;
                for i in [-1.0, 0.0, 1.0] {
                    for j in [-1.0, 0.0, 1.0] {
                        if i != 0.0 || j != 0.0 {
                            spots.push((i * h, j * h));
                        }
                    }
                }
            }
            _ => {
                let rr = r_slice - dollop - 0.004;
                for k in [-0.5, 0.0, 0.5] {
                    let a = k * angle * 0.6;
                    spots.push((rr * a.cos(), rr * a.sin()));
                }
            }
        }
    } else {
        spots.push(match kind {
            2 => (r_slice * 0.6, 0.0),
            _ => (0.0, 0.0),
        });
    }
    let berry = spots.len() == 1;
    for (x, y) in spots {
        let r = if berry { 0.011 } else { dollop };
        icing.push(sphere(p(x, y, top + r * 0.6), r));
    }
    Sdf::smooth_union(
        vec![Sdf::Union(sponge).part(0), Sdf::Union(icing).part(1)],
        0.002,
    )
}

fn candy(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.0, 1.0);
    if c.coin() {
        // Wrapped sweet: a middle with two twisted, fanned wrapper ends.
        let a = 0.009 + 0.009 * s + c.vary(0.0, 0.003);
        let b = c.vary(0.008, 0.012);
        let middle = if c.coin() {
            ellipsoid(
                p(0.0, 0.0, 0.0),
                Vec3::new(a, b, b * c.vary(0.75, 1.0)),
                id(),
            )
        } else {
            cylinder(p(-a, 0.0, 0.0), p(a, 0.0, 0.0), b, b * 0.5)
        };
        let fl = c.vary(0.011, 0.016) + 0.005 * s;
        let fw = c.vary(0.009, 0.014);
        let mut ends = Vec::new();
        for side in [1.0, -1.0] {
            // The twist (a short neck) and the crinkled fan beyond it: three flat lobes
            // spreading from the neck in one plane, turned about x.
            let twist = c.vary(0.0, PI);
            let spread = (fw / fl).atan().min(0.9);
            ends.push(capsule(
                p(side * (a - 0.003), 0.0, 0.0),
                p(side * (a + 0.006), 0.0, 0.0),
                0.0035,
            ));
            for k in [-1.0, 0.0, 1.0] {
                let dir = Vec3::new(side * (k * spread).cos(), (k * spread).sin(), 0.0);
                let dir = rot_x(twist) * dir;
                let centre = p(side * (a + 0.005), 0.0, 0.0) + dir * fl * 0.5;
                let rot = rot_x(twist) * rot_z(k * spread * side);
                ends.push(ellipsoid(
                    centre,
                    Vec3::new(fl * 0.5, fw * 0.4, 0.0022),
                    rot,
                ));
            }
        }
        Sdf::smooth_union(vec![middle.part(0), Sdf::Union(ends).part(1)], 0.003)
    } else {
        // Lollipop: a disc or ball on a stick (stick towards -x).
        let hr = 0.013 + 0.012 * s + c.vary(0.0, 0.003);
        let head = if c.coin() {
            let t = c.vary(0.008, 0.012);
            cylinder(p(0.0, -t * 0.5, 0.0), p(0.0, t * 0.5, 0.0), hr, t * 0.4)
        } else {
            sphere(p(0.0, 0.0, 0.0), hr * 0.75)
        };
        let stick_l = 0.055 + 0.035 * s + c.vary(0.0, 0.01);
        let stick = cylinder(
            p(-hr * 0.5, 0.0, 0.0),
            p(-hr - stick_l, 0.0, 0.0),
            0.0025,
            0.001,
        );
        Sdf::smooth_union(vec![head.part(0), stick.part(1)], 0.002)
    }
}

fn hamburger(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.045, 0.06);
    let hb = c.vary(0.011, 0.024);
    let hp = c.vary(0.009, 0.017);
    let double = c.vary(0.0, 1.0) < 0.4;
    let bun_bottom = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, hb), r * 0.98, 0.006);
    let mut z = hb;
    let mut filling = Vec::new();
    let mut patties = Vec::new();
    let lettuce = c.coin();
    let cheese = !lettuce || c.coin();
    if lettuce {
        // A frilled leaf: a disc with a ring of bumps poking out at the edge.
        filling.push(cylinder(
            p(0.0, 0.0, z - 0.001),
            p(0.0, 0.0, z + 0.004),
            r * 0.96,
            0.0015,
        ));
        let n = 12;
        let phase = c.vary(0.0, 1.0);
        for i in 0..n {
            let a = 2.0 * PI * (i as Real + phase) / n as Real;
            let dz = 0.0015 * (3.0 * a).sin();
            filling.push(sphere(
                p(r * 1.0 * a.cos(), r * 1.0 * a.sin(), z + 0.002 + dz),
                0.0045,
            ));
        }
        z += 0.004;
    }
    let pr = r * c.vary(1.0, 1.06);
    let cheese_turn = c.vary(0.0, PI * 0.5);
    for k in 0..(if double { 2 } else { 1 }) {
        patties.push(cylinder(p(0.0, 0.0, z), p(0.0, 0.0, z + hp), pr, 0.004));
        z += hp;
        if cheese && (k == 0 || double) {
            filling.push(rbox(
                p(0.0, 0.0, z + 0.0015),
                Vec3::new(r * 0.86, r * 0.86, 0.0022),
                0.0015,
                rot_z(cheese_turn + k as Real * 0.4),
            ));
            z += 0.003;
        }
    }
    let ht = r * c.vary(0.45, 0.9);
    let z0 = z - 0.0005;
    let bun_top = revolve(0.0, 0.0, z0, z0 + ht, move |zz| {
        let t = (zz - z0) / ht;
        r * (1.0 - t * t).max(0.0).sqrt() * (0.93 + 0.07 * smoothstep(0.0, 0.2, t))
    });
    Sdf::smooth_union(
        vec![
            bun_top.part(0),
            Sdf::Union(patties).part(1),
            Sdf::Union(filling).part(2),
            bun_bottom.part(3),
        ],
        0.0015,
    )
}

fn egg_tart(c: &mut ShapeCtx<'_>) -> Sdf {
    let r_top = c.size(0.033, 0.04);
    let r_bot = r_top * c.vary(0.6, 0.85);
    let h = c.vary(0.015, 0.03);
    let rim = c.vary(0.003, 0.0042);
    let radius_at = move |z: Real| r_bot + (r_top - r_bot) * (z / h);
    let cup = revolve(0.0, 0.0, 0.0, h, radius_at);
    let mut pastry = vec![
        cup,
        torus(p(0.0, 0.0, h), Vec3::z(), r_top - rim, rim + 0.0005),
    ];
    // Fluted sides: ribs from the bottom edge to the rim.
    let n = 12 + (c.vary(0.0, 8.0) as usize);
    let rib = c.vary(0.0028, 0.0035);
    for i in 0..n {
        let a = 2.0 * PI * i as Real / n as Real;
        let (ca, sa) = (a.cos(), a.sin());
        let (b0, b1) = (r_bot - rib * 0.4, r_top - rib * 0.4);
        pastry.push(capsule(
            p(b0 * ca, b0 * sa, 0.002),
            p(b1 * ca, b1 * sa, h),
            rib,
        ));
    }
    let dome = if c.coin() { c.vary(0.0, 0.006) } else { 0.0 };
    let cr = r_top - 2.0 * rim;
    let custard = revolve(0.0, 0.0, h - 0.004, h + rim * 0.4 + dome, move |z| {
        let t = (z - (h - 0.004)) / (rim * 0.4 + dome + 0.004);
        cr * (1.0 - t.powi(6)).max(0.0).sqrt()
    });
    Sdf::smooth_union(
        vec![Sdf::smooth_union(pastry, 0.002).part(0), custard.part(1)],
        0.0015,
    )
}

fn hot_dog(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.12, 0.2);
    let rb = c.vary(0.019, 0.029);
    let open = c.vary(0.45, 0.8);
    let mut bun = Vec::new();
    for side in [-1.0, 1.0] {
        bun.push(ellipsoid(
            p(0.0, side * rb * open, 0.0),
            Vec3::new(l * 0.5, rb * 0.8, rb),
            id(),
        ));
    }
    let bun = clip(Sdf::smooth_union(bun, 0.006), -Vec3::z(), rb * 0.7);
    let ls = l * c.vary(1.0, 1.25);
    let rs = c.vary(0.009, 0.014);
    let curve = c.vary(-0.015, 0.02);
    let zs = rb * c.vary(0.45, 0.65);
    let n = 8;
    let pts: Vec<Point3> = (0..=n)
        .map(|i| -1.0 + 2.0 * i as Real / n as Real)
        .map(|t| p(t * ls * 0.5, 0.0, zs + curve * t * t))
        .collect();
    let mut sausage = vec![capsule_chain(&pts, &[rs; 9], 0.0)];
    if c.coin() {
        // A zigzag of mustard along the top.
        let m = 9;
        let zz: Vec<Point3> = (0..=m)
            .map(|i| -0.75 + 1.5 * i as Real / m as Real)
            .enumerate()
            .map(|(i, t)| {
                let y = (if i % 2 == 0 { -0.6 } else { 0.6 }) * rs;
                p(t * ls * 0.5, y, zs + curve * t * t + rs * 0.75)
            })
            .collect();
        sausage.push(capsule_chain(&zz, &[0.003; 10], 0.0));
    }
    Sdf::smooth_union(
        vec![bun.part(0), Sdf::smooth_union(sausage, 0.002).part(1)],
        0.003,
    )
}

fn onion(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.03, 0.045);
    let hr = c.vary(1.45, 2.4);
    let h = r * hr;
    let pw = c.vary(0.5, 0.75);
    let peak = 0.5f64.powf(1.0 / pw);
    let norm = 1.0 / (PI * peak.powf(pw)).sin();
    let bulb = revolve(0.0, 0.0, 0.0, h, move |z| {
        let t = z / h;
        r * norm * (PI * t.powf(pw)).sin().max(0.0).powf(0.8)
    });
    let nr = c.vary(0.004, 0.006);
    let lean = c.vary(-0.004, 0.004);
    let neck = capsule(
        p(0.0, 0.0, h * 0.9),
        p(lean, 0.0, h + c.vary(0.008, 0.02)),
        nr,
    );
    let plate = cylinder(p(0.0, 0.0, -0.0015), p(0.0, 0.0, 0.004), r * 0.22, 0.0015);
    let mut roots = vec![plate];
    let n = 5 + (c.vary(0.0, 4.0) as usize);
    for i in 0..n {
        let a = 2.0 * PI * i as Real / n as Real + c.vary(-0.3, 0.3);
        let len = c.vary(0.006, 0.012);
        let r0 = r * 0.12;
        roots.push(capsule(
            p(r0 * a.cos(), r0 * a.sin(), 0.0),
            p(
                (r0 + len * 0.7) * a.cos(),
                (r0 + len * 0.7) * a.sin(),
                -len * 0.6,
            ),
            0.002,
        ));
    }
    Sdf::smooth_union(
        vec![bulb.part(0), neck.part(1), Sdf::Union(roots).part(2)],
        0.003,
    )
}

fn mango(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.10, 0.135);
    let w = l * c.vary(0.62, 0.8);
    let t = w * c.vary(0.75, 0.9);
    let belly = c.vary(0.05, 0.12) * w;
    let body = Sdf::smooth_union(
        vec![
            ellipsoid(
                p(0.0, 0.0, 0.0),
                Vec3::new(l * 0.5, w * 0.5, t * 0.5),
                rot_z(c.vary(-0.12, 0.0)),
            ),
            // The shoulder near the stem bulges towards +y, the beak end towards -y.
            ellipsoid(
                p(l * 0.18, w * 0.12, 0.0),
                Vec3::new(l * 0.3, w * 0.38, t * 0.44),
                id(),
            ),
            ellipsoid(
                p(-l * 0.28, -belly, 0.0),
                Vec3::new(l * 0.2, w * 0.3, t * 0.36),
                rot_z(0.4),
            ),
            // The beak: a blunt point near the far end, off to the belly side.
            ellipsoid(
                p(-l * 0.4, -w * c.vary(0.18, 0.3), 0.0),
                Vec3::new(l * 0.1, w * 0.14, t * 0.22),
                rot_z(0.6),
            ),
        ],
        0.02,
    );
    let stem = cylinder(
        p(l * 0.44, w * 0.1, 0.0),
        p(l * 0.5 + c.vary(0.01, 0.016), w * 0.11, 0.0),
        0.004,
        0.001,
    );
    Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.003)
}

fn peach(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.031, 0.037);
    let lobe = r * c.vary(0.06, 0.12);
    let hz = r * c.vary(0.92, 1.05);
    let body = Sdf::smooth_union(
        vec![
            ellipsoid(
                p(0.0, lobe, 0.0),
                Vec3::new(r - lobe * 0.5, r - lobe, hz),
                id(),
            ),
            ellipsoid(
                p(0.0, -lobe, 0.0),
                Vec3::new(r - lobe * 0.5, r - lobe, hz),
                id(),
            ),
            // A slight point at the bottom (the blossom end).
            sphere(p(0.0, 0.0, -hz + r * 0.35), r * 0.4),
        ],
        0.02,
    );
    // The crease: a ring groove along the +x meridian, and the stem cavity on top.
    // A soft, shallow depression: a wide tube sunk about a third of its radius into the skin
    // at the equator (the skin's +x extent found by sphere tracing, since the smooth union
    // bulges), fading out towards the stem and the tip.
    let groove = c.vary(0.006, 0.009);
    let mut x_skin = 2.0 * r;
    for _ in 0..40 {
        x_skin -= body.distance(&p(x_skin, 0.0, 0.0));
    }
    let crease = clip(
        torus(
            p(0.0, 0.0, 0.0),
            Vec3::y(),
            x_skin + groove * c.vary(0.6, 0.7),
            groove,
        ),
        -Vec3::x(),
        -r * 0.15,
    );
    let body = body
        .minus(crease, 0.006)
        .minus(sphere(p(0.0, 0.0, hz + 0.002), 0.007), 0.003);
    let stem = cylinder(
        p(0.0, 0.0, hz - 0.008),
        p(c.vary(-0.002, 0.002), 0.0, hz + c.vary(-0.001, 0.003)),
        0.0032,
        0.001,
    );
    Sdf::smooth_union(vec![body.part(0), stem.part(1)], 0.0015)
}

fn mangosteen(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.028, 0.034);
    let hz = r * c.vary(0.78, 0.97);
    let rind = ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(r, r, hz), id());
    // The stigma rosette at the bottom.
    let mut bottom = vec![rind];
    let m = 5 + (c.vary(0.0, 3.0) as usize);
    for i in 0..m {
        let a = 2.0 * PI * i as Real / m as Real;
        bottom.push(sphere(
            p(0.006 * a.cos(), 0.006 * a.sin(), -hz + 0.0015),
            0.0028,
        ));
    }
    let rind = Sdf::smooth_union(bottom, 0.003);
    // The calyx: four to six thick sepals lying on the top, and a stub of stem.
    let n = 4 + (c.vary(0.0, 3.0) as usize);
    let sl = r * c.vary(0.4, 0.55);
    let sw = sl * c.vary(0.7, 0.95);
    let turn = c.vary(0.0, PI);
    let mut calyx = Vec::new();
    for i in 0..n {
        let a = turn + 2.0 * PI * i as Real / n as Real;
        let phi = (sl * 0.75 / r).min(0.9); // polar angle of the sepal's centre
        let (sp, cp) = (phi.sin(), phi.cos());
        let centre = p(r * sp * a.cos(), r * sp * a.sin(), hz * cp);
        let normal = Vec3::new(sp * a.cos() / r, sp * a.sin() / r, cp / hz).normalize();
        let tangent = Vec3::new(cp * a.cos(), cp * a.sin(), -sp);
        calyx.push(ellipsoid(
            centre + normal * 0.001,
            Vec3::new(0.0035, sw * 0.5, sl * 0.5),
            frame_nz(normal, tangent),
        ));
    }
    let stem_h = c.vary(0.008, 0.016);
    calyx.push(cylinder(
        p(0.0, 0.0, hz - 0.003),
        p(c.vary(-0.002, 0.002), 0.0, hz + stem_h),
        0.0035,
        0.001,
    ));
    Sdf::smooth_union(
        vec![rind.part(0), Sdf::smooth_union(calyx, 0.003).part(1)],
        0.003,
    )
}

fn pie(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.0, 1.0);
    let h = c.vary(0.028, 0.042);
    let crimp = c.vary(0.006, 0.008);
    let top_kind = (c.vary(0.0, 3.0) as usize).min(2); // open filling, lattice, top crust
    if c.coin() {
        // A whole pie in its crust.
        let r = 0.06 + 0.05 * s;
        let r_bot = r * c.vary(0.78, 0.86);
        let rin = r - crimp * 1.6;
        let shellb = revolve(0.0, 0.0, 0.0, h, move |z| r_bot + (rin - r_bot) * z / h);
        let mut crust = vec![shellb];
        let n = 18 + (c.vary(0.0, 10.0) as usize);
        for i in 0..n {
            let a = 2.0 * PI * i as Real / n as Real;
            crust.push(ellipsoid(
                p(rin * a.cos(), rin * a.sin(), h),
                Vec3::new(crimp * 1.5, crimp * 0.9, crimp),
                rot_z(a),
            ));
        }
        let ft = rin - crimp * 0.6;
        let top = match top_kind {
            0 => cylinder(p(0.0, 0.0, h - 0.006), p(0.0, 0.0, h + 0.001), ft, 0.002),
            1 => {
                let mut v = vec![cylinder(
                    p(0.0, 0.0, h - 0.006),
                    p(0.0, 0.0, h - 0.0005),
                    ft,
                    0.002,
                )];
                let k = 5;
                let sw = c.vary(0.004, 0.005);
                for i in 0..k {
                    let o = ft * (-0.8 + 1.6 * i as Real / (k - 1) as Real);
                    let hl = (ft * ft - o * o).max(0.0).sqrt() * 0.98;
                    v.push(capsule(p(o, -hl, h), p(o, hl, h), sw));
                    v.push(capsule(p(-hl, o, h + 0.002), p(hl, o, h + 0.002), sw));
                }
                Sdf::Union(v)
            }
            _ => {
                let dome = c.vary(0.008, 0.016);
                let cap = revolve(0.0, 0.0, h - 0.006, h + dome, move |z| {
                    let t = ((z - (h - 0.006)) / (dome + 0.006)).clamp(0.0, 1.0);
                    ft * (1.0 - t * t).max(0.0).sqrt()
                });
                let mut vents = Vec::new();
                for i in 0..(3 + (c.vary(0.0, 3.0) as usize)) {
                    let a = 2.0 * PI * i as Real / 5.0;
                    let (x0, y0) = (ft * 0.25 * a.cos(), ft * 0.25 * a.sin());
                    let (x1, y1) = (ft * 0.5 * a.cos(), ft * 0.5 * a.sin());
                    vents.push(capsule(
                        p(x0, y0, h + dome * 0.95),
                        p(x1, y1, h + dome * 0.7),
                        0.0025,
                    ));
                }
                cap.minus(Sdf::Union(vents), 0.001)
            }
        };
        Sdf::smooth_union(
            vec![Sdf::smooth_union(crust, 0.003).part(0), top.part(1)],
            0.002,
        )
    } else {
        // A slice: wedge of filling on a crust base, crimped edge along the arc.
        let r = 0.1 + 0.03 * s;
        let angle = c.vary(0.6, 0.95);
        let base_t = 0.006;
        let base = slab(
            wedge(r, angle, 0.0),
            base_t,
            0.002,
            p(0.0, 0.0, base_t * 0.5),
            id(),
        );
        let inner = r - crimp * 1.2;
        let filling = slab(
            wedge(inner, angle, 0.004 / (angle * 0.5).sin()),
            h - base_t,
            0.002,
            p(0.0, 0.0, base_t + (h - base_t) * 0.5 - 0.0005),
            id(),
        );
        let mut crust = vec![base];
        let n = 3 + (angle * 6.0) as usize;
        for i in 0..n {
            let a = -angle * 0.45 + angle * 0.9 * i as Real / (n - 1) as Real;
            crust.push(ellipsoid(
                p(inner * a.cos(), inner * a.sin(), h * 0.55),
                Vec3::new(crimp * 1.3, crimp * 1.2, h * 0.5),
                rot_z(a),
            ));
        }
        let top = if top_kind == 2 {
            // Top crust over the filling.
            Sdf::smooth_union(
                vec![
                    filling.clone(),
                    slab(
                        wedge(inner, angle, 0.004 / (angle * 0.5).sin()),
                        0.005,
                        0.002,
                        p(0.0, 0.0, h + 0.001),
                        id(),
                    ),
                ],
                0.002,
            )
        } else {
            filling
        };
        Sdf::smooth_union(
            vec![Sdf::smooth_union(crust, 0.003).part(0), top.part(1)],
            0.002,
        )
    }
}

fn pitaya(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.095, 0.115);
    let w = l * c.vary(0.7, 0.85);
    let (a, hz) = (w * 0.5, l * 0.5);
    let skin = ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(a, a, hz), id());
    let mut bracts = Vec::new();
    let rows = [(-0.45, 4usize), (0.0, 5), (0.45, 5), (0.85, 4)];
    let twist = c.vary(0.0, PI);
    for (row, (el, n)) in rows.iter().enumerate() {
        let el = el + c.vary(-0.08, 0.08);
        for i in 0..*n {
            let th = twist + 2.0 * PI * (i as Real + 0.5 * row as Real) / *n as Real;
            let (ce, se) = (el.cos(), el.sin());
            let centre = p(a * ce * th.cos(), a * ce * th.sin(), hz * se);
            let normal = Vec3::new(ce * th.cos() / a, ce * th.sin() / a, se / hz).normalize();
            let up = Vec3::new(-se * th.cos() * a, -se * th.sin() * a, ce * hz).normalize();
            // Tilt the bract's tip outwards.
            let tilt = c.vary(0.25, 0.5);
            let dir = (up * tilt.cos() + normal * tilt.sin()).normalize();
            let len = l * c.vary(0.22, 0.3) * if row == 3 { 0.75 } else { 1.0 };
            let width = len * c.vary(0.45, 0.6);
            // A leaf outline in the local xy plane (x from the base to the tip), its base
            // sunk into the skin.
            let (hw, x0) = (width * 0.5, -len * 0.25);
            let leaf = vec![
                [x0, -hw * 0.6],
                [len * 0.3, -hw],
                [len * 0.75, 0.0],
                [len * 0.3, hw],
                [x0, hw * 0.6],
            ];
            bracts.push(slab(
                leaf,
                0.005,
                0.002,
                centre - normal * 0.0015,
                frame_xz(dir, normal),
            ));
        }
    }
    // The bud end on top and the stem stub below.
    bracts.push(capsule(
        p(0.0, 0.0, hz - 0.004),
        p(0.0, 0.0, hz + 0.006),
        0.005,
    ));
    let stem = cylinder(
        p(0.0, 0.0, -hz - 0.005),
        p(0.0, 0.0, -hz + 0.004),
        0.005,
        0.001,
    );
    Sdf::smooth_union(
        vec![
            Sdf::smooth_union(vec![skin, stem], 0.003).part(0),
            Sdf::smooth_union(bracts, 0.002).part(1),
        ],
        0.003,
    )
}

fn pizza(c: &mut ShapeCtx<'_>) -> Sdf {
    let s = c.size(0.0, 1.0);
    let base_t = c.vary(0.006, 0.011);
    let top_t = 0.003;
    let rim = c.vary(0.008, 0.016);
    let n_pep = 3 + (c.vary(0.0, 4.0) as usize);
    let pep_r = c.vary(0.013, 0.018);
    let mut peps: Vec<(Real, Real)> = Vec::new();
    // For a whole pizza: how many eighths have already been taken (none, one or two).
    let mut taken = 0.0;
    // For a slice: how far along it the tip has been bitten off (0 = intact).
    let mut bitten = 0.0;
    let (crust, topping_outline) = if c.coin() {
        // A slice.
        let r = 0.14 + 0.05 * s;
        let angle = c.vary(0.45, 1.05);
        if c.coin() {
            bitten = r * c.vary(0.12, 0.3);
        }
        let base = slab(
            wedge(r, angle, 0.0),
            base_t,
            0.002,
            p(0.0, 0.0, base_t * 0.5),
            id(),
        );
        let edge = Sdf::Intersect(vec![
            torus(p(0.0, 0.0, base_t * 0.6), Vec3::z(), r - rim, rim),
            Sdf::prim(crate::sdf::Primitive::HalfSpace {
                normal: Vec3::new(-(angle * 0.5).sin(), (angle * 0.5).cos(), 0.0),
                offset_m: 0.0,
            }),
            Sdf::prim(crate::sdf::Primitive::HalfSpace {
                normal: Vec3::new(-(angle * 0.5).sin(), -(angle * 0.5).cos(), 0.0),
                offset_m: 0.0,
            }),
        ]);
        let inset = 0.004;
        let outline = wedge(r - 1.6 * rim, angle, inset / (angle * 0.5).sin());
        for i in 0..n_pep {
            let t = 0.3 + 0.55 * (i as Real + 0.5) / n_pep as Real;
            let half_w = (t * r * (angle * 0.5).tan() - inset - pep_r).max(0.0);
            let y = c.vary(-half_w, half_w.max(1e-6));
            peps.push((t * r * 0.95, y));
        }
        (Sdf::smooth_union(vec![base, edge], 0.004), outline)
    } else {
        // A small whole pizza.
        let r = 0.08 + 0.04 * s;
        let base = cylinder(p(0.0, 0.0, 0.0), p(0.0, 0.0, base_t), r, 0.002);
        let edge = torus(p(0.0, 0.0, base_t * 0.6), Vec3::z(), r - rim, rim);
        let outline: Vec<[Real; 2]> = (0..24)
            .map(|i| 2.0 * PI * i as Real / 24.0)
            .map(|a| [(r - 1.6 * rim) * a.cos(), (r - 1.6 * rim) * a.sin()])
            .collect();
        let n = n_pep + 3;
        let turn = c.vary(0.0, PI);
        for i in 0..n {
            let a = turn + 2.0 * PI * i as Real / n as Real;
            let rr = (r - 1.6 * rim - pep_r) * c.vary(0.45, 0.9);
            peps.push((rr * a.cos(), rr * a.sin()));
        }
        peps.push((0.0, 0.0));
        taken = (c.vary(0.0, 3.0) as usize).min(2) as Real;
        (Sdf::smooth_union(vec![base, edge], 0.004), outline)
    };
    let mut topping = vec![slab(
        topping_outline,
        top_t + 0.001,
        0.001,
        p(0.0, 0.0, base_t + top_t * 0.5 - 0.0005),
        id(),
    )];
    for (x, y) in peps {
        topping.push(cylinder(
            p(x, y, base_t + top_t - 0.001),
            p(x, y, base_t + top_t + 0.0025),
            pep_r,
            0.001,
        ));
    }
    let pizza = Sdf::smooth_union(vec![crust.part(0), Sdf::Union(topping).part(1)], 0.0015);
    if taken > 0.0 {
        // Cut away the eaten slices: a tall wedge from the centre, towards +x.
        let angle = taken * PI / 4.0;
        pizza.minus(
            slab(wedge(0.3, angle, 0.0), 0.1, 0.0, p(0.0, 0.0, 0.0), id()),
            0.0,
        )
    } else if bitten > 0.0 {
        // A round bite out of the tip.
        pizza.minus(
            cylinder(p(0.0, 0.0, -0.05), p(0.0, 0.0, 0.05), bitten, 0.0),
            0.002,
        )
    } else {
        pizza
    }
}

fn sweet_potato(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.12, 0.24);
    let rmax = l * c.vary(0.14, 0.2);
    let bend_y = c.vary(-0.12, 0.12) * l;
    let bend_z = c.vary(0.0, 0.06) * l;
    let skew = c.vary(0.8, 1.25);
    let n = 10;
    let noise: Vec<Real> = (0..=n).map(|_| c.vary(0.9, 1.1)).collect();
    let pts: Vec<Point3> = (0..=n)
        .map(|i| i as Real / n as Real)
        .map(|t| {
            let u = 2.0 * t - 1.0;
            p(u * l * 0.42, bend_y * (1.0 - u * u), bend_z * (1.0 - u * u))
        })
        .collect();
    let radii: Vec<Real> = (0..=n)
        .map(|i| i as Real / n as Real)
        .map(|t| {
            let shape = (PI * t.powf(skew)).sin().max(0.0).powf(0.7);
            (rmax * shape * noise[(t * n as Real).round() as usize]).max(0.006)
        })
        .collect();
    let mut body = vec![capsule_chain(&pts, &radii, 0.01)];
    // A few knobbly bumps.
    for _ in 0..(2 + (c.vary(0.0, 3.0) as usize)) {
        let i = 3 + (c.vary(0.0, 5.0) as usize);
        let a = c.vary(0.0, 2.0 * PI);
        let q = pts[i] + Vec3::new(0.0, a.cos(), a.sin()) * radii[i] * 0.55;
        body.push(sphere(q, radii[i] * c.vary(0.45, 0.6)));
    }
    let body = Sdf::smooth_union(body, 0.012);
    // Thin root tails at both ends.
    let mut tips = Vec::new();
    for (end, prev, sign) in [(pts[n], pts[n - 1], 1.0), (pts[0], pts[1], -1.0)] {
        let dir = (end - prev).normalize();
        let len = c.vary(0.01, 0.025) * if sign > 0.0 { 1.0 } else { 0.7 };
        let bend = Vec3::new(0.0, c.vary(-0.3, 0.3), c.vary(-0.3, 0.1));
        tips.push(capsule(
            end - dir * 0.004,
            end + (dir + bend).normalize() * (len + 0.006),
            0.0032,
        ));
    }
    Sdf::smooth_union(vec![body.part(0), Sdf::Union(tips).part(1)], 0.004)
}

fn pomegranate(c: &mut ShapeCtx<'_>) -> Sdf {
    let r = c.size(0.034, 0.058);
    let hz = r * c.vary(0.82, 0.97);
    let rind = Sdf::smooth_union(
        vec![
            ellipsoid(p(0.0, 0.0, 0.0), Vec3::new(r, r, hz), id()),
            // A shoulder narrowing into the crown.
            ellipsoid(
                p(0.0, 0.0, hz * 0.55),
                Vec3::new(r * 0.55, r * 0.55, hz * 0.5),
                id(),
            ),
        ],
        0.015,
    );
    let nr = r * c.vary(0.22, 0.3);
    let nh = c.vary(0.008, 0.013);
    let z0 = hz - 0.004;
    let neck = cylinder(p(0.0, 0.0, z0), p(0.0, 0.0, z0 + nh), nr, 0.001);
    let mut crown = vec![neck];
    let n = 5 + (c.vary(0.0, 3.0) as usize);
    let sep_l = c.vary(0.008, 0.013);
    let flare = c.vary(0.4, 0.8);
    for i in 0..n {
        let a = 2.0 * PI * i as Real / n as Real;
        let base = p(nr * 0.8 * a.cos(), nr * 0.8 * a.sin(), z0 + nh);
        let dir = Vec3::new(flare * a.cos(), flare * a.sin(), 1.0).normalize();
        crown.push(capsule(base, base + dir * sep_l, 0.0028));
    }
    let crown = Sdf::smooth_union(crown, 0.002).minus(
        cylinder(
            p(0.0, 0.0, z0 + nh - 0.005),
            p(0.0, 0.0, z0 + nh + 0.01),
            nr - 0.003,
            0.0,
        ),
        0.001,
    );
    Sdf::smooth_union(vec![rind.part(0), crown.part(1)], 0.003)
}

fn sausage(c: &mut ShapeCtx<'_>) -> Sdf {
    let l = c.size(0.10, 0.22);
    let r = c.vary(0.009, 0.018);
    let bend = if c.coin() {
        c.vary(0.1, 0.8)
    } else {
        c.vary(1.0, 2.2)
    };
    let n = 16;
    let pts: Vec<Point3> = (0..=n)
        .map(|i| -0.5 + i as Real / n as Real)
        .map(|t| {
            if bend < 1e-3 {
                p(t * l, 0.0, 0.0)
            } else {
                let rc = l / bend;
                let th = t * bend;
                p(rc * th.sin(), rc * (1.0 - th.cos()), 0.0)
            }
        })
        .collect();
    let radii: Vec<Real> = (0..=n)
        .map(|i| i as Real / n as Real)
        .map(|t| r * (0.75 + 0.25 * (PI * t).sin().powf(0.3)))
        .collect();
    let casing = capsule_chain(&pts, &radii, 0.0);
    let mut ends = Vec::new();
    for (end, prev) in [(pts[n], pts[n - 1]), (pts[0], pts[1])] {
        let dir = (end - prev).normalize();
        let tip = end + dir * (radii[n] * 0.75 + 0.004);
        ends.push(capsule(end + dir * radii[n] * 0.4, tip, 0.0032));
        ends.push(sphere(tip + dir * 0.002, 0.0042));
    }
    Sdf::smooth_union(vec![casing.part(0), Sdf::Union(ends).part(1)], 0.003)
}
