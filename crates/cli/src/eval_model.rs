//! `regrasp eval model`: scores trained grasp-quality models on the initial grasps of collect
//! files (accuracy per object with Wilson intervals, the majority baseline, a split by whether
//! the imprints show an end of the object, McNemar tests between models). Table I trains its own
//! models; this scores existing ones, on new grasps of known objects or on objects no model saw.
//!
//! The work and the option definitions live in the Python package (`python -m regrasp.score`);
//! this subcommand forwards its arguments unchanged, so `regrasp eval model --help` shows the
//! options.

/// Arguments of `regrasp eval model`: forwarded to `python -m regrasp.score`.
pub type Args = crate::python::PassThroughArgs;

/// Runs `python -m regrasp.score` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.score", &args.args)
}
