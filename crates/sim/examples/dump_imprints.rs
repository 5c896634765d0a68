//! Writes the two imprints and the backgrounds of one grasp as binary PPM files.
//!
//! ```text
//! cargo run --release -p regrasp-sim --example dump_imprints -- OBJECT SEED INDEX OUT_DIR
//! ```

use std::io::Write;

use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::run_episode;
use regrasp_sim::objects::ObjectLibrary;
use regrasp_tactile::Image;

fn ppm(path: &std::path::Path, img: &Image) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    write!(f, "P6\n{} {}\n255\n", img.width_px(), img.height_px())?;
    f.write_all(img.as_bytes())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().collect();
    if a.len() != 5 {
        return Err("usage: dump_imprints OBJECT SEED INDEX OUT_DIR".into());
    }
    let cfg = CellConfig::builtin()?;
    let lib = ObjectLibrary::builtin()?;
    let r = run_episode(&cfg, lib.get(&a[1])?, a[2].parse()?, a[3].parse()?)?;
    let out = std::path::Path::new(&a[4]);
    std::fs::create_dir_all(out)?;
    ppm(&out.join("left.ppm"), &r.imprints.left)?;
    ppm(&out.join("right.ppm"), &r.imprints.right)?;
    ppm(&out.join("background_left.ppm"), &r.background.left)?;
    println!(
        "label {} noise {:.4} m, proposal {:?}",
        r.info.label, r.info.noise_offset_m, r.info.proposal
    );
    Ok(())
}
