//! The object URDF parser on arbitrary text: an object or an error, never a panic. Meshes
//! resolve under a folder that does not exist (the mesh reader has its own suite,
//! `crates/sim/tests/urdf_mutations.rs`).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use regrasp_sim::objects::ObjectSpec;
use regrasp_sim::record::ObjectSet;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let label = Path::new("fuzz.urdf");
    if let Ok(spec) =
        ObjectSpec::from_urdf_str(text, label, Path::new("/nonexistent"), ObjectSet::User, 0.5)
    {
        assert!(spec.mass_kg.is_finite() && spec.mass_kg > 0.0);
        assert!(spec.size_m().iter().all(|s| s.is_finite()));
    }
});
