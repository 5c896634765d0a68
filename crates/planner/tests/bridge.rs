//! The TorchScript bridge against tiny models written here with the venv's python.
//!
//! Skipped (with a message on stderr) only when torch is not importable by the venv's python.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use regrasp_planner::{
    CandidateTensor, GraspImprints, Planner, PlannerError, Policy, QualityModel, TorchScriptModel,
};
use regrasp_tactile::Image;

/// Writes every test model once per test process; `None` if torch is unavailable.
fn models() -> Option<&'static Path> {
    static DIR: OnceLock<Option<tempfile::TempDir>> = OnceLock::new();
    DIR.get_or_init(|| {
        let venv = regrasp_planner::find_venv()?;
        let python = venv.join("bin").join("python");
        let dir = tempfile::tempdir().unwrap();
        // A script file rather than `python -c`: torch.jit.script reads the classes' source.
        let script = dir.path().join("write_models.py");
        std::fs::write(&script, WRITE_MODELS).unwrap();
        let status = Command::new(&python)
            .arg(&script)
            .arg(dir.path())
            .status()
            .ok()?;
        if !status.success() {
            eprintln!(
                "SKIP: {} cannot write TorchScript models (torch missing?)",
                python.display()
            );
            return None;
        }
        Some(dir)
    })
    .as_ref()
    .map(|d| d.path())
}

const WRITE_MODELS: &str = r#"
import json, sys
import warnings

import torch

warnings.filterwarnings("ignore", category=FutureWarning)

out = sys.argv[1]
meta = {
    "preprocess": {"input_hw": [8, 12], "mean": [0.5, 0.5, 0.5], "std": [0.5, 0.5, 0.5],
                   "background": "none", "mirror_width_px": 3},
    "sensor": {"resolution_px": [16, 24], "active_area_m": [0.004, 0.006]},
}

class MeanDiff(torch.nn.Module):
    # quality = sigmoid(mean(left) - 2 * mean(right)): depends on both inputs and their order.
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(left.mean(dim=(1, 2, 3)) - 2.0 * right.mean(dim=(1, 2, 3)))

class Column(torch.nn.Module):
    # (N, 1) output is accepted too.
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(left.mean(dim=(1, 2, 3)) + right.mean(dim=(1, 2, 3))).unsqueeze(1)

class TwoOutputs(torch.nn.Module):
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(torch.stack([left.mean(dim=(1, 2, 3)), right.mean(dim=(1, 2, 3))], 1))

class Logits(torch.nn.Module):
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return left.mean(dim=(1, 2, 3)) + 5.0

class OneChannel(torch.nn.Module):
    def __init__(self) -> None:
        super().__init__()
        self.conv = torch.nn.Conv2d(1, 1, 3)
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(self.conv(left).mean(dim=(1, 2, 3)))

def save(module, name, metadata=meta):
    extra = {} if metadata is None else {"metadata.json": json.dumps(metadata)}
    torch.jit.save(torch.jit.script(module), f"{out}/{name}.pt", _extra_files=extra)

save(MeanDiff(), "mean_diff")
save(Column(), "column")
save(TwoOutputs(), "two_outputs")
save(Logits(), "logits")
save(OneChannel(), "one_channel")
save(MeanDiff(), "no_metadata", None)
save(MeanDiff(), "bad_metadata", {"preprocess": {"input_hw": [8, 12]}})
open(f"{out}/not_torchscript.pt", "wb").write(b"this is not a zip archive")

class Scalar(torch.nn.Module):
    def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(left.mean())

save(Scalar(), "scalar_output")

# Damaged metadata (the mutation cases of `damaged_models_are_clean_errors`).
def with_preprocess(**changes):
    return {**meta, "preprocess": {**meta["preprocess"], **changes}}

damaged = {
    "huge_input": with_preprocess(input_hw=[40000, 40000]),
    "absurd_input": with_preprocess(input_hw=[1000000000, 1000000000]),
    "overflowing_input": with_preprocess(input_hw=[2**62, 2**62]),
    "negative_input": with_preprocess(input_hw=[-8, 12]),
    "float_input": with_preprocess(input_hw=[8.5, 1e400]),
    "many_channels": with_preprocess(mean=[0.5] * 5000, std=[0.5] * 5000),
    "nan_mean": with_preprocess(mean=[float("nan")] * 3),
    "inf_std": with_preprocess(std=[float("inf")] * 3),
    "string_preprocess": {**meta, "preprocess": "subtract"},
    "list_metadata": [meta],
    "huge_sensor": {**meta, "sensor": {"resolution_px": [2**63, 2**63], "active_area_m": [1e308, -1]}},
    "huge_resolution": {**meta, "sensor": {"resolution_px": [2**40, 2**40], "active_area_m": [0.004, 0.006]}},
}
for name, m in damaged.items():
    torch.jit.save(torch.jit.script(MeanDiff()), f"{out}/{name}.pt",
                   _extra_files={"metadata.json": json.dumps(m)})
torch.jit.save(torch.jit.script(MeanDiff()), f"{out}/binary_metadata.pt",
               _extra_files={"metadata.json": b"\xff\xfe\x00 not utf-8"})
"#;

fn model_path(name: &str) -> Option<PathBuf> {
    models().map(|d| d.join(format!("{name}.pt")))
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

#[test]
fn scores_match_the_model_and_pad_order() {
    let Some(path) = model_path("mean_diff") else {
        return;
    };
    let model = TorchScriptModel::load(&path).unwrap();
    assert_eq!(model.spec().input_chw, [3, 8, 12]);
    assert_eq!(model.spec().sensor.resolution_px, [16, 24]);
    assert_eq!(model.spec().mirror_width_px(), 3);
    let [c, h, w] = model.spec().input_chw;
    let n = 3;
    let image = c * h * w;
    // Candidate i: left filled with a_i, right with b_i.
    let values = [(0.0f32, 0.0f32), (1.0, 0.0), (0.25, -0.5)];
    let mut data = Vec::with_capacity(n * 2 * image);
    for (a, b) in values {
        data.extend(std::iter::repeat_n(a, image));
        data.extend(std::iter::repeat_n(b, image));
    }
    let scores = model
        .score(CandidateTensor::from_vec(data, n, [c, h, w]).unwrap())
        .unwrap();
    for ((a, b), q) in values.iter().zip(&scores.quality) {
        let expected = sigmoid(f64::from(*a) - 2.0 * f64::from(*b));
        assert!((f64::from(*q) - expected).abs() < 1e-6, "{q} vs {expected}");
    }
    assert!(scores.model_time_s > 0.0);
}

#[test]
fn n_by_1_outputs_are_accepted() {
    let Some(path) = model_path("column") else {
        return;
    };
    let model = TorchScriptModel::load(&path).unwrap();
    let scores = model
        .score(CandidateTensor::zeros(4, model.spec().input_chw))
        .unwrap();
    assert_eq!(scores.quality, vec![0.5; 4]);
}

#[test]
fn tactile_policy_runs_through_torch() {
    let Some(path) = model_path("mean_diff") else {
        return;
    };
    let model = TorchScriptModel::load(&path).unwrap();
    // Sensor 16×24 px over 4×6 mm: 4 px per mm. The left pad is bright on its right half
    // (+y_hand). Moving the hand +y shifts the left imprint left: the dark half leaves and the
    // mirror refills the right edge with bright pixels, so the left mean grows with dy, and the
    // model rewards a bright left pad: the best candidate is the largest +y motion.
    let mut left = Image::zeros(16, 24, 3);
    for v in 0..16 {
        for u in 12..24 {
            for ch in 0..3 {
                left.as_bytes_mut()[(v * 24 + u) * 3 + ch] = 255;
            }
        }
    }
    let right = Image::zeros(16, 24, 3);
    let candidates = regrasp_planner::lateral_candidates(0.002, 0.001).unwrap();
    let planner = Planner::new(&model, candidates).unwrap();
    let imprints = GraspImprints::new(&left, &right);
    let plan = planner.plan(Policy::Tactile, &imprints).unwrap();
    assert_eq!(plan.ranked.len(), 5);
    // The argmax over the table, recomputed from the model on each candidate alone.
    for r in &plan.ranked {
        let single = Planner::new(&model, vec![r.motion]).unwrap();
        let q = model
            .score(single.candidate_tensor(&imprints).unwrap())
            .unwrap()
            .quality[0];
        assert!((q - r.quality).abs() < 1e-6);
    }
    assert!((plan.chosen.dy_m - 0.002).abs() < 1e-9, "{:?}", plan.ranked);
    assert!(plan.timing.model_s > 0.0 && plan.timing.score_s >= plan.timing.model_s);
}

fn load_err(name: &str) -> Option<(PathBuf, PlannerError)> {
    let path = model_path(name)?;
    let err = TorchScriptModel::load(&path).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains(&path.display().to_string()),
        "error does not name the file: {text}"
    );
    Some((path, err))
}

#[test]
fn wrong_output_shape_is_a_shape_error() {
    let Some((_, err)) = load_err("two_outputs") else {
        return;
    };
    assert!(matches!(err, PlannerError::ModelShape { .. }), "{err}");
    assert!(err.to_string().contains("(2, 2)"), "{err}");
}

#[test]
fn wrong_input_channels_is_a_shape_error() {
    let Some((_, err)) = load_err("one_channel") else {
        return;
    };
    assert!(matches!(err, PlannerError::ModelShape { .. }), "{err}");
}

#[test]
fn outputs_outside_unit_range_are_a_shape_error() {
    let Some((_, err)) = load_err("logits") else {
        return;
    };
    assert!(matches!(err, PlannerError::ModelShape { .. }), "{err}");
    assert!(err.to_string().contains("[0, 1]"), "{err}");
}

#[test]
fn non_torchscript_file_is_a_load_error() {
    let Some((_, err)) = load_err("not_torchscript") else {
        return;
    };
    assert!(matches!(err, PlannerError::ModelLoad { .. }), "{err}");
}

#[test]
fn missing_or_bad_metadata_is_a_metadata_error() {
    let Some((_, err)) = load_err("no_metadata") else {
        return;
    };
    assert!(matches!(err, PlannerError::ModelMetadata { .. }), "{err}");
    let Some((_, err)) = load_err("bad_metadata") else {
        return;
    };
    assert!(matches!(err, PlannerError::ModelMetadata { .. }), "{err}");
}

#[test]
fn missing_file_is_a_load_error() {
    let Some(dir) = models() else { return };
    let path = dir.join("nope.pt");
    let err = TorchScriptModel::load(&path).unwrap_err();
    assert!(matches!(err, PlannerError::ModelLoad { .. }), "{err}");
    assert!(err.to_string().contains("nope.pt"));
}

/// A PNG-independent splitmix64 stream: every byte mutation below is a function of its number.
fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Issue 25's mutation suite for the model bridge (a few dozen cases: torch loads are slow):
/// damaged metadata (huge, overflowing, negative, fractional input sizes, thousands of channels,
/// NaN / infinite statistics, wrong JSON types, bytes that are not UTF-8), a scalar output, and
/// byte mutations of a valid archive (bit flips, truncations, 8-byte fields, a splice of two
/// models). Each loads or is one `PlannerError` line naming the file; none panics or aborts.
/// Before the input bound (`MAX_INPUT_SIDE_PX`) the probe sized its zero batch from `input_hw`:
/// 40,000² px asked for 76.8 GB (`memory allocation … failed`, SIGABRT) and 10⁹ px overflowed
/// the capacity (a panic).
#[test]
fn damaged_models_are_clean_errors() {
    let Some(dir) = models() else { return };
    let mut files: Vec<PathBuf> = [
        "huge_input",
        "absurd_input",
        "overflowing_input",
        "negative_input",
        "float_input",
        "many_channels",
        "nan_mean",
        "inf_std",
        "string_preprocess",
        "list_metadata",
        "huge_sensor",
        "huge_resolution",
        "binary_metadata",
        "scalar_output",
    ]
    .iter()
    .map(|n| dir.join(format!("{n}.pt")))
    .collect();
    let good = std::fs::read(dir.join("mean_diff.pt")).unwrap();
    let other = std::fs::read(dir.join("column.pt")).unwrap();
    let mut state = 25u64;
    for k in 0..20 {
        let mut bytes = good.clone();
        let n = bytes.len();
        let at = (splitmix(&mut state) % n as u64) as usize;
        match k % 4 {
            0 => bytes[at] ^= 1 << (splitmix(&mut state) % 8),
            1 => bytes.truncate(at),
            2 => {
                let at = at.min(n - 8);
                let value = [u64::MAX, 1 << 63, splitmix(&mut state)][k % 3];
                bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
            }
            _ => {
                let from = (splitmix(&mut state) % other.len() as u64) as usize;
                bytes = [&good[..at], &other[from..]].concat();
            }
        }
        let path = dir.join(format!("mutated{k}.pt"));
        std::fs::write(&path, bytes).unwrap();
        files.push(path);
    }
    let mut refused = 0;
    for path in &files {
        let result = std::panic::catch_unwind(|| TorchScriptModel::load(path));
        let name = path.file_name().unwrap().to_string_lossy();
        match result {
            Err(_) => panic!("{name}: the loader panicked"),
            Ok(Ok(model)) => {
                eprintln!("{name}: loads");
                // It loaded: then it scores a batch like any model.
                model
                    .score(CandidateTensor::zeros(3, model.spec().input_chw))
                    .unwrap();
            }
            Ok(Err(e)) => {
                let line = e.to_string();
                assert!(
                    line.contains(path.to_str().unwrap()) && !line.contains('\n'),
                    "{name}: {line}"
                );
                refused += 1;
            }
        }
    }
    // Every damaged metadata file and the scalar output are refused (`huge_resolution` may load:
    // the sensor geometry sizes no buffer).
    assert!(refused >= 13, "{refused} of {} refused", files.len());
    let (_, err) = load_err("huge_input").unwrap();
    assert!(matches!(err, PlannerError::ModelMetadata { .. }), "{err}");
    assert!(err.to_string().contains("input_hw"), "{err}");
    let (_, err) = load_err("scalar_output").unwrap();
    assert!(matches!(err, PlannerError::ModelShape { .. }), "{err}");
}
