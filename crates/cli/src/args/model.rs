//! `--model` and the tactile policy's choice rule (`--min-gain`, `--smooth-mm`), shared by `plan`
//! and `eval regrasp`.

use std::path::{Path, PathBuf};

use anyhow::bail;
use regrasp_planner::{ChoiceRule, ModelSpec, TorchScriptModel};

/// The model of `--model`, else the default one: `$REGRASP_MODEL`, the model shipped inside the
/// installed Python package (a Python host), else the repository's
/// ([`regrasp_planner::default_model_path`]). Nothing is read.
pub fn model_path(model: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(p) = model {
        return Ok(p.to_path_buf());
    }
    if std::env::var_os("REGRASP_MODEL").is_none() {
        if let Some(packaged) = crate::host::packaged_model().filter(|p| p.is_file()) {
            return Ok(packaged);
        }
    }
    Ok(regrasp_planner::default_model_path()?)
}

/// The model of `--model`, else the default one ([`model_path`]), loaded.
pub fn load_model(model: Option<&Path>) -> anyhow::Result<TorchScriptModel> {
    Ok(TorchScriptModel::load(model_path(model)?)?)
}

/// `--smooth-mm` (of `plan` and `eval regrasp`) in metres, or an error naming the flag.
fn smoothing_m_from_mm(smooth_mm: f64) -> anyhow::Result<f64> {
    if !(smooth_mm.is_finite() && smooth_mm >= 0.0) {
        bail!("--smooth-mm must be a finite non-negative length, got {smooth_mm}");
    }
    Ok(smooth_mm / 1000.0)
}

/// Where the tactile policy's choice rule came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RuleSource {
    /// `--min-gain` / `--smooth-mm` on the command line (either one; the other is 0).
    Options,
    /// The model's metadata (`choice_rule`).
    Model,
    /// Neither: the paper's plain argmax.
    Argmax,
}

/// The rule `--min-gain` / `--smooth-mm` give (either one; the other then 0), None when neither
/// is given; an impossible value is an error naming the flag. Cheap: commands call it before
/// loading anything, to fail fast.
pub fn rule_options(
    min_gain: Option<f32>,
    smooth_mm: Option<f64>,
) -> anyhow::Result<Option<ChoiceRule>> {
    if min_gain.is_none() && smooth_mm.is_none() {
        return Ok(None);
    }
    let min_gain = min_gain.unwrap_or(0.0);
    if !(min_gain.is_finite() && (0.0..1.0).contains(&min_gain)) {
        bail!("--min-gain must be in [0, 1), got {min_gain}");
    }
    let smoothing_m = smoothing_m_from_mm(smooth_mm.unwrap_or(0.0))?;
    Ok(Some(
        ChoiceRule::new(min_gain, smoothing_m).map_err(anyhow::Error::msg)?,
    ))
}

/// The tactile policy's choice rule: the options' ([`rule_options`]) when either is given,
/// else the rule the model states in its metadata, else the paper's plain argmax.
pub fn choice_rule(
    min_gain: Option<f32>,
    smooth_mm: Option<f64>,
    spec: &ModelSpec,
) -> anyhow::Result<(ChoiceRule, RuleSource)> {
    Ok(
        match (rule_options(min_gain, smooth_mm)?, &spec.choice_rule) {
            (Some(rule), _) => (rule, RuleSource::Options),
            (None, Some(rule)) => (rule.clone(), RuleSource::Model),
            (None, None) => (ChoiceRule::ARGMAX, RuleSource::Argmax),
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(rule: Option<ChoiceRule>) -> ModelSpec {
        let mut spec = ModelSpec::new(
            regrasp_tactile::Preprocess::identity([4, 4], 3).unwrap(),
            regrasp_tactile::SensorGeometry::default(),
        );
        spec.choice_rule = rule;
        spec
    }

    #[test]
    fn options_beat_the_model_which_beats_the_argmax() {
        let model_rule = ChoiceRule::new(0.05, 0.010).unwrap();
        let with_rule = spec(Some(model_rule.clone()));
        assert_eq!(
            choice_rule(None, None, &with_rule).unwrap(),
            (model_rule, RuleSource::Model)
        );
        assert_eq!(
            choice_rule(None, None, &spec(None)).unwrap(),
            (ChoiceRule::ARGMAX, RuleSource::Argmax)
        );
        let (rule, source) = choice_rule(Some(0.0), None, &with_rule).unwrap();
        assert!(rule.is_argmax() && source == RuleSource::Options);
        let (rule, _) = choice_rule(None, Some(5.0), &with_rule).unwrap();
        assert_eq!((rule.min_gain, rule.smoothing_m), (0.0, 0.005));
        assert!(choice_rule(Some(1.0), None, &with_rule).is_err());
        assert!(choice_rule(None, Some(f64::NAN), &with_rule).is_err());
    }
}
