//! Python bindings of the tactile kernels of `regrasp_tactile`.
//!
//! Images are numpy `uint8` arrays `(H, W, C)`, C-contiguous; they are borrowed, not copied.
//! Wrong dtype, shape, contiguity or parameter values raise `ValueError` with a message naming
//! the argument. The kernels run with the GIL released.

use numpy::ndarray::Array;
use numpy::prelude::*;
use numpy::{PyArray2, PyArray3, PyArray5, PyReadonlyArray2, PyReadonlyArray3, PyUntypedArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use regrasp_tactile::{
    BackgroundMode, CandidateBatch, ContactMask, ImageView, PadImages, PadSide, Preprocess,
    SensorGeometry, TactileError, DEFAULT_MIRROR_WIDTH_PX,
};

fn value_error(err: TactileError) -> PyErr {
    PyValueError::new_err(err.to_string())
}

/// Checks that `obj` is a C-contiguous `uint8` numpy array of shape `(H, W, C)` and borrows it.
fn image_arg<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray3<'py, u8>> {
    let py = obj.py();
    let untyped = obj.cast::<PyUntypedArray>().map_err(|_| {
        let type_name = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into());
        PyValueError::new_err(format!(
            "{name}: expected a numpy.ndarray of dtype uint8 and shape (H, W, C), got {type_name}"
        ))
    })?;
    if untyped.ndim() != 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (H, W, C), got shape {:?}",
            untyped.shape()
        )));
    }
    if !untyped.dtype().is_equiv_to(&numpy::dtype::<u8>(py)) {
        return Err(PyValueError::new_err(format!(
            "{name}: expected dtype uint8, got {}",
            untyped.dtype()
        )));
    }
    if !untyped.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "{name}: array must be C-contiguous (use numpy.ascontiguousarray)"
        )));
    }
    let typed = obj
        .cast::<PyArray3<u8>>()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
    typed
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

fn opt_image_arg<'py>(
    name: &str,
    obj: Option<&Bound<'py, PyAny>>,
) -> PyResult<Option<PyReadonlyArray3<'py, u8>>> {
    match obj {
        Some(o) if !o.is_none() => image_arg(name, o).map(Some),
        _ => Ok(None),
    }
}

/// A view of a checked, borrowed array.
fn view<'a>(name: &str, array: &'a PyReadonlyArray3<'_, u8>) -> PyResult<ImageView<'a>> {
    let shape = array.shape();
    let data = array
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?;
    ImageView::new(shape[0], shape[1], shape[2], data).map_err(value_error)
}

/// The motions argument: a C-contiguous float64 array of shape `(N, 2)`.
fn motions_arg<'py>(obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray2<'py, f64>> {
    let py = obj.py();
    let bad = |what: String| PyValueError::new_err(format!("motions_m: {what}"));
    let untyped = obj
        .cast::<PyUntypedArray>()
        .map_err(|_| bad("expected a numpy.ndarray of dtype float64 and shape (N, 2)".into()))?;
    if untyped.ndim() != 2 || untyped.shape()[1] != 2 {
        return Err(bad(format!(
            "expected shape (N, 2) of (dy, dz) in metres, got shape {:?}",
            untyped.shape()
        )));
    }
    if !untyped.dtype().is_equiv_to(&numpy::dtype::<f64>(py)) {
        return Err(bad(format!(
            "expected dtype float64, got {}",
            untyped.dtype()
        )));
    }
    if !untyped.is_c_contiguous() {
        return Err(bad(
            "array must be C-contiguous (use numpy.ascontiguousarray)".into(),
        ));
    }
    let typed = obj
        .cast::<PyArray2<f64>>()
        .map_err(|e| bad(e.to_string()))?;
    typed.try_readonly().map_err(|e| bad(e.to_string()))
}

/// The preprocessing keyword arguments shared by `preprocess` and `candidate_batch`.
struct PrepArgs {
    height_px: Option<usize>,
    width_px: Option<usize>,
    mean: Option<Vec<f32>>,
    std: Option<Vec<f32>>,
    mirror_width_px: usize,
}

impl PrepArgs {
    /// Validated parameters; sizes default to the sensor's, statistics to the identity,
    /// background subtraction is on iff a background is given.
    fn build(self, sensor_hw: [usize; 2], channels: usize, subtract: bool) -> PyResult<Preprocess> {
        Preprocess::new(
            [
                self.height_px.unwrap_or(sensor_hw[0]),
                self.width_px.unwrap_or(sensor_hw[1]),
            ],
            self.mean.unwrap_or_else(|| vec![0.0; channels]),
            self.std.unwrap_or_else(|| vec![1.0; channels]),
            if subtract {
                BackgroundMode::Subtract
            } else {
                BackgroundMode::None
            },
            self.mirror_width_px,
        )
        .map_err(value_error)
    }
}

fn pad_arg(pad: &str) -> PyResult<PadSide> {
    match pad {
        "left" => Ok(PadSide::Left),
        "right" => Ok(PadSide::Right),
        other => Err(PyValueError::new_err(format!(
            "pad: expected \"left\" or \"right\", got {other:?}"
        ))),
    }
}

/// Translates an `(H, W, C)` uint8 image by `dx` columns (+ right) and `dy` rows (+ down) and
/// fills the exposed pixels with the paper's mirror fold of `width` pixels.
#[pyfunction]
#[pyo3(signature = (image, dx, dy, width = DEFAULT_MIRROR_WIDTH_PX))]
fn shift_mirror<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    dx: i64,
    dy: i64,
    width: usize,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let array = image_arg("image", image)?;
    let img = view("image", &array)?;
    let out = py
        .detach(|| regrasp_tactile::shift_mirror(img, dx, dy, width))
        .map_err(value_error)?;
    let shape = (out.height_px(), out.width_px(), out.channels());
    let arr = Array::from_shape_vec(shape, out.into_vec())
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// Preprocesses one `(H, W, C)` uint8 image into the model's `(C, h, w)` float32 input:
/// `((img − background) / 255 − mean) / std` after a nearest-neighbour resize to
/// `(height_px, width_px)`. Exactly the candidate batch kernel with the zero motion.
#[pyfunction]
#[pyo3(signature = (image, background = None, *, height_px = None, width_px = None, mean = None, std = None, mirror_width_px = DEFAULT_MIRROR_WIDTH_PX))]
#[allow(clippy::too_many_arguments)]
fn preprocess<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    background: Option<&Bound<'py, PyAny>>,
    height_px: Option<usize>,
    width_px: Option<usize>,
    mean: Option<Vec<f32>>,
    std: Option<Vec<f32>>,
    mirror_width_px: usize,
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let array = image_arg("image", image)?;
    let bg_array = opt_image_arg("background", background)?;
    let img = view("image", &array)?;
    let bg = bg_array
        .as_ref()
        .map(|b| view("background", b))
        .transpose()?;
    let [h, w, c] = img.shape();
    let params = PrepArgs {
        height_px,
        width_px,
        mean,
        std,
        mirror_width_px,
    }
    .build([h, w], c, bg.is_some())?;
    let out = py.detach(|| params.apply(img, bg)).map_err(value_error)?;
    let arr = Array::from_shape_vec(params.image_shape(), out)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

/// One grasp's pad images and `N` hand motions `(dy, dz)` in metres → the model input tensor
/// `(N, 2, C, h, w)` float32 (pads left, right), shift + mirror + preprocessing in one pass.
/// With `out` (a C-contiguous float32 array of that shape) the result is written there and `out`
/// is returned, so that repeated calls allocate nothing.
#[pyfunction]
#[pyo3(signature = (left, right, motions_m, *, background_left = None, background_right = None, active_area_m = (0.024, 0.032), height_px = None, width_px = None, mean = None, std = None, mirror_width_px = DEFAULT_MIRROR_WIDTH_PX, out = None))]
#[allow(clippy::too_many_arguments)]
fn candidate_batch<'py>(
    py: Python<'py>,
    left: &Bound<'py, PyAny>,
    right: &Bound<'py, PyAny>,
    motions_m: &Bound<'py, PyAny>,
    background_left: Option<&Bound<'py, PyAny>>,
    background_right: Option<&Bound<'py, PyAny>>,
    active_area_m: (f64, f64),
    height_px: Option<usize>,
    width_px: Option<usize>,
    mean: Option<Vec<f32>>,
    std: Option<Vec<f32>>,
    mirror_width_px: usize,
    out: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyArray5<f32>>> {
    let (left_a, right_a) = (image_arg("left", left)?, image_arg("right", right)?);
    let bg_left_a = opt_image_arg("background_left", background_left)?;
    let bg_right_a = opt_image_arg("background_right", background_right)?;
    let motions_a = motions_arg(motions_m)?;
    let pads = PadImages {
        left: view("left", &left_a)?,
        right: view("right", &right_a)?,
    };
    let backgrounds = match (&bg_left_a, &bg_right_a) {
        (Some(l), Some(r)) => Some(PadImages {
            left: view("background_left", l)?,
            right: view("background_right", r)?,
        }),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "background_left/background_right: give both or neither",
            ))
        }
    };
    let [h, w, c] = pads.left.shape();
    let geometry =
        SensorGeometry::new([h, w], [active_area_m.0, active_area_m.1]).map_err(value_error)?;
    let params = PrepArgs {
        height_px,
        width_px,
        mean,
        std,
        mirror_width_px,
    }
    .build([h, w], c, backgrounds.is_some())?;
    let flat = motions_a
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("motions_m: {e}")))?;
    let motions: Vec<[f64; 2]> = flat.chunks_exact(2).map(|m| [m[0], m[1]]).collect();
    let batch = CandidateBatch::new(&geometry, &params, pads, backgrounds).map_err(value_error)?;
    let shape = batch.output_shape(motions.len());
    // Allocated by numpy (which asks for huge pages on large arrays) rather than moved in from
    // a Vec: first-touch page faults of a fresh 100 MB Vec in 4 KiB pages cost several times
    // the kernel itself. Pass `out` to avoid fresh memory altogether.
    let array = match out {
        Some(o) if !o.is_none() => out_arg(o, shape)?,
        _ => PyArray5::<f32>::zeros(py, shape, false),
    };
    {
        let mut guard = array
            .try_readwrite()
            .map_err(|e| PyValueError::new_err(format!("out: {e}")))?;
        let slice = guard
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("out: {e}")))?;
        py.detach(|| batch.write_into(&motions, slice))
            .map_err(value_error)?;
    }
    Ok(array)
}

/// The `out` argument of `candidate_batch`: a writeable, C-contiguous float32 array of the
/// result's shape.
fn out_arg<'py>(obj: &Bound<'py, PyAny>, shape: [usize; 5]) -> PyResult<Bound<'py, PyArray5<f32>>> {
    let py = obj.py();
    let bad = |what: String| PyValueError::new_err(format!("out: {what}"));
    let untyped = obj
        .cast::<PyUntypedArray>()
        .map_err(|_| bad("expected a numpy.ndarray of dtype float32".into()))?;
    if untyped.shape() != shape {
        return Err(bad(format!(
            "expected shape {shape:?}, got {:?}",
            untyped.shape()
        )));
    }
    if !untyped.dtype().is_equiv_to(&numpy::dtype::<f32>(py)) {
        return Err(bad(format!(
            "expected dtype float32, got {}",
            untyped.dtype()
        )));
    }
    if !untyped.is_c_contiguous() {
        return Err(bad("array must be C-contiguous".into()));
    }
    obj.cast::<PyArray5<f32>>()
        .cloned()
        .map_err(|e| bad(e.to_string()))
}

/// The contact-patch centroid of one pad's image against its no-contact reference, or `None`
/// without contact. Returns a dict: `pixel_uv` (u, v), `in_pad_m` (x_pad, y_pad),
/// `in_hand_m` (y_hand, z_hand), `area_px`. `peel_halo=False` keeps the gel's elastic halo in
/// the mask (for a sensor without a fabric skin, `regrasp_tactile::contact::halo`).
#[pyfunction]
#[pyo3(signature = (image, background, *, pad = "left", active_area_m = (0.024, 0.032), threshold = ContactMask::default().threshold, min_pixels = ContactMask::default().min_pixels, peel_halo = ContactMask::default().peel_halo))]
#[allow(clippy::too_many_arguments)] // the Python signature's keywords
fn contact_centroid<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    background: &Bound<'py, PyAny>,
    pad: &str,
    active_area_m: (f64, f64),
    threshold: u8,
    min_pixels: usize,
    peel_halo: bool,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let pad = pad_arg(pad)?;
    let (img_a, bg_a) = (
        image_arg("image", image)?,
        image_arg("background", background)?,
    );
    let (img, bg) = (view("image", &img_a)?, view("background", &bg_a)?);
    let geometry = SensorGeometry::new(
        [img.height_px(), img.width_px()],
        [active_area_m.0, active_area_m.1],
    )
    .map_err(value_error)?;
    let mask = ContactMask {
        threshold,
        min_pixels,
        peel_halo,
        ..ContactMask::default()
    };
    let found = py
        .detach(|| regrasp_tactile::contact_centroid(&geometry, pad, img, bg, &mask))
        .map_err(value_error)?;
    found
        .map(|c| {
            let d = PyDict::new(py);
            d.set_item("pixel_uv", (c.pixel_uv[0], c.pixel_uv[1]))?;
            d.set_item("in_pad_m", (c.in_pad_m[0], c.in_pad_m[1]))?;
            d.set_item("in_hand_m", (c.in_hand_m[0], c.in_hand_m[1]))?;
            d.set_item("area_px", c.area_px)?;
            Ok(d)
        })
        .transpose()
}

/// The first and last image column (`u`) holding contact in one pad's image against its
/// no-contact reference, or `None` without contact (the test behind the planner's
/// `lateral_end_visible`: a span that stops short of a border shows an end of the object).
#[pyfunction]
#[pyo3(signature = (image, background, *, threshold = ContactMask::default().threshold, min_pixels = ContactMask::default().min_pixels, peel_halo = ContactMask::default().peel_halo))]
fn contact_column_span(
    py: Python<'_>,
    image: &Bound<'_, PyAny>,
    background: &Bound<'_, PyAny>,
    threshold: u8,
    min_pixels: usize,
    peel_halo: bool,
) -> PyResult<Option<(usize, usize)>> {
    let (img_a, bg_a) = (
        image_arg("image", image)?,
        image_arg("background", background)?,
    );
    let (img, bg) = (view("image", &img_a)?, view("background", &bg_a)?);
    let mask = ContactMask {
        threshold,
        min_pixels,
        peel_halo,
        ..ContactMask::default()
    };
    py.detach(|| regrasp_tactile::contact_column_span(img, bg, &mask))
        .map_err(value_error)
}

/// The imprint shift `(du, dv)` in pixels (rounded) that a hand motion `(dy, dz)` in metres
/// produces on `pad` ("left" or "right"), by the convention of `ARCHITECTURE.md`.
#[pyfunction]
#[pyo3(signature = (pad, motion_in_hand_m, *, resolution_px = (96, 128), active_area_m = (0.024, 0.032)))]
fn pixel_shift_for_hand_motion(
    pad: &str,
    motion_in_hand_m: (f64, f64),
    resolution_px: (usize, usize),
    active_area_m: (f64, f64),
) -> PyResult<(i64, i64)> {
    let pad = pad_arg(pad)?;
    let geometry = SensorGeometry::new(
        [resolution_px.0, resolution_px.1],
        [active_area_m.0, active_area_m.1],
    )
    .map_err(value_error)?;
    if !(motion_in_hand_m.0.is_finite() && motion_in_hand_m.1.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "motion_in_hand_m: must be finite, got {motion_in_hand_m:?}"
        )));
    }
    let [du, dv] =
        geometry.pixel_shift_for_hand_motion(pad, [motion_in_hand_m.0, motion_in_hand_m.1]);
    Ok((du, dv))
}

/// Registers the kernel functions and constants on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(shift_mirror, m)?)?;
    m.add_function(wrap_pyfunction!(preprocess, m)?)?;
    m.add_function(wrap_pyfunction!(candidate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(contact_centroid, m)?)?;
    m.add_function(wrap_pyfunction!(contact_column_span, m)?)?;
    m.add_function(wrap_pyfunction!(pixel_shift_for_hand_motion, m)?)?;
    m.add("DEFAULT_MIRROR_WIDTH_PX", DEFAULT_MIRROR_WIDTH_PX)?;
    Ok(())
}
