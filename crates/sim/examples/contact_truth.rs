//! The contact detector against the simulator's own truth: per imprint of a grasp, the pixels
//! the object indents (the renderer's solve: `offset − gap > 0`) against the detector's mask, with
//! and without the halo peel (BENCHMARKS.md, "Contact detection on real-sensor effects").
//!
//! ```text
//! cargo run --release -p regrasp-sim --example contact_truth -- [SEED] [GRASPS_PER_OBJECT]
//! ```
//!
//! Training objects only. Per mask: the area ratio (detected / true) and the error of the
//! contact's lateral ends (its first and last columns) where the true contact ends inside the
//! image, pixels.

use regrasp_sim::cell::CellConfig;
use regrasp_sim::episode::Episode;
use regrasp_sim::objects::ObjectLibrary;
use regrasp_sim::record::ObjectSet;
use regrasp_tactile::render::ImprintRenderer;
use regrasp_tactile::{contact_map, ContactMask};

/// The weighted mean `(u, v)` of row-major `weights`, `None` when they sum to 0.
fn centroid(weights: impl Iterator<Item = f64>, width: usize) -> Option<[f64; 2]> {
    let (mut sw, mut su, mut sv) = (0.0, 0.0, 0.0);
    for (i, w) in weights.enumerate() {
        sw += w;
        su += w * (i % width) as f64;
        sv += w * (i / width) as f64;
    }
    (sw > 0.0).then(|| [su / sw, sv / sw])
}

/// First and last column of a row-major mask, `None` when empty.
fn span(mask: &[bool], width: usize) -> Option<(usize, usize)> {
    let cols = |i: usize| i % width;
    let mut it = mask
        .iter()
        .enumerate()
        .filter(|(_, &m)| m)
        .map(|(i, _)| cols(i));
    let first = it.next()?;
    Some(it.fold((first, first), |(a, b), c| (a.min(c), b.max(c))))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let seed: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(3);
    let per_object: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(5);
    let cfg = CellConfig::builtin()?;
    let library = ObjectLibrary::builtin()?;
    let masks = [
        ("global threshold", ContactMask::global_threshold()),
        (
            "detector, halo kept",
            ContactMask {
                peel_halo: false,
                ..ContactMask::default()
            },
        ),
        ("detector (halo peeled)", ContactMask::default()),
    ];
    let mut ratios: Vec<Vec<f64>> = vec![Vec::new(); masks.len()];
    let mut end_errors: Vec<Vec<f64>> = vec![Vec::new(); masks.len()];
    // Centroid error over the true contact radius: weighted by `m − T`, and of the mask's area.
    let mut weighted_errors: Vec<Vec<f64>> = vec![Vec::new(); masks.len()];
    let mut area_errors: Vec<Vec<f64>> = vec![Vec::new(); masks.len()];
    let geometry = cfg.gripper.sensor.geometry;
    let renderers = [
        ImprintRenderer::new(cfg.gel.clone(), geometry, cfg.pad_seeds[0])?,
        ImprintRenderer::new(cfg.gel.clone(), geometry, cfg.pad_seeds[1])?,
    ];
    let width = geometry.resolution_px[1];
    for object in library.of_set(ObjectSet::Train) {
        for index in 0..per_object {
            let mut episode = Episode::new(&cfg, object, seed, index)?;
            episode.grasp_initial()?;
            let forces = episode.pad_forces_n();
            let imprints = episode.imprints()?.clone();
            let background = episode.background().clone();
            for k in 0..2 {
                let gap = episode.gap_field(k)?;
                let offset_m = renderers[k].indentation(&gap, forces[k])?.offset_m() as f32;
                let truth: Vec<bool> = gap.as_slice().iter().map(|&g| offset_m - g > 0.0).collect();
                let true_area = truth.iter().filter(|&&t| t).count();
                if true_area < 8 {
                    continue;
                }
                let (image, bg) = if k == 0 {
                    (&imprints.left, &background.left)
                } else {
                    (&imprints.right, &background.right)
                };
                let true_span = span(&truth, width);
                let radius_px = (true_area as f64 / std::f64::consts::PI).sqrt();
                let Some(true_c) = centroid(truth.iter().map(|&t| f64::from(u8::from(t))), width)
                else {
                    continue;
                };
                let error = |c: Option<[f64; 2]>| {
                    c.map_or(f64::INFINITY, |c| {
                        (c[0] - true_c[0]).hypot(c[1] - true_c[1]) / radius_px
                    })
                };
                for (m, (_, mask)) in masks.iter().enumerate() {
                    let map = contact_map(image.view(), bg.view(), mask)?;
                    ratios[m].push(map.area_px() as f64 / true_area as f64);
                    weighted_errors[m].push(error(centroid(
                        map.weights().iter().map(|&w| f64::from(w)),
                        width,
                    )));
                    area_errors[m].push(error(centroid(
                        map.mask().iter().map(|&c| f64::from(u8::from(c))),
                        width,
                    )));
                    if let (Some(t), Some(d)) = (true_span, span(map.mask(), width)) {
                        if t.0 > 0 {
                            end_errors[m].push(d.0 as f64 - t.0 as f64);
                        }
                        if t.1 + 1 < width {
                            end_errors[m].push(t.1 as f64 - d.1 as f64);
                        }
                    }
                }
            }
        }
    }
    println!("| mask | imprints | area ratio, median (10-90 %) | within +-30 % | ends in view | end error, px (outward +), median (10-90 %) | centroid error / radius, weighted m - T: median (90 %) | the same, the mask's area |");
    println!("|---|---|---|---|---|---|---|---|");
    for (m, (name, _)) in masks.iter().enumerate() {
        let q = |v: &mut Vec<f64>, p: f64| {
            v.sort_by(f64::total_cmp);
            v.get(((v.len() as f64 - 1.0) * p).round() as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        let within = ratios[m]
            .iter()
            .filter(|r| (**r - 1.0).abs() <= 0.3)
            .count();
        let n = ratios[m].len();
        let ends = end_errors[m].len();
        let (r, e) = (&mut ratios[m], &mut end_errors[m]);
        let (cw, ca) = (&mut weighted_errors[m], &mut area_errors[m]);
        let errors = format!(
            "{:.3} ({:.3}) | {:.3} ({:.3})",
            q(cw, 0.5),
            q(cw, 0.9),
            q(ca, 0.5),
            q(ca, 0.9)
        );
        println!(
            "| {name} | {n} | {:.2} ({:.2}-{:.2}) | {within} ({:.0} %) | {ends} | {:+.1} ({:+.1} to {:+.1}) | {errors} |",
            q(r, 0.5),
            q(r, 0.1),
            q(r, 0.9),
            100.0 * within as f64 / n.max(1) as f64,
            -q(e, 0.5),
            -q(e, 0.9),
            -q(e, 0.1),
        );
    }
    Ok(())
}
