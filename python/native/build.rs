//! Copies the shipped model (`assets/models/default.pt`, with its `README.md`) into
//! `$OUT_DIR/models/`, from where maturin puts it into the wheel as `regrasp/models/`
//! (`pyproject.toml`: `include = [{ path = "models/*", from = "out-dir", ... }]`), so that an
//! installed package finds its model without the repository.

use std::path::PathBuf;

fn main() {
    let manifest_dir =
        PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets it"));
    let from = manifest_dir.join("../../assets/models");
    let to = out_dir.join("models");
    std::fs::create_dir_all(&to).expect("create $OUT_DIR/models");
    for name in ["default.pt", "README.md"] {
        let src = from.join(name);
        println!("cargo:rerun-if-changed={}", src.display());
        if let Err(e) = std::fs::copy(&src, to.join(name)) {
            panic!("cannot copy the shipped model file {}: {e}", src.display());
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
