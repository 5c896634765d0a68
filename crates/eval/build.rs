//! Gives this crate's test binaries an rpath to the libpython that pyo3 links (through the
//! planner's embedded interpreter), so that they run without `LD_LIBRARY_PATH`. The folder comes
//! from `crates/planner/build.rs` (its `links = "regrasp_python"` metadata).

fn main() {
    if let Ok(lib_dir) = std::env::var("DEP_REGRASP_PYTHON_LIB_DIR") {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib_dir}");
    }
    println!("cargo:rerun-if-env-changed=DEP_REGRASP_PYTHON_LIB_DIR");
    println!("cargo:rerun-if-changed=build.rs");
}
