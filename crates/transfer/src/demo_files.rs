//! The files of one pair's built-in demonstrations: `<pair>.json` (the demonstrations, in the
//! import format) and `<pair>.yield.json` (how the candidates fared, and where a continuation
//! or a resume after a kill starts), written together at checkpoints and at the end.

use crate::demos::{
    CuratedDemos, DEMO_FORMAT, DemoConfig, DemoFile, DemoPose, DemoYield, Demonstration,
};
use crate::error::TransferError;
use std::path::{Path, PathBuf};

/// One pair's two files and what their yield records besides a run's result.
pub struct PairFiles<'a> {
    /// `<pair>.json`.
    pub path: &'a Path,
    /// `<pair>.yield.json`.
    pub yield_path: &'a Path,
    /// `<category>__<size>`.
    pub pair: &'a str,
    pub representative_id: &'a str,
    pub use_parts: &'a [String],
    pub config: &'a DemoConfig,
    /// odg-synth's resolved settings.
    pub synth: &'a serde_json::Value,
    pub seed: u64,
    /// The earlier run's yield and demonstrations, when this run continues one.
    pub earlier: Option<(&'a DemoYield, &'a [Demonstration])>,
}

fn part_path(target: &Path) -> PathBuf {
    PathBuf::from(format!("{}.part", target.display()))
}

impl PairFiles<'_> {
    /// Writes both files for `c` (this run's result so far, `seconds` into it; `in_progress`
    /// for a checkpoint) and returns the yield written.
    ///
    /// Both are written in full as `.part` files first, then renamed, the yield first: a kill
    /// before the first rename leaves the earlier files, one between the renames leaves a
    /// complete `<pair>.json.part` that [`finish_interrupted_write`] renames on the rerun.
    pub fn write(
        &self,
        c: &CuratedDemos,
        seconds: f64,
        in_progress: bool,
    ) -> Result<DemoYield, TransferError> {
        let mut demonstrations = self.earlier.map(|(_, d)| d.to_vec()).unwrap_or_default();
        demonstrations.extend(c.records.iter().map(|r| Demonstration {
            object_id: r.object_id.clone(),
            pose: DemoPose::Action(r.grasp.to_vec()),
            instructions: vec![],
            provenance: "curated-synthetic".into(),
        }));
        let file = DemoFile {
            format: DEMO_FORMAT.into(),
            demonstrations,
        };
        let yielded = DemoYield {
            pair: self.pair.to_string(),
            representative_id: self.representative_id.to_string(),
            kept: file.demonstrations.len(),
            wanted: self.config.per_pair,
            candidates: c.candidates,
            rounds: c.rounds,
            use_parts: self.use_parts.to_vec(),
            config: *self.config,
            synth_config: self.synth.clone(),
            approach_sites: c.approach_sites,
            funnel: c.funnel,
            no_demo_reason: c.no_demo_reason.clone(),
            seed: self.seed,
            seconds: seconds + self.earlier.map_or(0.0, |(y, _)| y.seconds),
            force_closure_values: c.force_closures.clone(),
            runs: 1 + self.earlier.map_or(0, |(y, _)| y.runs),
            in_progress,
        };
        let write_part = |target: &Path, text: serde_json::Result<String>| {
            let tmp = part_path(target);
            std::fs::write(&tmp, text.map_err(|e| TransferError::io(target, e))?)
                .map_err(|e| TransferError::io(&tmp, e))?;
            Ok::<_, TransferError>(tmp)
        };
        let yield_tmp = write_part(self.yield_path, serde_json::to_string_pretty(&yielded))?;
        let file_tmp = write_part(self.path, serde_json::to_string_pretty(&file))?;
        std::fs::rename(&yield_tmp, self.yield_path)
            .map_err(|e| TransferError::io(self.yield_path, e))?;
        std::fs::rename(&file_tmp, self.path).map_err(|e| TransferError::io(self.path, e))?;
        Ok(yielded)
    }
}

/// Completes or discards a write of [`PairFiles::write`] that a kill interrupted, so the
/// pair's two files agree again. Returns true when the demonstration file's rename was
/// completed.
///
/// A `<pair>.yield.json.part` means the kill came before the first rename: both `.part`
/// files are removed (the earlier files stand). A `<pair>.json.part` alone was written in full
/// before the yield's rename, which happened: it is renamed into place.
pub fn finish_interrupted_write(path: &Path, yield_path: &Path) -> Result<bool, TransferError> {
    let (file_tmp, yield_tmp) = (part_path(path), part_path(yield_path));
    if yield_tmp.exists() {
        std::fs::remove_file(&yield_tmp).map_err(|e| TransferError::io(&yield_tmp, e))?;
        if file_tmp.exists() {
            std::fs::remove_file(&file_tmp).map_err(|e| TransferError::io(&file_tmp, e))?;
        }
        return Ok(false);
    }
    if file_tmp.exists() {
        std::fs::rename(&file_tmp, path).map_err(|e| TransferError::io(path, e))?;
        return Ok(true);
    }
    Ok(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_write_killed_between_its_renames_is_completed_and_one_killed_before_is_discarded() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mug__large.json");
        let yield_path = dir.path().join("mug__large.yield.json");
        // Killed after the yield's rename: the demonstration file's complete .part is renamed.
        std::fs::write(&yield_path, "new yield").unwrap();
        std::fs::write(&path, "old demonstrations").unwrap();
        std::fs::write(part_path(&path), "new demonstrations").unwrap();
        assert!(finish_interrupted_write(&path, &yield_path).unwrap());
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "new demonstrations"
        );
        assert!(!part_path(&path).exists());
        // Killed before it: both .part files go, the earlier files stand.
        std::fs::write(part_path(&yield_path), "newer yield, half written").unwrap();
        std::fs::write(part_path(&path), "newer demonstrations").unwrap();
        assert!(!finish_interrupted_write(&path, &yield_path).unwrap());
        assert_eq!(std::fs::read_to_string(&yield_path).unwrap(), "new yield");
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "new demonstrations"
        );
        assert!(!part_path(&path).exists() && !part_path(&yield_path).exists());
        // Nothing interrupted: nothing changes.
        assert!(!finish_interrupted_write(&path, &yield_path).unwrap());
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "new demonstrations"
        );
    }
}
