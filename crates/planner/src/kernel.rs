//! The planner's uses of the tactile kernels, in one place: the candidate batch kernel, the
//! contact centroid and the imprint similarity.

use regrasp_tactile::{
    candidate_batch_into, BackgroundMode, Image, PadImages, Preprocess, SensorGeometry,
};

use crate::imprints::GraspImprints;
use crate::PlannerError;

/// Writes the `N×2×C×h×w` candidate tensor into `out`.
pub(crate) fn fill_candidate_tensor(
    imprints: &GraspImprints<'_>,
    geometry: &SensorGeometry,
    preprocess: &Preprocess,
    motions_in_hand_m: &[[f64; 2]],
    out: &mut [f32],
) -> Result<(), PlannerError> {
    let pads = PadImages {
        left: imprints.left.view(),
        right: imprints.right.view(),
    };
    let backgrounds = match (
        preprocess.background,
        imprints.background_left,
        imprints.background_right,
    ) {
        (BackgroundMode::Subtract, Some(left), Some(right)) => Some(PadImages {
            left: left.view(),
            right: right.view(),
        }),
        (BackgroundMode::Subtract, _, _) => {
            return Err(PlannerError::InvalidParameter {
                name: "background",
                reason: "the model subtracts a no-contact background: give one per pad".into(),
            })
        }
        (_, _, _) => None,
    };
    candidate_batch_into(
        geometry,
        preprocess,
        pads,
        backgrounds,
        motions_in_hand_m,
        out,
    )?;
    Ok(())
}

/// Normalised cross-correlation (Pearson correlation over all pixels and channels) of two
/// imprints, each taken relative to its background when one is given (so that the static
/// illumination pattern of the gel does not count as similarity). In [−1, 1]; two constant images
/// give 1 if equal and 0 otherwise.
///
/// The eval uses it to measure the paper's second approximation: how close the simulated imprint
/// (shift + mirror) is to the imprint actually recorded after the motion.
///
/// ```
/// use regrasp_tactile::Image;
/// let a = Image::from_vec(1, 4, 1, vec![0, 10, 20, 30]).unwrap();
/// let b = Image::from_vec(1, 4, 1, vec![5, 25, 45, 65]).unwrap();
/// let r = regrasp_planner::imprint_similarity(&a, None, &b, None).unwrap();
/// assert!((r - 1.0).abs() < 1e-12);
/// ```
pub fn imprint_similarity(
    a: &Image,
    background_a: Option<&Image>,
    b: &Image,
    background_b: Option<&Image>,
) -> Result<f64, PlannerError> {
    for other in [Some(b), background_a, background_b].into_iter().flatten() {
        if other.shape() != a.shape() {
            return Err(
                regrasp_tactile::TactileError::ShapeMismatch(a.shape(), other.shape()).into(),
            );
        }
    }
    let values = |img: &Image, bg: Option<&Image>| -> Vec<f64> {
        match bg {
            Some(bg) => img
                .as_bytes()
                .iter()
                .zip(bg.as_bytes())
                .map(|(&x, &y)| f64::from(x) - f64::from(y))
                .collect(),
            None => img.as_bytes().iter().map(|&x| f64::from(x)).collect(),
        }
    };
    let (xa, xb) = (values(a, background_a), values(b, background_b));
    let n = xa.len().max(1) as f64;
    let mean_a = xa.iter().sum::<f64>() / n;
    let mean_b = xb.iter().sum::<f64>() / n;
    let (mut cov, mut var_a, mut var_b) = (0.0, 0.0, 0.0);
    for (&p, &q) in xa.iter().zip(&xb) {
        let (dp, dq) = (p - mean_a, q - mean_b);
        cov += dp * dq;
        var_a += dp * dp;
        var_b += dq * dq;
    }
    if var_a == 0.0 || var_b == 0.0 {
        return Ok(if xa == xb { 1.0 } else { 0.0 });
    }
    Ok((cov / (var_a.sqrt() * var_b.sqrt())).clamp(-1.0, 1.0))
}
