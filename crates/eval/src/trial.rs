//! What one grasp's evaluation measures: one line of `trials.jsonl`, the record that reports,
//! `--merge` and `--resume` are built from.

use regrasp_planner::HandMotion;

use crate::failures::ImprintContact;
use crate::EvalPolicy;

/// One policy's result on one grasp.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct PolicyTrial {
    /// The policy.
    pub policy: EvalPolicy,
    /// Its motion (zero: kept the grasp).
    pub motion: HandMotion,
    /// The Eq. 1 label of the shake after the motion.
    pub label: f64,
    /// The model's predicted quality of the chosen motion (tactile policy only).
    pub predicted_quality: Option<f32>,
}

/// The similarity samples of one executed regrasp (mean over the two pads).
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct SimilaritySample {
    /// The motion's length, mm.
    pub motion_mm: f64,
    /// NCC of the planner's simulated imprint (shift + mirror) with the recorded one.
    pub simulated: f64,
    /// NCC of the initial imprint itself with the recorded one (no simulation).
    pub unshifted: f64,
}

/// Everything measured on one grasp (one line of `trials.jsonl`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct GraspTrial {
    /// The object's name.
    pub object: String,
    /// The grasp's index within its object.
    pub index: u32,
    /// Every policy's result, in the run's policy order.
    pub trials: Vec<PolicyTrial>,
    /// One sample per executed regrasp.
    pub similarity: Vec<SimilaritySample>,
    /// Whether every twin episode reproduced the initial imprints.
    pub pairing_ok: bool,
    /// Time spent deciding (every policy), seconds.
    pub plan_s: f64,
    /// Whether an initial imprint shows a lateral end of the object (see `oracle_visible`).
    pub end_visible: bool,
    /// Ground truth: the hand's signed lateral offset from the centre of mass at the initial
    /// grasp, metres (the ideal motion is its negative).
    pub offset_from_com_m: Option<f64>,
    /// What the initial imprints show (absent in folders written before 2026-12-18).
    #[serde(default)]
    pub imprint_contact: Option<ImprintContact>,
}

impl GraspTrial {
    /// The result of `policy` on this grasp, if it ran.
    pub fn of(&self, policy: EvalPolicy) -> Option<&PolicyTrial> {
        self.trials.iter().find(|t| t.policy == policy)
    }
}
