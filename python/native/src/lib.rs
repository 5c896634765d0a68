//! `regrasp._native`: the Rust side of the `regrasp` Python package.
//!
//! - `kernels`: the tactile kernels (`shift_mirror`, `preprocess`, `candidate_batch`,
//!   `contact_centroid`, ...), numpy in, numpy out, the GIL released while they run;
//! - `choice`: the planner's choice rule (`choose_candidate`, `smooth_over_motions`);
//! - `dataset`: the MCAP dataset reader (`read_grasps`);
//! - `sim`: the simulated cell step by step (`Cell`, `Episode`, `candidate_motions`), its
//!   configuration in `sim_config`.

mod choice;
mod cli;
mod dataset;
mod kernels;
mod sim;
mod sim_config;

use pyo3::prelude::*;

/// The extension module's init: registers every function.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    kernels::register(m)?;
    choice::register(m)?;
    dataset::register(m)?;
    cli::register(m)?;
    sim::register(m)?;
    Ok(())
}
