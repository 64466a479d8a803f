//! Conversion between DexGraspBench grasp records and this project's grasp file
//! (`docs/GRASP_FORMAT.md`), so grasps from BODex or DexGraspNet (which emit DexGraspBench's
//! `.npy` dicts) can come into this project and go back.
//!
//! A record's three hand qpos become the file's `pregrasp`, `action` and `squeeze` (31-D, object
//! frame, through [`QposMapping`]); its object folder, scale and pose become the file's
//! `object`, `object_scale` and `world_from_object_xyz_wxyz`, and the hand's MJCF path its
//! `hand`. One file holds the records of one (object, scale, pose).

use crate::error::DgbError;
use crate::qpos::{QPOS_DIM, QposMapping};
use crate::record::GraspRecord;
use odg_core::grasp_file::{GraspEntry, GraspFile, ParsedGrasp};
use std::path::{Path, PathBuf};

/// The records of one (object, scale, pose) as one grasp file, with a file stem naming them.
#[derive(Clone, Debug)]
pub struct ImportedGroup {
    /// `<object folder name>__scale<scale>__pose<k>` (k counts distinct poses of that object and
    /// scale in input order).
    pub file_stem: String,
    /// The ids of the records, in the order of the file's grasps.
    pub record_ids: Vec<String>,
    /// The grasp file.
    pub file: GraspFile,
}

/// Groups `records` by (object folder, scale, pose) and converts each group to a grasp file for
/// the hand at `hand_mjcf` (whose joint names `mapping` was built from).
pub fn records_to_grasp_files(
    records: &[GraspRecord],
    mapping: &QposMapping,
    hand_mjcf: &Path,
) -> Vec<ImportedGroup> {
    let mut groups: Vec<ImportedGroup> = Vec::new();
    let mut keys: Vec<(PathBuf, u64, [u64; 7])> = Vec::new();
    for r in records {
        let key = (
            r.obj_path.clone(),
            r.obj_scale.to_bits(),
            r.obj_pose.map(f64::to_bits),
        );
        let index = match keys.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                let pose_k = keys.iter().filter(|k| k.0 == key.0 && k.1 == key.1).count();
                keys.push(key);
                groups.push(ImportedGroup {
                    file_stem: format!("{}__scale{}__pose{pose_k}", r.object_name(), r.obj_scale),
                    record_ids: Vec::new(),
                    file: GraspFile {
                        format: Some(GraspFile::FORMAT.into()),
                        object: Some(r.obj_path.display().to_string()),
                        frame: Some("object".into()),
                        hand: Some(hand_mjcf.display().to_string()),
                        object_scale: Some(r.obj_scale),
                        world_from_object_xyz_wxyz: Some(r.obj_pose),
                        generation: None,
                        grasps: Vec::new(),
                    },
                });
                groups.len() - 1
            }
        };
        let action = |q: &[f64; QPOS_DIM]| mapping.qpos_to_action(q, &r.obj_pose).to_vec();
        let g = &mut groups[index];
        g.record_ids.push(r.id.clone());
        g.file.grasps.push(GraspEntry {
            action: action(&r.grasp_qpos),
            pregrasp: Some(action(&r.pregrasp_qpos)),
            squeeze: Some(action(&r.squeeze_qpos)),
            ..Default::default()
        });
    }
    groups
}

/// Converts a grasp file (read with `GraspFile::read`) back to DexGraspBench records. The
/// file must name its object folder (`object`) and scale (`object_scale`); a missing pose is
/// the identity, a missing pregrasp or squeeze is the grasp itself. Record ids are
/// `<id_prefix>/<index>`.
pub fn grasp_file_to_records(
    file: &GraspFile,
    grasps: &[ParsedGrasp],
    mapping: &QposMapping,
    id_prefix: &str,
) -> Result<Vec<GraspRecord>, DgbError> {
    let bad = |field: &str, reason: String| DgbError::BadField {
        what: id_prefix.into(),
        field: field.into(),
        reason,
    };
    let obj_path = file.object.as_ref().ok_or_else(|| {
        bad(
            "object",
            "missing: DexGraspBench needs the object folder (with urdf/meshes/)".into(),
        )
    })?;
    let obj_scale = file.object_scale.ok_or_else(|| {
        bad(
            "object_scale",
            "missing: DexGraspBench needs the object's scale".into(),
        )
    })?;
    let obj_pose = file
        .world_from_object_xyz_wxyz
        .unwrap_or([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    grasps
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let qpos = |a: &odg_core::GraspAction, field: &str| {
                mapping
                    .try_action_to_qpos(a, &obj_pose)
                    .map_err(|e| bad(&format!("grasps[{i}].{field}"), e.to_string()))
            };
            Ok(GraspRecord {
                id: format!("{id_prefix}/{i}"),
                obj_path: PathBuf::from(obj_path),
                obj_scale,
                obj_pose,
                pregrasp_qpos: qpos(g.pregrasp.as_ref().unwrap_or(&g.grasp), "pregrasp")?,
                grasp_qpos: qpos(&g.grasp, "action")?,
                squeeze_qpos: qpos(g.squeeze.as_ref().unwrap_or(&g.grasp), "squeeze")?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agreement::PeerData;

    fn peer_dir() -> Option<PathBuf> {
        let d = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/peer/dexgraspbench-example");
        if d.is_dir() {
            Some(d)
        } else {
            eprintln!("skipping: {} is absent", d.display());
            None
        }
    }

    /// Equal as poses: the quaternion comes back normalised (BODex stores f32 values that are
    /// unit only to ~1e-8) and may have the other sign.
    fn assert_qpos_close(a: &[f64; QPOS_DIM], b: &[f64; QPOS_DIM], what: &str) {
        let norm = a[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut a = *a;
        a[3..7].iter_mut().for_each(|v| *v /= norm);
        let sign = if a[3..7]
            .iter()
            .zip(&b[3..7])
            .map(|(x, y)| x * y)
            .sum::<f64>()
            < 0.0
        {
            -1.0
        } else {
            1.0
        };
        for k in 0..QPOS_DIM {
            let bk = if (3..7).contains(&k) {
                sign * b[k]
            } else {
                b[k]
            };
            assert!(
                (a[k] - bk).abs() < 1e-9,
                "{what}: qpos[{k}] {} became {bk}",
                a[k]
            );
        }
    }

    #[test]
    fn peer_records_round_trip_through_grasp_files() {
        let Some(dir) = peer_dir() else { return };
        let data = PeerData::try_load(&dir).unwrap();
        let hand = odg_hand::HandModel::try_load_menagerie_shadow(&data.hand_xml).unwrap();
        let mapping = QposMapping::try_from_hand(&hand, "rh_").unwrap();
        let picked: Vec<GraspRecord> = data
            .spread_sample(24)
            .into_iter()
            .map(|i| data.grasps[i].clone())
            .collect();
        let groups = records_to_grasp_files(&picked, &mapping, &data.hand_xml);
        assert!(groups.len() > 1, "24 spread grasps span several objects");
        assert_eq!(
            groups.iter().map(|g| g.file.grasps.len()).sum::<usize>(),
            picked.len()
        );
        let mut round_tripped = Vec::new();
        for g in &groups {
            // Through the file's JSON text, as a user would store it.
            let text = serde_json::to_string(&g.file).unwrap();
            let (file, parsed) = GraspFile::parse(&text).unwrap();
            let back = grasp_file_to_records(&file, &parsed, &mapping, &g.file_stem).unwrap();
            for (id, b) in g.record_ids.iter().zip(&back) {
                let a = picked.iter().find(|r| &r.id == id).unwrap();
                assert_eq!(a.obj_path, b.obj_path);
                assert_eq!(a.obj_scale, b.obj_scale);
                assert_eq!(a.obj_pose, b.obj_pose);
                assert_qpos_close(&a.pregrasp_qpos, &b.pregrasp_qpos, id);
                assert_qpos_close(&a.grasp_qpos, &b.grasp_qpos, id);
                assert_qpos_close(&a.squeeze_qpos, &b.squeeze_qpos, id);
            }
            round_tripped.extend(back.into_iter().zip(g.record_ids.iter().cloned()));
        }
        // The same physics verdicts: three grasps (one per group) through the real protocol.
        let cfg = crate::ProtocolConfig::default();
        let (originals, copies): (Vec<&GraspRecord>, Vec<&GraspRecord>) = round_tripped
            .iter()
            .step_by(round_tripped.len() / 3)
            .take(3)
            .map(|(b, id)| (picked.iter().find(|r| &r.id == id).unwrap(), b))
            .unzip();
        let va = crate::evaluate_grasps(&data.hand_xml, &originals, &cfg, &|| ()).unwrap();
        let vb = crate::evaluate_grasps(&data.hand_xml, &copies, &cfg, &|| ()).unwrap();
        for (a, b) in va.iter().zip(&vb) {
            assert_eq!(a.success, b.success);
            assert!(
                (a.delta_pos_m - b.delta_pos_m).abs() < 1e-3,
                "{a:?} vs {b:?}"
            );
        }
    }

    #[test]
    fn export_names_the_missing_field() {
        let mapping = QposMapping::try_from_mjcf_joint_names(
            &crate::qpos::DGB_JOINT_ORDER
                .iter()
                .map(|n| format!("rh_{n}"))
                .collect::<Vec<_>>(),
            "rh_",
            "test",
        )
        .unwrap();
        let (file, parsed) = GraspFile::parse(&format!(
            "{{\"grasps\": [{{\"action\": {:?}}}]}}",
            odg_core::GraspAction::from_pose(
                &odg_core::math::Iso3::identity(),
                [0.0; odg_core::NUM_FINGER_JOINTS]
            )
            .to_vec()
        ))
        .unwrap();
        let e = grasp_file_to_records(&file, &parsed, &mapping, "x").unwrap_err();
        assert!(e.to_string().contains("object"), "{e}");
    }
}
