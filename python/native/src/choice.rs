//! Python bindings of the planner's choice rule (`regrasp_planner::ChoiceRule`), so that the
//! offline replay of the choice (`regrasp eval choice`, training's planner check) chooses by the
//! same code as the planner.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use regrasp_planner::{ChoiceRule, HandMotion};

fn motions(motions_m: &[[f64; 2]]) -> PyResult<Vec<HandMotion>> {
    motions_m
        .iter()
        .enumerate()
        .map(|(k, &[dy_m, dz_m])| {
            if dy_m.is_finite() && dz_m.is_finite() {
                Ok(HandMotion::new(dy_m, dz_m))
            } else {
                Err(PyValueError::new_err(format!(
                    "motions_m: motion {k} is not finite ({dy_m}, {dz_m})"
                )))
            }
        })
        .collect()
}

fn rule(min_gain: f32, smooth_mm: f64) -> PyResult<ChoiceRule> {
    ChoiceRule::new(min_gain, smooth_mm / 1000.0).map_err(PyValueError::new_err)
}

/// The index of the candidate the planner's choice rule picks: `motions_m` (K × 2, hand-frame
/// `(dy, dz)`, metres), one predicted quality per candidate, the rule's `min_gain` and
/// `smooth_mm`, and optionally which candidates may be chosen (`allowed`, K booleans; the zero
/// motion always may). Raises `ValueError` with a one-line reason for bad input.
#[pyfunction]
#[pyo3(signature = (motions_m, quality, min_gain = 0.0, smooth_mm = 0.0, allowed = None))]
fn choose_candidate(
    motions_m: Vec<[f64; 2]>,
    quality: Vec<f32>,
    min_gain: f32,
    smooth_mm: f64,
    allowed: Option<Vec<bool>>,
) -> PyResult<usize> {
    let candidates = motions(&motions_m)?;
    rule(min_gain, smooth_mm)?
        .choose(&candidates, &quality, allowed.as_deref())
        .map_err(PyValueError::new_err)
}

/// The qualities smoothed over the motions as the planner's `--smooth-mm` does (Gaussian of
/// standard deviation `smooth_mm` over the distance between motions; the qualities themselves
/// for 0).
#[pyfunction]
fn smooth_over_motions(
    motions_m: Vec<[f64; 2]>,
    quality: Vec<f32>,
    smooth_mm: f64,
) -> PyResult<Vec<f32>> {
    let candidates = motions(&motions_m)?;
    if quality.len() != candidates.len() {
        return Err(PyValueError::new_err(format!(
            "{} qualities for {} motions",
            quality.len(),
            candidates.len()
        )));
    }
    let rule = rule(0.0, smooth_mm)?;
    Ok(regrasp_planner::smooth_over_motions(
        &candidates,
        &quality,
        rule.smoothing_m,
    ))
}

/// Registers the functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(choose_candidate, m)?)?;
    m.add_function(wrap_pyfunction!(smooth_over_motions, m)?)?;
    Ok(())
}
