//! The cell and the objects of a run: `--gripper-urdf` and `--objects` (with `collect`'s
//! `--procedural` and `--object-urdf`).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use regrasp_sim::cell::CellConfig;
use regrasp_sim::gripper::GripperSpec;
use regrasp_sim::objects::{ObjectLibrary, ObjectSpec};
use regrasp_sim::procedural::procedural_objects;
use regrasp_sim::record::ObjectSet;

/// The cell with the given gripper (or the built-in one).
pub fn cell_config(gripper_urdf: Option<&Path>) -> Result<CellConfig> {
    match gripper_urdf {
        None => CellConfig::builtin().context("built-in gripper"),
        Some(urdf) => {
            let sensor = regrasp_sim::gripper::sensor_config_for(urdf);
            let gripper = GripperSpec::from_files(urdf, &sensor)
                .with_context(|| format!("gripper {}", urdf.display()))?;
            Ok(CellConfig::with_gripper(gripper))
        }
    }
}

/// Resolves `--objects`, `--procedural` (`(seed, count)`) and `--object-urdf` into the objects
/// to collect, in that order.
pub fn resolve_objects(
    objects: Option<&str>,
    procedural: Option<(u64, u32)>,
    urdfs: &[PathBuf],
) -> Result<Vec<ObjectSpec>> {
    let library = ObjectLibrary::builtin().context("built-in object library")?;
    let mut out: Vec<ObjectSpec> = match objects {
        None if !urdfs.is_empty() || procedural.is_some() => Vec::new(),
        None => library.of_set(ObjectSet::Train).cloned().collect(),
        Some("train") => library.of_set(ObjectSet::Train).cloned().collect(),
        Some("test") => library.of_set(ObjectSet::Test).cloned().collect(),
        Some("all") => library.objects().to_vec(),
        Some(list) => {
            let mut v = Vec::new();
            for name in list.split(',').map(str::trim) {
                if name.is_empty() {
                    bail!("--objects {list:?}: empty object name");
                }
                v.push(library.get(name).context("--objects")?.clone());
            }
            v
        }
    };
    if let Some((seed, count)) = procedural {
        if count == 0 {
            bail!("--procedural must be at least 1, got 0");
        }
        out.extend(procedural_objects(seed, count).context("--procedural")?);
    }
    for path in urdfs {
        let spec = ObjectSpec::from_urdf_file(path)
            .with_context(|| format!("--object-urdf {}", path.display()))?;
        for warning in &spec.warnings {
            eprintln!("regrasp: warning: {warning}");
        }
        out.push(spec);
    }
    for (i, o) in out.iter().enumerate() {
        if out[..i].iter().any(|p| p.name == o.name) {
            bail!("object '{}' is given twice", o.name);
        }
    }
    Ok(out)
}
