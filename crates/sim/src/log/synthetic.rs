//! Synthetic grasp records for tests, examples and the Python binding's test helper.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use regrasp_tactile::Image;

use crate::depth_image::DepthImage;
use crate::record::{
    DepthCapture, ForceSample, GraspInfo, GraspProposal, GraspRecord, HandPose, HandPoseSample,
    ImprintPair, ObjectPoseSample, ObjectSet, Pose3, RegraspInfo,
};

const HEIGHT_PX: usize = 96;
const WIDTH_PX: usize = 128;
/// Load-cell rate of the synthetic streams, Hz.
const LOADCELL_HZ: f64 = 250.0;
/// Hand-pose rate of the synthetic streams, Hz.
const HAND_HZ: f64 = 50.0;
/// Shake start, s.
const T0_S: f64 = 0.6;
/// Episode length, s.
const END_S: f64 = 1.6;
/// Shake duration used for the label, s (the paper's `Ts`).
const SHAKE_S: f64 = 4.0;

/// A deterministic, physically meaningless grasp record derived from `(object, index, seed)`:
/// a gradient background, a bright disk whose column follows the noise offset, 1.6 s of
/// 250 Hz load-cell streams and 50 Hz hand poses; odd indices carry a regrasp. No physics:
/// use it to exercise the log, the collect runner and the readers.
///
/// ```
/// let a = regrasp_sim::log::synthetic_record("mug", 4, 9);
/// assert_eq!(a, regrasp_sim::log::synthetic_record("mug", 4, 9));
/// assert_eq!(a.info.grasp_id, "mug/4");
/// assert!(a.validate().is_ok());
/// ```
pub fn synthetic_record(object: &str, index: u32, seed: u64) -> GraspRecord {
    let mut key = seed ^ 0x9E37_79B9_7F4A_7C15;
    for b in object.bytes().chain(index.to_le_bytes()) {
        key = (key ^ u64::from(b)).wrapping_mul(0x0100_0000_01B3);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(key);
    let mass_kg = 0.1 + 0.02 * (object.len() % 10) as f64;
    let noise_offset_m: f64 = rng.random_range(-0.02..0.02);
    let held = rng.random_bool(0.5);
    let ti_s = (!held).then(|| T0_S + rng.random_range(0.05..0.9));
    let label = match ti_s {
        None => 1.0,
        Some(ti) => 0.5 * (ti - T0_S) / SHAKE_S,
    };
    let background = ImprintPair {
        left: gradient(0),
        right: gradient(7),
        captured_t_s: 0.0,
    };
    let column = WIDTH_PX as f64 / 2.0 + noise_offset_m / 0.032 * WIDTH_PX as f64;
    let imprints = ImprintPair {
        left: with_disk(&background.left, column, 48.0, 20.0),
        right: with_disk(&background.right, WIDTH_PX as f64 - column, 48.0, 20.0),
        captured_t_s: 0.4,
    };
    let regrasp = (index % 2 == 1).then(|| {
        let dy = rng.random_range(-0.01..0.01);
        (
            RegraspInfo {
                motion_in_hand_m: [dy, 0.0],
                t0_s: END_S - 0.1,
                ti_s: None,
                label: 1.0,
                drop_time_s: None,
            },
            ImprintPair {
                left: with_disk(&background.left, column - dy / 0.032 * 128.0, 48.0, 16.0),
                right: with_disk(
                    &background.right,
                    128.0 - column + dy / 0.032 * 128.0,
                    48.0,
                    16.0,
                ),
                captured_t_s: END_S - 0.2,
            },
        )
    });
    let weight_n = mass_kg * 9.81;
    let mut loadcells = [Vec::new(), Vec::new()];
    let n = (END_S * LOADCELL_HZ) as usize;
    for (cell, stream) in loadcells.iter_mut().enumerate() {
        for k in 0..n {
            let t_s = k as f64 / LOADCELL_HZ;
            let on_bin = t_s < 0.5 || ti_s.is_some_and(|ti| t_s >= ti);
            let base = 5.0 + if on_bin { weight_n / 2.0 } else { 0.0 };
            let spike = ti_s.is_some_and(|ti| (t_s - ti).abs() < 0.01) as u8 as f64 * 3.0;
            let force_n = base + spike + 0.01 * rng.random_range(-1.0..1.0) + 0.001 * cell as f64;
            stream.push(ForceSample { t_s, force_n });
        }
    }
    let yaw_rad = rng.random_range(-1.0..1.0);
    let position_m = [
        rng.random_range(-0.1..0.1),
        rng.random_range(-0.1..0.1),
        0.05,
    ];
    let hand_poses = (0..(END_S * HAND_HZ) as usize)
        .map(|k| {
            let t_s = k as f64 / HAND_HZ;
            let lift = if t_s > 0.5 { 0.1 } else { 0.0 };
            let shake = if t_s > T0_S {
                0.01 * (40.0 * t_s).sin()
            } else {
                0.0
            };
            HandPoseSample {
                t_s,
                world_from_hand: HandPose {
                    position_m: [position_m[0], position_m[1] + shake, position_m[2] + lift],
                    yaw_rad,
                },
            }
        })
        .collect::<Vec<HandPoseSample>>();
    // The object rides in the hand, tilting slowly about the hand's x axis.
    let object_poses = hand_poses
        .iter()
        .map(|h| {
            let tilt = 0.5 * (0.02 * h.t_s).min(0.2);
            let [x, y, z] = h.world_from_hand.position_m;
            ObjectPoseSample {
                t_s: h.t_s,
                world_from_object: Pose3 {
                    position_m: [x, y, z - 0.03],
                    rotation_xyzw: [tilt.sin(), 0.0, 0.0, tilt.cos()],
                },
            }
        })
        .collect();
    // A small depth picture of a box on the floor, with one pixel that saw nothing.
    let (w, h) = (8usize, 6usize);
    let depth_m = (0..w * h)
        .map(|i| match i {
            0 => f32::NAN,
            i if (2..6).contains(&(i % w)) && (2..4).contains(&(i / w)) => 0.65,
            _ => 0.70,
        })
        .collect();
    let depth = Some(DepthCapture {
        image: DepthImage {
            size_px: [w, h],
            depth_m,
        },
        focal_px: 16.0,
        position_m: [0.0, 0.0, 0.70],
        captured_t_s: 0.0,
    });
    let (regrasp_info, regrasp_imprints) = match regrasp {
        Some((i, p)) => (Some(i), Some(p)),
        None => (None, None),
    };
    GraspRecord {
        info: GraspInfo {
            grasp_id: GraspInfo::make_id(object, index),
            index,
            seed,
            object: object.to_string(),
            object_mass_kg: mass_kg,
            set: ObjectSet::Train,
            proposal: GraspProposal {
                world_from_hand: HandPose {
                    position_m,
                    yaw_rad,
                },
                width_m: 0.08,
            },
            noise_offset_m,
            grip_force_n: 30.0,
            t0_s: T0_S,
            ti_s,
            label,
            drop_time_s: ti_s.map(|t| t - 0.05),
            regrasp: regrasp_info,
            explored: Vec::new(),
            cell: None,
            pad_opening_m: None,
        },
        imprints,
        background,
        regrasp_imprints,
        loadcells,
        hand_poses,
        object_poses,
        depth,
    }
}

fn gradient(shift: usize) -> Image {
    let mut img = Image::zeros(HEIGHT_PX, WIDTH_PX, 3);
    let data = img.as_bytes_mut();
    for v in 0..HEIGHT_PX {
        for u in 0..WIDTH_PX {
            let i = (v * WIDTH_PX + u) * 3;
            data[i] = (40 + (u + shift) % 64) as u8;
            data[i + 1] = (60 + v / 2) as u8;
            data[i + 2] = 90;
        }
    }
    img
}

fn with_disk(bg: &Image, center_u: f64, center_v: f64, radius_px: f64) -> Image {
    let mut img = bg.clone();
    let w = img.width_px();
    let h = img.height_px();
    let data = img.as_bytes_mut();
    for v in 0..h {
        for u in 0..w {
            let d2 = (u as f64 + 0.5 - center_u).powi(2) + (v as f64 + 0.5 - center_v).powi(2);
            if d2 < radius_px * radius_px {
                let i = (v * w + u) * 3;
                let gain = 1.0 - d2 / (radius_px * radius_px);
                for c in 0..3 {
                    data[i + c] = (f64::from(data[i + c]) + 120.0 * gain).min(255.0) as u8;
                }
            }
        }
    }
    img
}
