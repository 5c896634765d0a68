"""The tactile kernels of ``regrasp._native`` against plain numpy implementations written here."""

import numpy as np
import pytest

import regrasp

RNG_SEED = 20181001


# --- numpy references ---------------------------------------------------------------------------


def fold_source(length: int, shift: int, width: int) -> np.ndarray:
    """Source index of every output index of a 1-D shift with the mirror fold (issue 2 text)."""
    keep_lo = max(shift, 0)
    keep_hi = length + min(shift, 0)  # exclusive
    band = min(width, keep_hi - keep_lo)
    out = np.arange(length) - shift
    for o in range(length):
        if o < keep_lo:
            k = keep_lo - 1 - o
            edge_side = keep_lo  # first kept output index
            step = 1
        elif o >= keep_hi:
            k = o - keep_hi
            edge_side = keep_hi - 1
            step = -1
        else:
            continue
        m = k % (2 * band)
        b = m if m < band else 2 * band - 1 - m
        out[o] = edge_side + step * b - shift
    return out


def shift_mirror_np(img: np.ndarray, dx: int, dy: int, width: int) -> np.ndarray:
    h, w, _ = img.shape
    rows = fold_source(h, dy, width)
    cols = fold_source(w, dx, width)
    return img[rows][:, cols]


def resize_map(src: int, dst: int) -> np.ndarray:
    return ((2 * np.arange(dst) + 1) * src) // (2 * dst)


def preprocess_np(img, bg, hw, mean, std) -> np.ndarray:
    rows, cols = resize_map(img.shape[0], hw[0]), resize_map(img.shape[1], hw[1])
    x = img[rows][:, cols].astype(np.float32)
    if bg is not None:
        x = x - bg[rows][:, cols].astype(np.float32)
    x = (x / np.float32(255) - np.asarray(mean, np.float32)) / np.asarray(std, np.float32)
    return np.ascontiguousarray(x.transpose(2, 0, 1))


def round_half_away(x: float) -> int:
    return int(np.sign(x) * np.floor(abs(x) + 0.5))


def pad_shift_np(pad: str, motion, resolution, area) -> tuple[int, int]:
    """ARCHITECTURE.md's table: u along +y (left) / -y (right), v along -z."""
    u_dir = np.array([1.0, 0.0]) if pad == "left" else np.array([-1.0, 0.0])
    v_dir = np.array([0.0, -1.0])
    d = np.asarray(motion, np.float64)
    du = -(d @ u_dir) * resolution[1] / area[1]
    dv = -(d @ v_dir) * resolution[0] / area[0]
    return round_half_away(du), round_half_away(dv)


def random_image(rng, h: int, w: int, c: int = 3) -> np.ndarray:
    return rng.integers(0, 256, size=(h, w, c), dtype=np.uint8)


# --- shift_mirror ---------------------------------------------------------------------------------


def test_issue_examples():
    row = np.arange(8, dtype=np.uint8).reshape(1, 8, 1)
    assert regrasp.shift_mirror(row, 3, 0, 2).ravel().tolist() == [1, 1, 0, 0, 1, 2, 3, 4]
    assert regrasp.shift_mirror(row, -3, 0, 2).ravel().tolist() == [3, 4, 5, 6, 7, 7, 6, 6]
    col = row.reshape(8, 1, 1)
    assert regrasp.shift_mirror(col, 0, 3, 2).ravel().tolist() == [1, 1, 0, 0, 1, 2, 3, 4]


def test_shift_mirror_matches_numpy_fold():
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(40):
        h, w, c = rng.integers(1, 40), rng.integers(1, 40), rng.integers(1, 4)
        img = random_image(rng, h, w, c)
        dx = int(rng.integers(-(w - 1), w))
        dy = int(rng.integers(-(h - 1), h))
        width = int(rng.integers(1, 20))
        got = regrasp.shift_mirror(img, dx, dy, width)
        assert got.dtype == np.uint8 and got.shape == img.shape
        np.testing.assert_array_equal(got, shift_mirror_np(img, dx, dy, width))


def test_default_width_is_15_and_differs_from_np_pad_for_long_shifts():
    row = np.arange(64, dtype=np.uint8).reshape(1, 64, 1)
    got = regrasp.shift_mirror(row, 40, 0)
    np.testing.assert_array_equal(got, shift_mirror_np(row, 40, 0, 15))
    assert regrasp.DEFAULT_MIRROR_WIDTH_PX == 15
    # np.pad(mode="symmetric") reflects the whole remaining image, not a 15 px band.
    padded = np.pad(row[:, :24], ((0, 0), (40, 0), (0, 0)), mode="symmetric")
    assert not np.array_equal(got, padded)


def test_zero_shift_is_identity_and_no_content_is_an_error():
    rng = np.random.default_rng(RNG_SEED + 1)
    img = random_image(rng, 12, 17)
    np.testing.assert_array_equal(regrasp.shift_mirror(img, 0, 0), img)
    for dx, dy in [(17, 0), (-17, 0), (0, 12), (0, -40)]:
        with pytest.raises(ValueError, match="no content"):
            regrasp.shift_mirror(img, dx, dy)
    with pytest.raises(ValueError, match="mirror_width_px"):
        regrasp.shift_mirror(img, 1, 0, 0)


def test_bad_arrays_raise_value_error():
    img = np.zeros((8, 8, 3), np.uint8)
    with pytest.raises(ValueError, match="dtype uint8"):
        regrasp.shift_mirror(img.astype(np.float32), 1, 1)
    with pytest.raises(ValueError, match=r"shape \(H, W, C\)"):
        regrasp.shift_mirror(img[:, :, 0], 1, 1)
    with pytest.raises(ValueError, match="C-contiguous"):
        regrasp.shift_mirror(img[:, ::2], 1, 1)
    with pytest.raises(ValueError, match="numpy.ndarray"):
        regrasp.shift_mirror([[1, 2]], 1, 1)


# --- preprocess -----------------------------------------------------------------------------------


@pytest.mark.parametrize("with_background", [False, True])
@pytest.mark.parametrize("hw", [(96, 128), (224, 224), (40, 50)])
def test_preprocess_matches_numpy(with_background, hw):
    rng = np.random.default_rng(RNG_SEED + 2)
    img, bg = random_image(rng, 96, 128), random_image(rng, 96, 128)
    mean, std = [0.1, 0.2, 0.3], [0.5, 0.25, 2.0]
    got = regrasp.preprocess(
        img,
        bg if with_background else None,
        height_px=hw[0],
        width_px=hw[1],
        mean=mean,
        std=std,
    )
    assert got.dtype == np.float32 and got.shape == (3, *hw)
    want = preprocess_np(img, bg if with_background else None, hw, mean, std)
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6)


def test_preprocess_defaults_are_scaling_only():
    img = np.array([[[0], [51], [255]]], np.uint8)
    got = regrasp.preprocess(img)
    np.testing.assert_allclose(got.ravel(), [0.0, 0.2, 1.0], rtol=1e-6)
    with pytest.raises(ValueError, match="std"):
        regrasp.preprocess(img, std=[0.0])
    with pytest.raises(ValueError, match="channel"):
        regrasp.preprocess(np.zeros((4, 4, 3), np.uint8), mean=[0.0], std=[1.0])


# --- candidate_batch ------------------------------------------------------------------------------


def candidate_batch_np(left, right, motions, bgs, area, hw, mean, std, width) -> np.ndarray:
    out = []
    for motion in motions:
        per_pad = []
        for pad, img, bg in (("left", left, bgs[0]), ("right", right, bgs[1])):
            du, dv = pad_shift_np(pad, motion, img.shape[:2], area)
            shifted = shift_mirror_np(img, du, dv, width)
            bg_shifted = None if bg is None else shift_mirror_np(bg, du, dv, width)
            per_pad.append(preprocess_np(shifted, bg_shifted, hw, mean, std))
        out.append(np.stack(per_pad))
    return np.stack(out) if out else np.zeros((0, 2, 3, *hw), np.float32)


@pytest.mark.parametrize("with_background", [False, True])
def test_candidate_batch_matches_numpy(with_background):
    rng = np.random.default_rng(RNG_SEED + 3)
    left, right = random_image(rng, 96, 128), random_image(rng, 96, 128)
    bgs = (random_image(rng, 96, 128), random_image(rng, 96, 128))
    # Up to ±10 mm along y (40 px) and ±6 mm along z (24 px): multi-fold mirrors included.
    motions = np.column_stack([rng.uniform(-0.01, 0.01, 9), rng.uniform(-0.006, 0.006, 9)])
    motions[0] = 0.0
    mean, std, hw = [0.4, 0.5, 0.6], [0.2, 0.3, 0.25], (64, 80)
    kwargs = {}
    if with_background:
        kwargs = {"background_left": bgs[0], "background_right": bgs[1]}
    got = regrasp.candidate_batch(
        left, right, motions, height_px=hw[0], width_px=hw[1], mean=mean, std=std, **kwargs
    )
    assert got.dtype == np.float32 and got.shape == (9, 2, 3, *hw)
    assert got.flags["C_CONTIGUOUS"]
    want = candidate_batch_np(
        left,
        right,
        motions,
        bgs if with_background else (None, None),
        (0.024, 0.032),
        hw,
        mean,
        std,
        15,
    )
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6)
    # The zero motion is the preprocessed image, bit for bit.
    pre = regrasp.preprocess(
        left, kwargs.get("background_left"), height_px=hw[0], width_px=hw[1], mean=mean, std=std
    )
    np.testing.assert_array_equal(got[0, 0], pre)


def test_candidate_batch_errors():
    img = np.zeros((96, 128, 3), np.uint8)
    ok = np.zeros((1, 2))
    with pytest.raises(ValueError, match="both or neither"):
        regrasp.candidate_batch(img, img, ok, background_left=img)
    with pytest.raises(ValueError, match=r"shape \(N, 2\)"):
        regrasp.candidate_batch(img, img, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="float64"):
        regrasp.candidate_batch(img, img, np.zeros((3, 2), np.float32))
    with pytest.raises(ValueError, match="candidate 1"):
        regrasp.candidate_batch(img, img, np.array([[0.0, 0.0], [0.05, 0.0]]))
    with pytest.raises(ValueError, match="not finite"):
        regrasp.candidate_batch(img, img, np.array([[np.nan, 0.0]]))
    with pytest.raises(ValueError, match="image shapes differ|active_area_m|resolution"):
        regrasp.candidate_batch(img, img[:48], ok)
    with pytest.raises(ValueError, match="active_area_m"):
        regrasp.candidate_batch(img, img, ok, active_area_m=(0.0, 0.032))
    assert regrasp.candidate_batch(img, img, np.zeros((0, 2))).shape == (0, 2, 3, 96, 128)


def test_candidate_batch_writes_into_out():
    rng = np.random.default_rng(RNG_SEED + 6)
    left, right = random_image(rng, 96, 128), random_image(rng, 96, 128)
    motions = np.array([[0.001, 0.0], [0.0, -0.002]])
    want = regrasp.candidate_batch(left, right, motions, height_px=32, width_px=48)
    out = np.full((2, 2, 3, 32, 48), np.nan, np.float32)
    got = regrasp.candidate_batch(left, right, motions, height_px=32, width_px=48, out=out)
    assert got is out
    np.testing.assert_array_equal(out, want)
    with pytest.raises(ValueError, match="out: expected shape"):
        regrasp.candidate_batch(left, right, motions, out=out)
    with pytest.raises(ValueError, match="out: expected dtype float32"):
        regrasp.candidate_batch(
            left, right, motions, height_px=32, width_px=48, out=out.astype(np.float64)
        )


# --- geometry -------------------------------------------------------------------------------------


def test_pixel_shift_sign_conventions():
    mm = 0.001
    # Hand +y: left imprint left, right imprint right (4 px per mm on the default sensor).
    assert regrasp.pixel_shift_for_hand_motion("left", (mm, 0.0)) == (-4, 0)
    assert regrasp.pixel_shift_for_hand_motion("right", (mm, 0.0)) == (4, 0)
    # Hand up (+z): both imprints down.
    assert regrasp.pixel_shift_for_hand_motion("left", (0.0, mm)) == (0, 4)
    assert regrasp.pixel_shift_for_hand_motion("right", (0.0, mm)) == (0, 4)
    rng = np.random.default_rng(RNG_SEED + 4)
    for _ in range(50):
        motion = tuple(rng.uniform(-0.02, 0.02, 2))
        for pad in ("left", "right"):
            got = regrasp.pixel_shift_for_hand_motion(pad, motion)
            assert got == pad_shift_np(pad, motion, (96, 128), (0.024, 0.032))
    with pytest.raises(ValueError, match="pad"):
        regrasp.pixel_shift_for_hand_motion("middle", (0.0, 0.0))


# --- contact centroid -----------------------------------------------------------------------------


def centroid_np(img, bg, threshold):
    """The area centroid of the pixels whose largest channel difference exceeds ``threshold``
    (the detector's mask where nothing is peeled or filled, as for the blob below)."""
    diff = np.abs(img.astype(np.int16) - bg.astype(np.int16)).max(axis=2)
    inside = diff > threshold
    v, u = np.indices(diff.shape)
    return u[inside].mean(), v[inside].mean()


def test_contact_centroid_matches_numpy_and_geometry():
    rng = np.random.default_rng(RNG_SEED + 5)
    bg = rng.integers(80, 120, size=(96, 128, 3), dtype=np.uint8)
    img = bg.copy()
    v, u = np.indices((96, 128))
    blob = (u - 90.0) ** 2 / 64 + (v - 30.0) ** 2 / 25 <= 1.0
    img[blob] = np.clip(img[blob].astype(int) + rng.integers(20, 100, (blob.sum(), 3)), 0, 255)
    got = regrasp.contact_centroid(img, bg, pad="left")
    assert got is not None
    want_u, want_v = centroid_np(img, bg, 12)
    assert got["pixel_uv"] == pytest.approx((want_u, want_v), abs=1e-9)
    assert got["area_px"] == int(blob.sum())
    # Left pad: +u is +y, +v is -z; pixel centres at (u + 0.5 - W/2) * w/W.
    x_pad = (want_u + 0.5 - 64) * 0.032 / 128
    y_pad = (want_v + 0.5 - 48) * 0.024 / 96
    assert got["in_pad_m"] == pytest.approx((x_pad, y_pad))
    assert got["in_hand_m"] == pytest.approx((x_pad, -y_pad))
    right = regrasp.contact_centroid(img, bg, pad="right")
    assert right["in_hand_m"] == pytest.approx((-x_pad, -y_pad))


def test_contact_centroid_none_without_contact():
    bg = np.full((96, 128, 3), 100, np.uint8)
    assert regrasp.contact_centroid(bg, bg) is None
    img = bg.copy()
    img[3, 3] = 255  # one noisy pixel is not a contact
    assert regrasp.contact_centroid(img, bg) is None
    assert regrasp.contact_centroid(img, bg, min_pixels=1) is not None


def test_peel_halo_keyword_keeps_the_gels_halo():
    # A 10 x 10 px press of 20 DN inside rings of 60, 40 and 20 DN decaying outward (the gel's
    # halo around a sharp edge): peeled by default, kept with peel_halo=False.
    bg = np.zeros((48, 64, 3), dtype=np.uint8)
    img = bg.copy()
    v, u = np.indices((48, 64))
    ring = np.maximum(np.abs(u - 32), np.abs(v - 24)) - 5
    for d, dn in ((0, 60), (1, 40), (2, 20)):
        img[ring == d] = dn
    img[ring < 0] = 20
    peeled = regrasp.contact_centroid(img, bg)
    kept = regrasp.contact_centroid(img, bg, peel_halo=False)
    assert peeled is not None and kept is not None
    assert peeled["area_px"] == 11 * 11
    assert kept["area_px"] == 15 * 15
    assert regrasp._native.contact_column_span(img, bg) == (27, 37)
    assert regrasp._native.contact_column_span(img, bg, peel_halo=False) == (25, 39)
