//! Per-grasp results and batch summaries.

use serde::{Deserialize, Serialize};

/// Which protocol(s) to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// The paper's: gravity on, 2 s, success when the object moves < 0.2 m.
    Paper,
    /// DexGraspBench-style: gravity off, ±x, ±y, ±z forces in turn, < 5 cm and < 15° each.
    SixDir,
    /// Both, reported side by side.
    Both,
}

impl Protocol {
    pub fn runs_paper(self) -> bool {
        matches!(self, Protocol::Paper | Protocol::Both)
    }
    pub fn runs_six_dir(self) -> bool {
        matches!(self, Protocol::SixDir | Protocol::Both)
    }
}

/// One of the six force directions, in the order they are applied (as DexGraspBench).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    #[serde(rename = "-x")]
    NegX,
    #[serde(rename = "+x")]
    PosX,
    #[serde(rename = "-y")]
    NegY,
    #[serde(rename = "+y")]
    PosY,
    #[serde(rename = "-z")]
    NegZ,
    #[serde(rename = "+z")]
    PosZ,
}

impl Direction {
    /// The six directions in application order.
    pub const ALL: [Direction; 6] = [
        Direction::NegX,
        Direction::PosX,
        Direction::NegY,
        Direction::PosY,
        Direction::NegZ,
        Direction::PosZ,
    ];

    /// Unit vector in the object (world) frame.
    pub fn unit(self) -> [f64; 3] {
        match self {
            Direction::NegX => [-1.0, 0.0, 0.0],
            Direction::PosX => [1.0, 0.0, 0.0],
            Direction::NegY => [0.0, -1.0, 0.0],
            Direction::PosY => [0.0, 1.0, 0.0],
            Direction::NegZ => [0.0, 0.0, -1.0],
            Direction::PosZ => [0.0, 0.0, 1.0],
        }
    }
}

/// The paper's protocol on one grasp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperOutcome {
    /// The object's centre of mass moved less than the threshold (0.2 m) in the rollout.
    pub success: bool,
    /// Centre-of-mass displacement at the end of the rollout, metres.
    pub displacement_m: f64,
    /// Rotation of the object at the end of the rollout, degrees.
    pub rotation_deg: f64,
    /// Hand–object contacts at the end of the rollout.
    pub final_contacts: usize,
}

/// One direction of the six-direction protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DirectionOutcome {
    pub direction: Direction,
    /// The object stayed within 5 cm and 15° of where it was when the force started.
    pub success: bool,
    /// Largest displacement seen at the checks, metres (at the failing check if it failed).
    pub displacement_m: f64,
    /// Largest rotation seen at the checks, degrees.
    pub rotation_deg: f64,
}

/// The six-direction protocol on one grasp.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SixDirOutcome {
    /// Every direction succeeded and the initial penetration was within the limit.
    pub success: bool,
    /// The grasp failed at once because its initial penetration exceeded the limit (1 cm);
    /// `directions` is then empty.
    pub rejected_for_penetration: bool,
    /// Largest displacement over the directions, metres.
    pub displacement_m: f64,
    /// Largest rotation over the directions, degrees.
    pub rotation_deg: f64,
    /// Per-direction results, in [`Direction::ALL`] order.
    pub directions: Vec<DirectionOutcome>,
}

/// Everything measured for one grasp. A grasp that could not be simulated has `error` set,
/// counts as a failure, and has no protocol outcomes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspEvaluation {
    /// Index of the grasp in the input.
    pub index: usize,
    /// Deepest hand–object penetration at the start (the pregrasp if given, else the grasp), metres.
    pub initial_penetration_m: Option<f64>,
    pub paper: Option<PaperOutcome>,
    pub six_dir: Option<SixDirOutcome>,
    /// Non-fatal notes (joints clamped into their limits).
    pub warnings: Vec<String>,
    /// Why the grasp could not be simulated (invalid numbers, MuJoCo divergence).
    pub error: Option<String>,
}

impl GraspEvaluation {
    /// A failed record carrying only an error.
    pub fn from_error(index: usize, error: String) -> Self {
        GraspEvaluation {
            index,
            initial_penetration_m: None,
            paper: None,
            six_dir: None,
            warnings: Vec::new(),
            error: Some(error),
        }
    }
    /// Success under the paper's protocol (false when it did not run or errored).
    pub fn paper_success(&self) -> bool {
        self.paper.as_ref().is_some_and(|p| p.success)
    }
    /// Success under the six-direction protocol (false when it did not run or errored).
    pub fn six_dir_success(&self) -> bool {
        self.six_dir.as_ref().is_some_and(|p| p.success)
    }
}

/// Rates over a batch. Grasps with an error count as failures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchSummary {
    pub grasps: usize,
    pub errors: usize,
    /// Paper protocol success rate in [0, 1], if it ran.
    pub paper_success_rate: Option<f64>,
    /// Mean centre-of-mass displacement over the paper-successful grasps, centimetres (the
    /// paper's "simulation displacement"); `None` when none succeeded.
    pub paper_mean_displacement_cm: Option<f64>,
    /// Six-direction success rate in [0, 1], if it ran.
    pub six_dir_success_rate: Option<f64>,
}

impl BatchSummary {
    /// Summarises results of `protocol`.
    pub fn from_results(results: &[GraspEvaluation], protocol: Protocol) -> Self {
        let n = results.len();
        let rate = |ok: usize| if n == 0 { 0.0 } else { ok as f64 / n as f64 };
        let paper_ok: Vec<f64> = results
            .iter()
            .filter_map(|r| {
                r.paper
                    .as_ref()
                    .filter(|p| p.success)
                    .map(|p| p.displacement_m)
            })
            .collect();
        BatchSummary {
            grasps: n,
            errors: results.iter().filter(|r| r.error.is_some()).count(),
            paper_success_rate: protocol.runs_paper().then(|| rate(paper_ok.len())),
            paper_mean_displacement_cm: (protocol.runs_paper() && !paper_ok.is_empty())
                .then(|| 100.0 * paper_ok.iter().sum::<f64>() / paper_ok.len() as f64),
            six_dir_success_rate: protocol
                .runs_six_dir()
                .then(|| rate(results.iter().filter(|r| r.six_dir_success()).count())),
        }
    }
}
