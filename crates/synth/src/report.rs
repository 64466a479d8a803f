//! Quality of a synthesis folder per category: yield, six-direction success share among kept
//! grasps, mean penetration depth, and the paper's style diversity.

use crate::error::SynthError;
use crate::shard::{self, GraspRecord, ObjectSummary};
use odg_core::GraspAction;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Grasps per object the diversity uses (the paper's 10 samples).
pub const DIVERSITY_SAMPLES: usize = 10;

/// The paper's diversity of a set of grasps: the mean over pairs of
/// `(‖t_a − t_b‖ + ‖Log(R_aᵀ R_b)‖ + ‖q_a − q_b‖) / 3` (metres, radians, radians mixed as the
/// paper does). `None` for fewer than two grasps or an undecodable rotation.
pub fn diversity(grasps: &[GraspAction]) -> Option<f64> {
    if grasps.len() < 2 {
        return None;
    }
    let rots: Vec<_> = grasps
        .iter()
        .map(|g| g.try_rotation().ok())
        .collect::<Option<Vec<_>>>()?;
    let mut sum = 0.0;
    let mut pairs = 0usize;
    for a in 0..grasps.len() {
        for b in a + 1..grasps.len() {
            let dt = (nalgebra::Vector3::from(grasps[a].translation_m)
                - nalgebra::Vector3::from(grasps[b].translation_m))
            .norm();
            let rel = nalgebra::Rotation3::from_matrix_unchecked(rots[a].transpose() * rots[b]);
            let dr = rel.angle();
            let dq = grasps[a]
                .joints_rad
                .iter()
                .zip(&grasps[b].joints_rad)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt();
            sum += (dt + dr + dq) / 3.0;
            pairs += 1;
        }
    }
    Some(sum / pairs as f64)
}

/// One category's (or the total's) figures.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CategoryReport {
    pub category: String,
    pub objects: usize,
    pub objects_with_grasps: usize,
    pub candidates: usize,
    pub kept: usize,
    /// kept / candidates.
    pub yield_fraction: f64,
    /// Among kept grasps.
    pub six_direction_success_rate: Option<f64>,
    pub paper_success_rate: Option<f64>,
    pub mean_penetration_depth_m: Option<f64>,
    pub max_penetration_depth_m: Option<f64>,
    /// Mean over objects of [`diversity`] of their first [`DIVERSITY_SAMPLES`] grasps.
    pub diversity: Option<f64>,
    pub seconds: f64,
}

/// The report of a folder.
#[derive(Clone, Debug, Default, Serialize)]
pub struct FolderReport {
    pub categories: Vec<CategoryReport>,
    pub total: CategoryReport,
    /// `(object, reason)` for objects without a kept grasp.
    pub without_grasp: Vec<(String, String)>,
    /// Why candidates were dropped, summed over the objects' summaries.
    pub failures: shard::FailureCounts,
    /// Objects copied in from other runs (`synth merge`, `merged.json`), with the folder
    /// each came from.
    pub merged: Vec<(String, String)>,
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn summarise(category: &str, objects: &[(ObjectSummary, Vec<GraspRecord>)]) -> CategoryReport {
    let records: Vec<&GraspRecord> = objects.iter().flat_map(|(_, r)| r).collect();
    let rate = |f: &dyn Fn(&GraspRecord) -> bool| {
        mean(
            &records
                .iter()
                .map(|r| if f(r) { 1.0 } else { 0.0 })
                .collect::<Vec<_>>(),
        )
    };
    let depths: Vec<f64> = records.iter().map(|r| r.penetration_depth_m).collect();
    let divs: Vec<f64> = objects
        .iter()
        .filter_map(|(_, r)| {
            let g: Vec<GraspAction> = r
                .iter()
                .take(DIVERSITY_SAMPLES)
                .filter_map(|x| GraspAction::try_from_slice(&x.grasp, "shard").ok())
                .collect();
            diversity(&g)
        })
        .collect();
    let candidates: usize = objects.iter().map(|(s, _)| s.candidates).sum();
    let kept: usize = objects.iter().map(|(s, _)| s.kept).sum();
    CategoryReport {
        category: category.into(),
        objects: objects.len(),
        objects_with_grasps: objects.iter().filter(|(s, _)| s.kept > 0).count(),
        candidates,
        kept,
        yield_fraction: if candidates > 0 {
            kept as f64 / candidates as f64
        } else {
            0.0
        },
        six_direction_success_rate: rate(&|r| r.sim_six_success),
        paper_success_rate: rate(&|r| r.sim_paper_success),
        mean_penetration_depth_m: mean(&depths),
        max_penetration_depth_m: depths.iter().copied().reduce(f64::max),
        diversity: mean(&divs),
        seconds: objects.iter().map(|(s, _)| s.seconds).sum(),
    }
}

/// Reads every finished object of `dir` (summary and shard) and reports per category.
pub fn try_report(dir: &Path) -> Result<FolderReport, SynthError> {
    let err = |e: std::io::Error| SynthError::Shard {
        path: dir.display().to_string(),
        reason: e.to_string(),
    };
    // A sealed folder (kept in the repository) must match its manifest before it is read.
    crate::manifest::verify(dir)?;
    let mut by_category: BTreeMap<String, Vec<(ObjectSummary, Vec<GraspRecord>)>> = BTreeMap::new();
    let mut without_grasp = Vec::new();
    let mut failures = shard::FailureCounts::default();
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .map_err(err)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    entries.sort_by_key(|e| e.path());
    for entry in entries {
        let path = entry.path();
        if !path.to_string_lossy().ends_with(".summary.json") {
            continue;
        }
        let summary = shard::read_summary(&path)?;
        let (shard_path, _) = shard::object_paths(dir, &summary.object_id);
        let records = shard::read_parquet(&shard_path)?;
        if records.len() != summary.kept {
            return Err(SynthError::Shard {
                path: shard_path.display().to_string(),
                reason: format!(
                    "{} rows, but its summary says {} kept",
                    records.len(),
                    summary.kept
                ),
            });
        }
        if let Some(reason) = &summary.no_grasp_reason {
            without_grasp.push((summary.object_id.clone(), reason.clone()));
        }
        failures.add(&summary.failures);
        let cat = if summary.category.is_empty() {
            "(unloaded)".to_string()
        } else {
            summary.category.clone()
        };
        by_category.entry(cat).or_default().push((summary, records));
    }
    let categories: Vec<CategoryReport> =
        by_category.iter().map(|(c, o)| summarise(c, o)).collect();
    let all: Vec<(ObjectSummary, Vec<GraspRecord>)> = by_category.into_values().flatten().collect();
    let mut total = summarise("all", &all);
    // The total's diversity is the mean of the categories' (each category weighs the same).
    total.diversity = mean(
        &categories
            .iter()
            .filter_map(|c| c.diversity)
            .collect::<Vec<_>>(),
    );
    let merged = crate::merge::MergeLog::try_read(dir)?
        .objects
        .into_iter()
        .map(|m| (m.object_id, m.from))
        .collect();
    Ok(FolderReport {
        categories,
        total,
        without_grasp,
        failures,
        merged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use odg_core::math::{Iso3, Vec3};

    #[test]
    fn diversity_follows_the_paper_formula() {
        let a = GraspAction::from_pose(&Iso3::identity(), [0.0; 22]);
        let b = GraspAction::from_pose(
            &Iso3::new(Vec3::new(0.3, 0.0, 0.4), Vec3::new(0.0, 0.0, 0.5)),
            {
                let mut q = [0.0; 22];
                q[0] = 0.6;
                q[1] = 0.8;
                q
            },
        );
        // (0.5 m + 0.5 rad + 1.0 rad) / 3
        assert!((diversity(&[a, b]).unwrap() - 2.0 / 3.0).abs() < 1e-12);
        assert!((diversity(&[a, a]).unwrap()).abs() < 1e-12);
        assert!(diversity(&[a]).is_none());
    }
}
