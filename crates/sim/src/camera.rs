//! The depth camera over the bin: a pinhole camera (intrinsics as a nalgebra matrix) looking
//! straight down, rendered by ray casting the rapier scene (the gripper excluded: it is parked out
//! of view when the picture is taken), and the point cloud with normals computed from the depth
//! image alone, as a real RGB-D pipeline would.
//!
//! Camera frame: `z_cam` along the optical axis (world −z), `x_cam` = world +x, `y_cam` = world −y;
//! pixel `(u, v)` looks along `K⁻¹·(u + 0.5, v + 0.5, 1)`.

use nalgebra::{Matrix3, Vector3};
use rapier3d::prelude::*;

use crate::cell::Cell;
pub use crate::config::DepthCameraConfig;
pub use crate::depth_image::DepthImage;

impl DepthCameraConfig {
    /// The intrinsic matrix `K`.
    pub fn intrinsics(&self) -> Matrix3<f64> {
        let [w, h] = self.size_px;
        Matrix3::new(
            self.focal_px,
            0.0,
            w as f64 / 2.0,
            0.0,
            self.focal_px,
            h as f64 / 2.0,
            0.0,
            0.0,
            1.0,
        )
    }

    /// World direction (unit) of the ray through the centre of pixel `(u, v)`.
    pub fn ray_direction(&self, k_inv: &Matrix3<f64>, u: usize, v: usize) -> Vector3<f64> {
        let d_cam = k_inv * Vector3::new(u as f64 + 0.5, v as f64 + 0.5, 1.0);
        Vector3::new(d_cam.x, -d_cam.y, -d_cam.z).normalize()
    }
}

/// A point cloud in the world frame, with normals estimated from the depth image.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointCloud {
    /// Points, world frame, metres.
    pub points_m: Vec<[f64; 3]>,
    /// Unit normals (towards the camera), world frame; same order as the points.
    pub normals: Vec<[f64; 3]>,
}

/// Renders the depth image of the cell by ray casting (gripper excluded).
///
/// With `object_mesh` (the object's triangulated surface, object frame) the object is ray cast
/// through that mesh instead of its primitive colliders (same surface, ~10× faster rays).
pub fn render_depth(
    cell: &Cell,
    cam: &DepthCameraConfig,
    object_mesh: Option<&rapier3d::parry::shape::TriMesh>,
) -> DepthImage {
    let k_inv = cam
        .intrinsics()
        .try_inverse()
        .unwrap_or_else(Matrix3::identity);
    let [w, h] = cam.size_px;
    let excluded = cell.gripper_bodies();
    let object = cell.object_handles();
    let mesh_object = object.filter(|_| object_mesh.is_some()).map(|(_, c)| c);
    let object_pose = mesh_object.map(|c| *cell.world.colliders[c].position());
    let predicate = |h: ColliderHandle, c: &Collider| {
        c.parent().is_none_or(|p| !excluded.contains(&p)) && Some(h) != mesh_object
    };
    let filter = QueryFilter::default().predicate(&predicate);
    let qp = cell.world.query_pipeline_with_filter(filter);
    let origin = Vector::new(
        cam.position_m[0] as f32,
        cam.position_m[1] as f32,
        cam.position_m[2] as f32,
    );
    let mut depth_m = Vec::with_capacity(w * h);
    for v in 0..h {
        for u in 0..w {
            let d = cam.ray_direction(&k_inv, u, v);
            let ray = Ray::new(origin, Vector::new(d.x as f32, d.y as f32, d.z as f32));
            let mut hit = qp
                .cast_ray(&ray, cam.max_range_m as f32, true)
                .map(|(_, t)| t);
            if let (Some(mesh), Some(pose)) = (object_mesh, object_pose.as_ref()) {
                use rapier3d::parry::query::RayCast;
                if let Some(t) = mesh.cast_ray(pose, &ray, cam.max_range_m as f32, true) {
                    hit = Some(hit.map_or(t, |h| h.min(t)));
                }
            }
            match hit.map(|t| ((), t)) {
                // Depth along the optical axis = range · cos(angle to the axis).
                Some((_, toi)) => depth_m.push(toi * (-d.z) as f32),
                None => depth_m.push(f32::NAN),
            }
        }
    }
    DepthImage {
        size_px: cam.size_px,
        depth_m,
    }
}

/// Back-projects a depth image into a world point cloud; normals from the cross product of the
/// neighbouring points' differences (central differences, a neighbour across a depth jump of more
/// than `jump_m` is not used; pixels without two valid directions get no point).
pub fn point_cloud(depth: &DepthImage, cam: &DepthCameraConfig, jump_m: f64) -> PointCloud {
    let k_inv = cam
        .intrinsics()
        .try_inverse()
        .unwrap_or_else(Matrix3::identity);
    let [w, h] = depth.size_px;
    let c = Vector3::new(cam.position_m[0], cam.position_m[1], cam.position_m[2]);
    let point = |u: usize, v: usize| -> Option<Vector3<f64>> {
        let z = depth.depth_m[v * w + u] as f64;
        if !z.is_finite() {
            return None;
        }
        let d_cam = k_inv * Vector3::new(u as f64 + 0.5, v as f64 + 0.5, 1.0);
        let p_cam = d_cam * z;
        Some(c + Vector3::new(p_cam.x, -p_cam.y, -p_cam.z))
    };
    let mut cloud = PointCloud::default();
    for v in 0..h {
        for u in 0..w {
            let Some(p) = point(u, v) else { continue };
            let near = |q: Option<Vector3<f64>>| q.filter(|q| (q.z - p.z).abs() <= jump_m);
            let diff = |a: Option<Vector3<f64>>, b: Option<Vector3<f64>>| match (near(a), near(b)) {
                (Some(a), Some(b)) => Some(a - b),
                (Some(a), None) => Some(a - p),
                (None, Some(b)) => Some(p - b),
                (None, None) => None,
            };
            let du = diff(
                (u + 1 < w).then(|| point(u + 1, v)).flatten(),
                (u > 0).then(|| point(u - 1, v)).flatten(),
            );
            let dv = diff(
                (v + 1 < h).then(|| point(u, v + 1)).flatten(),
                (v > 0).then(|| point(u, v - 1)).flatten(),
            );
            let (Some(du), Some(dv)) = (du, dv) else {
                continue;
            };
            let mut n = du.cross(&dv);
            if n.norm() < 1e-12 {
                continue;
            }
            n = n.normalize();
            if n.z < 0.0 {
                n = -n;
            }
            cloud.points_m.push([p.x, p.y, p.z]);
            cloud.normals.push([n.x, n.y, n.z]);
        }
    }
    cloud
}
