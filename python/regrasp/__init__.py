"""Tactile regrasp: grasp adjustments via simulated tactile transformations.

The heavy lifting (image kernels, MCAP decoding) lives in the Rust extension ``regrasp._native``;
learning lives in :mod:`regrasp.model` and :mod:`regrasp.train`.
"""

from regrasp._native import *  # noqa: F403
