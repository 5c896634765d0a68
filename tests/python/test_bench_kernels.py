"""Benchmarks: the Rust candidate batch kernel against a vectorised numpy implementation.

Run with ``.venv/bin/python -m pytest tests/python/test_bench_kernels.py --benchmark-enable``
(``RAYON_NUM_THREADS=1`` for one core). With benchmarks disabled (the default in pyproject.toml)
each case runs once as a correctness check of the numpy implementation against the kernel.
"""

import numpy as np
import pytest

import regrasp

AREA_M = (0.032, 0.032)  # 224 px over 32 mm on both axes
MEAN = np.array([0.485, 0.456, 0.406], np.float32)
STD = np.array([0.229, 0.224, 0.225], np.float32)
WIDTH = 15


def fold_maps(length: int, shifts: np.ndarray, width: int) -> np.ndarray:
    """Vectorised mirror-fold index maps: ``(len(shifts), length)`` source indices."""
    o = np.arange(length)[None, :]
    d = shifts[:, None]
    keep_lo = np.maximum(d, 0)
    keep_hi = length + np.minimum(d, 0)
    band = np.minimum(width, keep_hi - keep_lo)
    low = o < keep_lo
    high = o >= keep_hi
    k = np.where(low, keep_lo - 1 - o, o - keep_hi)
    m = np.mod(k, 2 * band)
    b = np.where(m < band, m, 2 * band - 1 - m)
    src = o - d
    src = np.where(low, b, src)
    return np.where(high, length - 1 - b, src)


def candidate_batch_numpy(left, right, motions, bg_left=None, bg_right=None) -> np.ndarray:
    """The batch kernel in vectorised numpy (no resize: 224 -> 224)."""
    h, w, _ = left.shape
    pads = np.stack([left, right]).astype(np.float32)
    if bg_left is not None:
        pads -= np.stack([bg_left, bg_right]).astype(np.float32)
    planes = ((pads / np.float32(255) - MEAN) / STD).transpose(0, 3, 1, 2)  # 2, C, H, W
    du = np.stack([-motions[:, 0], motions[:, 0]], axis=1) * (w / AREA_M[1])  # N, 2
    dv = np.stack([motions[:, 1], motions[:, 1]], axis=1) * (h / AREA_M[0])
    du = (np.sign(du) * np.floor(np.abs(du) + 0.5)).astype(np.int64)
    dv = (np.sign(dv) * np.floor(np.abs(dv) + 0.5)).astype(np.int64)
    rows = fold_maps(h, dv.ravel(), WIDTH).reshape(len(motions), 2, h)
    cols = fold_maps(w, du.ravel(), WIDTH).reshape(len(motions), 2, w)
    pad_idx = np.arange(2)[None, :, None, None, None]
    chan_idx = np.arange(3)[None, None, :, None, None]
    return planes[
        pad_idx, chan_idx, rows[:, :, None, :, None], cols[:, :, None, None, :]
    ]  # N, 2, C, h, w


def candidate_batch_numpy_take(left, right, motions) -> np.ndarray:
    """The same with one pass of ``np.take`` per candidate and pad (often faster than one 5-D
    fancy index): the second numpy baseline."""
    h, w, _ = left.shape
    planes = ((np.stack([left, right]) / np.float32(255) - MEAN) / STD).astype(np.float32)
    planes = np.ascontiguousarray(planes.transpose(0, 3, 1, 2))
    out = np.empty((len(motions), 2, 3, h, w), np.float32)
    for n, (dy, dz) in enumerate(motions):
        for p, sign in enumerate((-1.0, 1.0)):
            du = sign * dy * (w / AREA_M[1])
            dv = dz * (h / AREA_M[0])
            du = int(np.sign(du) * np.floor(abs(du) + 0.5))
            dv = int(np.sign(dv) * np.floor(abs(dv) + 0.5))
            rows = fold_maps(h, np.array([dv]), WIDTH)[0]
            cols = fold_maps(w, np.array([du]), WIDTH)[0]
            out[n, p] = planes[p].take(rows, axis=1).take(cols, axis=2)
    return out


def motions(n: int) -> np.ndarray:
    k = np.arange(n)
    return np.column_stack([0.016 * (k / max(n, 2) - 0.5), 0.008 * (k % 3 - 1.0)])


@pytest.fixture(scope="module")
def pads():
    rng = np.random.default_rng(7)
    return [rng.integers(0, 256, (224, 224, 3), dtype=np.uint8) for _ in range(4)]


def rust(pads, m, background: bool) -> np.ndarray:
    kwargs = {"background_left": pads[2], "background_right": pads[3]} if background else {}
    return regrasp.candidate_batch(
        pads[0],
        pads[1],
        m,
        active_area_m=AREA_M,
        mean=MEAN.tolist(),
        std=STD.tolist(),
        mirror_width_px=WIDTH,
        **kwargs,
    )


@pytest.mark.parametrize("n", [11, 121])
def test_bench_batch_rust(benchmark, pads, n):
    m = motions(n)
    out = benchmark(rust, pads, m, False)
    assert out.shape == (n, 2, 3, 224, 224)


@pytest.mark.parametrize("n", [11, 121])
def test_bench_batch_rust_out(benchmark, pads, n):
    """Into a reused output array (no fresh memory: what a planning loop would do)."""
    m = motions(n)
    out = np.empty((n, 2, 3, 224, 224), np.float32)

    def run() -> np.ndarray:
        return regrasp.candidate_batch(
            pads[0],
            pads[1],
            m,
            active_area_m=AREA_M,
            mean=MEAN.tolist(),
            std=STD.tolist(),
            mirror_width_px=WIDTH,
            out=out,
        )

    assert benchmark(run) is out
    if n <= 11:
        np.testing.assert_array_equal(out, rust(pads, m, False))


@pytest.mark.parametrize("n", [11, 121])
def test_bench_batch_numpy(benchmark, pads, n):
    m = motions(n)
    out = benchmark(candidate_batch_numpy, pads[0], pads[1], m)
    assert out.shape == (n, 2, 3, 224, 224)
    if n <= 11:  # the check costs seconds at 121 candidates
        np.testing.assert_allclose(out, rust(pads, m, False), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("n", [11, 121])
def test_bench_batch_numpy_take(benchmark, pads, n):
    m = motions(n)
    out = benchmark(candidate_batch_numpy_take, pads[0], pads[1], m)
    assert out.shape == (n, 2, 3, 224, 224)
    if n <= 11:  # the check costs seconds at 121 candidates
        np.testing.assert_allclose(out, rust(pads, m, False), rtol=1e-5, atol=1e-5)


def test_bench_batch_rust_background(benchmark, pads):
    m = motions(11)
    out = benchmark(rust, pads, m, True)
    want = candidate_batch_numpy(pads[0], pads[1], m, pads[2], pads[3])
    np.testing.assert_allclose(out, want, rtol=1e-5, atol=1e-5)


def test_bench_batch_numpy_background(benchmark, pads):
    m = motions(11)
    benchmark(candidate_batch_numpy, pads[0], pads[1], m, pads[2], pads[3])
