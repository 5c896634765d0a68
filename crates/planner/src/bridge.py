"""Helper run inside the planner's embedded interpreter (crates/planner/src/torch.rs).

Loads a TorchScript grasp-quality model with its metadata.json and runs batched forward passes
on a float32 buffer shared with Rust (torch.from_numpy: no copy).
"""

import os
import time
import warnings

import numpy as np
import torch

torch.set_grad_enabled(False)


def _threads() -> int:
    """Intra-op threads: $REGRASP_TORCH_THREADS, default 1. On the project's shared 2-core
    machines one thread was 2-4x faster than two for the planner's batches (the closed-loop eval
    also runs the simulator on the other cores)."""
    try:
        return max(1, int(os.environ.get("REGRASP_TORCH_THREADS", "1")))
    except ValueError:
        return 1


torch.set_num_threads(_threads())
# torch.jit.load/script warn that TorchScript is deprecated: the planner knows; keep stderr clean.
warnings.filterwarnings("ignore", category=FutureWarning, module=r"torch\.jit")


def load(path: str) -> tuple[torch.jit.ScriptModule, str]:
    """Loads the model on the CPU; returns it and its metadata.json text ("" if absent)."""
    extra = {"metadata.json": ""}
    model = torch.jit.load(path, map_location="cpu", _extra_files=extra)
    model.eval()
    # Freezing inlines the weights and folds batch norms into the convolutions: the same outputs,
    # about twice as fast on the CPU. Only `forward` is kept, which is all the planner calls.
    try:
        model = torch.jit.freeze(model)
    except Exception:  # any model that torch cannot freeze still runs unfrozen
        pass
    meta = extra["metadata.json"]
    if isinstance(meta, bytes):
        meta = meta.decode("utf-8")
    return model, meta


def forward(
    model: torch.jit.ScriptModule, flat: np.ndarray, n: int, c: int, h: int, w: int
) -> tuple[np.ndarray, float]:
    """Scores N candidate pairs stored as one N x 2 x C x H x W buffer.

    Returns the N qualities (float32) and the seconds spent in the model itself.
    """
    x = torch.from_numpy(flat).view(n, 2, c, h, w)
    start = time.perf_counter()
    with torch.inference_mode():
        out = model(x[:, 0], x[:, 1])
    model_s = time.perf_counter() - start
    if not isinstance(out, torch.Tensor):
        raise ValueError(f"forward returned {type(out).__name__}, expected a tensor")
    if out.dim() == 2 and out.shape[1] == 1:
        out = out[:, 0]
    if out.dim() != 1 or out.shape[0] != n:
        raise ValueError(f"output shape {tuple(out.shape)}, expected ({n},) or ({n}, 1)")
    return out.to(torch.float32).contiguous().numpy(), model_s
