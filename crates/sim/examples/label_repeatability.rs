//! How repeatable a grasp's label is: each grasp of a border-noise run is executed again with its
//! lateral offset moved by a fraction of a millimetre (the object's drop, rest pose and proposal
//! unchanged: the noise draw is replaced by a fixed offset), and the label compared with the
//! grasp's own. A cell whose labels flip under 0.25 mm caps any predictor of the label, Table I
//! included; the figure is the share of grasps whose success flips.
//!
//! ```text
//! cargo run --release -p regrasp-sim --example label_repeatability -- \
//!     [--per-object N] [--seed S] [--border-mm W] [--set train|test] [--threads T] [--shake-scale F]
//! ```

use rayon::prelude::*;
use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::{run_episode_with_outcome, Episode};
use regrasp_sim::objects::ObjectLibrary;
use regrasp_sim::record::ObjectSet;

/// Offsets added to each grasp's own, metres.
const DELTAS_M: [f64; 4] = [-0.0005, -0.00025, 0.00025, 0.0005];

fn flag<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let per_object: u32 = flag(&args, "--per-object", 10);
    let seed: u64 = flag(&args, "--seed", 21);
    let border_mm: f64 = flag(&args, "--border-mm", 20.0);
    let set: String = flag(&args, "--set", "train".to_string());
    let threads: usize = flag(&args, "--threads", 2);
    let shake_scale: f64 = flag(&args, "--shake-scale", 1.0);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global()?;
    let library = ObjectLibrary::builtin()?;
    let wanted = if set == "test" {
        ObjectSet::Test
    } else {
        ObjectSet::Train
    };
    let mut cfg = CellConfig::builtin()?;
    cfg.noise.border_spread_m = Some(border_mm * 1e-3);
    cfg.shake.amplitude_m *= shake_scale;
    println!(
        "object grasps success flips(±0.25mm) flips(±0.5mm) label_spread(mean |Δlabel|, ±0.5mm)"
    );
    let (mut all, mut flips_q, mut flips_h) = (0usize, 0usize, 0usize);
    for object in library.objects().iter().filter(|o| o.set == wanted) {
        let rows: Vec<(bool, [bool; 4], f64)> = (0..per_object)
            .into_par_iter()
            .map(|index| -> Result<_, String> {
                let base = Episode::new(&cfg, object, seed, index).map_err(|e| e.to_string())?;
                let offset_m = base.noise_offset_m();
                let (_, own, _) = run_episode_with_outcome(&cfg, object, seed, index)
                    .map_err(|e| e.to_string())?;
                let mut flipped = [false; 4];
                let mut spread = 0.0;
                for (k, d) in DELTAS_M.iter().enumerate() {
                    let mut moved = cfg.clone();
                    moved.noise.fixed_offset_m = Some(offset_m + d);
                    let (_, o, _) = run_episode_with_outcome(&moved, object, seed, index)
                        .map_err(|e| e.to_string())?;
                    flipped[k] = (o.label > 0.5) != (own.label > 0.5);
                    if d.abs() > 0.0003 {
                        spread += (o.label - own.label).abs() / 2.0;
                    }
                }
                Ok((own.label > 0.5, flipped, spread))
            })
            .filter_map(Result::ok)
            .collect();
        let n = rows.len();
        let held = rows.iter().filter(|r| r.0).count();
        let fq = rows.iter().filter(|r| r.1[1] || r.1[2]).count();
        let fh = rows.iter().filter(|r| r.1[0] || r.1[3]).count();
        let spread = rows.iter().map(|r| r.2).sum::<f64>() / n.max(1) as f64;
        println!(
            "{} {n} {:.2} {fq} {fh} {spread:.3}",
            object.name,
            held as f64 / n.max(1) as f64
        );
        all += n;
        flips_q += fq;
        flips_h += fh;
    }
    println!(
        "all {all} grasps: success flips under ±0.25 mm in {:.1} %, under ±0.5 mm in {:.1} %",
        100.0 * flips_q as f64 / all.max(1) as f64,
        100.0 * flips_h as f64 / all.max(1) as f64
    );
    Ok(())
}
