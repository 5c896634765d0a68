//! Gives this crate's test, example and bench binaries an rpath to the libpython that pyo3 links,
//! so that they run without `LD_LIBRARY_PATH`. (The `regrasp` binary gets the same from
//! `crates/cli/build.rs`, through the `links` metadata: a link argument only reaches the package
//! that emits it.)

fn main() {
    let config = pyo3_build_config::get();
    if let Some(lib_dir) = config.lib_dir() {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{lib_dir}");
        // For dependents' build scripts (`links = "regrasp_python"`): DEP_REGRASP_PYTHON_LIB_DIR.
        println!("cargo:lib_dir={lib_dir}");
    }
    println!("cargo:rerun-if-env-changed=PYO3_PYTHON");
    println!("cargo:rerun-if-changed=build.rs");
}
