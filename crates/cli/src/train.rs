//! `regrasp train`: trains the grasp-quality network (Adam, binary cross-entropy on the Eq. 1 labels, TorchScript export).
//!
//! The work and the option definitions live in the Python package (`python -m regrasp.train`); this
//! subcommand forwards its arguments unchanged, so `regrasp train --help` shows the options.

/// Arguments of `regrasp train`: forwarded to `python -m regrasp.train`.
pub type Args = crate::python::PassThroughArgs;

/// Runs `python -m regrasp.train` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.train", &args.args)
}
