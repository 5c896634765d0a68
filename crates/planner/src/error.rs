//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong while planning a regrasp.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// The embedded Python cannot import torch (no venv found, or torch not installed in it).
    #[error("cannot import torch in the embedded Python ({searched}): {reason}")]
    TorchMissing {
        /// Which site-packages folder was added, or that none was found.
        searched: String,
        /// Python's message.
        reason: String,
    },
    /// The model file cannot be read or is not a TorchScript archive.
    #[error("{}: not a loadable TorchScript model: {reason}", path.display())]
    ModelLoad {
        /// The model file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The model loads, but its `metadata.json` extra file is missing or malformed.
    #[error("{}: bad metadata.json: {reason}", path.display())]
    ModelMetadata {
        /// The model file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The model does not accept `N×C×H×W` pairs or does not return `N` qualities in [0, 1].
    #[error("{}: model does not fit the planner's interface: {reason}", path.display())]
    ModelShape {
        /// The model file.
        path: PathBuf,
        /// What the probe saw.
        reason: String,
    },
    /// A forward pass failed or returned a value outside [0, 1] (or NaN).
    #[error("model forward pass failed: {0}")]
    Forward(String),
    /// No model was given and the default one cannot be found.
    #[error("no default model found (looked for {0}); pass --model or set REGRASP_MODEL")]
    NoDefaultModel(String),
    /// An impossible parameter (empty candidate set, non-finite motion, zero steps, ...).
    #[error("invalid parameter {name}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A tactile kernel rejected its input.
    #[error(transparent)]
    Tactile(#[from] regrasp_tactile::TactileError),
}
