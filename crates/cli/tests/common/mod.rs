//! What the CLI's integration tests share: running the built `regrasp` binary.

use std::path::Path;
use std::process::{Command, Output};

/// Runs the built `regrasp` with `args` in folder `cwd` (without a package search path from the
/// environment, so that tests see only the folders they give) and returns its output.
pub fn regrasp(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_regrasp"))
        .args(args)
        .current_dir(cwd)
        .env_remove("ROS_PACKAGE_PATH")
        .output()
        .expect("run regrasp")
}
