//! Contact summary: which object part each hand link touches, and with what share of the
//! link's keypoints, in the paper's annotation-prompt format (appendix "Text Description
//! Generation"): `"Grasp on <object>: <object_part>: contacted by <hand_link>(<percentage>%), ..."`.
//!
//! Rules (fixed here, documented in docs/GRASP_FORMAT.md):
//! - A keypoint is in contact when its signed distance to the object is at most
//!   [`ContactConfig::threshold_m`] (default 5 mm); points inside the object count.
//! - A contacting keypoint belongs to the part of the face nearest to it (each keypoint
//!   counts for at most one part), so a link's shares over all parts add up to ≤ 100%.
//! - Share = contacting keypoints of that link on that part / all keypoints of that link.
//! - Text: parts in label order, joined by `"; "`; within a part, links by decreasing share
//!   (ties: the order given), joined by `", "`; percentages rounded to whole numbers, a
//!   non-zero share below 0.5% shown as `1%`. Parts no link touches are left out; with no
//!   contact at all the text is `"Grasp on <object>: no contact"`.

use crate::parts::PartLabels;
use crate::solid::Solid;
use odg_core::math::Point3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Settings of [`contact_summary`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// A keypoint is in contact when its signed distance to the object is ≤ this, metres.
    /// Default 0.005 (5 mm).
    #[serde(default = "default_threshold_m")]
    pub threshold_m: f64,
}

fn default_threshold_m() -> f64 {
    5e-3
}

impl Default for ContactConfig {
    fn default() -> Self {
        ContactConfig {
            threshold_m: default_threshold_m(),
        }
    }
}

/// The keypoints of one hand link in the object frame.
#[derive(Clone, Copy, Debug)]
pub struct LinkKeypoints<'a> {
    pub link: &'a str,
    pub points_in_object: &'a [Point3],
}

/// One link's contact with one part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinkContact {
    pub link: String,
    /// Keypoints of the link in contact with this part.
    pub contacting: usize,
    /// All keypoints of the link.
    pub total: usize,
    /// `contacting / total`, in [0, 1].
    pub share: f64,
}

/// The links touching one part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PartContacts {
    pub part: String,
    /// Links with at least one contacting keypoint, by decreasing share.
    pub links: Vec<LinkContact>,
}

/// Result of [`contact_summary`]: parts with at least one contact, in label order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContactSummary {
    pub threshold_m: f64,
    pub parts: Vec<PartContacts>,
}

/// Computes the per-part, per-link contact shares (see the module docs for the rules).
pub fn contact_summary(
    object: &Solid,
    parts: &PartLabels,
    links: &[LinkKeypoints],
    config: &ContactConfig,
) -> ContactSummary {
    // counts[part][link]
    let mut counts = vec![vec![0usize; links.len()]; parts.names.len()];
    let (lo, hi) = object.aabb();
    for (li, l) in links.iter().enumerate() {
        // The contacting face of each keypoint, or None. A bounded query first (fast: the BVH
        // prunes what is farther than the threshold); only points left over that lie in the
        // object's box can still be inside deeper than the threshold and get a full query.
        let faces: Vec<Option<u32>> = l
            .points_in_object
            .par_iter()
            .map(
                |p| match object.query_within(p, config.threshold_m.max(0.0)) {
                    Some(q) => (q.signed_distance_m <= config.threshold_m).then_some(q.face),
                    None if (0..3).all(|k| p[k] >= lo[k] && p[k] <= hi[k]) => {
                        let q = object.query(p);
                        (q.signed_distance_m <= config.threshold_m).then_some(q.face)
                    }
                    None => None,
                },
            )
            .collect();
        for face in faces.into_iter().flatten() {
            counts[parts.face_part[face as usize] as usize][li] += 1;
        }
    }
    let mut out = Vec::new();
    for (pi, name) in parts.names.iter().enumerate() {
        let mut lc: Vec<LinkContact> = links
            .iter()
            .enumerate()
            .filter(|(li, _)| counts[pi][*li] > 0)
            .map(|(li, l)| {
                let total = l.points_in_object.len();
                LinkContact {
                    link: l.link.to_string(),
                    contacting: counts[pi][li],
                    total,
                    share: counts[pi][li] as f64 / total as f64,
                }
            })
            .collect();
        if lc.is_empty() {
            continue;
        }
        // Stable sort keeps the given link order for equal shares.
        lc.sort_by(|a, b| b.share.total_cmp(&a.share));
        out.push(PartContacts {
            part: name.clone(),
            links: lc,
        });
    }
    ContactSummary {
        threshold_m: config.threshold_m,
        parts: out,
    }
}

impl ContactSummary {
    /// The annotation-prompt line for this grasp.
    pub fn to_text(&self, object_name: &str) -> String {
        if self.parts.is_empty() {
            return format!("Grasp on {object_name}: no contact");
        }
        let parts: Vec<String> = self
            .parts
            .iter()
            .map(|p| {
                let links: Vec<String> = p
                    .links
                    .iter()
                    .map(|l| {
                        let pct = (l.share * 100.0).round().max(1.0) as u32;
                        format!("{}({pct}%)", l.link)
                    })
                    .collect();
                format!("{}: contacted by {}", p.part, links.join(", "))
            })
            .collect();
        format!("Grasp on {object_name}: {}", parts.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::primitives::box_mesh;
    use crate::solid::try_solid;

    #[test]
    fn shares_per_part_and_the_prompt_text() {
        // A 10 cm cube; its two top faces (z = max: faces 2 and 3) are the "lid".
        let m = box_mesh(Point3::new(0.0, 0.0, 0.0), Point3::new(0.1, 0.1, 0.1));
        let mut face_part = vec![1u16; 12];
        face_part[2] = 0;
        face_part[3] = 0;
        let parts = PartLabels::try_new(vec!["lid".into(), "body".into()], face_part, 12).unwrap();
        let solid = try_solid(&m, "tin").unwrap();
        // thumb: 1 of 4 points 2 mm above the lid, 1 inside near the lid, 2 far away.
        let thumb = [
            Point3::new(0.05, 0.05, 0.102),
            Point3::new(0.05, 0.05, 0.099),
            Point3::new(0.05, 0.05, 0.2),
            Point3::new(0.05, 0.05, 0.3),
        ];
        // index: 3 of 3 points 4 mm from the x = 0.1 side (body), one exactly at 5 mm.
        let index = [
            Point3::new(0.104, 0.05, 0.05),
            Point3::new(0.104, 0.06, 0.04),
            Point3::new(0.105, 0.05, 0.05),
        ];
        // pinky: 1 of 3 near the lid only, 6 mm away: no contact.
        let pinky = [
            Point3::new(0.05, 0.05, 0.106),
            Point3::new(0.5, 0.5, 0.5),
            Point3::new(0.6, 0.6, 0.6),
        ];
        let links = [
            LinkKeypoints {
                link: "thdistal",
                points_in_object: &thumb,
            },
            LinkKeypoints {
                link: "ffdistal",
                points_in_object: &index,
            },
            LinkKeypoints {
                link: "lfdistal",
                points_in_object: &pinky,
            },
        ];
        let s = contact_summary(&solid, &parts, &links, &ContactConfig::default());
        assert_eq!(s.parts.len(), 2);
        assert_eq!(s.parts[0].part, "lid");
        assert_eq!(
            s.parts[0].links,
            vec![LinkContact {
                link: "thdistal".into(),
                contacting: 2,
                total: 4,
                share: 0.5
            }]
        );
        assert_eq!(s.parts[1].links[0].share, 1.0);
        assert_eq!(
            s.to_text("tin"),
            "Grasp on tin: lid: contacted by thdistal(50%); body: contacted by ffdistal(100%)"
        );
        // A wider threshold brings the pinky in; shares sort within the part.
        let wide = contact_summary(
            &solid,
            &parts,
            &links,
            &ContactConfig { threshold_m: 0.007 },
        );
        assert_eq!(
            wide.to_text("tin"),
            "Grasp on tin: lid: contacted by thdistal(50%), lfdistal(33%); body: contacted by ffdistal(100%)"
        );
        let none = contact_summary(
            &solid,
            &parts,
            &links[2..],
            &ContactConfig { threshold_m: 0.001 },
        );
        assert_eq!(none.to_text("tin"), "Grasp on tin: no contact");
        // Without labels: one part named "object".
        let whole = contact_summary(
            &solid,
            &PartLabels::whole_object(12),
            &links[..1],
            &ContactConfig::default(),
        );
        assert_eq!(
            whole.to_text("tin"),
            "Grasp on tin: object: contacted by thdistal(50%)"
        );
    }
}
