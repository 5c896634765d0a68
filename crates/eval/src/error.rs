//! The crate's one error type.

use std::path::Path;

/// Everything that can go wrong while evaluating regrasp policies, merging parts or resuming a
/// run. Messages name the file or the grasp they are about; `source()` carries the cause.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// The simulated cell failed.
    #[error(transparent)]
    Sim(#[from] regrasp_sim::SimError),
    /// The planner (or one of its kernels) refused its input.
    #[error(transparent)]
    Planner(#[from] regrasp_planner::PlannerError),
    /// An impossible parameter (unknown policy, ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// One grasp `object/index` failed: the cause is the source.
    #[error("{grasp}")]
    Grasp {
        /// `object/index`.
        grasp: String,
        /// What went wrong.
        #[source]
        source: Box<EvalError>,
    },
    /// A privileged policy needs the centre of mass of an object that has none.
    #[error("the object has no centre of mass")]
    NoCentreOfMass,
    /// A file or folder cannot be read or written (`what` names it and the action).
    #[error("{what}")]
    Io {
        /// E.g. `"results/table2.json: cannot read"`.
        what: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file or line is not what it should be, or a record cannot be written as JSON.
    #[error("{what}")]
    Json {
        /// E.g. `"results/trials.jsonl:3: not a grasp trial"`.
        what: String,
        /// The cause.
        #[source]
        source: serde_json::Error,
    },
    /// Output folders or files that do not fit together (parts of different runs, a grasp
    /// given twice, nothing to report, ...).
    #[error("{0}")]
    Mismatch(String),
}

impl EvalError {
    /// `"{path}: cannot read"` with its cause.
    pub(crate) fn read(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            what: format!("{}: cannot read", path.display()),
            source,
        }
    }

    /// Wraps `self` as the failure of grasp `grasp` (`object/index`).
    pub(crate) fn of_grasp(self, grasp: &str) -> Self {
        Self::Grasp {
            grasp: grasp.to_string(),
            source: Box::new(self),
        }
    }
}

impl From<serde_json::Error> for EvalError {
    /// A record that cannot be written as JSON (not expected: every record is plain data).
    fn from(source: serde_json::Error) -> Self {
        Self::Json {
            what: "cannot write a record as JSON".to_string(),
            source,
        }
    }
}
