//! Agreement of the contact detector with the old global threshold on the simulator's own
//! imprints (BENCHMARKS.md, "Contact detection on real-sensor effects"): per imprint, whether
//! the column span or the centroid moves by more than 1 px. The reference is the global
//! threshold, or with `unpeeled` the detector with the gel's halo kept (what the halo peel alone
//! changes).
//!
//! ```text
//! regrasp collect --objects test --grasps-per-object 10 --seed 5 --out /tmp/contact_check.mcap
//! cargo run --release -p regrasp-sim --example contact_agreement -- /tmp/contact_check.mcap [global|unpeeled]
//! ```

use regrasp_sim::log::read_log;
use regrasp_tactile::{
    contact_centroid, contact_column_span, ContactMask, PadSide, SensorGeometry,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: contact_agreement FILE.mcap")?;
    let log = read_log(&path)?;
    // The reference: the plain global threshold (default), or the detector with the halo kept
    // (`unpeeled`: what the halo peel alone changes).
    let old = match std::env::args().nth(2).as_deref() {
        None | Some("global") => ContactMask::global_threshold(),
        Some("unpeeled") => ContactMask {
            peel_halo: false,
            ..ContactMask::default()
        },
        Some(other) => {
            return Err(format!("unknown reference {other:?}: global or unpeeled").into())
        }
    };
    let new = ContactMask::default();
    let (mut images, mut span_moved, mut centroid_moved, mut presence_changed) = (0, 0, 0, 0);
    let (mut max_span_px, mut max_centroid_px) = (0usize, 0.0f64);
    let start = std::time::Instant::now();
    for grasp in &log.grasps {
        let mut pairs = vec![&grasp.imprints];
        pairs.extend(grasp.regrasp_imprints.as_ref());
        for pair in pairs {
            for (pad, image, background) in [
                (PadSide::Left, &pair.left, &grasp.background.left),
                (PadSide::Right, &pair.right, &grasp.background.right),
            ] {
                images += 1;
                let (img, bg) = (image.view(), background.view());
                let geometry = SensorGeometry::new(
                    [image.height_px(), image.width_px()],
                    SensorGeometry::default().active_area_m,
                )?;
                let spans = [
                    contact_column_span(img, bg, &old)?,
                    contact_column_span(img, bg, &new)?,
                ];
                let centroids = [
                    contact_centroid(&geometry, pad, img, bg, &old)?,
                    contact_centroid(&geometry, pad, img, bg, &new)?,
                ];
                match (spans, centroids) {
                    ([Some(a), Some(b)], [Some(ca), Some(cb)]) => {
                        let ds = a.0.abs_diff(b.0).max(a.1.abs_diff(b.1));
                        let dc = (ca.pixel_uv[0] - cb.pixel_uv[0])
                            .hypot(ca.pixel_uv[1] - cb.pixel_uv[1]);
                        max_span_px = max_span_px.max(ds);
                        max_centroid_px = max_centroid_px.max(dc);
                        if (ds > 1 || dc > 1.0) && std::env::var_os("CONTACT_VERBOSE").is_some() {
                            let map = regrasp_tactile::contact_map(img, bg, &new)?;
                            println!(
                                "  {} {pad:?}: span {a:?} -> {b:?}, centroid moved {dc:.2} px, \
                                 compensated {}, sigma {:.2} DN, threshold {:.1} DN, area {} -> {}",
                                grasp.info.object,
                                map.compensated(),
                                map.noise_sigma_dn(),
                                map.threshold_dn(),
                                ca.area_px,
                                cb.area_px
                            );
                        }
                        span_moved += usize::from(ds > 1);
                        centroid_moved += usize::from(dc > 1.0);
                    }
                    ([None, None], [None, None]) => {}
                    _ => presence_changed += 1,
                }
            }
        }
    }
    println!(
        "{} grasps, {images} imprints: span moved > 1 px {span_moved} ({:.2} %), centroid moved \
         > 1 px {centroid_moved} ({:.2} %), contact found by one only {presence_changed}; \
         largest span change {max_span_px} px, largest centroid change {max_centroid_px:.3} px \
         ({:.1} s)",
        log.grasps.len(),
        100.0 * span_moved as f64 / images.max(1) as f64,
        100.0 * centroid_moved as f64 / images.max(1) as f64,
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
