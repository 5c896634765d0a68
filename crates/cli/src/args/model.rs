//! `--model` and the tactile policy's `--smooth-mm`, shared by `plan` and `eval regrasp`.

use std::path::Path;

use anyhow::bail;
use regrasp_planner::TorchScriptModel;

/// The model of `--model`, else the default one.
pub fn load_model(model: Option<&Path>) -> anyhow::Result<TorchScriptModel> {
    let path = match model {
        Some(p) => p.to_path_buf(),
        None => regrasp_planner::default_model_path()?,
    };
    Ok(TorchScriptModel::load(&path)?)
}

/// `--smooth-mm` (of `plan` and `eval regrasp`) in metres, or an error naming the flag.
pub fn smoothing_m_from_mm(smooth_mm: f64) -> anyhow::Result<f64> {
    if !(smooth_mm.is_finite() && smooth_mm >= 0.0) {
        bail!("--smooth-mm must be a finite non-negative length, got {smooth_mm}");
    }
    Ok(smooth_mm / 1000.0)
}
