//! The transfer of one pair's demonstrations to its other instances (steps 1–8 together) and
//! the validation filter.

use crate::deepsdf::{Decoder, DeepSdfConfig, Normalisation, chamfer_distance_m, train_pair};
use crate::error::TransferError;
use crate::refine::{RefineConfig, refine};
use crate::samples::{SampleConfig, SdfSamples, mesh_bounds, sample_sdf};
use crate::track::{extract_contacts, interpolate_codes, track_points};
use odg_core::grasp_file::ParsedGrasp;
use odg_core::math::Point3;
use odg_core::{ACTION_DIM, GraspAction};
use odg_objects::ObjectPool;
use odg_sim::Protocol;
use odg_synth::pipeline::{
    PostConfig, PreparedObject, SynthConfig, grasp_contacts, pregrasp_and_squeeze,
};
use odg_synth::shard::{GraspRecord, GraspSource};
use odg_synth::{Kinematics, SynthHand, SynthObject};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a transferred grasp must pass to be kept.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ValidationConfig {
    /// Require success under the paper's protocol (default true).
    pub require_paper_success: bool,
    /// Require six-direction success too (default false: the demonstrations are held to it,
    /// transfers to the paper's protocol).
    pub require_six_direction_success: bool,
    /// Largest penetration depth after the settle, metres (default 0.002).
    pub max_penetration_depth_m: f64,
    /// Smallest share of the contacts on the part each link touched on the source
    /// (default 0.7).
    pub min_same_part_share: f64,
}

impl Default for ValidationConfig {
    fn default() -> Self {
        ValidationConfig {
            require_paper_success: true,
            require_six_direction_success: false,
            max_penetration_depth_m: 0.002,
            min_same_part_share: 0.7,
        }
    }
}

/// Everything the transfer uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TransferConfig {
    pub samples: SampleConfig,
    pub deepsdf: DeepSdfConfig,
    /// Interpolation steps from source to target code (default 10, Tink's).
    pub interpolation_steps: usize,
    /// A hand surface point within this of the source surface is a contact, metres
    /// (default 0.003).
    pub contact_threshold_m: f64,
    pub refine: RefineConfig,
    pub validation: ValidationConfig,
    /// Grid cell of the reconstruction check, metres (default 0.004).
    pub reconstruction_cell_m: f64,
    /// Surface samples per shape for the Chamfer distance (default 1500).
    pub chamfer_points: usize,
}

impl Default for TransferConfig {
    fn default() -> Self {
        TransferConfig {
            samples: SampleConfig::default(),
            deepsdf: DeepSdfConfig::default(),
            interpolation_steps: 10,
            contact_threshold_m: 0.003,
            refine: RefineConfig::default(),
            validation: ValidationConfig::default(),
            reconstruction_cell_m: 0.004,
            chamfer_points: 1500,
        }
    }
}

/// A pair's trained shape space and its reconstruction check.
#[derive(Clone, Debug)]
pub struct PairShapes {
    pub decoder: Decoder,
    /// Chamfer distance (metres) of each instance's reconstruction to its mesh, by id.
    pub chamfer_m: BTreeMap<String, f64>,
}

/// Steps 1–3 for a pair: SDF samples, DeepSDF, reconstruction with the Chamfer distance.
pub fn fit_pair(
    pool: &ObjectPool,
    instance_ids: &[String],
    config: &TransferConfig,
    seed: u64,
) -> Result<PairShapes, TransferError> {
    let mut data: Vec<(String, SdfSamples)> = Vec::new();
    let mut meshes = Vec::new();
    let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = -lo;
    for (k, id) in instance_ids.iter().enumerate() {
        let obj_err = |e: &dyn std::fmt::Display| TransferError::Object {
            id: id.clone(),
            reason: e.to_string(),
        };
        let shape = pool.shape(id).map_err(|e| obj_err(&e))?;
        let asset = pool.asset(id).map_err(|e| obj_err(&e))?;
        let (l, h) = mesh_bounds(&asset.mesh);
        for a in 0..3 {
            lo[a] = lo[a].min(l[a]);
            hi[a] = hi[a].max(h[a]);
        }
        let f = |p: &Point3| shape.signed_distance(p);
        data.push((
            id.clone(),
            sample_sdf(
                id,
                &asset.mesh,
                &f,
                &config.samples,
                seed.wrapping_add(k as u64),
            )?,
        ));
        meshes.push(asset.mesh);
    }
    let decoder = train_pair(
        &data,
        Normalisation::from_bounds(&lo, &hi),
        &config.deepsdf,
        seed,
    )?;
    let mut chamfer_m = BTreeMap::new();
    for (id, mesh) in instance_ids.iter().zip(&meshes) {
        let code = decoder.code(id).expect("every instance has a code");
        let (l, h) = mesh_bounds(mesh);
        let rec = decoder.reconstruct(code, (l, h), config.reconstruction_cell_m)?;
        let pts = |m: &odg_core::Mesh, s| {
            odg_geom::sample::sample_surface(m, config.chamfer_points, s)
                .map(|x| x.points)
                .map_err(|e| TransferError::DeepSdf {
                    what: format!("reconstruction of {id}"),
                    reason: e.to_string(),
                })
        };
        chamfer_m.insert(
            id.clone(),
            chamfer_distance_m(&pts(&rec, seed)?, &pts(mesh, seed + 1)?),
        );
    }
    Ok(PairShapes { decoder, chamfer_m })
}

/// The outcome of one transfer attempt.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AttemptReport {
    pub source_id: String,
    pub target_id: String,
    pub demo_index: usize,
    /// Source contact points extracted.
    pub source_contacts: usize,
    /// Mean distance of the hand contact points to their tracked targets before and after
    /// refinement, metres.
    pub initial_contact_distance_m: f64,
    pub refined_contact_distance_m: f64,
    pub penetration_depth_m: f64,
    pub same_part_share: f64,
    pub paper_success: bool,
    pub six_direction_success: bool,
    pub kept: bool,
    /// Why it was rejected (None when kept).
    pub rejection: Option<String>,
}

/// Share of `contacts` (link, part, share) on the part each link touched most on the source.
pub fn same_part_share(
    source: &[crate::track::ContactPoint],
    link_names: &[String],
    contacts: &[(String, String, f64)],
) -> f64 {
    let mut counts: BTreeMap<(&str, &str), usize> = BTreeMap::new();
    for c in source {
        *counts
            .entry((link_names[c.link].as_str(), c.part.as_str()))
            .or_default() += 1;
    }
    let mut major: BTreeMap<&str, (&str, usize)> = BTreeMap::new();
    for ((l, p), n) in counts {
        let e = major.entry(l).or_insert((p, 0));
        if n > e.1 {
            *e = (p, n);
        }
    }
    contacts
        .iter()
        .filter(|(l, p, _)| major.get(l.as_str()).is_some_and(|(mp, _)| mp == p))
        // fold from +0.0: `sum` of no floats is −0.0, which the reports would record.
        .fold(0.0, |total, (_, _, share)| total + share)
}

/// Why a transfer is rejected for its depth: in mm to 0.01, so a value just over the limit
/// does not print as the limit itself.
fn depth_rejection(depth_m: f64, limit_m: f64) -> String {
    format!(
        "penetration {:.2} mm above {:.2} mm",
        1e3 * depth_m,
        1e3 * limit_m
    )
}

/// Why a transfer is rejected for its same-part share (to 0.1 %; an empty share, −0.0 from
/// an empty sum, prints as 0).
fn share_rejection(share: f64, min_share: f64) -> String {
    format!(
        "{:.1} % of contacts on the same part, below {:.1} %",
        100.0 * share + 0.0,
        100.0 * min_share
    )
}

/// Transfers `demo` (a grasp on `source`) to `target` through the pair's shape space
/// (steps 4–8) and validates it. Returns the report and, when kept, the record.
pub fn transfer_one<K: Kinematics>(
    hand: &SynthHand<K>,
    shapes: &PairShapes,
    source: &PreparedObject,
    target: &PreparedObject,
    demo: &GraspAction,
    demo_index: usize,
    config: &TransferConfig,
    seed: u64,
) -> Result<(AttemptReport, Option<GraspRecord>), TransferError> {
    let dec = &shapes.decoder;
    let code = |id: &str| {
        dec.code(id).ok_or_else(|| TransferError::Object {
            id: id.into(),
            reason: "not in this pair's shape space".into(),
        })
    };
    let codes = interpolate_codes(
        code(&source.id)?,
        code(&target.id)?,
        config.interpolation_steps.max(1),
    );
    let contacts = extract_contacts(
        hand,
        &source.solid,
        &source.parts,
        demo,
        config.contact_threshold_m,
    )?;
    let pts: Vec<Point3> = contacts
        .iter()
        .map(|c| Point3::from(c.object_point))
        .collect();
    let tracked = track_points(dec, &codes, &pts, &target.solid);
    let anchors: Vec<(usize, Point3, Point3)> = contacts
        .iter()
        .zip(&tracked)
        .map(|(c, y)| (c.link, Point3::from(c.point_in_link), *y))
        .collect();
    let object = SynthObject::new(
        &target.id,
        &target.solid,
        target.surface_points.points().to_vec(),
    );
    let refined = refine(hand, &object, demo, &anchors, &config.refine)?;
    let settled = target
        .simulator
        .settle(&refined.action)
        .map_err(|e| TransferError::stage("settle", e))?
        .settled;
    let post = PostConfig {
        contact_threshold_m: config.contact_threshold_m,
        ..PostConfig::default()
    };
    let (pre, squeeze) = pregrasp_and_squeeze(hand, target, &settled, &post)
        .map_err(|e| TransferError::stage("pregrasp", e))?;
    let sim = target.simulator.evaluate(
        demo_index,
        &ParsedGrasp {
            grasp: settled,
            pregrasp: Some(pre),
            squeeze: Some(squeeze),
        },
        Protocol::Both,
    );
    let (depth, target_contacts) = grasp_contacts(hand, target, &settled, &post)
        .map_err(|e| TransferError::stage("contacts", e))?;
    let same = same_part_share(&contacts, &hand.geometry.link_names, &target_contacts);
    let v = &config.validation;
    let rejection = if contacts.is_empty() {
        Some("the demonstration touches nothing within the contact threshold".to_string())
    } else if let Some(e) = &sim.error {
        Some(format!("simulation error: {e}"))
    } else if v.require_paper_success && !sim.paper_success() {
        Some("fails the paper's simulation protocol".into())
    } else if v.require_six_direction_success && !sim.six_dir_success() {
        Some("fails the six-direction protocol".into())
    } else if depth > v.max_penetration_depth_m {
        Some(depth_rejection(depth, v.max_penetration_depth_m))
    } else if same < v.min_same_part_share {
        Some(share_rejection(same, v.min_same_part_share))
    } else {
        None
    };
    let report = AttemptReport {
        source_id: source.id.clone(),
        target_id: target.id.clone(),
        demo_index,
        source_contacts: contacts.len(),
        initial_contact_distance_m: refined.initial_contact_distance_m,
        refined_contact_distance_m: refined.mean_contact_distance_m,
        penetration_depth_m: depth,
        same_part_share: same,
        paper_success: sim.paper_success(),
        six_direction_success: sim.six_dir_success(),
        kept: rejection.is_none(),
        rejection,
    };
    let record = report.kept.then(|| {
        let arr = |a: &GraspAction| -> [f64; ACTION_DIM] {
            a.to_vec().try_into().expect("an action has 31 numbers")
        };
        GraspRecord {
            object_id: target.id.clone(),
            category: target.category.clone(),
            grasp_index: demo_index as u32,
            seed,
            grasp: arr(&settled),
            pregrasp: arr(&pre),
            squeeze: arr(&squeeze),
            // Transfers are not energy-optimised: the synthesis energies do not apply.
            energy_total: f64::NAN,
            energy_force_closure: f64::NAN,
            energy_distance_m: refined.mean_contact_distance_m,
            energy_penetration_object_m: f64::NAN,
            energy_penetration_hand_m: f64::NAN,
            energy_self_penetration_m: f64::NAN,
            energy_joint_limits_rad: f64::NAN,
            penetration_depth_m: depth,
            contact_links: target_contacts.iter().map(|c| c.0.clone()).collect(),
            contact_parts: target_contacts.iter().map(|c| c.1.clone()).collect(),
            contact_shares: target_contacts.iter().map(|c| c.2).collect(),
            sim_paper_success: sim.paper_success(),
            sim_paper_displacement_m: sim.paper.as_ref().map_or(f64::NAN, |p| p.displacement_m),
            sim_six_success: sim.six_dir_success(),
            sim_six_directions_passed: sim.six_dir.as_ref().map_or(0, |s| {
                s.directions.iter().filter(|d| d.success).count() as i32
            }),
            source: Some(GraspSource::Transfer),
        }
    });
    Ok((report, record))
}

/// Builds the synthesis view of a pool instance (solid, parts, surface samples, scenes).
pub fn prepare(pool: &ObjectPool, id: &str, seed: u64) -> Result<PreparedObject, TransferError> {
    let asset = pool.asset(id).map_err(|e| TransferError::Object {
        id: id.into(),
        reason: e.to_string(),
    })?;
    let names: Vec<String> = asset.parts.iter().map(|p| p.name.clone()).collect();
    PreparedObject::try_new(
        id,
        &asset.category,
        &asset.mesh,
        &asset.face_parts,
        &names,
        &SynthConfig::default(),
        seed,
    )
    .map_err(|e| TransferError::Object {
        id: id.into(),
        reason: e.to_string(),
    })
}

#[cfg(test)]
mod rejection_tests {
    use super::{depth_rejection, share_rejection};

    #[test]
    fn a_value_just_past_a_limit_never_prints_as_the_limit() {
        // 69.6 % printed as "70 %" read as if the 70 % rule had been misapplied.
        assert_eq!(
            share_rejection(0.696, 0.7),
            "69.6 % of contacts on the same part, below 70.0 %"
        );
        assert_eq!(
            depth_rejection(0.00204, 0.002),
            "penetration 2.04 mm above 2.00 mm"
        );
    }

    #[test]
    fn an_empty_share_prints_as_zero_not_minus_zero() {
        let empty: f64 = std::iter::empty::<f64>().sum();
        assert!(share_rejection(empty, 0.7).starts_with("0.0 %"));
        assert!(share_rejection(-0.0, 0.7).starts_with("0.0 %"));
    }
}
