//! `regrasp eval quality`: the paper's Table I, grasp-quality accuracy on known objects (held-out split) and unknown objects (leave-one-object-out).
//!
//! The work and the option definitions live in the Python package (`python -m regrasp.quality`); this
//! subcommand forwards its arguments unchanged, so `regrasp eval quality --help` shows the options.

/// Arguments of `regrasp eval quality`: forwarded to `python -m regrasp.quality`.
pub type Args = crate::python::PassThroughArgs;

/// Runs `python -m regrasp.quality` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.quality", &args.args)
}
