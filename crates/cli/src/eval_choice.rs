//! `regrasp eval choice`: an offline proxy of Table II, the tactile planner's choice replayed on
//! densely explored grasps (`regrasp collect --explore-every-motion`), whose every candidate was
//! executed and labelled in the simulator.
//!
//! The work and the option definitions live in the Python package (`python -m regrasp.choice`);
//! this subcommand forwards its arguments unchanged, so `regrasp eval choice --help` shows the
//! options.

/// Arguments of `regrasp eval choice`: forwarded to `python -m regrasp.choice`.
pub type Args = crate::python::PassThroughArgs;

/// Runs `python -m regrasp.choice` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.choice", &args.args)
}
