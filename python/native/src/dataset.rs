//! The MCAP dataset reader for Python: `read_grasps(path) -> dict of numpy arrays`, through the
//! Rust reader of `regrasp_sim::log` (MCAP is never parsed in Python).
//!
//! Register with [`register`] from the module init.

use std::ffi::CString;
use std::path::{Path, PathBuf};

use numpy::ndarray::{Array, Array1, Array2, Array3, Array4};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use regrasp_sim::log::ros2::{is_ros2_bag, TopicMap};
use regrasp_sim::log::{synthetic_record, GraspSource, LogWriter};
use regrasp_sim::record::GraspRecord;
use regrasp_sim::SimError;

/// A [`SimError`] as the Python exception the project documents: `FileNotFoundError` /
/// `OSError` for I/O problems, `ValueError` for everything else; the message names the file.
fn to_py(err: SimError) -> PyErr {
    let msg = std::iter::successors(Some(&err as &dyn std::error::Error), |e| e.source())
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(": ");
    match &err {
        SimError::Io { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(msg)
        }
        SimError::Io { .. } => PyOSError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// Column-wise accumulation of the grasps of one file.
#[derive(Default)]
struct Columns {
    shape: Option<[usize; 3]>,
    n: usize,
    left: Vec<u8>,
    right: Vec<u8>,
    background_left: Vec<u8>,
    background_right: Vec<u8>,
    regrasp_left: Vec<u8>,
    regrasp_right: Vec<u8>,
    has_regrasp: Vec<bool>,
    label: Vec<f32>,
    index: Vec<i64>,
    seed: Vec<u64>,
    object: Vec<String>,
    grasp_name: Vec<String>,
    set: Vec<String>,
    mass_kg: Vec<f64>,
    noise_offset_m: Vec<f64>,
    grip_force_n: Vec<f64>,
    t0_s: Vec<f64>,
    ti_s: Vec<f64>,
    drop_time_s: Vec<f64>,
    imprint_t_s: Vec<f64>,
    proposal_position_m: Vec<f64>,
    proposal_yaw_rad: Vec<f64>,
    proposal_width_m: Vec<f64>,
    regrasp_motion_m: Vec<f64>,
    regrasp_label: Vec<f64>,
    regrasp_ti_s: Vec<f64>,
    /// Per grasp, the dense exploration's `(dy, dz, label)` entries.
    explored: Vec<Vec<[f64; 3]>>,
    /// Per grasp, its cell calibration as JSON (None where the file does not record it).
    cell: Vec<Option<String>>,
}

impl Columns {
    fn push(&mut self, r: &GraspRecord, path: &Path) -> Result<(), SimError> {
        if !r.info.label.is_finite() {
            return Err(SimError::Format {
                path: path.to_path_buf(),
                reason: format!(
                    "grasp {} has no label: map the recording's label topic (--topic label=TOPIC)",
                    r.info.grasp_id
                ),
            });
        }
        let shape = r.imprints.left.shape();
        match self.shape {
            None => self.shape = Some(shape),
            Some(s) if s != shape => {
                return Err(SimError::Format {
                    path: path.to_path_buf(),
                    reason: format!(
                        "grasp {}: imprint shape {shape:?} differs from the first grasp's {s:?}",
                        r.info.grasp_id
                    ),
                })
            }
            Some(_) => {}
        }
        self.n += 1;
        self.left.extend_from_slice(r.imprints.left.as_bytes());
        self.right.extend_from_slice(r.imprints.right.as_bytes());
        self.background_left
            .extend_from_slice(r.background.left.as_bytes());
        self.background_right
            .extend_from_slice(r.background.right.as_bytes());
        let px = shape.iter().product::<usize>();
        match &r.regrasp_imprints {
            Some(p) => {
                self.regrasp_left.extend_from_slice(p.left.as_bytes());
                self.regrasp_right.extend_from_slice(p.right.as_bytes());
            }
            None => {
                self.regrasp_left.resize(self.regrasp_left.len() + px, 0);
                self.regrasp_right.resize(self.regrasp_right.len() + px, 0);
            }
        }
        let i = &r.info;
        self.has_regrasp.push(i.regrasp.is_some());
        self.label.push(i.label as f32);
        self.index.push(i64::from(i.index));
        self.seed.push(i.seed);
        self.object.push(i.object.clone());
        self.grasp_name.push(i.grasp_id.clone());
        self.set.push(i.set.as_str().to_string());
        self.mass_kg.push(i.object_mass_kg);
        self.noise_offset_m.push(i.noise_offset_m);
        self.grip_force_n.push(i.grip_force_n);
        self.t0_s.push(i.t0_s);
        self.ti_s.push(i.ti_s.unwrap_or(f64::NAN));
        self.drop_time_s.push(i.drop_time_s.unwrap_or(f64::NAN));
        self.imprint_t_s.push(r.imprints.captured_t_s);
        self.proposal_position_m
            .extend_from_slice(&i.proposal.world_from_hand.position_m);
        self.proposal_yaw_rad
            .push(i.proposal.world_from_hand.yaw_rad);
        self.proposal_width_m.push(i.proposal.width_m);
        let (motion, label, ti) = match &i.regrasp {
            Some(g) => (g.motion_in_hand_m, g.label, g.ti_s.unwrap_or(f64::NAN)),
            None => ([f64::NAN; 2], f64::NAN, f64::NAN),
        };
        self.regrasp_motion_m.extend_from_slice(&motion);
        self.regrasp_label.push(label);
        self.regrasp_ti_s.push(ti);
        self.explored.push(
            i.explored
                .iter()
                .map(|e| [e.motion_in_hand_m[0], e.motion_in_hand_m[1], e.label])
                .collect(),
        );
        self.cell
            .push(i.cell.as_ref().and_then(|c| serde_json::to_string(c).ok()));
        Ok(())
    }
}

/// Reads the whole file (a native log or a ROS 2 bag, read through `map` if it is a bag);
/// returns the columns and the tail note (recovered grasps), if any.
fn read_columns(
    path: &Path,
    map: Option<&TopicMap>,
) -> Result<(Columns, Option<String>), SimError> {
    let mut cols = Columns::default();
    let mut file = GraspSource::open_for_bags(path, map)?;
    let mut note = None;
    while let Some(item) = file.next() {
        match item {
            Ok(record) => cols.push(&record, path)?,
            Err(e) if file.error_is_fatal() || cols.n == 0 => return Err(e),
            Err(e) => {
                note = Some(format!("recovered {} complete grasps; {e}", cols.n));
                break;
            }
        }
    }
    if cols.n == 0 {
        return Err(SimError::Format {
            path: path.to_path_buf(),
            reason: "no complete grasp in the file".into(),
        });
    }
    Ok((cols, note))
}

fn images<'py>(
    py: Python<'py>,
    data: Vec<u8>,
    n: usize,
    shape: [usize; 3],
) -> PyResult<Bound<'py, PyAny>> {
    let arr: Array4<u8> = Array::from_shape_vec((n, shape[0], shape[1], shape[2]), data)
        .map_err(|e| PyValueError::new_err(format!("image buffer: {e}")))?;
    Ok(arr.into_pyarray(py).into_any())
}

fn column<'py, T: numpy::Element>(py: Python<'py>, v: Vec<T>) -> Bound<'py, PyAny> {
    Array1::from_vec(v).into_pyarray(py).into_any()
}

/// The dense exploration as `(N, K, 2)` motions and `(N, K)` labels, `K` the most entries any
/// grasp has, NaN-padded.
fn explored_arrays<'py>(
    py: Python<'py>,
    explored: &[Vec<[f64; 3]>],
) -> (Bound<'py, PyAny>, Bound<'py, PyAny>) {
    let k = explored.iter().map(Vec::len).max().unwrap_or(0);
    let mut motion = Array3::from_elem((explored.len(), k, 2), f64::NAN);
    let mut label = Array2::from_elem((explored.len(), k), f64::NAN);
    for (row, entries) in explored.iter().enumerate() {
        for (j, e) in entries.iter().enumerate() {
            motion[[row, j, 0]] = e[0];
            motion[[row, j, 1]] = e[1];
            label[[row, j]] = e[2];
        }
    }
    (
        motion.into_pyarray(py).into_any(),
        label.into_pyarray(py).into_any(),
    )
}

fn matrix<'py>(py: Python<'py>, v: Vec<f64>, cols: usize) -> PyResult<Bound<'py, PyAny>> {
    let n = v.len() / cols;
    let arr = Array2::from_shape_vec((n, cols), v)
        .map_err(|e| PyValueError::new_err(format!("column buffer: {e}")))?;
    Ok(arr.into_pyarray(py).into_any())
}

/// Reads the grasps of a `regrasp collect` MCAP file into a dict of numpy arrays (N grasps):
///
/// - images, `(N, H, W, 3)` uint8: `left`, `right`, `background_left`, `background_right`
///   (also under `left_background` / `right_background`), and, only if some grasp has a
///   regrasp, `regrasp_left` / `regrasp_right` (zeros where `has_regrasp` is false);
/// - `label` float32 (Eq. 1), `grasp_id` / `index` int64 (the grasp's index within its object),
///   `seed` uint64, `has_regrasp` bool;
/// - float64: `mass_kg`, `noise_offset_m`, `grip_force_n`, `t0_s`, `ti_s` and `drop_time_s`
///   (NaN when the object did not fall), `imprint_t_s`, `proposal_position_m` (N, 3),
///   `proposal_yaw_rad`, `proposal_width_m`, `regrasp_motion_m` (N, 2; NaN without regrasp),
///   `regrasp_label`, `regrasp_ti_s`;
/// - only if some grasp has a dense exploration (`collect --explore-every-motion`):
///   `explored_motion_m` (N, K, 2) float64, the `(dy, dz)` of each explored motion, and
///   `explored_label` (N, K) float64, its Eq. 1 label (NaN-padded to the longest list);
/// - lists of str: `object`, `grasp_name` (`"<object>/<index>"`), `set`; `cell`, each grasp's
///   cell calibration as JSON (gel friction, solver iterations, friction model, time step, the
///   noise; `regrasp show` prints it), None in files written before it was recorded;
/// - `source` (the path) and `recovered` (None, or a note when a truncated/damaged tail was
///   dropped; a `UserWarning` is issued too).
///
/// `path` may be a ROS 2 bag (a rosbag2 directory or an MCAP file of profile `ros2`): one
/// written by `regrasp export ros2`, or a lab's recording read through `topics`, the
/// `KEY=TOPIC` entries of `regrasp_sim::log::ros2::TopicMap` (ignored for native logs).
///
/// Raises `FileNotFoundError`/`OSError` (unreadable) or `ValueError` (empty, not an MCAP, wrong
/// schema, no complete grasp, a grasp without a label, a malformed topic map), the message
/// naming the file.
#[pyfunction]
#[pyo3(signature = (path, topics = Vec::new()))]
fn read_grasps<'py>(
    py: Python<'py>,
    path: PathBuf,
    topics: Vec<String>,
) -> PyResult<Bound<'py, PyDict>> {
    let map = TopicMap::parse(&topics).map_err(PyValueError::new_err)?;
    let (cols, note) = py
        .detach(|| read_columns(&path, map.as_ref()))
        .map_err(to_py)?;
    let n = cols.n;
    let shape = cols.shape.unwrap_or([0, 0, 3]);
    let d = PyDict::new(py);
    d.set_item("left", images(py, cols.left, n, shape)?)?;
    d.set_item("right", images(py, cols.right, n, shape)?)?;
    let bl = images(py, cols.background_left, n, shape)?;
    let br = images(py, cols.background_right, n, shape)?;
    d.set_item("background_left", &bl)?;
    d.set_item("background_right", &br)?;
    d.set_item("left_background", bl)?;
    d.set_item("right_background", br)?;
    if cols.has_regrasp.iter().any(|&b| b) {
        d.set_item("regrasp_left", images(py, cols.regrasp_left, n, shape)?)?;
        d.set_item("regrasp_right", images(py, cols.regrasp_right, n, shape)?)?;
    }
    d.set_item("has_regrasp", column(py, cols.has_regrasp))?;
    d.set_item("label", column(py, cols.label))?;
    let index = column(py, cols.index);
    d.set_item("grasp_id", &index)?;
    d.set_item("index", index)?;
    d.set_item("seed", column(py, cols.seed))?;
    d.set_item("mass_kg", column(py, cols.mass_kg))?;
    d.set_item("noise_offset_m", column(py, cols.noise_offset_m))?;
    d.set_item("grip_force_n", column(py, cols.grip_force_n))?;
    d.set_item("t0_s", column(py, cols.t0_s))?;
    d.set_item("ti_s", column(py, cols.ti_s))?;
    d.set_item("drop_time_s", column(py, cols.drop_time_s))?;
    d.set_item("imprint_t_s", column(py, cols.imprint_t_s))?;
    d.set_item(
        "proposal_position_m",
        matrix(py, cols.proposal_position_m, 3)?,
    )?;
    d.set_item("proposal_yaw_rad", column(py, cols.proposal_yaw_rad))?;
    d.set_item("proposal_width_m", column(py, cols.proposal_width_m))?;
    d.set_item("regrasp_motion_m", matrix(py, cols.regrasp_motion_m, 2)?)?;
    d.set_item("regrasp_label", column(py, cols.regrasp_label))?;
    d.set_item("regrasp_ti_s", column(py, cols.regrasp_ti_s))?;
    if cols.explored.iter().any(|e| !e.is_empty()) {
        let (motion, label) = explored_arrays(py, &cols.explored);
        d.set_item("explored_motion_m", motion)?;
        d.set_item("explored_label", label)?;
    }
    d.set_item("object", cols.object)?;
    d.set_item("grasp_name", cols.grasp_name)?;
    d.set_item("set", cols.set)?;
    d.set_item("cell", cols.cell)?;
    d.set_item("source", path.display().to_string())?;
    match note {
        Some(note) => {
            let message = CString::new(format!("{}: {note}", path.display()))
                .unwrap_or_else(|_| c"truncated grasp log".to_owned());
            let category = py.get_type::<PyUserWarning>();
            PyErr::warn(py, category.as_any(), &message, 1)?;
            d.set_item("recovered", note)?;
        }
        None => d.set_item("recovered", py.None())?,
    }
    Ok(d)
}

/// Test helper: writes `n` synthetic grasps (no physics; see
/// `regrasp_sim::log::synthetic_record`) for objects `objects` round-robin into an MCAP grasp
/// log at `path`. If `truncate_tail` is true the file is left as a run killed in the middle of
/// its last grasp would leave it.
#[pyfunction]
#[pyo3(signature = (path, n, objects = vec!["bar".to_string(), "mug".to_string()], seed = 0, truncate_tail = false))]
fn _write_synthetic_dataset(
    py: Python<'_>,
    path: PathBuf,
    n: usize,
    objects: Vec<String>,
    seed: u64,
    truncate_tail: bool,
) -> PyResult<()> {
    if objects.is_empty() {
        return Err(PyValueError::new_err("objects must not be empty"));
    }
    if truncate_tail && n == 0 {
        return Err(PyValueError::new_err(
            "truncate_tail needs at least one grasp",
        ));
    }
    let record = |k: usize| {
        let object = &objects[k % objects.len()];
        synthetic_record(object, (k / objects.len()) as u32, seed)
    };
    py.detach(|| -> Result<(), SimError> {
        let mut w = LogWriter::create(&path)?;
        for k in 0..n {
            w.write_grasp(&record(k))?;
        }
        w.finish()?;
        if truncate_tail {
            // The file length once the first `k` grasps are flushed (what a run killed right
            // after grasp k leaves): the cut goes into the middle of the last grasp's bytes,
            // whatever the size of the summary after them.
            let flushed_len = |k: usize| -> Result<u64, SimError> {
                let mut w = LogWriter::new(std::io::Cursor::new(Vec::new()), &path)?;
                for j in 0..k {
                    w.write_grasp(&record(j))?;
                }
                Ok(w.abandon().into_inner().len() as u64)
            };
            let cut = (flushed_len(n - 1)? + flushed_len(n)?) / 2;
            let io = |source| SimError::Io {
                path: path.clone(),
                source,
            };
            let file = std::fs::OpenOptions::new()
                .write(true)
                .open(&path)
                .map_err(io)?;
            file.set_len(cut).map_err(io)?;
        }
        Ok(())
    })
    .map_err(to_py)
}

/// Whether `path` is a ROS 2 bag (a directory, or an MCAP file of profile `ros2`).
#[pyfunction]
fn is_ros2_bag_path(path: PathBuf) -> PyResult<bool> {
    is_ros2_bag(&path).map_err(to_py)
}

/// Adds `read_grasps`, `is_ros2_bag_path` and `_write_synthetic_dataset` to the extension module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_grasps, m)?)?;
    m.add_function(wrap_pyfunction!(is_ros2_bag_path, m)?)?;
    m.add_function(wrap_pyfunction!(_write_synthetic_dataset, m)?)?;
    Ok(())
}
