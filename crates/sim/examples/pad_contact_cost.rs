//! Wall time of one grasp episode with the soft and the rigid pad contact, and the simulated
//! time it covers (the per-step cost of the contact model).
//!
//! ```text
//! cargo run --release -p regrasp-sim --example pad_contact_cost [object] [grasps]
//! ```

use std::time::Instant;

use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::Episode;
use regrasp_sim::objects::ObjectLibrary;
use regrasp_sim::pad_contact::PadContactModel;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "metal_bar".into());
    let grasps: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(4);
    let library = ObjectLibrary::builtin()?;
    let object = library.get(&name)?;
    for model in [PadContactModel::Rigid, PadContactModel::Soft] {
        let mut cfg = CellConfig::builtin()?;
        cfg.pad_contact = model;
        let (mut wall_s, mut sim_s, mut held) = (0.0, 0.0, 0);
        for index in 0..grasps {
            let start = Instant::now();
            let mut episode = Episode::new(&cfg, object, 1, index)?;
            let t0 = episode.cell().time_s();
            episode.grasp_initial()?;
            let outcome = episode.lift_and_shake()?;
            wall_s += start.elapsed().as_secs_f64();
            sim_s += episode.cell().time_s() - t0;
            held += usize::from(outcome.label > 0.99);
        }
        let steps = sim_s / cfg.dt_s;
        println!(
            "{name} {}: {:.3} s per grasp, {:.1} us per step over {:.0} steps per grasp, {held}/{grasps} held",
            model.name(),
            wall_s / grasps as f64,
            wall_s / steps * 1e6,
            steps / grasps as f64
        );
    }
    Ok(())
}
