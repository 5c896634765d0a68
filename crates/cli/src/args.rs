//! Option groups and option parsing shared by several subcommands, so that no subcommand
//! imports another: the lateral noise and the contact physics (`collect`, `eval regrasp`), the
//! cell and its objects (`collect`, `eval regrasp`), the model and the tactile policy's
//! smoothing (`plan`, `eval regrasp`).

mod cell;
mod model;
mod noise;
mod physics;

pub use cell::{cell_config, resolve_objects};
pub use model::{choice_rule, load_model, rule_options, RuleSource};
pub use noise::NoiseArgs;
pub use physics::{describe_calibration, PhysicsArgs};
