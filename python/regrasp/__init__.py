"""Tactile regrasp: grasp adjustments via simulated tactile transformations.

The heavy lifting (image kernels, MCAP decoding) lives in the Rust extension ``regrasp._native``;
learning lives in :mod:`regrasp.model` and :mod:`regrasp.train`. The kernels are re-exported
here: :func:`shift_mirror`, :func:`preprocess`, :func:`candidate_batch`,
:func:`contact_centroid`, :func:`pixel_shift_for_hand_motion`.
"""

from regrasp._native import *  # noqa: F403
from regrasp._native import DEFAULT_MIRROR_WIDTH_PX as DEFAULT_MIRROR_WIDTH_PX
from regrasp._native import candidate_batch as candidate_batch
from regrasp._native import contact_centroid as contact_centroid
from regrasp._native import pixel_shift_for_hand_motion as pixel_shift_for_hand_motion
from regrasp._native import preprocess as preprocess
from regrasp._native import shift_mirror as shift_mirror
