//! Attribute values: numbers, vectors, frames (`pos` plus one of `quat`, `axisangle`,
//! `euler`, `xyaxes`, `zaxis`), resolved with the `<compiler>` settings.

use super::xml_tree::Element;
use crate::error::HandError;
use nalgebra::Unit;
use odg_core::math::{Iso3, Mat3, UnitQuat, Vec3};

/// The `<compiler>` settings this loader honours (MuJoCo's defaults otherwise).
#[derive(Clone, Debug)]
pub(crate) struct Compiler {
    /// `angle="degree"` (MuJoCo's default) or `"radian"`.
    pub angle_in_degrees: bool,
    /// `eulerseq`, three letters of `xyzXYZ` (lower case: rotating axes; upper: fixed).
    pub euler_seq: [u8; 3],
    /// `meshdir`, else `assetdir`, else empty.
    pub mesh_dir: Option<String>,
    /// `autolimits` (MuJoCo's default `true`): a joint with a `range` is limited.
    pub auto_limits: bool,
}

impl Default for Compiler {
    fn default() -> Self {
        Compiler {
            angle_in_degrees: true,
            euler_seq: *b"xyz",
            mesh_dir: None,
            auto_limits: true,
        }
    }
}

impl Compiler {
    /// Overlays the attributes of one `<compiler>` element.
    pub fn apply(&mut self, el: &Element) -> Result<(), HandError> {
        if let Some(a) = el.attr("angle") {
            self.angle_in_degrees = match a {
                "degree" => true,
                "radian" => false,
                other => {
                    return Err(invalid(
                        el,
                        "angle",
                        format!("expected \"degree\" or \"radian\", got \"{other}\""),
                    ));
                }
            };
        }
        if let Some(s) = el.attr("eulerseq") {
            let b = s.as_bytes();
            if b.len() != 3 || !b.iter().all(|c| b"xyzXYZ".contains(c)) {
                return Err(invalid(
                    el,
                    "eulerseq",
                    format!("expected three letters of xyzXYZ, got \"{s}\""),
                ));
            }
            self.euler_seq = [b[0], b[1], b[2]];
        }
        if let Some(d) = el.attr("assetdir")
            && self.mesh_dir.is_none()
        {
            self.mesh_dir = Some(d.to_string());
        }
        if let Some(d) = el.attr("meshdir") {
            self.mesh_dir = Some(d.to_string());
        }
        if let Some(a) = el.attr("autolimits") {
            self.auto_limits = parse_bool(el, "autolimits", a)?;
        }
        Ok(())
    }

    /// Converts an angle written in the model's unit to radians.
    pub fn angle_rad(&self, v: f64) -> f64 {
        if self.angle_in_degrees {
            v.to_radians()
        } else {
            v
        }
    }
}

/// An error about attribute `attr` of `el`.
pub(crate) fn invalid(el: &Element, attr: &str, message: String) -> HandError {
    HandError::MjcfInvalid {
        path: el.file.as_path().to_path_buf(),
        what: format!("{} attribute `{attr}`", el.describe()),
        message,
    }
}

pub(crate) fn parse_bool(el: &Element, attr: &str, v: &str) -> Result<bool, HandError> {
    match v {
        "true" => Ok(true),
        "false" => Ok(false),
        other => Err(invalid(
            el,
            attr,
            format!("expected \"true\" or \"false\", got \"{other}\""),
        )),
    }
}

/// Parses a whitespace-separated list of finite numbers.
pub(crate) fn parse_floats(el: &Element, attr: &str, v: &str) -> Result<Vec<f64>, HandError> {
    v.split_whitespace()
        .map(|t| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(x) => Err(invalid(el, attr, format!("value {x} is not finite"))),
            Err(_) => Err(invalid(el, attr, format!("\"{t}\" is not a number"))),
        })
        .collect()
}

/// Parses exactly `N` numbers.
pub(crate) fn parse_n<const N: usize>(
    el: &Element,
    attr: &str,
    v: &str,
) -> Result<[f64; N], HandError> {
    let xs = parse_floats(el, attr, v)?;
    xs.as_slice().try_into().map_err(|_| {
        invalid(
            el,
            attr,
            format!("expected {N} numbers, got {} (\"{v}\")", xs.len()),
        )
    })
}

/// A lookup of resolved attributes: the element's own first, then its default class.
pub(crate) struct Attrs<'a> {
    pub el: &'a Element,
    pub defaults: &'a [(String, String)],
}

impl<'a> Attrs<'a> {
    pub fn get(&self, name: &str) -> Option<&'a str> {
        self.el.attr(name).or_else(|| {
            self.defaults
                .iter()
                .find(|(k, _)| k == name)
                .map(|(_, v)| v.as_str())
        })
    }

    pub fn vec3(&self, name: &str) -> Result<Option<Vec3>, HandError> {
        self.get(name)
            .map(|v| parse_n::<3>(self.el, name, v).map(Vec3::from))
            .transpose()
    }

    pub fn f64(&self, name: &str) -> Result<Option<f64>, HandError> {
        self.get(name)
            .map(|v| parse_n::<1>(self.el, name, v).map(|a| a[0]))
            .transpose()
    }

    pub fn i32(&self, name: &str) -> Result<Option<i32>, HandError> {
        self.get(name)
            .map(|v| {
                v.trim()
                    .parse::<i32>()
                    .map_err(|_| invalid(self.el, name, format!("\"{v}\" is not an integer")))
            })
            .transpose()
    }

    /// The frame `parent_from_this` from `pos` and the orientation attributes. An orientation
    /// written on the element itself wins over one inherited from its class.
    pub fn frame(&self, compiler: &Compiler) -> Result<Iso3, HandError> {
        let pos = self.vec3("pos")?.unwrap_or_else(Vec3::zeros);
        let own = Attrs {
            el: self.el,
            defaults: &[],
        };
        let has_own = ORIENTATION_ATTRS.iter().any(|k| self.el.attr(k).is_some());
        let rot = if has_own {
            own.orientation(compiler)?
        } else {
            self.orientation(compiler)?
        };
        Ok(Iso3::from_parts(pos.into(), rot))
    }

    fn orientation(&self, compiler: &Compiler) -> Result<UnitQuat, HandError> {
        let el = self.el;
        let given: Vec<&str> = ORIENTATION_ATTRS
            .iter()
            .copied()
            .filter(|k| self.get(k).is_some())
            .collect();
        if given.len() > 1 {
            return Err(invalid(
                el,
                given[1],
                format!(
                    "only one orientation may be given, found {}",
                    given.join(", ")
                ),
            ));
        }
        let Some(&kind) = given.first() else {
            return Ok(UnitQuat::identity());
        };
        let v = self.get(kind).unwrap_or_default();
        match kind {
            "quat" => {
                let [w, x, y, z] = parse_n::<4>(el, kind, v)?;
                let q = nalgebra::Quaternion::new(w, x, y, z);
                if q.norm() < 1e-12 {
                    return Err(invalid(el, kind, "the quaternion is zero".into()));
                }
                Ok(UnitQuat::from_quaternion(q))
            }
            "axisangle" => {
                let [x, y, z, a] = parse_n::<4>(el, kind, v)?;
                let axis = unit(el, kind, Vec3::new(x, y, z))?;
                Ok(UnitQuat::from_axis_angle(&axis, compiler.angle_rad(a)))
            }
            "euler" => {
                let angles = parse_n::<3>(el, kind, v)?;
                let mut q = UnitQuat::identity();
                for (i, &c) in compiler.euler_seq.iter().enumerate() {
                    let axis = match c.to_ascii_lowercase() {
                        b'x' => Vec3::x_axis(),
                        b'y' => Vec3::y_axis(),
                        _ => Vec3::z_axis(),
                    };
                    let r = UnitQuat::from_axis_angle(&axis, compiler.angle_rad(angles[i]));
                    // Lower case: rotating (intrinsic) axes, post-multiply; upper case: fixed axes.
                    q = if c.is_ascii_lowercase() { q * r } else { r * q };
                }
                Ok(q)
            }
            "xyaxes" => {
                let a = parse_n::<6>(el, kind, v)?;
                let x = unit(el, kind, Vec3::new(a[0], a[1], a[2]))?.into_inner();
                let y_raw = Vec3::new(a[3], a[4], a[5]);
                let y = unit(el, kind, y_raw - x * x.dot(&y_raw))?.into_inner();
                let z = x.cross(&y);
                let m = Mat3::from_columns(&[x, y, z]);
                Ok(UnitQuat::from_rotation_matrix(
                    &nalgebra::Rotation3::from_matrix_unchecked(m),
                ))
            }
            _ => {
                let [x, y, z] = parse_n::<3>(el, kind, v)?;
                Ok(z_to(&unit(el, kind, Vec3::new(x, y, z))?.into_inner()))
            }
        }
    }
}

const ORIENTATION_ATTRS: [&str; 5] = ["quat", "axisangle", "euler", "xyaxes", "zaxis"];

fn unit(el: &Element, attr: &str, v: Vec3) -> Result<Unit<Vec3>, HandError> {
    if v.norm() < 1e-12 {
        return Err(invalid(el, attr, "the direction is zero".into()));
    }
    Ok(Unit::new_normalize(v))
}

/// The minimal rotation taking +z to `dir` (unit); a half turn about x when `dir` is −z, as
/// MuJoCo does.
pub(crate) fn z_to(dir: &Vec3) -> UnitQuat {
    UnitQuat::rotation_between(&Vec3::z(), dir)
        .unwrap_or_else(|| UnitQuat::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI))
}
