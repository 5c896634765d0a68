//! `regrasp show FILE.mcap --grasp K --out k.png`: one grasp's imprints and load-cell trace.
//!
//! The PNG holds, top to bottom: a title (grasp id, object, set and mass, Eq. 1 label and
//! outcome, the regrasp if any), the left and right imprints (3× nearest-neighbour) under their
//! pad labels, the imprints after the regrasp if the grasp has one, and the load-cell plot:
//! the two traces (`/loadcell/0` blue, `/loadcell/1` orange) over the episode, time in seconds
//! against force in newtons, with vertical markers at the shake start `t0` (grey), the detected
//! impact `ti` (red) and the ground-truth drop (green), all named in the legend. For a regrasped
//! grasp the recorded streams are the regrasped episode's, so the markers are the regrasp's. Text
//! is drawn in the embedded font ([`crate::figure`]); the grasp's scalars are also printed on
//! stdout.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use image::{imageops, Rgb, RgbImage};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use regrasp_sim::log::GraspSource;
use regrasp_sim::record::GraspRecord;

/// Arguments of `regrasp show`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// A `regrasp collect` MCAP file, or a ROS 2 bag (a `regrasp export ros2` bag, or a lab's
    /// recording read through `--topic`).
    pub file: PathBuf,
    /// With a ROS 2 recording: which topic holds what, `KEY=TOPIC`, repeated (keys: left,
    /// right, left_background, right_background, event, label).
    #[arg(long = "topic", value_name = "KEY=TOPIC")]
    pub topics: Vec<String>,
    /// Which grasp: its position in the file (0-based) or its id (`<object>/<index>`).
    #[arg(long, default_value = "0")]
    pub grasp: String,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
}

/// Image scale of the imprints in the figure.
const SCALE: u32 = 3;
/// Gap between panels and the figure's outer margin, pixels.
const GAP_PX: u32 = 8;
/// Height of the load-cell plot, pixels.
const PLOT_HEIGHT_PX: u32 = 330;
/// Title font size and line pitch, pixels.
const TITLE_PX: u32 = 20;
/// Subtitle (and pad label) font size, pixels.
const TEXT_PX: u32 = 15;
/// Line pitch of the subtitle lines, pixels.
const LINE_PX: u32 = 20;
/// Height of the band with the pad labels above each row of imprints, pixels.
const PAD_LABEL_PX: u32 = 22;

fn find_grasp(args: &Args) -> Result<GraspRecord> {
    let position: Option<usize> = args.grasp.parse().ok();
    let map = crate::args::topic_map(&args.topics)?;
    let file = GraspSource::open(&args.file, map.as_ref())?;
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

/// One grasp's outcome in words, from its Eq. 1 label and detected impact (see
/// `regrasp_sim::label`).
fn outcome(label: f64, t0_s: f64, ti_s: Option<f64>) -> String {
    if regrasp_sim::collect::is_success(label) {
        return "success: held through the whole shake".into();
    }
    match ti_s {
        Some(ti) if ti > t0_s => format!(
            "failure: dropped {:.2} s into the shake (impact {ti:.2} s)",
            ti - t0_s
        ),
        Some(ti) => format!("failure: fell at the shake start (impact {ti:.2} s)"),
        None => "failure: not lifted (its weight was still on the bin at the shake start)".into(),
    }
}

/// Whether the grasp is a lab's recording read through a topic map (no simulated shake: no
/// shake start, no load cells) rather than a simulated or exported one.
fn is_recording(record: &GraspRecord) -> bool {
    !record.info.t0_s.is_finite() && record.loadcells.iter().all(Vec::is_empty)
}

/// A recorded grasp's label in words.
fn recorded_label(label: f64) -> String {
    if !label.is_finite() {
        return "no label (map the recording's label topic: --topic label=TOPIC)".into();
    }
    let verdict = if regrasp_sim::collect::is_success(label) {
        "success"
    } else {
        "failure"
    };
    format!("label {label:.3} from the recording's label topic: {verdict}")
}

/// The title lines: who the grasp is, and what happened to it.
fn title_lines(record: &GraspRecord) -> Vec<String> {
    let info = &record.info;
    if is_recording(record) {
        return vec![
            format!(
                "grasp {} — from the ROS 2 recording {} (read through --topic)",
                info.grasp_id, info.object
            ),
            recorded_label(info.label),
        ];
    }
    let mut lines = vec![
        format!(
            "grasp {} — {} ({} set, {:.3} kg), lateral noise {} mm",
            info.grasp_id,
            info.object,
            info.set.as_str(),
            info.object_mass_kg,
            crate::figure::signed_mm(info.noise_offset_m),
        ),
        format!(
            "label {:.3} (Eq. 1), {}",
            info.label,
            outcome(info.label, info.t0_s, info.ti_s)
        ),
    ];
    if let Some(r) = &info.regrasp {
        let [dy, dz] = r.motion_in_hand_m;
        let motion = if dz == 0.0 {
            format!("dy = {} mm", crate::figure::signed_mm(dy))
        } else {
            format!(
                "dy = {} mm, dz = {} mm",
                crate::figure::signed_mm(dy),
                crate::figure::signed_mm(dz)
            )
        };
        lines.push(format!(
            "after regrasp {motion}: label {:.3}, {}",
            r.label,
            outcome(r.label, r.t0_s, r.ti_s)
        ));
    }
    lines
}

fn plot_err(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("plot: {e}")
}

fn draw_trace(record: &GraspRecord, width: u32, height: u32) -> Result<RgbImage> {
    let mut buf = vec![255u8; (width * height * 3) as usize];
    {
        let root =
            crate::figure::Canvas::with_buffer(&mut buf, (width, height)).into_drawing_area();
        let samples = || record.loadcells.iter().flatten();
        let t_end = samples().map(|s| s.t_s).fold(record.end_time_s(), f64::max);
        let (mut f_lo, mut f_hi) = samples().fold((f64::MAX, f64::MIN), |(lo, hi), s| {
            (lo.min(s.force_n), hi.max(s.force_n))
        });
        if f_lo > f_hi {
            (f_lo, f_hi) = (0.0, 1.0);
        }
        let pad = 0.05 * (f_hi - f_lo).max(1e-3);
        // Room above the traces for the legend.
        let (f_lo, f_hi) = (f_lo - pad, f_hi + 6.0 * pad);
        let caption = match &record.info.regrasp {
            Some(_) => "load cells under the bin (the regrasped episode's shake)",
            None => "load cells under the bin",
        };
        let mut chart = ChartBuilder::on(&root)
            .margin(8)
            .caption(caption, crate::figure::style(TEXT_PX, BLACK))
            .x_label_area_size(44)
            .y_label_area_size(62)
            .build_cartesian_2d(0.0..t_end.max(1e-3), f_lo..f_hi)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("time [s]")
            .y_desc("load-cell force [N]")
            .label_style(crate::figure::style(13, BLACK))
            .axis_desc_style(crate::figure::style(TEXT_PX, BLACK))
            .x_labels(10)
            .y_labels(6)
            .y_label_formatter(&|f| format!("{f:.1}"))
            .draw()
            .map_err(plot_err)?;
        let grey = RGBColor(90, 90, 90);
        let green = RGBColor(40, 160, 60);
        // The streams are those of the episode that was shaken last: the regrasp's, if any.
        let (t0, ti, drop) = match &record.info.regrasp {
            Some(r) => (r.t0_s, r.ti_s, r.drop_time_s),
            None => (record.info.t0_s, record.info.ti_s, record.info.drop_time_s),
        };
        let colours = [RGBColor(31, 119, 180), RGBColor(255, 127, 14)];
        for (k, (stream, colour)) in record.loadcells.iter().zip(colours).enumerate() {
            chart
                // One pixel wide: plotters' wide polylines spike at sharp reversals.
                .draw_series(LineSeries::new(
                    stream.iter().map(|s| (s.t_s, s.force_n)),
                    colour.stroke_width(1),
                ))
                .map_err(plot_err)?
                .label(format!("load cell {k}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        // Wide and pale first, so that a marker at the same time stays visible over it. An
        // event that did not happen keeps its legend entry, saying so.
        let markers = [
            (
                drop,
                green.mix(0.55).stroke_width(6),
                drop.map_or("ground-truth drop: none".into(), |t| {
                    format!("ground-truth drop {t:.2} s")
                }),
            ),
            (
                ti,
                RED.stroke_width(2),
                ti.map_or("detected impact ti: none".into(), |t| {
                    format!("detected impact ti = {t:.2} s")
                }),
            ),
        ];
        for (t, line, name) in markers {
            chart
                .draw_series(t.map(|t| PathElement::new(vec![(t, f_lo), (t, f_hi)], line)))
                .map_err(plot_err)?
                .label(name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], line));
        }
        let dashed = grey.stroke_width(2);
        chart
            .draw_series(std::iter::once(DashedPathElement::new(
                vec![(t0, f_lo), (t0, f_hi)],
                6,
                4,
                dashed,
            )))
            .map_err(plot_err)?
            .label(format!("shake start t0 = {t0:.2} s"))
            .legend(move |(x, y)| DashedPathElement::new(vec![(x, y), (x + 20, y)], 6, 4, dashed));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font(crate::figure::style(13, BLACK))
            .background_style(WHITE)
            .border_style(BLACK)
            .draw()
            .map_err(plot_err)?;
        root.present().map_err(plot_err)?;
    }
    RgbImage::from_raw(width, height, buf).context("plot buffer")
}

/// Draws the whole figure of one grasp.
fn figure(record: &GraspRecord) -> Result<RgbImage> {
    use crate::figure::{style, write_lines, Anchor};
    let (w, h) = (
        record.imprints.left.width_px() as u32 * SCALE,
        record.imprints.left.height_px() as u32 * SCALE,
    );
    let title = title_lines(record);
    let title_h = GAP_PX + TITLE_PX + 6 + (title.len() as u32 - 1) * LINE_PX + GAP_PX;
    let width = 2 * w + 3 * GAP_PX;
    let rows = 1 + u32::from(record.regrasp_imprints.is_some());
    // A recording has no load cells: no plot.
    let plot_h = if is_recording(record) {
        0
    } else {
        PLOT_HEIGHT_PX + GAP_PX
    };
    let height = title_h + rows * (PAD_LABEL_PX + h + GAP_PX) + plot_h;
    let mut canvas = RgbImage::from_pixel(width, height, Rgb([255, 255, 255]));
    let lines: Vec<_> = title
        .into_iter()
        .enumerate()
        .map(|(k, t)| {
            let s = if k == 0 {
                style(TITLE_PX, BLACK)
            } else {
                style(TEXT_PX, BLACK)
            };
            (t, s)
        })
        .collect();
    // The first line is larger: place it alone, then the rest under it.
    write_lines(
        &mut canvas,
        &lines[..1],
        (GAP_PX as i32, GAP_PX as i32),
        0,
        Anchor::TopLeft,
    )?;
    write_lines(
        &mut canvas,
        &lines[1..],
        (GAP_PX as i32, (GAP_PX + TITLE_PX + 6) as i32),
        LINE_PX as i32,
        Anchor::TopLeft,
    )?;
    let mut y = title_h;
    let mut pairs = vec![(&record.imprints, String::new())];
    if let (Some(re), Some(r)) = (&record.regrasp_imprints, &record.info.regrasp) {
        pairs.push((
            re,
            format!(
                " after regrasp dy = {} mm",
                crate::figure::signed_mm(r.motion_in_hand_m[0])
            ),
        ));
    }
    for (pair, suffix) in pairs {
        for (k, (img, name)) in [(&pair.left, "left pad"), (&pair.right, "right pad")]
            .into_iter()
            .enumerate()
        {
            let x = GAP_PX + k as u32 * (w + GAP_PX);
            write_lines(
                &mut canvas,
                &[(format!("{name}{suffix}"), style(TEXT_PX, BLACK))],
                ((x + w / 2) as i32, (y + 2) as i32),
                0,
                Anchor::TopCentre,
            )?;
            blit(&mut canvas, img, x, y + PAD_LABEL_PX)?;
        }
        y += PAD_LABEL_PX + h + GAP_PX;
    }
    if plot_h > 0 {
        let plot = draw_trace(record, width - 2 * GAP_PX, PLOT_HEIGHT_PX)?;
        imageops::replace(&mut canvas, &plot, i64::from(GAP_PX), i64::from(y));
    }
    Ok(canvas)
}

/// Runs `regrasp show`.
pub fn run(args: Args) -> Result<()> {
    let record = find_grasp(&args)?;
    let canvas = figure(&record)?;
    canvas
        .save(&args.out)
        .with_context(|| format!("{}: cannot write the PNG", args.out.display()))?;
    let info = &record.info;
    if is_recording(&record) {
        println!(
            "{} (ROS 2 recording): {}",
            info.grasp_id,
            recorded_label(info.label)
        );
        println!("wrote {}", args.out.display());
        return Ok(());
    }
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
