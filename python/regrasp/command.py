"""The ``regrasp`` command of an installed package (``[project.scripts]``, also
``python -m regrasp``): the Rust command line compiled into the extension
(:func:`regrasp._native.run_cli`), run in this interpreter.

It behaves as the ``regrasp`` binary built by cargo: the Python subcommands (``train``,
``eval quality``, ...) run with this interpreter (``sys.executable``), the default model is the
one shipped inside the package (:func:`packaged_model`), SIGINT and SIGTERM stop a run cleanly.
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Sequence
from pathlib import Path


def packaged_model() -> Path | None:
    """The model shipped inside the installed package (``regrasp/models/default.pt``, put there by
    the wheel build), or ``None`` in a source checkout, whose model is the repository's
    ``assets/models/default.pt``."""
    path = Path(__file__).resolve().parent / "models" / "default.pt"
    return path if path.is_file() else None


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line ``argv`` (default: ``sys.argv[1:]``) and exits with its status."""
    from regrasp import _native

    args = list(sys.argv[1:] if argv is None else argv)
    # The Rust side handles SIGINT itself (a clean stop, then a hard one): Python's handler
    # would raise KeyboardInterrupt after it returns.
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    # The planner's TorchScript bridge adds the venv's site-packages; in this interpreter they
    # are already on sys.path, and this keeps it from looking for another venv.
    if sys.prefix != sys.base_prefix:
        os.environ.setdefault("REGRASP_VENV", sys.prefix)
    model = packaged_model()
    code = _native.run_cli(["regrasp", *args], sys.executable, None if model is None else model)
    sys.stdout.flush()
    raise SystemExit(code)
