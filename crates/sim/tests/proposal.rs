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
