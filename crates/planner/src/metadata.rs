//! Reading a model's `metadata.json` into a [`ModelSpec`].
//!
//! Keys read (the whole document stays available as
//! [`TorchScriptModel::metadata`](crate::TorchScriptModel::metadata)):
//! - `"preprocess"` (required): the tactile crate's [`Preprocess`](regrasp_tactile::Preprocess)
//!   (`input_hw`, `mean`, `std`, `background`, `mirror_width_px`), validated on reading;
//! - `"sensor"` (optional, default: the tactile crate's default sensor): `{"resolution_px": [H, W],
//!   "active_area_m": [h_m, w_m]}`, the geometry of the training imprints;
//! - `"input_shape"` (optional): `[C, h, w]`, checked against the preprocessing if present;
//! - `"choice_rule"` (optional): the [`ChoiceRule`](crate::ChoiceRule) the model was validated with.
//!
//! The model's input is bounded ([`MAX_INPUT_SIDE_PX`], [`MAX_INPUT_CHANNELS`]): the planner
//! allocates its candidate batch from these numbers, so a damaged `input_hw` (`[40000, 40000]`)
//! would otherwise abort the process on the first probe instead of being one error line.

use crate::model::ModelSpec;

/// The largest model input height or width, pixels (the shipped model takes 48 × 64).
pub const MAX_INPUT_SIDE_PX: usize = 2048;

/// The most input channels a model may take (the imprints are RGB).
pub const MAX_INPUT_CHANNELS: usize = 4;

/// Builds the spec from parsed metadata; the error is a one-line reason.
pub(crate) fn spec_from_metadata(meta: &serde_json::Value) -> Result<ModelSpec, String> {
    let obj = meta
        .as_object()
        .ok_or_else(|| "top level is not a JSON object".to_string())?;
    let preprocess_value = obj
        .get("preprocess")
        .ok_or_else(|| "no \"preprocess\" key".to_string())?;
    let preprocess: regrasp_tactile::Preprocess = serde_json::from_value(preprocess_value.clone())
        .map_err(|e| format!("\"preprocess\": {e}"))?;
    let sensor = match obj.get("sensor") {
        Some(v) => {
            let s: regrasp_tactile::SensorGeometry =
                serde_json::from_value(v.clone()).map_err(|e| format!("\"sensor\": {e}"))?;
            s.validate().map_err(|e| format!("\"sensor\": {e}"))?;
            s
        }
        None => regrasp_tactile::SensorGeometry::default(),
    };
    let input_chw = preprocess.image_shape();
    if preprocess.input_hw.iter().any(|&s| s > MAX_INPUT_SIDE_PX) {
        return Err(format!(
            "\"preprocess\": input_hw {:?} exceeds {MAX_INPUT_SIDE_PX} px per side",
            preprocess.input_hw
        ));
    }
    if input_chw[0] > MAX_INPUT_CHANNELS {
        return Err(format!(
            "\"preprocess\": {} channels (mean/std), at most {MAX_INPUT_CHANNELS}",
            input_chw[0]
        ));
    }
    if let Some(v) = obj.get("input_shape") {
        let shape: Vec<usize> =
            serde_json::from_value(v.clone()).map_err(|e| format!("\"input_shape\": {e}"))?;
        if shape.as_slice() != input_chw.as_slice() {
            return Err(format!(
                "\"input_shape\" {shape:?} does not match the preprocessing's {input_chw:?}"
            ));
        }
    }
    let choice_rule = obj
        .get("choice_rule")
        .map(crate::ChoiceRule::from_metadata)
        .transpose()?;
    Ok(ModelSpec {
        input_chw,
        preprocess,
        sensor,
        choice_rule,
    })
}

impl ModelSpec {
    /// The spec a model's parsed `metadata.json` describes (what [`TorchScriptModel::load`]
    /// reads: `preprocess`, `sensor`, `input_shape`, `choice_rule`), or a one-line reason it describes
    /// none.
    ///
    /// ```
    /// let meta = serde_json::json!({"preprocess": {"input_hw": [96, 128], "mean": [0.0, 0.0, 0.0],
    ///     "std": [1.0, 1.0, 1.0], "background": "none", "mirror_width_px": 15}});
    /// let spec = regrasp_planner::ModelSpec::from_metadata(&meta).unwrap();
    /// assert_eq!(spec.input_chw, [3, 96, 128]);
    /// assert!(regrasp_planner::ModelSpec::from_metadata(&serde_json::json!([1])).is_err());
    /// ```
    ///
    /// [`TorchScriptModel::load`]: crate::TorchScriptModel::load
    pub fn from_metadata(meta: &serde_json::Value) -> Result<Self, String> {
        spec_from_metadata(meta)
    }
}
