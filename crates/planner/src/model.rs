//! The grasp-quality model interface and the candidate batch it scores.

use crate::PlannerError;

/// A batch of `count` candidate imprint pairs, stored as one `count × 2 × C × H × W` float32
/// buffer (pad axis: left, right), already preprocessed for the model. It owns its buffer so that
/// the TorchScript bridge can hand it to numpy/torch without copying.
#[derive(Clone, Debug, PartialEq)]
pub struct CandidateTensor {
    data: Vec<f32>,
    count: usize,
    chw: [usize; 3],
}

impl CandidateTensor {
    /// A zero-filled batch of `count` pairs of `C × H × W` images.
    ///
    /// ```
    /// let b = regrasp_planner::CandidateTensor::zeros(11, [3, 96, 128]);
    /// assert_eq!(b.as_slice().len(), 11 * 2 * 3 * 96 * 128);
    /// ```
    pub fn zeros(count: usize, chw: [usize; 3]) -> Self {
        Self {
            data: vec![0.0; count * 2 * chw.iter().product::<usize>()],
            count,
            chw,
        }
    }

    /// Wraps a filled buffer, checking its length.
    pub fn from_vec(data: Vec<f32>, count: usize, chw: [usize; 3]) -> Result<Self, PlannerError> {
        let expected = count * 2 * chw.iter().product::<usize>();
        if data.len() != expected {
            return Err(PlannerError::InvalidParameter {
                name: "batch",
                reason: format!(
                    "buffer of {} floats, but {count}×2×{}×{}×{} needs {expected}",
                    data.len(),
                    chw[0],
                    chw[1],
                    chw[2]
                ),
            });
        }
        Ok(Self { data, count, chw })
    }

    /// Number of candidate pairs `N`.
    pub fn count(&self) -> usize {
        self.count
    }

    /// `[C, H, W]` of one image.
    pub fn chw(&self) -> [usize; 3] {
        self.chw
    }

    /// Floats in one image (`C·H·W`).
    pub fn image_len(&self) -> usize {
        self.chw.iter().product()
    }

    /// The whole `N × 2 × C × H × W` buffer.
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }

    /// The whole buffer, mutable (what the tactile batch kernel fills).
    pub fn as_mut_slice(&mut self) -> &mut [f32] {
        &mut self.data
    }

    /// Candidate `i`'s left and right images (`C × H × W` each).
    ///
    /// # Panics
    /// If `i >= count`.
    pub fn pair(&self, i: usize) -> (&[f32], &[f32]) {
        let n = self.image_len();
        let start = 2 * i * n;
        (
            &self.data[start..start + n],
            &self.data[start + n..start + 2 * n],
        )
    }

    /// Consumes the batch, returning its buffer.
    pub fn into_vec(self) -> Vec<f32> {
        self.data
    }
}

/// The qualities of one scored batch.
#[derive(Clone, Debug, PartialEq)]
pub struct Scores {
    /// One predicted grasp quality in [0, 1] per candidate, in batch order.
    pub quality: Vec<f32>,
    /// Seconds spent inside the model's forward pass (0 where not measured).
    pub model_time_s: f64,
}

/// What a quality model expects: its input size, preprocessing, and the sensor and mirror width the
/// imprints must be simulated with. For a TorchScript model all of it comes from `metadata.json`.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// Channels, rows, columns of one model input image.
    pub input_chw: [usize; 3],
    /// Preprocessing (resize, normalisation, background subtraction) the model was trained with.
    pub preprocess: regrasp_tactile::Preprocess,
    /// Sensor geometry (resolution and active area) of the training imprints. The planner uses its
    /// active area with the resolution of the imprints it is given.
    pub sensor: regrasp_tactile::SensorGeometry,
    /// The choice rule the model was validated with (`"choice_rule"` in its metadata), if it
    /// states one; the planner's callers use it unless told otherwise.
    pub choice_rule: Option<crate::ChoiceRule>,
}

impl ModelSpec {
    /// A spec from its preprocessing and sensor (`input_chw` follows from the preprocessing).
    ///
    /// ```
    /// use regrasp_tactile::{Preprocess, SensorGeometry};
    /// let spec = regrasp_planner::ModelSpec::new(
    ///     Preprocess::identity([96, 128], 3).unwrap(),
    ///     SensorGeometry::default(),
    /// );
    /// assert_eq!(spec.input_chw, [3, 96, 128]);
    /// ```
    pub fn new(
        preprocess: regrasp_tactile::Preprocess,
        sensor: regrasp_tactile::SensorGeometry,
    ) -> Self {
        Self {
            input_chw: preprocess.image_shape(),
            preprocess,
            sensor,
            choice_rule: None,
        }
    }

    /// Width of the mirror band that fills pixels uncovered by a shift (the paper: 15 px).
    pub fn mirror_width_px(&self) -> usize {
        self.preprocess.mirror_width_px
    }
}

/// A grasp-quality model: scores a batch of candidate imprint pairs.
///
/// Implemented by [`TorchScriptModel`](crate::TorchScriptModel) and, for tests and baselines, by
/// [`FnModel`].
pub trait QualityModel: Send + Sync {
    /// What the model expects.
    fn spec(&self) -> &ModelSpec;

    /// One quality in [0, 1] per candidate pair of `batch` (consumed: a bridge may move it).
    fn score(&self, batch: CandidateTensor) -> Result<Scores, PlannerError>;
}

/// A [`QualityModel`] from a closure scoring one pair of preprocessed images. For tests and
/// hand-written baselines.
///
/// ```
/// use regrasp_planner::{FnModel, ModelSpec, QualityModel, CandidateTensor};
/// use regrasp_tactile::{Preprocess, SensorGeometry};
/// let spec = ModelSpec::new(Preprocess::identity([4, 4], 1).unwrap(), SensorGeometry::default());
/// let model = FnModel::new(spec, |left: &[f32], _right: &[f32]| left[0].clamp(0.0, 1.0));
/// let scores = model.score(CandidateTensor::zeros(3, [1, 4, 4])).unwrap();
/// assert_eq!(scores.quality, vec![0.0; 3]);
/// ```
pub struct FnModel<F> {
    spec: ModelSpec,
    f: F,
}

impl<F> FnModel<F>
where
    F: Fn(&[f32], &[f32]) -> f32 + Send + Sync,
{
    /// Wraps `f(left, right) -> quality`.
    pub fn new(spec: ModelSpec, f: F) -> Self {
        Self { spec, f }
    }
}

impl<F> QualityModel for FnModel<F>
where
    F: Fn(&[f32], &[f32]) -> f32 + Send + Sync,
{
    fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    fn score(&self, batch: CandidateTensor) -> Result<Scores, PlannerError> {
        let quality = (0..batch.count())
            .map(|i| {
                let (left, right) = batch.pair(i);
                (self.f)(left, right)
            })
            .collect::<Vec<_>>();
        check_qualities(&quality, batch.count())?;
        Ok(Scores {
            quality,
            model_time_s: 0.0,
        })
    }
}

/// Checks that a model returned `count` finite qualities in [0, 1].
pub(crate) fn check_qualities(quality: &[f32], count: usize) -> Result<(), PlannerError> {
    if quality.len() != count {
        return Err(PlannerError::Forward(format!(
            "{} qualities for {count} candidates",
            quality.len()
        )));
    }
    if let Some((i, q)) = quality
        .iter()
        .enumerate()
        .find(|(_, q)| !(q.is_finite() && (0.0..=1.0).contains(*q)))
    {
        return Err(PlannerError::Forward(format!(
            "candidate {i} got quality {q}, outside [0, 1] (does the model end in a sigmoid?)"
        )));
    }
    Ok(())
}
