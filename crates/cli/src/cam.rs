//! `regrasp cam`: class-activation maps of the grasp-quality model over one grasp's two imprints (the paper's "what is the network looking at?").
//!
//! The work and the option definitions live in the Python package (`python -m regrasp.cam`); this
//! subcommand forwards its arguments unchanged, so `regrasp cam --help` shows the options.

/// Arguments of `regrasp cam`: forwarded to `python -m regrasp.cam`.
pub type Args = crate::python::PassThroughArgs;

/// Runs `python -m regrasp.cam` with the arguments.
pub fn run(args: Args) -> anyhow::Result<()> {
    crate::python::run_module("regrasp.cam", &args.args)
}
