//! Contact detection on real-sensor effects: the old global threshold against the detector, per
//! effect, over the test set of `regrasp_tactile::contact::cases` (BENCHMARKS.md).
//!
//! ```text
//! cargo run --release -p regrasp-tactile --example contact_effects [-- --verbose] [-- --bare]
//! ```

use regrasp_tactile::contact::cases;
use regrasp_tactile::render::{GelModel, SensorEffects};
use regrasp_tactile::{ContactMask, TactileError};

fn main() -> Result<(), TactileError> {
    let start = std::time::Instant::now();
    // `--bare`: the same presses on a gel without its fabric skin.
    let scenes = if std::env::args().any(|a| a == "--bare") {
        let mut gel = GelModel::default();
        gel.set_skin(false);
        cases::scenes_with(&gel, &cases::RESOLUTIONS_PX)?
    } else {
        cases::scenes()?
    };
    let detectors = [
        ("old", ContactMask::global_threshold()),
        ("new", ContactMask::default()),
    ];
    println!(
        "{} scenes ({} presses x {} resolutions)\n",
        scenes.len(),
        cases::presses().len(),
        cases::RESOLUTIONS_PX.len()
    );
    println!("| effect | detector | centroid err / radius (median, max) | area ratio (min, median, max) | meet targets |");
    println!("|---|---|---|---|---|");
    let verbose = std::env::args().any(|a| a == "--verbose");
    let mut detect_s = 0.0;
    for (effect, effects) in SensorEffects::catalogue(5) {
        let frames: Vec<_> = scenes
            .iter()
            .map(|s| effects.apply(s.frame.view()))
            .collect::<Result<_, _>>()?;
        for (name, mask) in &detectors {
            let t = std::time::Instant::now();
            let scores: Vec<_> = scenes
                .iter()
                .zip(&frames)
                .map(|(s, f)| cases::score(s, f, mask))
                .collect::<Result<_, _>>()?;
            detect_s += t.elapsed().as_secs_f64();
            if verbose {
                for (s, sc) in scenes.iter().zip(&scores) {
                    if !sc.meets_targets() {
                        println!("    {effect} {name} {}: {sc:?}", s.label);
                    }
                }
            }
            let mut err: Vec<f64> = scores
                .iter()
                .map(|s| s.centroid_error_over_radius)
                .collect();
            let mut area: Vec<f64> = scores.iter().map(|s| s.area_ratio).collect();
            err.sort_by(f64::total_cmp);
            area.sort_by(f64::total_cmp);
            let ok = scores.iter().filter(|s| s.meets_targets()).count();
            println!(
                "| {effect} | {name} | {:.3}, {:.3} | {:.2}, {:.2}, {:.2} | {ok}/{} |",
                err[err.len() / 2],
                err[err.len() - 1],
                area[0],
                area[area.len() / 2],
                area[area.len() - 1],
                scores.len()
            );
        }
    }
    println!(
        "\n{:.1} s in all, {:.1} s detecting",
        start.elapsed().as_secs_f64(),
        detect_s
    );
    Ok(())
}
