//! Aggregates result folders into the paper-style tables (markdown and LaTeX).
//!
//! Per group (functional / non-functional × seen / unseen): SIV (cm³) and PD (cm) are means
//! over grasps with metrics; SR (%) = successful grasps / (trials × samples) with failed
//! grasps and failed samples counted as failures; SD (cm) the mean displacement over the
//! paper-successful grasps; SR6 (%) the same for the six-direction protocol; style diversity
//! the mean over samples; alignment (%) over all grasps (failures are not aligned); time the
//! mean generation seconds per grasp; VLM (0–10) the mean judge score over the grasps the
//! judge scored (a column only when some folder was run with `--vlm-judge`).
//!
//! A row is named after its folder, followed by the checkpoint's ablation label when the run
//! recorded one (`run.json`'s `ablation`).

use std::path::Path;

use serde::Serialize;

use crate::error::{EvalError, Result};
use crate::run::{RunSettings, SampleRecord, read_results};
use crate::samples::Group;

/// Aggregated metrics of one method on one group.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroupMetrics {
    pub samples: usize,
    pub failed_samples: usize,
    pub grasps: usize,
    pub siv_cm3: Option<f64>,
    pub pd_cm: Option<f64>,
    pub sr_percent: Option<f64>,
    pub sd_cm: Option<f64>,
    pub sr_six_dir_percent: Option<f64>,
    pub style_diversity: Option<f64>,
    pub alignment_percent: Option<f64>,
    pub seconds_per_grasp: Option<f64>,
    /// Mean VLM judge score (0–10) over the grasps it scored; `None` without a judge.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub judge_score: Option<f64>,
    /// Grasps the judge scored (of `grasps`).
    pub judged_grasps: usize,
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// Aggregates the records of one group (see the module docs for each figure).
pub fn aggregate(records: &[&SampleRecord]) -> GroupMetrics {
    let slots: usize = records.iter().map(|r| r.trials).sum();
    let grasps: Vec<_> = records.iter().flat_map(|r| &r.grasps).collect();
    let geo: Vec<_> = grasps.iter().filter_map(|g| g.geometry.as_ref()).collect();
    let pct = |n: usize| (slots > 0).then(|| 100.0 * n as f64 / slots as f64);
    let sd: Vec<f64> = grasps
        .iter()
        .filter(|g| g.paper_success)
        .filter_map(|g| g.paper_displacement_cm)
        .collect();
    let judged: Vec<f64> = grasps.iter().filter_map(|g| g.judge_score).collect();
    GroupMetrics {
        samples: records.len(),
        failed_samples: records.iter().filter(|r| r.error.is_some()).count(),
        grasps: slots,
        siv_cm3: mean(
            &geo.iter()
                .map(|g| g.intersection_volume_cm3)
                .collect::<Vec<_>>(),
        ),
        pd_cm: mean(
            &geo.iter()
                .map(|g| g.penetration_depth_cm)
                .collect::<Vec<_>>(),
        ),
        sr_percent: pct(grasps.iter().filter(|g| g.paper_success).count()),
        sd_cm: mean(&sd),
        sr_six_dir_percent: pct(grasps.iter().filter(|g| g.six_dir_success).count()),
        style_diversity: mean(
            &records
                .iter()
                .filter_map(|r| r.style_diversity)
                .collect::<Vec<_>>(),
        ),
        alignment_percent: pct(geo.iter().filter(|g| g.aligned).count()),
        seconds_per_grasp: mean(
            &records
                .iter()
                .filter_map(|r| r.seconds_per_grasp)
                .collect::<Vec<_>>(),
        ),
        judge_score: mean(&judged),
        judged_grasps: judged.len(),
    }
}

/// One method (one result folder) aggregated per group, in [`Group::ALL`] order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodRow {
    pub name: String,
    pub groups: Vec<(String, Option<GroupMetrics>)>,
    /// Every sample of the folder pooled (the ablation and pose-generation tables' "averaged
    /// over the four splits").
    pub all: Option<GroupMetrics>,
    /// The functional samples pooled (the ablation table's alignment / perceptual column is
    /// over the functional splits only, as in the paper).
    pub functional: Option<GroupMetrics>,
}

/// Reads a result folder; the row is named after the folder.
pub fn method_row(dir: &Path) -> Result<MethodRow> {
    let path = dir.join("results.jsonl");
    if !path.exists() {
        return Err(EvalError::NoResults(dir.into()));
    }
    let records = read_results(&path)?;
    let mut name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string());
    let settings = std::fs::read_to_string(dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<RunSettings>(&t).ok());
    if let Some(label) = settings.and_then(|s| s.ablation) {
        name = format!("{name} ({label})");
    }
    let groups = Group::ALL
        .iter()
        .map(|g| {
            let rs: Vec<&SampleRecord> = records.iter().filter(|r| r.group == *g).collect();
            (
                g.name().to_string(),
                (!rs.is_empty()).then(|| aggregate(&rs)),
            )
        })
        .collect();
    let all: Vec<&SampleRecord> = records.iter().collect();
    let func: Vec<&SampleRecord> = records.iter().filter(|r| r.group.functional).collect();
    Ok(MethodRow {
        name,
        groups,
        all: (!all.is_empty()).then(|| aggregate(&all)),
        functional: (!func.is_empty()).then(|| aggregate(&func)),
    })
}

const COLS: [&str; 8] = [
    "SIV cm³ ↓",
    "PD cm ↓",
    "SR % ↑",
    "SD cm ↓",
    "SR6 % ↑",
    "Div ↑",
    "Align % ↑",
    "s/grasp",
];
const TEX_COLS: [&str; 8] = [
    "SIV$\\downarrow$",
    "PD$\\downarrow$",
    "SR$\\uparrow$",
    "SD$\\downarrow$",
    "SR6$\\uparrow$",
    "Div$\\uparrow$",
    "Align$\\uparrow$",
    "s/grasp",
];

/// Whether any row has judge scores (then the tables get a VLM column).
fn judged(rows: &[MethodRow]) -> bool {
    rows.iter()
        .any(|r| r.all.as_ref().is_some_and(|m| m.judged_grasps > 0))
}

fn cells(m: &Option<GroupMetrics>, judged: bool) -> Vec<String> {
    let f = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |x| format!("{x:.d$}"));
    let mut c = match m {
        None => vec!["–".into(); 8],
        Some(m) => vec![
            f(m.siv_cm3, 2),
            f(m.pd_cm, 2),
            f(m.sr_percent, 1),
            f(m.sd_cm, 2),
            f(m.sr_six_dir_percent, 1),
            f(m.style_diversity, 3),
            f(m.alignment_percent, 1),
            f(m.seconds_per_grasp, 3),
        ],
    };
    if judged {
        c.push(f(m.as_ref().and_then(|m| m.judge_score), 2));
    }
    c
}

/// The main table as markdown: one table per group (functional seen, functional unseen,
/// non-functional seen, non-functional unseen), one row per method.
pub fn markdown(rows: &[MethodRow]) -> String {
    let judged = judged(rows);
    let mut cols = COLS.to_vec();
    if judged {
        cols.push("VLM 0–10 ↑");
    }
    let mut s = String::new();
    for (gi, g) in Group::ALL.iter().enumerate() {
        s.push_str(&format!(
            "### {}\n\n| method | samples | {} |\n|---|---|{}\n",
            g.name(),
            cols.join(" | "),
            "---|".repeat(cols.len())
        ));
        for r in rows {
            let m = &r.groups[gi].1;
            let n = m.as_ref().map_or("0".to_string(), |m| {
                if m.failed_samples > 0 {
                    format!("{} ({} failed)", m.samples, m.failed_samples)
                } else {
                    m.samples.to_string()
                }
            });
            s.push_str(&format!(
                "| {} | {} | {} |\n",
                r.name,
                n,
                cells(m, judged).join(" | ")
            ));
        }
        s.push('\n');
    }
    s
}

fn tex_escape(s: &str) -> String {
    s.replace('\\', "\\textbackslash{}")
        .replace('_', "\\_")
        .replace('%', "\\%")
        .replace('&', "\\&")
        .replace('#', "\\#")
}

/// The main table as LaTeX (booktabs): functional then non-functional blocks, each with seen
/// and unseen column groups, as the paper lays it out.
pub fn latex(rows: &[MethodRow]) -> String {
    let judged = judged(rows);
    let mut cols = TEX_COLS.to_vec();
    if judged {
        cols.push("VLM$\\uparrow$");
    }
    let k = cols.len();
    let mut s = String::new();
    for (title, gis) in [("Functional", [0usize, 1]), ("Non-functional", [2, 3])] {
        s.push_str(&format!(
            "% {title} categories\n\\begin{{tabular}}{{l{}}}\n\\toprule\n",
            "c".repeat(2 * k)
        ));
        s.push_str(&format!(" & \\multicolumn{{{k}}}{{c}}{{{title} seen}} & \\multicolumn{{{k}}}{{c}}{{{title} unseen}} \\\\\n"));
        s.push_str(&format!(
            "\\cmidrule(lr){{2-{}}}\\cmidrule(lr){{{}-{}}}\n",
            k + 1,
            k + 2,
            2 * k + 1
        ));
        s.push_str(&format!(
            "Method & {} & {} \\\\\n\\midrule\n",
            cols.join(" & "),
            cols.join(" & ")
        ));
        for r in rows {
            let mut c = cells(&r.groups[gis[0]].1, judged);
            c.extend(cells(&r.groups[gis[1]].1, judged));
            let c: Vec<String> = c
                .into_iter()
                .map(|x| if x == "–" { "--".into() } else { x })
                .collect();
            s.push_str(&format!(
                "{} & {} \\\\\n",
                tex_escape(&r.name),
                c.join(" & ")
            ));
        }
        s.push_str("\\bottomrule\n\\end{tabular}\n\n");
    }
    s
}

/// Cells of the ablation table: SIV, PD, SD, SR, Div over all splits, alignment over the
/// functional splits; with `time`, seconds per grasp (the pose-generation table).
fn summary_cells(r: &MethodRow, time: bool, judged: bool) -> Vec<String> {
    let f = |v: Option<f64>, d: usize| v.map_or("–".to_string(), |x| format!("{x:.d$}"));
    let a = r.all.as_ref();
    let mut c = vec![
        f(a.and_then(|m| m.siv_cm3), 2),
        f(a.and_then(|m| m.pd_cm), 2),
        f(a.and_then(|m| m.sd_cm), 2),
        f(a.and_then(|m| m.sr_percent), 1),
        f(a.and_then(|m| m.style_diversity), 3),
        f(r.functional.as_ref().and_then(|m| m.alignment_percent), 1),
    ];
    if judged {
        c.push(f(r.functional.as_ref().and_then(|m| m.judge_score), 2));
    }
    if time {
        c.push(f(a.and_then(|m| m.seconds_per_grasp), 3));
    }
    c
}

const SUMMARY_COLS: [&str; 6] = [
    "SIV cm³ ↓",
    "PD cm ↓",
    "SD cm ↓",
    "SR % ↑",
    "Div ↑",
    "Align % (func) ↑",
];

/// The ablation table (paper Table 3 layout: one row per folder, metrics pooled over the four
/// splits, alignment over the functional ones) and, with `time`, the pose-generation table
/// (paper Table 7: the same plus seconds per grasp), as markdown.
pub fn markdown_summary(rows: &[MethodRow], time: bool) -> String {
    let judged = judged(rows);
    let mut cols = SUMMARY_COLS.to_vec();
    if judged {
        cols.push("VLM 0–10 (func) ↑");
    }
    if time {
        cols.push("Time s ↓");
    }
    let mut s = format!(
        "| method | samples | {} |\n|---|---|{}\n",
        cols.join(" | "),
        "---|".repeat(cols.len())
    );
    for r in rows {
        let samples = r.all.as_ref().map_or(0, |m| m.samples);
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            r.name,
            samples,
            summary_cells(r, time, judged).join(" | ")
        ));
    }
    s
}

/// The ablation / pose-generation table as LaTeX (booktabs).
pub fn latex_summary(rows: &[MethodRow], time: bool) -> String {
    let mut cols = vec![
        "SIV$\\downarrow$",
        "PD$\\downarrow$",
        "SD$\\downarrow$",
        "SR(\\%)$\\uparrow$",
        "Style Div.$\\uparrow$",
        "Align(\\%)$\\uparrow$",
    ];
    let judged = judged(rows);
    if judged {
        cols.push("VLM$\\uparrow$");
    }
    if time {
        cols.push("Time (s)$\\downarrow$");
    }
    let mut s = format!(
        "\\begin{{tabular}}{{l{}}}\n\\toprule\nMethod & {} \\\\\n\\midrule\n",
        "c".repeat(cols.len()),
        cols.join(" & ")
    );
    for r in rows {
        let c: Vec<String> = summary_cells(r, time, judged)
            .into_iter()
            .map(|x| if x == "–" { "--".into() } else { x })
            .collect();
        s.push_str(&format!(
            "{} & {} \\\\\n",
            tex_escape(&r.name),
            c.join(" & ")
        ));
    }
    s.push_str("\\bottomrule\n\\end{tabular}\n");
    s
}

/// All three tables as one markdown document: main (per group), ablation, pose generation.
pub fn markdown_all(rows: &[MethodRow]) -> String {
    format!(
        "## Main results (per split)\n\n{}## Ablation (pooled over the four splits; alignment over the functional splits)\n\n{}\n## Pose generation vs. optimisation (with time per grasp)\n\n{}",
        markdown(rows),
        markdown_summary(rows, false),
        markdown_summary(rows, true)
    )
}

/// All three tables as LaTeX.
pub fn latex_all(rows: &[MethodRow]) -> String {
    format!(
        "% Main results\n{}% Ablation (pooled over the four splits)\n{}\n% Pose generation vs. optimisation\n{}",
        latex(rows),
        latex_summary(rows, false),
        latex_summary(rows, true)
    )
}

/// The kind of a grasp source string: `model` or `retrieval`, without the training object
/// (`retrieval:mug/001`) or the refinement mark (`+refine`).
pub fn source_kind(source: &str) -> &str {
    source.split(['+', ':']).next().unwrap_or(source)
}

/// One row of [`by_source`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SourceRow {
    /// [`source_kind`] of the grasps.
    pub source: String,
    pub grasps: usize,
    /// Paper-protocol success, %.
    pub sr_percent: f64,
    /// Six-direction success, %.
    pub sr_six_dir_percent: f64,
    /// Functional alignment, % of the grasps (as the table's: a grasp without metrics is not
    /// aligned).
    pub alignment_percent: f64,
}

/// Success and alignment by grasp source ([`source_kind`]) over a result folder's grasps that
/// record one (methods that mix sources: `eval --method ours --validate N --retrieval K`).
/// Empty when no grasp records a source.
pub fn by_source(dir: &Path) -> Result<Vec<SourceRow>> {
    let records = read_results(&dir.join("results.jsonl"))?;
    let mut counts: std::collections::BTreeMap<String, [usize; 4]> = Default::default();
    for g in records.iter().flat_map(|r| &r.grasps) {
        let Some(source) = &g.source else { continue };
        let c = counts.entry(source_kind(source).to_string()).or_default();
        c[0] += 1;
        c[1] += usize::from(g.paper_success);
        c[2] += usize::from(g.six_dir_success);
        c[3] += usize::from(g.geometry.as_ref().is_some_and(|m| m.aligned));
    }
    Ok(counts
        .into_iter()
        .map(|(source, [n, paper, six, aligned])| {
            let pct = |x: usize| 100.0 * x as f64 / n as f64;
            SourceRow {
                source,
                grasps: n,
                sr_percent: pct(paper),
                sr_six_dir_percent: pct(six),
                alignment_percent: pct(aligned),
            }
        })
        .collect())
}

/// [`by_source`] as a Markdown table (empty text when there is nothing to show).
pub fn markdown_by_source(rows: &[SourceRow]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut out = String::from(
        "## Grasps by source\n\n| source | grasps | SR % (paper) | SR6 % | alignment % |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        out.push_str(&format!(
            "| {} | {} | {:.1} | {:.1} | {:.1} |\n",
            r.source, r.grasps, r.sr_percent, r.sr_six_dir_percent, r.alignment_percent
        ));
    }
    out
}

/// Reads `dirs` and writes `out/results.md`, `out/results.tex`, `out/results.json`.
pub fn write_report(dirs: &[&Path], out: &Path) -> Result<Vec<MethodRow>> {
    let rows = dirs
        .iter()
        .map(|d| method_row(d))
        .collect::<Result<Vec<_>>>()?;
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| EvalError::Io { path: p, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
    for (name, text) in [
        ("results.md", markdown_all(&rows)),
        ("results.tex", latex_all(&rows)),
        (
            "results.json",
            serde_json::to_string_pretty(&rows).expect("rows serialise"),
        ),
    ] {
        let p = out.join(name);
        std::fs::write(&p, text).map_err(io(&p))?;
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::GeometryMetrics;
    use crate::run::GraspRecord;

    fn grasp(success: bool, disp: f64, six: bool, aligned: bool, siv: f64) -> GraspRecord {
        GraspRecord {
            action: vec![0.0; 31],
            geometry: Some(GeometryMetrics {
                penetration_depth_cm: 0.5,
                intersection_volume_cm3: siv,
                contacts_per_part: vec![],
                aligned,
            }),
            paper_success: success,
            paper_displacement_cm: Some(disp),
            six_dir_success: six,
            error: None,
            judge_score: None,
            judge_error: None,
            source: None,
        }
    }

    fn record(key: &str, grasps: Vec<GraspRecord>, error: Option<String>) -> SampleRecord {
        SampleRecord {
            key: key.into(),
            category: "knife".into(),
            object_id: "knife/000".into(),
            instruction: "cut".into(),
            group: Group {
                functional: true,
                seen: true,
            },
            seed: 0,
            trials: 2,
            grasps,
            style_diversity: Some(0.2),
            seconds_per_grasp: Some(0.1),
            error,
        }
    }

    #[test]
    fn grasps_are_counted_by_source_without_refine_or_object() {
        let with = |source: Option<&str>, success: bool, six: bool| GraspRecord {
            source: source.map(String::from),
            // Aligned exactly when it holds (paper protocol), to tell the columns apart.
            ..grasp(success, 1.0, six, success, 0.0)
        };
        let a = record(
            "a",
            vec![
                with(Some("model+refine"), true, false),
                with(Some("retrieval:mug/001+refine"), true, true),
                with(Some("retrieval:mug/004"), false, false),
                with(None, true, true),
            ],
            None,
        );
        let dir = tempfile::tempdir().expect("tempdir");
        let line = serde_json::to_string(&a).expect("serialises");
        std::fs::write(dir.path().join("results.jsonl"), format!("{line}\n")).expect("write");
        let rows = by_source(dir.path()).expect("reads");
        let row = |source: &str, grasps, sr, six, align| SourceRow {
            source: source.into(),
            grasps,
            sr_percent: sr,
            sr_six_dir_percent: six,
            alignment_percent: align,
        };
        assert_eq!(
            rows,
            vec![
                row("model", 1, 100.0, 0.0, 100.0),
                row("retrieval", 2, 50.0, 50.0, 50.0)
            ]
        );
        let md = markdown_by_source(&rows);
        assert!(
            md.contains("| retrieval | 2 | 50.0 | 50.0 | 50.0 |"),
            "{md}"
        );
        assert_eq!(source_kind("retrieval:mug/001+refine"), "retrieval");
        assert_eq!(source_kind("model"), "model");
        assert!(markdown_by_source(&[]).is_empty());
    }

    #[test]
    fn failed_samples_count_as_failed_grasps_and_sd_uses_successes_only() {
        let a = record(
            "a",
            vec![
                grasp(true, 1.0, true, true, 2.0),
                grasp(false, 30.0, false, false, 4.0),
            ],
            None,
        );
        let b = record("b", vec![], Some("simulator crashed".into()));
        let m = aggregate(&[&a, &b]);
        assert_eq!(m.grasps, 4);
        assert_eq!(m.failed_samples, 1);
        assert!((m.sr_percent.expect("sr") - 25.0).abs() < 1e-12);
        assert!((m.sr_six_dir_percent.expect("sr6") - 25.0).abs() < 1e-12);
        assert!(
            (m.sd_cm.expect("sd") - 1.0).abs() < 1e-12,
            "SD over successes only"
        );
        assert!((m.siv_cm3.expect("siv") - 3.0).abs() < 1e-12);
        assert!((m.alignment_percent.expect("align") - 25.0).abs() < 1e-12);
        let row = MethodRow {
            name: "odg_model".into(),
            groups: Group::ALL
                .iter()
                .enumerate()
                .map(|(i, g)| (g.name().into(), (i == 0).then(|| m.clone())))
                .collect(),
            all: Some(m.clone()),
            functional: Some(m.clone()),
        };
        let md = markdown(std::slice::from_ref(&row));
        assert!(
            md.contains("| odg_model | 2 (1 failed) | 3.00 | 0.50 | 25.0 | 1.00 | 25.0 |"),
            "{md}"
        );
        let summary = markdown_summary(std::slice::from_ref(&row), true);
        // SIV, PD, SD, SR, Div, Align (functional), time.
        assert!(
            summary
                .contains("| odg_model | 2 | 3.00 | 0.50 | 1.00 | 25.0 | 0.200 | 25.0 | 0.100 |"),
            "{summary}"
        );
        let ablation = markdown_summary(std::slice::from_ref(&row), false);
        assert!(!ablation.contains("Time"), "{ablation}");
        let all = latex_all(std::slice::from_ref(&row));
        assert!(
            all.contains("Time (s)") && all.contains("odg\\_model & 3.00 & 0.50 & 1.00 & 25.0"),
            "{all}"
        );
        let tex = latex(&[row]);
        assert!(tex.contains("odg\\_model & 3.00 & 0.50 & 25.0"), "{tex}");
        assert!(tex.contains("Functional seen") && tex.contains("Non-functional unseen"));
    }

    #[test]
    fn judge_scores_add_a_column_and_an_ablation_labels_its_row() {
        let dir = tempfile::tempdir().expect("tempdir");
        let run = dir.path().join("no-aff");
        std::fs::create_dir_all(&run).expect("mkdir");
        let settings = RunSettings {
            source: "ckpt".into(),
            trials: 2,
            seed: 0,
            squeeze: true,
            ablation: Some("w/o affordance grounding".into()),
            judge: Some("judge-model @ http://127.0.0.1:1/v1".into()),
            sim: None,
        };
        std::fs::write(
            run.join("run.json"),
            serde_json::to_string(&settings).expect("json"),
        )
        .expect("write");
        let mut scored = grasp(true, 1.0, true, true, 2.0);
        scored.judge_score = Some(8.0);
        let mut unscored = grasp(false, 30.0, false, false, 4.0);
        unscored.judge_error = Some("no valid score after 2 attempts".into());
        let rec = record("a", vec![scored, unscored], None);
        std::fs::write(
            run.join("results.jsonl"),
            format!("{}\n", serde_json::to_string(&rec).expect("json")),
        )
        .expect("write");
        let row = method_row(&run).expect("row");
        assert_eq!(row.name, "no-aff (w/o affordance grounding)");
        let all = row.all.as_ref().expect("pooled");
        assert_eq!(
            (all.judge_score, all.judged_grasps),
            (Some(8.0), 1),
            "the mean is over the scored grasps only"
        );
        let md = markdown_all(std::slice::from_ref(&row));
        assert!(
            md.contains("VLM 0–10 ↑") && md.contains("VLM 0–10 (func) ↑"),
            "{md}"
        );
        assert!(
            md.contains("| 50.0 | 0.100 | 8.00 |"),
            "main table: alignment, time, judge: {md}"
        );
        assert!(md.contains("| 50.0 | 8.00 | 0.100 |"), "pose table: {md}");
        let tex = latex_all(std::slice::from_ref(&row));
        assert!(
            tex.contains("\\multicolumn{9}{c}{Functional seen}") && tex.contains("VLM$\\uparrow$"),
            "{tex}"
        );
        // Without a judge the tables keep their columns.
        let mut plain = row.clone();
        for m in plain.all.iter_mut().chain(plain.functional.iter_mut()) {
            m.judge_score = None;
            m.judged_grasps = 0;
        }
        let md = markdown_all(&[plain]);
        assert!(!md.contains("VLM"), "{md}");
    }
}
