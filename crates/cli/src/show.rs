//! `regrasp show FILE.mcap --grasp K --out k.png`: one grasp's imprints and load-cell trace.
//!
//! The PNG holds, top to bottom: the left and right imprints (3× nearest-neighbour), the
//! regrasp imprints if the grasp has a regrasp, and the two load-cell traces over the episode
//! (`/loadcell/0` blue, `/loadcell/1` orange) with vertical markers at the shake start `t0`
//! (grey), the detected impact `ti` (red) and the ground-truth drop time (green). No text is
//! drawn; the grasp's scalars are printed on stdout.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use image::{imageops, Rgb, RgbImage};
use plotters::prelude::*;
use regrasp_sim::log::GraspFile;
use regrasp_sim::record::GraspRecord;

/// Arguments of `regrasp show`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A `regrasp collect` MCAP file.
    pub file: PathBuf,
    /// Which grasp: its position in the file (0-based) or its id (`<object>/<index>`).
    #[arg(long, default_value = "0")]
    pub grasp: String,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
}

/// Image scale of the imprints in the figure.
const SCALE: u32 = 3;
/// Gap between panels, pixels.
const GAP_PX: u32 = 8;
/// Height of the load-cell plot, pixels.
const PLOT_HEIGHT_PX: u32 = 260;

fn find_grasp(args: &Args) -> Result<GraspRecord> {
    let position: Option<usize> = args.grasp.parse().ok();
    let file = GraspFile::open(&args.file)?;
    let mut seen = 0usize;
    for item in file {
        // The reader's errors name the file already.
        let record = item?;
        let hit = match position {
            Some(k) => seen == k,
            None => record.info.grasp_id == args.grasp,
        };
        if hit {
            return Ok(record);
        }
        seen += 1;
    }
    match position {
        Some(k) => bail!(
            "{}: no grasp {k} (the file holds {seen} complete grasps)",
            args.file.display()
        ),
        None => bail!("{}: no grasp with id {:?}", args.file.display(), args.grasp),
    }
}

fn blit(canvas: &mut RgbImage, img: &regrasp_tactile::Image, x: u32, y: u32) -> Result<()> {
    let (w, h) = (img.width_px() as u32, img.height_px() as u32);
    let src =
        RgbImage::from_raw(w, h, img.as_bytes().to_vec()).context("imprint is not an RGB image")?;
    let big = imageops::resize(&src, w * SCALE, h * SCALE, imageops::FilterType::Nearest);
    imageops::replace(canvas, &big, i64::from(x), i64::from(y));
    Ok(())
}

fn draw_trace(record: &GraspRecord, width: u32, height: u32) -> Result<RgbImage> {
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
        let samples = || record.loadcells.iter().flatten();
        let t_end = samples().map(|s| s.t_s).fold(record.end_time_s(), f64::max);
        let (mut f_lo, mut f_hi) = samples().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
            (lo.min(s.force_n), hi.max(s.force_n))
        });
        if f_lo > f_hi {
            (f_lo, f_hi) = (0.0, 1.0);
        }
        let pad = 0.05 * (f_hi - f_lo).max(1e-3);
        let (f_lo, f_hi) = (f_lo - pad, f_hi + pad);
        let mut chart = ChartBuilder::on(&root)
            .margin(6)
            .build_cartesian_2d(0.0..t_end.max(1e-3), f_lo..f_hi)
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let axis = BLACK.stroke_width(1);
        let frame = [
            (0.0, f_lo),
            (t_end, f_lo),
            (t_end, f_hi),
            (0.0, f_hi),
            (0.0, f_lo),
        ];
        chart
            .draw_series(std::iter::once(PathElement::new(frame.to_vec(), axis)))
            .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        let grey = RGBColor(150, 150, 150);
        let green = RGBColor(40, 160, 60);
        let mut markers = vec![(record.info.t0_s, grey)];
        markers.extend(record.info.ti_s.map(|t| (t, RED)));
        markers.extend(record.info.drop_time_s.map(|t| (t, green)));
        if let Some(r) = &record.info.regrasp {
            markers.push((r.t0_s, grey));
            markers.extend(r.ti_s.map(|t| (t, RED)));
        }
        for (t, colour) in markers {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(t, f_lo), (t, f_hi)],
                    colour.stroke_width(2),
                )))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        }
        let colours = [RGBColor(31, 119, 180), RGBColor(255, 127, 14)];
        for (stream, colour) in record.loadcells.iter().zip(colours) {
            chart
                .draw_series(LineSeries::new(
                    stream.iter().map(|s| (s.t_s, s.force_n)),
                    colour.stroke_width(2),
                ))
                .map_err(|e| anyhow::anyhow!("plot: {e}"))?;
        }
        root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    }
    RgbImage::from_raw(width, height, buf).context("plot buffer")
}

/// Runs `regrasp show`.
pub fn run(args: Args) -> Result<()> {
    let record = find_grasp(&args)?;
    let (w, h) = (
        record.imprints.left.width_px() as u32 * SCALE,
        record.imprints.left.height_px() as u32 * SCALE,
    );
    let width = 2 * w + 3 * GAP_PX;
    let rows = 1 + u32::from(record.regrasp_imprints.is_some());
    let height = rows * (h + GAP_PX) + PLOT_HEIGHT_PX + 2 * GAP_PX;
    let mut canvas = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    blit(&mut canvas, &record.imprints.left, GAP_PX, GAP_PX)?;
    blit(&mut canvas, &record.imprints.right, 2 * GAP_PX + w, GAP_PX)?;
    let mut y = GAP_PX + h + GAP_PX;
    if let Some(re) = &record.regrasp_imprints {
        blit(&mut canvas, &re.left, GAP_PX, y)?;
        blit(&mut canvas, &re.right, 2 * GAP_PX + w, y)?;
        y += h + GAP_PX;
    }
    let plot = draw_trace(&record, width - 2 * GAP_PX, PLOT_HEIGHT_PX)?;
    imageops::replace(&mut canvas, &plot, i64::from(GAP_PX), i64::from(y));
    canvas
        .save(&args.out)
        .with_context(|| format!("{}: cannot write the PNG", args.out.display()))?;
    let info = &record.info;
    println!(
        "{} ({}, {:.3} kg): label {:.3}, noise offset {:+.1} mm, t0 {:.2} s, ti {}, drop {}{}",
        info.grasp_id,
        info.set.as_str(),
        info.object_mass_kg,
        info.label,
        // `+ 0.0` prints a zero offset (−0.0 from a negative draw × 0 noise) as "+0.0".
        info.noise_offset_m * 1e3 + 0.0,
        info.t0_s,
        info.ti_s.map_or("-".into(), |t| format!("{t:.2} s")),
        info.drop_time_s.map_or("-".into(), |t| format!("{t:.2} s")),
        info.regrasp.map_or(String::new(), |r| format!(
            "; regrasp ({:+.1}, {:+.1}) mm → label {:.3}",
            r.motion_in_hand_m[0] * 1e3,
            r.motion_in_hand_m[1] * 1e3,
            r.label
        )),
    );
    match &info.cell {
        Some(cell) => println!("cell: {}", crate::args::describe_calibration(cell)),
        None => println!("cell: not recorded (a file written before 2026-12-17)"),
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
