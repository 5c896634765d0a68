//! The tactile policy's choice rule: how the predicted qualities of the candidates become one
//! motion.
//!
//! The paper's rule is the plain argmax ([`ChoiceRule::ARGMAX`]). Two options regularise it: a
//! minimum predicted gain before the hand moves at all ([`Planner::with_min_gain`]) and a Gaussian
//! smoothing of the qualities over the candidate motions ([`Planner::with_smoothing`]). The values
//! suit a given model, so a model may carry the rule it was validated with in its
//! `metadata.json` (key `"choice_rule"`, e.g. `{"min_gain": 0.05, "smooth_mm": 10, "chosen_on":
//! "..."}`); `regrasp plan` and `regrasp eval regrasp` use it unless `--min-gain` /
//! `--smooth-mm` are given.
//!
//! [`ChoiceRule::choose`] is the rule itself, the one code path of the planner and of the
//! offline replay in Python.
//!
//! [`Planner::with_min_gain`]: crate::Planner::with_min_gain
//! [`Planner::with_smoothing`]: crate::Planner::with_smoothing

use crate::HandMotion;

/// The tactile policy's choice rule.
#[derive(Clone, Debug, PartialEq)]
pub struct ChoiceRule {
    /// Keep the grasp unless the best candidate's (smoothed) predicted quality beats keeping it by
    /// at least this much; in [0, 1).
    pub min_gain: f32,
    /// Standard deviation of the Gaussian that smooths the qualities over the motions, metres
    /// (0: none).
    pub smoothing_m: f64,
    /// Where the values were chosen (free text from the model's metadata; empty if not stated).
    pub chosen_on: String,
}

impl ChoiceRule {
    /// The paper's plain argmax over every candidate.
    pub const ARGMAX: ChoiceRule = ChoiceRule {
        min_gain: 0.0,
        smoothing_m: 0.0,
        chosen_on: String::new(),
    };

    /// A rule from its two values, validated.
    ///
    /// ```
    /// use regrasp_planner::ChoiceRule;
    /// let rule = ChoiceRule::new(0.05, 0.010).unwrap();
    /// assert!(!rule.is_argmax());
    /// assert!(ChoiceRule::new(1.5, 0.0).is_err());
    /// assert!(ChoiceRule::ARGMAX.is_argmax());
    /// ```
    pub fn new(min_gain: f32, smoothing_m: f64) -> Result<Self, String> {
        if !(min_gain.is_finite() && (0.0..1.0).contains(&min_gain)) {
            return Err(format!("min_gain must be in [0, 1), got {min_gain}"));
        }
        if !(smoothing_m.is_finite() && smoothing_m >= 0.0) {
            return Err(format!(
                "smoothing must be finite and >= 0, got {smoothing_m} m"
            ));
        }
        Ok(Self {
            min_gain,
            smoothing_m,
            chosen_on: String::new(),
        })
    }

    /// Whether this is the paper's plain argmax (no minimum gain, no smoothing).
    pub fn is_argmax(&self) -> bool {
        self.min_gain == 0.0 && self.smoothing_m == 0.0
    }

    /// Reads a rule from the `"choice_rule"` value of a model's metadata: an object with
    /// `min_gain` (number in [0, 1)), `smooth_mm` (number >= 0) and optionally `chosen_on`
    /// (string). The error is a one-line reason.
    pub(crate) fn from_metadata(value: &serde_json::Value) -> Result<Self, String> {
        let obj = value
            .as_object()
            .ok_or_else(|| "\"choice_rule\" is not a JSON object".to_string())?;
        let number = |key: &str| -> Result<f64, String> {
            obj.get(key)
                .ok_or_else(|| format!("\"choice_rule\" has no \"{key}\""))?
                .as_f64()
                .ok_or_else(|| format!("\"choice_rule\".\"{key}\" is not a number"))
        };
        let min_gain = number("min_gain")?;
        let smooth_mm = number("smooth_mm")?;
        let mut rule = Self::new(min_gain as f32, smooth_mm / 1000.0)
            .map_err(|e| format!("\"choice_rule\": {e}"))?;
        if let Some(v) = obj.get("chosen_on") {
            rule.chosen_on = v
                .as_str()
                .ok_or_else(|| "\"choice_rule\".\"chosen_on\" is not a string".to_string())?
                .to_string();
        }
        Ok(rule)
    }
}

impl Default for ChoiceRule {
    fn default() -> Self {
        Self::ARGMAX
    }
}

impl ChoiceRule {
    /// The index of the candidate this rule chooses, given one predicted quality per candidate
    /// (`quality`, in candidate order) and optionally which candidates may be chosen (`allowed`;
    /// the zero motion always may): the candidates are ranked by their qualities smoothed over
    /// the motions ([`smooth_over_motions`]), best first, ties to the smaller motion and then to
    /// the earlier candidate; the best allowed one is chosen, unless the zero motion is a
    /// candidate and the best beats it by less than `min_gain`. The planner's tactile policy
    /// chooses exactly this way; `regrasp eval choice` and training's planner replay call it
    /// through `regrasp._native.choose_candidate`.
    ///
    /// ```
    /// use regrasp_planner::{ChoiceRule, HandMotion};
    /// let line: Vec<HandMotion> = (-1..=1).map(|k| HandMotion::new(0.01 * k as f64, 0.0)).collect();
    /// let quality = [0.2, 0.5, 0.58];
    /// assert_eq!(ChoiceRule::ARGMAX.choose(&line, &quality, None).unwrap(), 2);
    /// // A gain of 0.08 over keeping the grasp is below a 0.1 minimum: keep (the zero motion).
    /// let rule = ChoiceRule::new(0.1, 0.0).unwrap();
    /// assert_eq!(rule.choose(&line, &quality, None).unwrap(), 1);
    /// assert!(ChoiceRule::ARGMAX.choose(&line, &[0.1, f32::NAN, 0.2], None).is_err());
    /// ```
    ///
    /// # Errors
    /// A one-line reason for no candidates, lengths that differ or a quality that is not
    /// finite.
    pub fn choose(
        &self,
        candidates: &[HandMotion],
        quality: &[f32],
        allowed: Option<&[bool]>,
    ) -> Result<usize, String> {
        if candidates.is_empty() {
            return Err("no candidates to choose from".into());
        }
        if quality.len() != candidates.len() {
            return Err(format!(
                "{} qualities for {} candidates",
                quality.len(),
                candidates.len()
            ));
        }
        if let Some(k) = quality.iter().position(|q| !q.is_finite()) {
            return Err(format!("quality {k} is not finite ({})", quality[k]));
        }
        let all = vec![true; candidates.len()];
        let allowed = match allowed {
            Some(a) if a.len() != candidates.len() => {
                return Err(format!(
                    "{} allowed flags for {} candidates",
                    a.len(),
                    candidates.len()
                ))
            }
            Some(a) => a,
            None => &all,
        };
        let score = smooth_over_motions(candidates, quality, self.smoothing_m);
        let order = rank_order(candidates, &score);
        Ok(pick(candidates, &score, &order, allowed, self.min_gain))
    }
}

/// The candidates' indices best first by `score`; ties → smaller |motion|, then input order.
pub(crate) fn rank_order(candidates: &[HandMotion], score: &[f32]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| {
        score[b]
            .total_cmp(&score[a])
            .then(candidates[a].norm_m().total_cmp(&candidates[b].norm_m()))
            .then(a.cmp(&b))
    });
    order
}

/// The chosen index: the first allowed candidate of `order` (the zero motion is always
/// allowed; the first of `order` if none is), or the zero motion when it is a candidate and
/// that one's score beats it by less than `min_gain`.
pub(crate) fn pick(
    candidates: &[HandMotion],
    score: &[f32],
    order: &[usize],
    allowed: &[bool],
    min_gain: f32,
) -> usize {
    let best = order
        .iter()
        .copied()
        .find(|&k| allowed[k] || candidates[k].is_zero())
        .unwrap_or(order[0]);
    match order.iter().copied().find(|&k| candidates[k].is_zero()) {
        Some(keep) if score[best] - score[keep] < min_gain => keep,
        _ => best,
    }
}

/// Each candidate's quality replaced by the Gaussian-kernel-weighted mean (standard deviation
/// `sigma_m`, over the distance between motions) of all candidates' qualities; the qualities
/// themselves when `sigma_m` is 0 (see
/// [`Planner::with_smoothing`](crate::Planner::with_smoothing)). `quality` holds one value per
/// candidate, in candidate order.
///
/// ```
/// use regrasp_planner::{smooth_over_motions, HandMotion};
/// let line: Vec<HandMotion> = (-1..=1).map(|k| HandMotion::new(0.006 * k as f64, 0.0)).collect();
/// // A lone spike is spread over its neighbours; a constant line stays constant.
/// let spiky = smooth_over_motions(&line, &[0.0, 0.9, 0.0], 0.005);
/// assert!(spiky[1] < 0.9 && spiky[0] > 0.0 && (spiky[0] - spiky[2]).abs() < 1e-6);
/// let flat = smooth_over_motions(&line, &[0.4; 3], 0.005);
/// assert!(flat.iter().all(|q| (q - 0.4).abs() < 1e-6));
/// assert_eq!(smooth_over_motions(&line, &[0.1, 0.2, 0.3], 0.0), vec![0.1, 0.2, 0.3]);
/// ```
pub fn smooth_over_motions(candidates: &[HandMotion], quality: &[f32], sigma_m: f64) -> Vec<f32> {
    debug_assert_eq!(candidates.len(), quality.len(), "one quality per candidate");
    if sigma_m <= 0.0 {
        return quality.to_vec();
    }
    let two_var_m2 = 2.0 * sigma_m * sigma_m;
    candidates
        .iter()
        .map(|a| {
            let (mut sum, mut weight) = (0.0_f64, 0.0_f64);
            for (b, &q) in candidates.iter().zip(quality) {
                let (dy_m, dz_m) = (a.dy_m - b.dy_m, a.dz_m - b.dz_m);
                let w = (-(dy_m * dy_m + dz_m * dz_m) / two_var_m2).exp();
                sum += w * f64::from(q);
                weight += w;
            }
            (sum / weight) as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_metadata_form() {
        let v = serde_json::json!({"min_gain": 0.05, "smooth_mm": 10, "chosen_on": "dense train"});
        let rule = ChoiceRule::from_metadata(&v).unwrap();
        assert_eq!(rule.min_gain, 0.05);
        assert!((rule.smoothing_m - 0.010).abs() < 1e-12);
        assert_eq!(rule.chosen_on, "dense train");
    }

    #[test]
    fn refuses_bad_values_with_a_reason() {
        for (v, needle) in [
            (serde_json::json!(3), "not a JSON object"),
            (serde_json::json!({"smooth_mm": 1}), "no \"min_gain\""),
            (
                serde_json::json!({"min_gain": 1.0, "smooth_mm": 1}),
                "min_gain",
            ),
            (
                serde_json::json!({"min_gain": 0.1, "smooth_mm": -1}),
                "smoothing",
            ),
            (
                serde_json::json!({"min_gain": "a", "smooth_mm": 1}),
                "not a number",
            ),
            (
                serde_json::json!({"min_gain": 0.1, "smooth_mm": 1, "chosen_on": 4}),
                "not a string",
            ),
        ] {
            let err = ChoiceRule::from_metadata(&v).unwrap_err();
            assert!(err.contains(needle), "{v}: {err}");
        }
    }
}
