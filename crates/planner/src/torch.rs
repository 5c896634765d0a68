//! The TorchScript bridge: a `torch.jit` model called through the embedded Python interpreter.
//!
//! The candidate buffer moves into numpy without a copy (`PyArray::from_vec`), torch shares it
//! (`torch.from_numpy`), and the model sees the views `x[:, 0]` and `x[:, 1]`. Forward passes run
//! under `torch.inference_mode()`. See `bridge.py` for the Python side.

use std::ffi::CString;
use std::path::{Path, PathBuf};

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyModule;

use crate::model::{check_qualities, CandidateTensor, ModelSpec, QualityModel, Scores};
use crate::PlannerError;

const BRIDGE_PY: &str = include_str!("bridge.py");

/// The bridge module, imported once per process (this imports torch). `PyOnceLock` rather than
/// `OnceLock`: importing torch releases the GIL, and a second thread blocking on a plain lock while
/// holding the GIL would deadlock.
static BRIDGE: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

/// One line from a Python exception: `Type: message`, whitespace collapsed, long messages cut.
fn py_err_line(py: Python<'_>, err: &PyErr) -> String {
    let kind = err
        .get_type(py)
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "Exception".into());
    let msg = err.value(py).to_string();
    let mut line = format!(
        "{kind}: {}",
        msg.split_whitespace().collect::<Vec<_>>().join(" ")
    );
    if line.len() > 400 {
        let mut cut = 400;
        while !line.is_char_boundary(cut) {
            cut -= 1;
        }
        line.truncate(cut);
        line.push_str(" …");
    }
    line
}

/// Adds the project venv's site-packages (see [`find_venv`](crate::find_venv)) and imports the
/// bridge (and with it torch). Done once per process; later calls return the same module.
fn bridge(py: Python<'_>) -> Result<Bound<'_, PyModule>, PlannerError> {
    let module = BRIDGE.get_or_try_init(py, || {
        let version = py.version_info();
        let site_packages = crate::find_venv().map(|venv| {
            venv.join("lib")
                .join(format!("python{}.{}", version.major, version.minor))
                .join("site-packages")
        });
        let searched = match &site_packages {
            Some(p) => format!("site-packages {}", p.display()),
            None => "no .venv found; set REGRASP_VENV".to_string(),
        };
        let missing = |py: Python<'_>, err: PyErr| PlannerError::TorchMissing {
            searched: searched.clone(),
            reason: py_err_line(py, &err),
        };
        if let Some(dir) = &site_packages {
            if dir.is_dir() {
                py.import("site")
                    .and_then(|site| {
                        site.call_method1("addsitedir", (dir.to_string_lossy().as_ref(),))
                    })
                    .map_err(|e| missing(py, e))?;
            }
        }
        let code = CString::new(BRIDGE_PY).map_err(|e| PlannerError::Forward(e.to_string()))?;
        PyModule::from_code(
            py,
            &code,
            c"regrasp_planner_bridge.py",
            c"regrasp_planner_bridge",
        )
        .map(|m| m.unbind())
        .map_err(|e| missing(py, e))
    })?;
    Ok(module.bind(py).clone())
}

/// Checks that torch can be imported in the embedded interpreter (with the venv found by
/// [`find_venv`](crate::find_venv)), returning its version.
pub fn torch_version() -> Result<String, PlannerError> {
    Python::attach(|py| {
        let _bridge = bridge(py)?;
        py.import("torch")
            .and_then(|t| t.getattr("__version__"))
            .and_then(|v| v.extract::<String>())
            .map_err(|e| PlannerError::Forward(py_err_line(py, &e)))
    })
}

/// A TorchScript grasp-quality model (`forward(left, right)` on `N×C×H×W` float32 → `N`
/// qualities), loaded once and probed.
pub struct TorchScriptModel {
    path: PathBuf,
    model: Py<PyAny>,
    spec: ModelSpec,
    metadata: serde_json::Value,
}

impl std::fmt::Debug for TorchScriptModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TorchScriptModel")
            .field("path", &self.path)
            .field("spec", &self.spec)
            .finish_non_exhaustive()
    }
}

impl TorchScriptModel {
    /// Loads `path` with `torch.jit.load` (CPU), reads its `metadata.json` extra file into a
    /// [`ModelSpec`], and probes it with one zero batch of two pairs: the output must have shape
    /// `(2,)` or `(2, 1)` and lie in [0, 1].
    ///
    /// Errors: [`PlannerError::TorchMissing`], [`PlannerError::ModelLoad`] (missing file, not
    /// TorchScript), [`PlannerError::ModelMetadata`], [`PlannerError::ModelShape`], each naming the
    /// file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, PlannerError> {
        let path = path.as_ref().to_path_buf();
        if !path.is_file() {
            return Err(PlannerError::ModelLoad {
                path,
                reason: "no such file".into(),
            });
        }
        let (model, metadata_text) = Python::attach(|py| -> Result<_, PlannerError> {
            let bridge = bridge(py)?;
            let loaded = bridge
                .call_method1("load", (path.to_string_lossy().as_ref(),))
                .map_err(|e| PlannerError::ModelLoad {
                    path: path.clone(),
                    reason: py_err_line(py, &e),
                })?;
            let (model, meta): (Py<PyAny>, String) =
                loaded.extract().map_err(|e| PlannerError::ModelLoad {
                    path: path.clone(),
                    reason: py_err_line(py, &e),
                })?;
            Ok((model, meta))
        })?;
        let metadata_err = |reason: String| PlannerError::ModelMetadata {
            path: path.clone(),
            reason,
        };
        if metadata_text.trim().is_empty() {
            return Err(metadata_err(
                "the file has no metadata.json extra file".into(),
            ));
        }
        let metadata: serde_json::Value =
            serde_json::from_str(&metadata_text).map_err(|e| metadata_err(e.to_string()))?;
        let spec = crate::metadata::spec_from_metadata(&metadata).map_err(metadata_err)?;
        let this = Self {
            path,
            model,
            spec,
            metadata,
        };
        this.probe()?;
        Ok(this)
    }

    fn probe(&self) -> Result<(), PlannerError> {
        let shape_err = |reason: String| PlannerError::ModelShape {
            path: self.path.clone(),
            reason,
        };
        let [c, h, w] = self.spec.input_chw;
        let batch = CandidateTensor::zeros(2, [c, h, w]);
        match self.forward(batch) {
            Ok(scores) => check_qualities(&scores.quality, 2)
                .map_err(|e| shape_err(format!("on a zero batch of 2 pairs of {c}×{h}×{w}: {e}"))),
            Err(PlannerError::Forward(reason)) => Err(shape_err(format!(
                "forward(left, right) on two zero 2×{c}×{h}×{w} tensors failed: {reason}"
            ))),
            Err(other) => Err(other),
        }
    }

    fn forward(&self, batch: CandidateTensor) -> Result<Scores, PlannerError> {
        let count = batch.count();
        let [c, h, w] = batch.chw();
        Python::attach(|py| {
            let bridge = bridge(py)?;
            // Moves the Vec into numpy: no copy.
            let flat = PyArray1::from_vec(py, batch.into_vec());
            let out = bridge
                .call_method1("forward", (self.model.bind(py), flat, count, c, h, w))
                .map_err(|e| PlannerError::Forward(py_err_line(py, &e)))?;
            let (quality, model_time_s): (Bound<'_, PyArray1<f32>>, f64) = out
                .extract()
                .map_err(|e| PlannerError::Forward(py_err_line(py, &e)))?;
            let quality = quality
                .readonly()
                .to_vec()
                .map_err(|e| PlannerError::Forward(e.to_string()))?;
            Ok(Scores {
                quality,
                model_time_s,
            })
        })
    }

    /// The model file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The parsed `metadata.json`, whole.
    pub fn metadata(&self) -> &serde_json::Value {
        &self.metadata
    }
}

impl QualityModel for TorchScriptModel {
    fn spec(&self) -> &ModelSpec {
        &self.spec
    }

    fn score(&self, batch: CandidateTensor) -> Result<Scores, PlannerError> {
        let count = batch.count();
        let scores = self.forward(batch)?;
        check_qualities(&scores.quality, count)?;
        Ok(scores)
    }
}
