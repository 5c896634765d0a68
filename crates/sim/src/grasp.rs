//! Top-down antipodal grasp proposals from the point cloud (the paper's vision baseline, after
//! Zeng et al. 2017), and the lateral noise infusion.
//!
//! # Proposal
//!
//! 1. Object points: cloud points more than [`ProposalConfig::min_height_m`] above the bin floor
//!    and inside the bin's inner area (the wall tops are not the object).
//! 2. Candidate closing directions: [`ProposalConfig::yaw_candidates`] yaws over 180°, starting
//!    from the minor principal axis of the object points (nalgebra eigen-decomposition).
//! 3. For each yaw: the points in the band the fingers would sweep (`|lateral| ≤` finger half
//!    width around the centroid, or around a point slid along the lateral axis, see 4) give the
//!    width along the closing axis. The candidate is kept if
//!    the opening (width + 2 × clearance) fits the gripper, the fingers (opening + finger depth)
//!    stay clear of the bin walls, and the two extreme regions are antipodal: the horizontal
//!    components of their (camera-side) normals, `n₊·x_hand` and `n₋·x_hand`, must not point
//!    inwards by more than the friction cone (`atan(μ_assumed)`); flat tops (normals up) are taken
//!    as vertical side faces. The narrowest feasible width wins (ties: the more antipodal).
//! 4. Bands over the whole object: if no yaw gives a feasible band through the centroid, the
//!    band slides along each yaw's lateral axis, one finger half-width at a time to either side,
//!    and the first distance with a feasible band wins (as in 3 among its bands): the band
//!    nearest the centroid carries the least gravity torque. An object gets no proposal only
//!    when no band anywhere is feasible.
//! 5. The hand goes to the band's middle along the closing axis and to the band's centre along
//!    the lateral axis, at the height that puts the pads' centre at half the object's height, but no
//!    lower than the fingertip clearance above the floor and no lower than what keeps the palm
//!    above the object's top.
//!
//! # Noise infusion
//!
//! The proposal is offset along `y_hand` by `u · fraction · half_extent` with `u` uniform in
//! `[−1, 1]` (from the episode's RNG) and `half_extent` the object's half size along `y_hand`
//! measured from the cloud, so that grasps near the object's ends happen while successes and
//! failures stay balanced ([`NoiseConfig`]).

use nalgebra::{Matrix2, SymmetricEigen, Vector2};

use crate::camera::PointCloud;
use crate::config::BinConfig;
pub use crate::config::{NoiseConfig, ProposalConfig, DEFAULT_BORDER_SPREAD_M};
use crate::gripper::GripperSpec;
use crate::record::{GraspProposal, HandPose};

/// A proposal plus what the noise infusion needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proposal {
    /// The grasp (hand pose at closing, opening).
    pub grasp: GraspProposal,
    /// The object's half size along `y_hand` from the cloud, metres.
    pub lateral_half_extent_m: f64,
    /// The object's two ends along `y_hand` from the cloud, relative to the proposal (the
    /// most negative and the most positive point), metres.
    pub lateral_ends_m: [f64; 2],
    /// Highest object point, metres above the floor.
    pub top_z_m: f64,
    /// Number of object points used.
    pub object_points: usize,
    /// Where the chosen band lies along `y_hand` from the cloud's centroid, metres: 0 for the
    /// band through the centroid, else the slide that first found a feasible band (a mallet's
    /// handle beside its heavy head).
    pub band_offset_m: f64,
}

/// Proposes an antipodal top-down grasp, or says why none exists.
///
/// # Errors
/// A reason string (too few object points, nothing fits the stroke, ...).
pub fn propose(
    cloud: &PointCloud,
    bin: &BinConfig,
    gripper: &GripperSpec,
    cfg: &ProposalConfig,
) -> Result<Proposal, String> {
    let hx = bin.inner_size_m[0] / 2.0 - 0.004;
    let hy = bin.inner_size_m[1] / 2.0 - 0.004;
    let idx: Vec<usize> = (0..cloud.points_m.len())
        .filter(|&i| {
            let p = cloud.points_m[i];
            p[2] > cfg.min_height_m && p[0].abs() < hx && p[1].abs() < hy
        })
        .collect();
    if idx.len() < 15 {
        return Err(format!("only {} object points in view", idx.len()));
    }
    let n = idx.len() as f64;
    let mut c = Vector2::zeros();
    let mut top_z: f64 = 0.0;
    for &i in &idx {
        let p = cloud.points_m[i];
        c += Vector2::new(p[0], p[1]);
        top_z = top_z.max(p[2]);
    }
    c /= n;
    let mut cov = Matrix2::zeros();
    for &i in &idx {
        let p = cloud.points_m[i];
        let d = Vector2::new(p[0], p[1]) - c;
        cov += d * d.transpose();
    }
    cov /= n;
    let eig = SymmetricEigen::new(cov);
    let minor = if eig.eigenvalues[0] <= eig.eigenvalues[1] {
        eig.eigenvectors.column(0).into_owned()
    } else {
        eig.eigenvectors.column(1).into_owned()
    };
    let yaw0 = minor.y.atan2(minor.x);
    let [finger_half_y, finger_depth] = gripper.finger_footprint_m();
    let cone_sin = (cfg.assumed_friction.atan()).sin();

    // Bands across the object, nearest the centroid first: ring 0 is the band through the
    // centroid (the grasp with the least gravity torque), ring r the two bands r pad half-widths
    // to either side along each yaw's lateral axis. The first ring with a feasible band wins, and
    // within it the narrowest band (ties: the more antipodal); the slide stops where the bands
    // leave the object.
    let reach_m = idx
        .iter()
        .map(|&i| {
            let p = cloud.points_m[i];
            (Vector2::new(p[0], p[1]) - c).norm()
        })
        .fold(0.0, f64::max);
    let step_m = finger_half_y.max(1e-3);
    let rings = (reach_m / step_m).ceil() as usize;
    let band = Band {
        cloud,
        idx: &idx,
        centroid: c,
        top_z,
        bin,
        gripper,
        cfg,
        cone_sin,
        finger_half_y,
        finger_depth,
        max_open: gripper.max_opening_m(),
    };
    let mut best: Option<BandGrasp> = None;
    for ring in 0..=rings {
        let sides: &[f64] = if ring == 0 { &[0.0] } else { &[-1.0, 1.0] };
        for &side in sides {
            let offset_m = side * ring as f64 * step_m;
            for k in 0..cfg.yaw_candidates.max(1) {
                let yaw = yaw0 + std::f64::consts::PI * k as f64 / cfg.yaw_candidates.max(1) as f64;
                if let Some(candidate) = band.grasp(yaw, offset_m) {
                    if best.as_ref().is_none_or(|b| candidate.score < b.score) {
                        best = Some(candidate);
                    }
                }
            }
        }
        if best.is_some() {
            break;
        }
    }
    let Some(BandGrasp {
        lateral_ends_m,
        grasp,
        band_offset_m,
        ..
    }) = best
    else {
        return Err(
            "no band of the object gives an antipodal grasp that fits the stroke and clears the \
             bin at any yaw"
                .into(),
        );
    };
    Ok(Proposal {
        grasp,
        lateral_half_extent_m: (lateral_ends_m[1] - lateral_ends_m[0]) / 2.0,
        lateral_ends_m,
        top_z_m: top_z,
        object_points: idx.len(),
        band_offset_m,
    })
}

/// A feasible band: its grasp and what the proposal reports of it.
struct BandGrasp {
    /// `width − 0.01 · antipodality`: lower is better.
    score: f64,
    lateral_ends_m: [f64; 2],
    grasp: GraspProposal,
    band_offset_m: f64,
}

/// What every band of one proposal shares: the object points and the limits.
struct Band<'a> {
    cloud: &'a PointCloud,
    idx: &'a [usize],
    centroid: Vector2<f64>,
    top_z: f64,
    bin: &'a BinConfig,
    gripper: &'a GripperSpec,
    cfg: &'a ProposalConfig,
    cone_sin: f64,
    /// Half the fingers' width along the lateral axis, metres.
    finger_half_y: f64,
    /// The fingers' depth along the closing axis, metres.
    finger_depth: f64,
    /// The widest opening, metres.
    max_open: f64,
}

impl Band<'_> {
    /// The grasp of the band the fingers sweep when closing along `yaw`, centred `offset_m`
    /// from the centroid along the yaw's lateral axis, if it is feasible (fits the stroke,
    /// antipodal, clear of the walls).
    fn grasp(&self, yaw: f64, offset_m: f64) -> Option<BandGrasp> {
        let (cloud, c, cfg, bin, gripper) =
            (self.cloud, self.centroid, self.cfg, self.bin, self.gripper);
        let (finger_half_y, finger_depth, max_open) =
            (self.finger_half_y, self.finger_depth, self.max_open);
        let cone_sin = self.cone_sin;
        let top_z = self.top_z;
        let idx = self.idx;
        let a = Vector2::new(yaw.cos(), yaw.sin());
        let l = Vector2::new(-yaw.sin(), yaw.cos());
        let mut smin = f64::INFINITY;
        let mut smax = f64::NEG_INFINITY;
        let mut band = Vec::new();
        for &i in idx {
            let p = cloud.points_m[i];
            let d = Vector2::new(p[0], p[1]) - c;
            if (d.dot(&l) - offset_m).abs() <= finger_half_y {
                let s = d.dot(&a);
                smin = smin.min(s);
                smax = smax.max(s);
                band.push((i, s));
            }
        }
        if band.len() < 5 {
            return None;
        }
        let width = smax - smin;
        let opening = width + 2.0 * cfg.clearance_m;
        if opening > max_open {
            return None;
        }
        // Antipodal check on the extreme regions.
        let mean_h = |pick: &dyn Fn(f64) -> bool| {
            let mut h = 0.0;
            let mut m = 0;
            for &(i, s) in &band {
                if pick(s) {
                    let nrm = cloud.normals[i];
                    h += nrm[0] * a.x + nrm[1] * a.y;
                    m += 1;
                }
            }
            if m == 0 {
                0.0
            } else {
                h / m as f64
            }
        };
        let h_plus = mean_h(&|s| s >= smax - 0.004);
        let h_minus = mean_h(&|s| s <= smin + 0.004);
        if h_plus < -cone_sin || h_minus > cone_sin {
            return None;
        }
        if offset_m != 0.0 && !self.outline_antipodal(&band, yaw, offset_m) {
            return None;
        }
        let antipodal = (h_plus - h_minus) / 2.0;
        let mut centre = c + a * ((smin + smax) / 2.0);
        if offset_m != 0.0 {
            centre += l * offset_m;
        }
        // Fingers clear of the walls (both fingers, both lateral edges).
        let reach = opening / 2.0 + finger_depth;
        let clear = [-1.0, 1.0].iter().all(|&sx| {
            [-1.0, 1.0].iter().all(|&sy| {
                let q = centre + a * (sx * reach) + l * (sy * finger_half_y);
                q.x.abs() < bin.inner_size_m[0] / 2.0 - 0.002
                    && q.y.abs() < bin.inner_size_m[1] / 2.0 - 0.002
            })
        });
        if !clear {
            return None;
        }
        let z = (top_z / 2.0)
            .max(cfg.fingertip_clearance_m - gripper.fingertip_z_m())
            .max(top_z - gripper.palm_bottom_z_m() + 0.005);
        let hand_yaw_rad = wrap_yaw(yaw);
        let grasp = GraspProposal {
            world_from_hand: HandPose {
                position_m: [centre.x, centre.y, z],
                yaw_rad: hand_yaw_rad,
            },
            width_m: opening,
        };
        // The object's extent along the hand's y axis, which is `l` turned by the half turn
        // `wrap_yaw` may have added (the ends were mirrored for such yaws, so border noise
        // grasped an asymmetric object's short end where the cloud put its long one), relative
        // to the band's centre.
        let l_hand = Vector2::new(-hand_yaw_rad.sin(), hand_yaw_rad.cos());
        let band_along_hand_m = offset_m * l.dot(&l_hand);
        let (mut lmin, mut lmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for &i in idx {
            let p = cloud.points_m[i];
            let d = Vector2::new(p[0], p[1]) - c;
            lmin = lmin.min(d.dot(&l_hand));
            lmax = lmax.max(d.dot(&l_hand));
        }
        if offset_m != 0.0 {
            lmin -= band_along_hand_m;
            lmax -= band_along_hand_m;
        }
        Some(BandGrasp {
            score: width - 0.01 * antipodal,
            lateral_ends_m: [lmin, lmax],
            grasp,
            band_offset_m: band_along_hand_m,
        })
    }

    /// Whether the band's outline is antipodal: across the band (four bins of its width), the
    /// extreme points along the closing axis lie on a line within the friction cone of
    /// perpendicular. The top-face normals cannot tell a face from a corner; a slid band often
    /// ends at the object's corners, where the fingers would close on two slanted edges.
    fn outline_antipodal(&self, band: &[(usize, f64)], yaw: f64, offset_m: f64) -> bool {
        const BINS: usize = 4;
        let finger_half_y = self.finger_half_y;
        let l = Vector2::new(-yaw.sin(), yaw.cos());
        let mut lo = [f64::INFINITY; BINS];
        let mut hi = [f64::NEG_INFINITY; BINS];
        for &(i, s) in band {
            let p = self.cloud.points_m[i];
            let t = (Vector2::new(p[0], p[1]) - self.centroid).dot(&l) - offset_m;
            let k = (((t + finger_half_y) / (2.0 * finger_half_y)) * BINS as f64)
                .floor()
                .clamp(0.0, (BINS - 1) as f64) as usize;
            lo[k] = lo[k].min(s);
            hi[k] = hi[k].max(s);
        }
        let spread = |v: &[f64; BINS]| {
            let seen = v.iter().filter(|x| x.is_finite());
            let (min, max) = seen.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
            max - min
        };
        let allowed_m =
            self.cfg.assumed_friction * 2.0 * finger_half_y * (BINS - 1) as f64 / BINS as f64;
        spread(&lo) <= allowed_m && spread(&hi) <= allowed_m
    }
}

/// The lateral offset of a border-noise grasp ([`NoiseConfig::border_spread_m`]) from one
/// uniform draw `u` in `[-1, 1]`: its sign picks the end (`ends_m[1]` for `u ≥ 0`, `ends_m[0]`
/// otherwise), and `|u|` runs the grasp from `spread_m` inside the border to `spread_m` past it,
/// the border being where the pad's outer edge (`pad_half_width_m` from its centre) meets the end.
///
/// ```
/// use regrasp_sim::grasp::border_offset_m;
/// // A 200 mm object centred on the proposal, a 32 mm pad, ±30 mm.
/// let ends_m = [-0.1, 0.1];
/// assert!((border_offset_m(0.5, ends_m, 0.016, 0.03) - 0.084).abs() < 1e-12);
/// assert!((border_offset_m(1.0, ends_m, 0.016, 0.03) - 0.114).abs() < 1e-12);
/// assert!((border_offset_m(-0.0001, ends_m, 0.016, 0.03) + 0.054).abs() < 1e-5);
/// ```
pub fn border_offset_m(u: f64, ends_m: [f64; 2], pad_half_width_m: f64, spread_m: f64) -> f64 {
    at_border(
        u,
        ends_m,
        pad_half_width_m,
        (2.0 * u.abs() - 1.0) * spread_m,
    )
}

/// The offset that puts the pad's outer edge `along_m` past the border of the end that `u`'s
/// sign picks (negative: inside it).
fn at_border(u: f64, ends_m: [f64; 2], pad_half_width_m: f64, along_m: f64) -> f64 {
    if u >= 0.0 {
        ends_m[1] - pad_half_width_m + along_m
    } else {
        ends_m[0] + pad_half_width_m - along_m
    }
}

/// [`border_offset_m`] with different reaches on the two sides of the border: `|u|` runs the
/// grasp from `inside_m` inside the border (the pad's outer edge on the object, `inside_m` from
/// its end) to `past_m` past it, uniformly. Equal reaches are exactly [`border_offset_m`].
///
/// ```
/// use regrasp_sim::grasp::{border_offset_between_m, border_offset_m};
/// let ends_m = [-0.1, 0.1];
/// // From 5 mm inside the end to 25 mm past it (a 32 mm pad).
/// assert!((border_offset_between_m(0.0001, ends_m, 0.016, 0.005, 0.025) - 0.079).abs() < 1e-5);
/// assert!((border_offset_between_m(1.0, ends_m, 0.016, 0.005, 0.025) - 0.109).abs() < 1e-12);
/// assert!((border_offset_between_m(-1.0, ends_m, 0.016, 0.005, 0.025) + 0.109).abs() < 1e-12);
/// // Equal reaches give the symmetric noise.
/// let same = border_offset_between_m(0.3, ends_m, 0.016, 0.02, 0.02);
/// assert_eq!(same, border_offset_m(0.3, ends_m, 0.016, 0.02));
/// ```
pub fn border_offset_between_m(
    u: f64,
    ends_m: [f64; 2],
    pad_half_width_m: f64,
    inside_m: f64,
    past_m: f64,
) -> f64 {
    if inside_m == past_m {
        return border_offset_m(u, ends_m, pad_half_width_m, past_m);
    }
    let along_m = -inside_m + u.abs() * (inside_m + past_m);
    at_border(u, ends_m, pad_half_width_m, along_m)
}

/// The widest finger opening (up to the gripper's maximum) at `pose` that keeps both fingers
/// `margin_m` inside the bin's inner walls; at least `min_opening_m`.
pub fn clear_opening_m(
    pose: &HandPose,
    bin: &BinConfig,
    gripper: &GripperSpec,
    min_opening_m: f64,
    margin_m: f64,
) -> f64 {
    let [half_y, depth] = gripper.finger_footprint_m();
    let (s, c) = pose.yaw_rad.sin_cos();
    let a = Vector2::new(c, s);
    let l = Vector2::new(-s, c);
    let centre = Vector2::new(pose.position_m[0], pose.position_m[1]);
    let fits = |opening: f64| {
        [-1.0, 1.0].iter().all(|&sx| {
            [-1.0, 1.0].iter().all(|&sy| {
                let q = centre + a * (sx * (opening / 2.0 + depth)) + l * (sy * half_y);
                q.x.abs() < bin.inner_size_m[0] / 2.0 - margin_m
                    && q.y.abs() < bin.inner_size_m[1] / 2.0 - margin_m
            })
        })
    };
    let max = gripper.max_opening_m();
    let mut o = max;
    while o > min_opening_m && !fits(o) {
        o -= 0.002;
    }
    o.max(min_opening_m).min(max)
}

/// Wraps a yaw into `(−π/2, π/2]` (a parallel-jaw grasp is symmetric under a half turn).
fn wrap_yaw(yaw: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let mut y = yaw % pi;
    if y <= -pi / 2.0 {
        y += pi;
    }
    if y > pi / 2.0 {
        y -= pi;
    }
    y
}

/// The hand pose offset by `dy` along `y_hand` and `dz` along `z_hand`.
pub fn offset_pose(pose: &HandPose, dy_m: f64, dz_m: f64) -> HandPose {
    let (s, c) = pose.yaw_rad.sin_cos();
    HandPose {
        position_m: [
            pose.position_m[0] - s * dy_m,
            pose.position_m[1] + c * dy_m,
            pose.position_m[2] + dz_m,
        ],
        yaw_rad: pose.yaw_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_along_the_lateral_axis() {
        let p = HandPose {
            position_m: [0.0, 0.0, 0.1],
            yaw_rad: std::f64::consts::FRAC_PI_2,
        };
        // Hand x along world y, so y_hand is world −x.
        let q = offset_pose(&p, 0.01, 0.002);
        assert!((q.position_m[0] + 0.01).abs() < 1e-12);
        assert!(q.position_m[1].abs() < 1e-12);
        assert!((q.position_m[2] - 0.102).abs() < 1e-12);
    }
}
