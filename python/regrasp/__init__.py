"""Tactile regrasp: grasp adjustments via simulated tactile transformations.

The heavy lifting (image kernels, MCAP decoding) lives in the Rust extension ``regrasp._native``;
learning lives in :mod:`regrasp.model` and :mod:`regrasp.train`. The kernels are re-exported
here: :func:`shift_mirror`, :func:`preprocess`, :func:`candidate_batch`,
:func:`contact_centroid`, :func:`pixel_shift_for_hand_motion`; the package's version is
``regrasp.__version__``.
"""

from importlib.metadata import PackageNotFoundError as _PackageNotFoundError
from importlib.metadata import version as _version

from regrasp import _gym_hook
from regrasp._native import *  # noqa: F403
from regrasp._native import DEFAULT_MIRROR_WIDTH_PX as DEFAULT_MIRROR_WIDTH_PX
from regrasp._native import candidate_batch as candidate_batch
from regrasp._native import contact_centroid as contact_centroid
from regrasp._native import pixel_shift_for_hand_motion as pixel_shift_for_hand_motion
from regrasp._native import preprocess as preprocess
from regrasp._native import shift_mirror as shift_mirror

# The extension's step-by-step classes return plain dicts; `regrasp.Cell` / `regrasp.Episode`
# are their typed wrappers in regrasp.sim (lazy, below).
for _raw in ("Cell", "Episode"):
    globals().pop(_raw, None)
del _raw

try:
    #: The installed package's version (the workspace version in Cargo.toml, via maturin).
    __version__: str = _version("regrasp")
except _PackageNotFoundError:  # imported from a source tree that was never installed
    __version__ = "0+unknown"

# The Gymnasium environment `regrasp/TactileRegrasp-v0` (regrasp.env), registered without
# importing gymnasium here (regrasp._gym_hook).
_gym_hook.install()

# Learning side (dataset, model, training, export): re-exported lazily so that `import regrasp`
# (e.g. for `regrasp.read_grasps`) does not pay for importing torch.
_LAZY_EXPORTS = {
    "GraspDataset": "regrasp.dataset",
    "PreprocessParams": "regrasp.dataset",
    "GraspQualityNet": "regrasp.model",
    "TrainConfig": "regrasp.recipe",
    "load_torchscript": "regrasp.export",
    "RegraspInputError": "regrasp.errors",
    "Cell": "regrasp.sim",
    "Episode": "regrasp.sim",
}


def __getattr__(name: str) -> object:
    """Imports the learning-side names of ``_LAZY_EXPORTS`` on first use."""
    module = _LAZY_EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'regrasp' has no attribute {name!r}")
    import importlib

    return getattr(importlib.import_module(module), name)
