//! The episode's reset: the object dropped at a random pose drawn from the episode's generator,
//! then left to settle on the bin floor (with rolling resistance while it settles).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier3d::math::{Pose, Rotation, Vector};

use crate::cell::Cell;
use crate::objects::ObjectSpec;

/// Drops the object at a random pose from the generator and lets it settle.
pub(super) fn drop_object(cell: &mut Cell, object: &ObjectSpec, rng: &mut ChaCha8Rng) {
    // Uniform random rotation (Shoemake).
    let (u1, u2, u3): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
    let tau = std::f64::consts::TAU;
    let q = Rotation::from_xyzw(
        ((1.0 - u1).sqrt() * (tau * u2).sin()) as f32,
        ((1.0 - u1).sqrt() * (tau * u2).cos()) as f32,
        (u1.sqrt() * (tau * u3).sin()) as f32,
        (u1.sqrt() * (tau * u3).cos()) as f32,
    )
    .normalize();
    let x: f64 = rng.random_range(-0.04..=0.04);
    let y: f64 = rng.random_range(-0.04..=0.04);
    let radius = {
        let s = object.size_m();
        0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt()
    };
    let pose = Pose::from_parts(Vector::new(x as f32, y as f32, (radius + 0.01) as f32), q);
    cell.add_object(object, pose);
    // Rolling resistance while settling (a cylinder on a rigid floor would roll for seconds).
    cell.set_object_damping(2.0, 2.0);
    let dt = cell.config().dt_s;
    let mut calm = 0.0;
    let mut t = 0.0;
    while t < 2.0 {
        cell.step();
        t += dt;
        let (v, w) = cell.object_speed().unwrap_or((0.0, 0.0));
        calm = if v < 0.005 && w < 0.05 {
            calm + dt
        } else {
            0.0
        };
        if t > 0.3 && calm >= 0.1 {
            break;
        }
    }
    cell.set_object_damping(0.0, 0.0);
}
