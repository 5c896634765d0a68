"""Registers ``regrasp/TactileRegrasp-v0`` with Gymnasium on ``import regrasp``, without making
that import pay for Gymnasium (about 0.1 s) or fail without it.

If Gymnasium is already imported, the environment is registered at once; otherwise a one-shot
import hook (a ``sys.meta_path`` finder) registers it right after ``import gymnasium``
finishes, whenever that happens. Without Gymnasium installed nothing happens.
``gymnasium.make("regrasp:regrasp/TactileRegrasp-v0")`` works from a fresh interpreter too
(Gymnasium imports the module before the id).
"""

from __future__ import annotations

import importlib.util
import sys
import warnings
from collections.abc import Sequence
from importlib.abc import MetaPathFinder
from importlib.machinery import ModuleSpec
from types import ModuleType


def _register() -> None:
    """Registers the environment; a failure (e.g. an incompatible Gymnasium) is a warning."""
    try:
        from regrasp.env import register

        register()
    except Exception as err:  # never break the user's `import gymnasium`
        warnings.warn(f"regrasp: could not register the Gymnasium environment: {err}", stacklevel=2)


class _RegisterAfterGymnasium(MetaPathFinder):
    """Finds ``gymnasium`` through the other finders, and makes its loader register the
    environment after the package has run; then steps out of ``sys.meta_path``."""

    def find_spec(
        self,
        fullname: str,
        path: Sequence[str] | None,
        target: ModuleType | None = None,
    ) -> ModuleSpec | None:
        """The real spec of ``gymnasium`` with the registration chained to its execution."""
        if fullname != "gymnasium":
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        loader = spec.loader if spec is not None else None
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        exec_module = loader.exec_module

        def exec_then_register(module: ModuleType) -> None:
            exec_module(module)
            _register()

        loader.exec_module = exec_then_register  # type: ignore[method-assign]
        return spec


def install() -> None:
    """Registers now if Gymnasium is imported, else once it is (idempotent)."""
    if sys.modules.get("gymnasium") is not None:
        _register()
    elif not any(isinstance(f, _RegisterAfterGymnasium) for f in sys.meta_path):
        sys.meta_path.insert(0, _RegisterAfterGymnasium())
