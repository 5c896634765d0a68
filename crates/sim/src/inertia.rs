//! Mass properties of an object description: the inertia the collision geometry implies, and the
//! check that a given inertia tensor is one a rigid body can have.

use rapier3d::math::Pose;
use rapier3d::parry::mass_properties::MassProperties;
use rapier3d::parry::shape::SharedShape;

/// Whether a symmetric inertia tensor (kg·m²) is one a rigid body can have: finite, every
/// principal moment positive, and none larger than the sum of the other two (the triangle
/// inequality, within a relative 1e-6). The error says which condition fails.
pub(crate) fn physical_inertia(inertia: &[[f64; 3]; 3]) -> Result<(), String> {
    if inertia.iter().flatten().any(|x| !x.is_finite()) {
        return Err("inertia is not finite".into());
    }
    let m = nalgebra::Matrix3::from_fn(|a, b| 0.5 * (inertia[a][b] + inertia[b][a]));
    let mut moments: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
    moments.sort_by(f64::total_cmp);
    let [small, mid, large] = [moments[0], moments[1], moments[2]];
    if small <= 0.0 {
        return Err(format!(
            "non-physical inertia (principal moments {small:.3e}, {mid:.3e}, {large:.3e} kg m²: not all positive)"
        ));
    }
    if large > (small + mid) * (1.0 + 1e-6) {
        return Err(format!(
            "non-physical inertia (principal moments {small:.3e}, {mid:.3e}, {large:.3e} kg m²: the largest exceeds the sum of the other two)"
        ));
    }
    Ok(())
}

/// The inertia tensor about `com` (object frame, kg·m²) of `parts` at uniform density, scaled
/// to `mass_kg`; zero when the parts have no volume.
pub(crate) fn shape_inertia(
    parts: &[(Pose, SharedShape)],
    mass_kg: f64,
    com: [f64; 3],
) -> [[f64; 3]; 3] {
    let mut total = MassProperties::default();
    for (pose, shape) in parts {
        total += shape.mass_properties(1.0).transform_by(pose);
    }
    if total.mass() <= 0.0 {
        return [[0.0; 3]; 3];
    }
    let scale = mass_kg / total.mass() as f64;
    let m = total.reconstruct_inertia_matrix();
    let c = total.local_com;
    let d = [
        c.x as f64 - com[0],
        c.y as f64 - com[1],
        c.z as f64 - com[2],
    ];
    let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            let delta = if a == b { 1.0 } else { 0.0 };
            m.col(b)[a] as f64 * scale + mass_kg * (d2 * delta - d[a] * d[b])
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_what_no_rigid_body_has() {
        let diag = |a: f64, b: f64, c: f64| [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
        assert!(physical_inertia(&diag(1.0, 1.0, 1.0)).is_ok());
        assert!(
            physical_inertia(&diag(1.0, 1.0, 2.0)).is_ok(),
            "a thin disc is on the bound"
        );
        let err = physical_inertia(&diag(1.0, 1.0, 0.0)).unwrap_err();
        assert!(err.contains("not all positive"), "{err}");
        let err = physical_inertia(&diag(1.0, 1.0, 2.5)).unwrap_err();
        assert!(err.contains("exceeds the sum"), "{err}");
        assert!(physical_inertia(&diag(f64::NAN, 1.0, 1.0)).is_err());
    }
}
