//! Tactile regrasp planning (Hogan, Bauza et al. 2018, "Grasp Adjustment Policy").
//!
//! Given the two imprints of an initial grasp, the planner proposes candidate hand motions in the
//! gripper's plane ([`CandidateLayout`]), simulates each candidate's imprints by shift + mirror
//! (the tactile crate's batch kernel, straight into one `N × 2 × C × H × W` float32 tensor),
//! scores them in one batch with a [`QualityModel`] and picks the best ([`Policy::Tactile`]).
//! Baselines: [`Policy::None`] (keep the grasp) and [`Policy::Centroid`] (centre the mean contact
//! centroid on the pads).
//!
//! The production model is a TorchScript file ([`TorchScriptModel`]) run through an embedded
//! Python interpreter (pyo3), found in the project's `.venv` ([`find_venv`]).
//!
//! ```no_run
//! use regrasp_planner::{CandidateLayout, GraspImprints, Planner, Policy, TorchScriptModel};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let model = TorchScriptModel::load("assets/models/default.pt")?;
//! let planner = Planner::new(&model, CandidateLayout::Lateral11.motions())?;
//! # let (left, right) = (regrasp_tactile::Image::zeros(96, 128, 3), regrasp_tactile::Image::zeros(96, 128, 3));
//! let plan = planner.plan(Policy::Tactile, &GraspImprints::new(&left, &right))?;
//! println!("move the hand by {:?}", plan.chosen);
//! # Ok(()) }
//! ```

mod candidates;
mod choice_rule;
mod error;
mod imprints;
mod kernel;
mod metadata;
mod model;
mod policy;
mod torch;
mod venv;

pub use candidates::{
    grid_candidates, lateral_candidates, retain_feasible, CandidateLayout, HandMotion,
    PAPER_HALF_RANGE_M, VERTICAL_HALF_RANGE_M,
};
pub use choice_rule::{smooth_over_motions, ChoiceRule};
pub use error::PlannerError;
pub use imprints::GraspImprints;
pub use kernel::imprint_similarity;
pub use metadata::{MAX_INPUT_CHANNELS, MAX_INPUT_SIDE_PX};
pub use model::{CandidateTensor, FnModel, ModelSpec, QualityModel, Scores};
pub use policy::{
    centroid_motion, lateral_end_visible, Plan, PlanTiming, Planner, Policy, RankedCandidate,
};
pub use torch::{torch_version, TorchScriptModel};
pub use venv::{default_model_candidates, default_model_path, find_venv};
