"""The package's error type. Every library module raises :class:`RegraspInputError` for bad
input (a file that is not what it should be, an impossible parameter); the command-line entry
points (``regrasp._cli.run_main``) turn it into one error line and exit code 2."""

from __future__ import annotations


class RegraspInputError(Exception):
    """Bad user input: a missing or malformed file, an empty dataset, an unknown object name or an
    impossible parameter. The message names the file or parameter and the problem, on one line."""
