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
//! [`Planner::with_min_gain`]: crate::Planner::with_min_gain
//! [`Planner::with_smoothing`]: crate::Planner::with_smoothing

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
