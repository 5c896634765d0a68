//! Writes a PNG strip of simulated regrasp imprints: one synthetic contact imprint on the left
//! pad, shifted + mirrored for hand motions along y from −6 mm to +6 mm (top row) and along z
//! from −4 mm to +4 mm (bottom row).
//!
//! `cargo run -p regrasp-tactile --example shift_strip -- [OUT.png]` (default
//! `out/shift_strip.png`).

use std::error::Error;
use std::path::PathBuf;

use regrasp_tactile::{shift_mirror, Image, PadSide, SensorGeometry, DEFAULT_MIRROR_WIDTH_PX};

/// A GelSlim-looking test imprint: a bluish gel with a bright elliptical contact and ridges.
fn synthetic_imprint(geometry: &SensorGeometry) -> Image {
    let [h, w] = geometry.resolution_px;
    let mut img = Image::zeros(h, w, 3);
    for v in 0..h {
        for u in 0..w {
            let (x, y) = (u as f64 - 0.62 * w as f64, v as f64 - 0.45 * h as f64);
            let inside = (x / 22.0).powi(2) + (y / 14.0).powi(2);
            let ridge = 0.5 + 0.5 * ((u as f64 + 0.3 * v as f64) / 3.0).sin();
            let contact = (1.0 - inside).max(0.0) * (0.6 + 0.4 * ridge);
            let px = &mut img.as_bytes_mut()[(v * w + u) * 3..(v * w + u + 1) * 3];
            px[0] = (40.0 + 200.0 * contact) as u8;
            px[1] = (60.0 + 150.0 * contact + 20.0 * v as f64 / h as f64) as u8;
            px[2] = (110.0 + 120.0 * contact) as u8;
        }
    }
    img
}

fn main() -> Result<(), Box<dyn Error>> {
    let out_path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("out/shift_strip.png"));
    let geometry = SensorGeometry::default();
    let [h, w] = geometry.resolution_px;
    let imprint = synthetic_imprint(&geometry);
    let rows: [Vec<[f64; 2]>; 2] = [
        (-3..=3).map(|k| [0.002 * f64::from(k), 0.0]).collect(),
        (-3..=3)
            .map(|k| [0.0, 0.004 / 3.0 * f64::from(k)])
            .collect(),
    ];
    let gap = 4;
    let columns = rows[0].len();
    let (strip_w, strip_h) = (columns * (w + gap) - gap, 2 * h + gap);
    let mut strip =
        image::RgbImage::from_pixel(strip_w as u32, strip_h as u32, image::Rgb([255; 3]));
    for (r, motions) in rows.iter().enumerate() {
        for (k, &motion) in motions.iter().enumerate() {
            let [du, dv] = geometry.pixel_shift_for_hand_motion(PadSide::Left, motion);
            let shifted = shift_mirror(imprint.view(), du, dv, DEFAULT_MIRROR_WIDTH_PX)?;
            for v in 0..h {
                for u in 0..w {
                    let rgb = [0, 1, 2].map(|c| shifted.get(v, u, c));
                    let (x, y) = (k * (w + gap) + u, r * (h + gap) + v);
                    strip.put_pixel(x as u32, y as u32, image::Rgb(rgb));
                }
            }
        }
    }
    if let Some(dir) = out_path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    strip
        .save(&out_path)
        .map_err(|e| format!("{}: {e}", out_path.display()))?;
    println!("wrote {}", out_path.display());
    Ok(())
}
