//! The policies an evaluation runs: the planner's (what a robot can run) and the privileged
//! references that only the simulator can run, because they read its ground truth.

use regrasp_planner::Policy;

use crate::EvalError;

/// One policy of an evaluation.
///
/// Written in files by its name alone (`"none"`, `"oracle"`, ...), as [`Policy`] is, so that
/// `trials.jsonl` and `table2.json` read the same whether a policy is the planner's or not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EvalPolicy {
    /// A policy of the planner ([`regrasp_planner::Planner::plan`]).
    Planner(Policy),
    /// A privileged reference: the candidate nearest to the object's true centre of mass
    /// (ground truth at the initial grasp, [`crate::oracle_motion`]): what a policy that knew
    /// the centre of mass could gain with this candidate set and these initial grasps.
    Oracle,
    /// The oracle's motion, but only when an imprint shows where the object ends laterally (a
    /// pad's contact stops short of a lateral image border,
    /// [`regrasp_planner::lateral_end_visible`]); otherwise keep the grasp: what a policy could
    /// gain from the lateral-position information the imprints carry.
    OracleVisible,
    /// A privileged bound: every candidate motion is executed (each in its own twin episode)
    /// and the one whose shake ended best is kept (highest label; ties → keep the grasp, then
    /// the smallest motion). No policy that picks one of these candidates can do better on the
    /// same initial grasps.
    Hindsight,
}

impl EvalPolicy {
    /// Keep the initial grasp.
    pub const NONE: Self = Self::Planner(Policy::None);
    /// The paper's centroid-centring baseline.
    pub const CENTROID: Self = Self::Planner(Policy::Centroid);
    /// The paper's tactile policy.
    pub const TACTILE: Self = Self::Planner(Policy::Tactile);

    /// Every policy, in the order of the paper's table.
    pub const ALL: [Self; 6] = [
        Self::NONE,
        Self::CENTROID,
        Self::TACTILE,
        Self::Oracle,
        Self::OracleVisible,
        Self::Hindsight,
    ];

    /// Whether the policy needs the simulator's ground truth.
    pub fn is_privileged(&self) -> bool {
        !matches!(self, Self::Planner(_))
    }

    /// The command-line name.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Planner(p) => p.name(),
            Self::Oracle => "oracle",
            Self::OracleVisible => "oracle_visible",
            Self::Hindsight => "hindsight",
        }
    }
}

impl From<Policy> for EvalPolicy {
    fn from(p: Policy) -> Self {
        Self::Planner(p)
    }
}

impl std::fmt::Display for EvalPolicy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for EvalPolicy {
    type Err = EvalError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| EvalError::InvalidParameter {
                name: "policy",
                reason: format!(
                    "unknown policy {s:?} (expected none, centroid, tactile, oracle, oracle_visible or hindsight)"
                ),
            })
    }
}

impl serde::Serialize for EvalPolicy {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for EvalPolicy {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}
