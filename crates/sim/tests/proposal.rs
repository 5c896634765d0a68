//! The grasp proposal against synthetic point clouds.

use regrasp_sim::camera::PointCloud;
use regrasp_sim::cell::CellConfig;
use regrasp_sim::grasp::{offset_pose, propose};

/// The top face (20 mm up) of a T-shaped object in the bin's centre, long axis at `angle_rad`:
/// a 26 mm wide bar from −60 to +100 mm along its axis and a 50 mm wide head from +100 to
/// +140 mm, so the cloud's centroid is off the bar's middle and the two ends are at different
/// distances from it. Points every 2 mm, normals up.
fn t_shape(angle_rad: f64) -> PointCloud {
    let (s, c) = angle_rad.sin_cos();
    let mut cloud = PointCloud {
        points_m: Vec::new(),
        normals: Vec::new(),
    };
    for i in 0..=100 {
        let along = -0.06 + 0.002 * i as f64;
        let half_w = if along > 0.1 { 0.025 } else { 0.013 };
        let mut across = -half_w;
        while across <= half_w + 1e-9 {
            cloud
                .points_m
                .push([c * along - s * across, s * along + c * across, 0.02]);
            cloud.normals.push([0.0, 0.0, 1.0]);
            across += 0.002;
        }
    }
    cloud
}

/// Regression: the ends were measured along the candidate yaw's lateral axis, but the hand's
/// yaw is that yaw wrapped into (−π/2, π/2]; where the wrap added a half turn the ends came out
/// mirrored, and border noise placed the pads past the short end of an asymmetric object (a
/// miss) when it meant its long one.
#[test]
fn lateral_ends_lie_along_the_hands_y_axis_at_every_yaw() {
    let cfg = CellConfig::builtin().unwrap();
    for k in 0..24 {
        let angle_rad = std::f64::consts::PI * k as f64 / 12.0;
        let cloud = t_shape(angle_rad);
        let p = propose(&cloud, &cfg.bin, &cfg.gripper, &cfg.proposal).unwrap();
        let hand = p.grasp.world_from_hand;
        let (s, c) = hand.yaw_rad.sin_cos();
        let along_y_hand =
            |q: &[f64; 3]| (q[0] - hand.position_m[0]) * -s + (q[1] - hand.position_m[1]) * c;
        let lo = cloud
            .points_m
            .iter()
            .map(along_y_hand)
            .fold(f64::MAX, f64::min);
        let hi = cloud
            .points_m
            .iter()
            .map(along_y_hand)
            .fold(f64::MIN, f64::max);
        let [end_lo, end_hi] = p.lateral_ends_m;
        assert!(
            (end_lo - lo).abs() < 1e-9 && (end_hi - hi).abs() < 1e-9,
            "object at {:.0}°: ends {:?}, along y_hand [{lo:.4}, {hi:.4}]",
            angle_rad.to_degrees(),
            p.lateral_ends_m
        );
        // The two ends are unequal (the head side is further from the centroid), and moving
        // the hand by an end puts its centre over that end of the object.
        assert!((end_hi + end_lo).abs() > 0.01, "{:?}", p.lateral_ends_m);
        let at_end = offset_pose(&hand, end_hi, 0.0);
        let nearest_m = cloud
            .points_m
            .iter()
            .map(|q| {
                ((q[0] - at_end.position_m[0]).powi(2) + (q[1] - at_end.position_m[1]).powi(2))
                    .sqrt()
            })
            .fold(f64::MAX, f64::min);
        assert!(
            nearest_m < 0.03,
            "no object point near the +y end: {nearest_m} m"
        );
    }
}

/// The top face (`height_m` up) of a mallet-like outline in the bin's centre, along x: a handle
/// `handle_w_m` wide from −140 to +60 mm and a head `head_len_m` long (across, along y) and
/// `head_w_m` wide (along x) from +60 mm. Points every 2 mm, normals up.
fn hammer_like(handle_w_m: f64, head_len_m: f64, head_w_m: f64) -> PointCloud {
    let mut cloud = PointCloud {
        points_m: Vec::new(),
        normals: Vec::new(),
    };
    let mut push = |x: f64, y: f64| {
        cloud.points_m.push([x, y, 0.024]);
        cloud.normals.push([0.0, 0.0, 1.0]);
    };
    let mut x = -0.14;
    while x < 0.06 {
        let mut y = -handle_w_m / 2.0;
        while y <= handle_w_m / 2.0 + 1e-9 {
            push(x, y);
            y += 0.002;
        }
        x += 0.002;
    }
    let mut x = 0.06;
    while x <= 0.06 + head_w_m + 1e-9 {
        let mut y = -head_len_m / 2.0;
        while y <= head_len_m / 2.0 + 1e-9 {
            push(x, y);
            y += 0.002;
        }
        x += 0.002;
    }
    cloud
}

/// Regression (issue 22): a mallet whose cloud centroid lies on its wide head got "no grasp
/// proposal", though its handle is an easy grasp: the band now slides along the object.
#[test]
fn a_mallet_is_grasped_by_its_handle_beside_the_head() {
    let cfg = CellConfig::builtin().unwrap();
    let cloud = hammer_like(0.024, 0.13, 0.09);
    let p = propose(&cloud, &cfg.bin, &cfg.gripper, &cfg.proposal).unwrap();
    let hand = p.grasp.world_from_hand;
    assert!(p.band_offset_m.abs() > 0.005, "{p:?}");
    // On the handle (x < 60 mm), closing across it: the opening is the handle's 24 mm plus
    // the clearances.
    assert!(hand.position_m[0] < 0.06 - 0.01, "{hand:?}");
    assert!(
        (p.grasp.width_m - (0.024 + 2.0 * cfg.proposal.clearance_m)).abs() < 0.005,
        "{p:?}"
    );
    // The ends are relative to the band: the hand moved by them lands on the object's ends.
    let (s, c) = hand.yaw_rad.sin_cos();
    let along = |q: &[f64; 3]| (q[0] - hand.position_m[0]) * -s + (q[1] - hand.position_m[1]) * c;
    let lo = cloud.points_m.iter().map(along).fold(f64::MAX, f64::min);
    let hi = cloud.points_m.iter().map(along).fold(f64::MIN, f64::max);
    assert!((p.lateral_ends_m[0] - lo).abs() < 1e-9 && (p.lateral_ends_m[1] - hi).abs() < 1e-9);
}

/// A hammer's small head leaves the cloud's centroid on its handle: the band through the
/// centroid is taken, as before the slide existed.
#[test]
fn a_hammer_is_grasped_through_its_centroid() {
    let cfg = CellConfig::builtin().unwrap();
    let cloud = hammer_like(0.024, 0.10, 0.025);
    let p = propose(&cloud, &cfg.bin, &cfg.gripper, &cfg.proposal).unwrap();
    assert_eq!(p.band_offset_m, 0.0, "{p:?}");
}

/// An object with no feasible band anywhere (a slab wider than the stroke in every direction)
/// still gets the one-line reason.
#[test]
fn no_band_anywhere_is_still_an_error() {
    let cfg = CellConfig::builtin().unwrap();
    let mut cloud = PointCloud {
        points_m: Vec::new(),
        normals: Vec::new(),
    };
    for i in 0..=90 {
        for j in 0..=70 {
            cloud
                .points_m
                .push([-0.09 + 0.002 * i as f64, -0.07 + 0.002 * j as f64, 0.02]);
            cloud.normals.push([0.0, 0.0, 1.0]);
        }
    }
    let err = propose(&cloud, &cfg.bin, &cfg.gripper, &cfg.proposal).unwrap_err();
    assert!(err.contains("no band"), "{err}");
}

/// The mallet and the hammer as URDFs in the cell: dropped into the bin, seen by the depth
/// camera, proposed and grasped (issue 22: the mallet got "no grasp proposal" before).
#[test]
fn mallet_and_hammer_urdfs_get_proposals_in_the_cell() {
    let cfg = CellConfig::builtin().unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    for name in ["mallet", "hammer"] {
        let spec =
            regrasp_sim::objects::ObjectSpec::from_urdf_file(&dir.join(format!("{name}.urdf")))
                .unwrap();
        for index in 0..3 {
            let ep = regrasp_sim::episode::Episode::new(&cfg, &spec, 1, index)
                .unwrap_or_else(|e| panic!("{name} #{index}: {e}"));
            let p = ep.proposal();
            // Both close across the 24 mm handle.
            assert!(p.grasp.width_m < 0.06, "{name} #{index}: {p:?}");
            if name == "mallet" {
                assert!(p.band_offset_m.abs() > 0.005, "{name} #{index}: {p:?}");
            }
        }
    }
}
