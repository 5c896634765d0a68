//! The closed-loop evaluation of regrasp policies in the simulated cell (the paper's Table II).
//!
//! For every grasp `(seed, object, index)` the trial engine ([`run_grasp`], [`evaluate`], one
//! [`TrialConfig`]) simulates a noisy initial grasp, lets every policy choose a motion from its
//! imprints, executes each distinct motion in a twin episode of the same triple, and labels
//! each shake by Eq. 1; success is label > 0.5 ([`is_success`]). Besides the planner's
//! policies ([`EvalPolicy::Planner`]) it runs the privileged references that only the
//! simulator can: [`EvalPolicy::Oracle`] and [`EvalPolicy::OracleVisible`] read the object's
//! true centre of mass, [`EvalPolicy::Hindsight`] executes every candidate and keeps the best.
//!
//! A run's grasps ([`GraspTrial`], one line of `trials.jsonl` each) aggregate into a
//! [`Report`] (pure data), rendered by [`markdown`], [`csv`] and [`json`] and written by
//! [`write_report`]. Parts of a run (`--shard`) join with [`merge`]; a stopped run continues
//! from its [`Journal`] and report ([`earlier_trials`]).
//!
//! ```no_run
//! use regrasp_eval::{evaluate, RunConfig, TrialConfig};
//! use regrasp_planner::TorchScriptModel;
//!
//! /// Grasps 0 and 1 of metal_bar under the options of `run`, scored with `model`.
//! fn two_grasps(run: &RunConfig, model: &TorchScriptModel) -> Result<(), Box<dyn std::error::Error>> {
//!     let config = TrialConfig::new(regrasp_sim::cell::CellConfig::builtin()?, run);
//!     let library = regrasp_sim::objects::ObjectLibrary::builtin()?;
//!     let bar = library.get("metal_bar")?;
//!     let tasks = [(bar, 0), (bar, 1)];
//!     let stop = std::sync::atomic::AtomicBool::new(false);
//!     let results = evaluate(&config, model, &tasks, None, &stop, &|_| {})?;
//!     assert_eq!(results.len(), 2);
//!     Ok(())
//! }
//! ```

mod atomic;
mod config;
pub mod csv;
mod engine;
mod error;
mod failures;
mod journal;
pub mod json;
pub mod markdown;
mod merge;
mod oracle;
mod output;
mod part;
mod policy;
mod report;
mod run;
mod stats;
mod trial;

pub use atomic::write_atomically;
pub use config::TrialConfig;
pub use engine::{evaluate, run_grasp};
pub use error::EvalError;
pub use failures::{FailureDiagnostics, FailureRow, FailureSample, ImprintContact};
pub use journal::{earlier_trials, journal_path, Earlier, Journal};
pub use merge::{merge, Merged};
pub use oracle::{oracle_motion, END_MARGIN_PX};
pub use output::write_report;
pub use part::{read_part, read_trials, PartFile};
pub use policy::EvalPolicy;
pub use regrasp_sim::calibration::{CellPhysics, FrictionModel};
pub use report::{paper_success_percent, relative, Cell, DirectionRow, Report, SimilarityBin};
pub use run::{model_sha256, RunConfig};
pub use stats::{is_success, wilson_95};
pub use trial::{GraspTrial, PolicyTrial, SimilaritySample};
