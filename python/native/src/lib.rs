//! `regrasp._native`: the Rust side of the `regrasp` Python package.
//!
//! - [`kernels`]: the tactile kernels (`shift_mirror`, `preprocess`, `candidate_batch`,
//!   `contact_centroid`, ...), numpy in, numpy out, the GIL released while they run;
//! - [`dataset`]: the MCAP dataset reader (`read_grasps`).

mod dataset;
mod kernels;

use pyo3::prelude::*;

/// The extension module's init: registers every function.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    kernels::register(m)?;
    dataset::register(m)?;
    Ok(())
}
