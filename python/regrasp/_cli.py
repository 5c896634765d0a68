"""Shared plumbing for the ``python -m regrasp.<module>`` entry points: the one user-facing error
type and the wrapper that turns it into one line on stderr and exit status 2 (no traceback)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn

from regrasp.errors import RegraspInputError as RegraspInputError


class ArgumentParser(argparse.ArgumentParser):
    """``argparse.ArgumentParser`` whose command-line errors are one line (``"<prog>: error: ..."``,
    exit status 2) like every other user error, instead of a usage block followed by the error."""

    def error(self, message: str) -> NoReturn:
        print(f"{self.prog}: error: {' '.join(message.split())} (see --help)", file=sys.stderr)
        raise SystemExit(2)


def print_report(markdown: str, out_dir: str | Path, files: Sequence[str], seconds: float) -> None:
    """Prints a command's Markdown report on stdout and, on stderr, which ``files`` it wrote into
    ``out_dir`` and how long it took."""
    print(markdown)
    print(
        f"wrote {Path(out_dir) / files[0]}, {', '.join(files[1:])} ({seconds:.0f} s)",
        file=sys.stderr,
    )


def run_main(
    prog: str, main: Callable[[Sequence[str] | None], None], argv: Sequence[str] | None
) -> int:
    """Runs ``main(argv)``; a :class:`RegraspInputError` becomes ``"<prog>: error: <message>"`` on
    stderr and return value 2. Anything else propagates (a bug deserves its traceback).
    Warnings (a truncated file whose complete grasps are used, say) are printed as one line
    each, ``"<prog>: warning: <message>"``."""
    import warnings

    def one_line(
        message: Warning | str,
        category: type[Warning],
        filename: str,
        lineno: int,
        line: str | None = None,
    ) -> str:
        return f"{prog}: warning: {' '.join(str(message).split())}\n"

    warnings.formatwarning = one_line
    try:
        main(argv)
    except RegraspInputError as err:
        message = " ".join(str(err).split())
        print(f"{prog}: error: {message}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    return 0


def positive_int(text: str) -> int:
    """``argparse`` type: an integer ≥ 1."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def non_negative_int(text: str) -> int:
    """``argparse`` type: an integer ≥ 0."""
    import argparse

    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be non-negative, got {value}")
    return value


def _finite_float(text: str, ok: Callable[[float], bool], what: str) -> float:
    """``argparse`` type helper: a finite float for which ``ok`` holds, else an
    ``ArgumentTypeError`` saying it ``must be`` ``what``."""
    import math

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(value) or not ok(value):
        raise argparse.ArgumentTypeError(f"must be {what}, got {text}")
    return value


def positive_float(text: str) -> float:
    """``argparse`` type: a finite float > 0."""
    return _finite_float(text, lambda v: v > 0, "a finite number > 0")


def non_negative_float(text: str) -> float:
    """``argparse`` type: a finite float ≥ 0."""
    return _finite_float(text, lambda v: v >= 0, "a finite number >= 0")


def fraction(text: str) -> float:
    """``argparse`` type: a float in [0, 1)."""
    return _finite_float(text, lambda v: 0.0 <= v < 1.0, "in [0, 1)")
