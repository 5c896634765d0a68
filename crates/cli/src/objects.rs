//! `regrasp objects`: the object library as a table (name, set, mass, size, friction), with
//! generated objects on request (`--procedural N`, their URDFs written by `--write-urdf DIR`).

use std::path::PathBuf;

use anyhow::Context;
use regrasp_sim::objects::{ObjectLibrary, ObjectSpec};
use regrasp_sim::procedural::procedural_urdf;

/// Arguments.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Only this set: `train`, `test` or `all` (`--objects` as in `collect` and `eval regrasp`,
    /// which also take a list of names).
    #[arg(long, visible_alias = "objects", default_value = "all")]
    set: String,
    /// Also list a user's object URDF (primitives or OBJ/STL meshes).
    #[arg(long = "object-urdf", value_name = "PATH")]
    object_urdf: Vec<PathBuf>,
    /// Also list the first N generated objects of `--procedural-seed` (as `regrasp collect
    /// --procedural N` makes them).
    #[arg(long, value_name = "N")]
    procedural: Option<u32>,
    /// Seed of the generated objects.
    #[arg(
        long,
        value_name = "SEED",
        default_value_t = 1,
        requires = "procedural"
    )]
    procedural_seed: u64,
    /// Write the generated objects' URDFs into this folder (`<name>.urdf`).
    #[arg(long, value_name = "DIR", requires = "procedural")]
    write_urdf: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let library = ObjectLibrary::builtin().context("loading the built-in object library")?;
    let mut rows: Vec<ObjectSpec> = match args.set.as_str() {
        "all" => library.objects().to_vec(),
        "train" | "test" => library
            .objects()
            .iter()
            .filter(|o| o.set.as_str() == args.set)
            .cloned()
            .collect(),
        other => anyhow::bail!("--set must be train, test or all, got '{other}'"),
    };
    if let Some(count) = args.procedural {
        if let Some(dir) = &args.write_urdf {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("--write-urdf {}: cannot create it", dir.display()))?;
        }
        for index in 0..count {
            let generated = procedural_urdf(args.procedural_seed, index);
            rows.push(generated.object()?);
            if let Some(dir) = &args.write_urdf {
                let path = dir.join(format!("{}.urdf", generated.name));
                std::fs::write(&path, generated.urdf)
                    .with_context(|| format!("--write-urdf: cannot write {}", path.display()))?;
            }
        }
    }
    for path in &args.object_urdf {
        let spec = ObjectSpec::from_urdf_file(path)?;
        for warning in &spec.warnings {
            eprintln!("regrasp: warning: {warning}");
        }
        rows.push(spec);
    }
    println!(
        "{:<18} {:<10} {:>8} {:>18} {:>8} {:>6}",
        "name", "set", "mass_g", "size_mm (x*y*z)", "friction", "parts"
    );
    for o in &rows {
        let s = o.size_m();
        println!(
            "{:<18} {:<10} {:>8.0} {:>18} {:>8.2} {:>6}",
            o.name,
            o.set.as_str(),
            o.mass_kg * 1000.0,
            format!("{:.0}x{:.0}x{:.0}", s[0] * 1e3, s[1] * 1e3, s[2] * 1e3),
            o.friction,
            o.parts.len()
        );
    }
    Ok(())
}
