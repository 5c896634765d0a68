//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong in the simulated cell, the episodes and the logs.
///
/// Each variant names the file or parameter at fault, so that the CLI can print it as one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A file could not be read or written.
    ///
    /// The message names the file only; the operating-system error is the `source` (anyhow's
    /// `{:#}` in the CLI prints the chain, `regrasp._native` appends it).
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A URDF (gripper or object) is malformed or breaks the documented conventions.
    #[error("{}: {reason}", path.display())]
    Urdf {
        /// The URDF file (or the file it references).
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A data file (sensor config, object library, log) is malformed.
    #[error("{}: {reason}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A parameter is outside its valid range (NaN, non-positive size, unknown name, ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An episode method was called in the wrong state (e.g. `lift_and_shake` before closing).
    #[error("episode state: {0}")]
    EpisodeState(String),
    /// No grasp could be proposed from the point cloud.
    #[error("no grasp proposal for object {object}: {reason}")]
    NoGrasp {
        /// Object name.
        object: String,
        /// Why not.
        reason: String,
    },
    /// An error from the tactile crate (rendering, image shapes).
    #[error(transparent)]
    Tactile(#[from] regrasp_tactile::TactileError),
}

/// `text` on one line: each run of whitespace (newlines included) becomes one space. For the
/// messages of dependencies that span lines (urdf-rs's XML errors), which the CLI prints as one.
pub(crate) fn one_line(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}
