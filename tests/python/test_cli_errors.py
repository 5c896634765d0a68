"""End-to-end bad-input behaviour of the installed ``regrasp`` binary.

(Over 700 lines on purpose: one short test per bad input of every command, the contract in one
place; splitting it by command would scatter the shared fixtures.)

The contract users rely on: bad input (missing or malformed URDF/mesh, a corrupt or truncated
MCAP, a model file that is not TorchScript or has the wrong output shape, images of the wrong
size, NaN, impossible parameters) gives ONE error line on stderr that names the offending file
(or parameter) and the problem, exit code 2, no panic and no Python traceback, and nothing
already written is lost.

Every test runs the real binary (``<repo>/.venv/bin/regrasp``, else ``target/release/regrasp``,
or ``$REGRASP_BIN``) on tiny inputs written into a temporary folder.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
VENV = REPO / ".venv"
OBJECT_URDF = REPO / "assets" / "objects" / "blue_tube.urdf"
GRIPPER_URDF = REPO / "assets" / "gripper" / "wsg50_gelslim.urdf"
GRIPPER_SENSOR = REPO / "assets" / "gripper" / "wsg50_gelslim.sensor.json"

#: Seconds before a single command counts as hung.
TIMEOUT_S = 180
#: The tiny dataset of the MCAP cases.
COLLECT_ARGS = ["--objects", "blue_tube", "--grasps-per-object", "2", "--seed", "5"]

# Problem wordings (case-insensitive regular expressions).
MISSING = r"no such file|not found|does not exist|cannot open|missing"
MALFORMED_XML = r"malformed|xml|parse|syntax|no elements|unexpected"
NOT_MCAP = r"not an mcap|not a grasp log|empty|magic|invalid mcap"
TRUNCATED = r"truncat|damaged|ended in the middle|incomplete|corrupt"
NOT_TORCHSCRIPT = r"torchscript|not a loadable|not a model|zip archive|corrupt"
UNWRITABLE = r"cannot write|cannot create|not a directory|does not exist|permission"


def _find_binary() -> Path | None:
    candidates = []
    if os.environ.get("REGRASP_BIN"):
        candidates.append(Path(os.environ["REGRASP_BIN"]))
    candidates += [VENV / "bin" / "regrasp", REPO / "target" / "release" / "regrasp"]
    for path in candidates:
        if path.is_file() and os.access(path, os.X_OK):
            return path
    return None


BINARY = _find_binary()

pytestmark = pytest.mark.skipif(
    BINARY is None,
    reason=(
        f"no regrasp binary: neither {VENV / 'bin' / 'regrasp'} nor "
        f"{REPO / 'target' / 'release' / 'regrasp'} exists (run `make setup` or "
        "`cargo build --release -p regrasp-cli`)"
    ),
)


def _env() -> dict[str, str]:
    """The caller's environment; a binary outside the venv is pointed at the venv's Python, as
    the installed ``.venv/bin/regrasp`` finds it on its own."""
    env = dict(os.environ)
    venv_python = VENV / "bin" / "python"
    if BINARY is not None and BINARY.parent != VENV / "bin" and venv_python.exists():
        env.setdefault("REGRASP_PYTHON", str(venv_python))
        env.setdefault("REGRASP_VENV", str(VENV))
    return env


def regrasp(args: Sequence[str | Path], cwd: Path) -> subprocess.CompletedProcess[str]:
    """Runs the binary with ``args`` in ``cwd``; stdout and stderr captured as text."""
    assert BINARY is not None
    return subprocess.run(
        [str(BINARY), *map(str, args)],
        cwd=cwd,
        env=_env(),
        capture_output=True,
        text=True,
        errors="replace",
        timeout=TIMEOUT_S,
        check=False,
    )


_ANSI = re.compile(r"\x1b\[[0-9;?]*[A-Za-z]")


def _is_progress_noise(line: str) -> bool:
    """A progress-bar redraw (tqdm / indicatif): carriage returns or terminal escapes."""
    return "\r" in line or "\x1b[" in line


def error_line(proc: subprocess.CompletedProcess[str]) -> str:
    """Checks the bad-input contract on a finished command and returns its one error line:
    exit code 2, no traceback or panic, and stderr's non-empty content a single line (progress
    redraws before it are tolerated)."""
    report = f"exit code {proc.returncode}\nstderr:\n{proc.stderr}\nstdout:\n{proc.stdout}"
    assert "Traceback" not in proc.stderr, report
    assert "panicked" not in proc.stderr, report
    assert proc.returncode == 2, report
    lines = [line for line in proc.stderr.split("\n") if line.strip()]
    assert lines, f"no error message on stderr\n{report}"
    *before, last = lines
    extra = [line for line in before if not _is_progress_noise(line)]
    assert not extra, f"stderr has {len(extra) + 1} lines, not one\n{report}"
    line = _ANSI.sub("", last.split("\r")[-1]).strip()
    assert line.startswith("regrasp") and "error:" in line, f"not an error line: {line!r}"
    return line


def assert_error(
    proc: subprocess.CompletedProcess[str], names: Sequence[str | Path], problem: str
) -> str:
    """:func:`error_line`, plus: the line contains every one of ``names`` (file paths as given
    on the command line, or parameters) and matches the ``problem`` regular expression."""
    line = error_line(proc)
    for name in names:
        assert str(name) in line, f"the error line does not name {str(name)!r}: {line!r}"
    assert re.search(problem, line, re.IGNORECASE), (
        f"the error line does not say the problem ({problem}): {line!r}"
    )
    return line


def write_bytes(path: Path, data: bytes) -> Path:
    path.write_bytes(data)
    return path


def edited(src: Path, dst: Path, old: str, new: str, count: int = -1) -> Path:
    """Copies the text file ``src`` to ``dst`` with ``old`` replaced by ``new``."""
    text = src.read_text()
    assert old in text, f"{src} no longer contains {old!r}: update the test"
    dst.write_text(text.replace(old, new, count))
    return dst


def gripper_copy(dst: Path, urdf_text: str | None = None) -> Path:
    """A gripper URDF at ``dst`` (the shipped one, or ``urdf_text``) with its sensor config
    beside it (``<stem>.sensor.json``), so that only the URDF is at fault."""
    dst.write_text(GRIPPER_URDF.read_text() if urdf_text is None else urdf_text)
    shutil.copyfile(GRIPPER_SENSOR, dst.with_name(f"{dst.stem}.sensor.json"))
    return dst


def read_grasps_quietly(path: Path) -> dict:
    import regrasp

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the "recovered N complete grasps" note
        return regrasp.read_grasps(path)


@dataclass(frozen=True)
class Fixtures:
    """Files shared by the tests (written once per module)."""

    folder: Path
    #: Two complete blue_tube grasps (seed 5).
    mcap: Path
    #: ``mcap`` cut inside its second grasp: exactly one complete grasp.
    truncated: Path
    #: 96 × 128 RGB PNGs, and one of 90 × 128.
    left_png: Path
    right_png: Path
    small_png: Path
    #: 4 KiB of random bytes named like a model.
    random_model: Path
    #: TorchScript with valid metadata whose forward returns N qualities.
    model: Path
    #: TorchScript with valid metadata whose forward returns (N, 3).
    wrong_shape_model: Path


def _one_grasp_cut(mcap: Path, dst: Path) -> Path:
    """Writes the longest tested prefix of ``mcap`` that holds exactly one complete grasp."""
    data = mcap.read_bytes()
    for fraction in (0.75, 0.7, 0.65, 0.6, 0.55, 0.5):
        dst.write_bytes(data[: int(len(data) * fraction)])
        try:
            if len(read_grasps_quietly(dst)["label"]) == 1:
                return dst
        except ValueError:
            continue
    pytest.fail(f"no prefix of {mcap} holds exactly one complete grasp")


def _write_models(folder: Path) -> tuple[Path, Path]:
    """Two TorchScript files with valid metadata: ``(one_score.pt, three_scores.pt)``, whose
    forward returns N qualities and an N × 3 tensor respectively."""
    import json

    import torch

    class ThreeScores(torch.nn.Module):
        def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
            return torch.zeros(left.shape[0], 3) + right.mean()

    class OneScore(torch.nn.Module):
        def forward(self, left: torch.Tensor, right: torch.Tensor) -> torch.Tensor:
            return torch.sigmoid(left.mean(dim=(1, 2, 3)) - right.mean(dim=(1, 2, 3)))

    metadata = {
        "format": "regrasp-grasp-quality/1",
        "preprocess": {
            "input_hw": [24, 32],
            "mean": [0.0, 0.0, 0.0],
            "std": [1.0, 1.0, 1.0],
            "background": "none",
            "mirror_width_px": 15,
        },
        "input_shape": [3, 24, 32],
        "sensor": {"resolution_px": [96, 128], "active_area_m": [0.024, 0.032]},
    }
    paths = (folder / "one_score.pt", folder / "three_scores.pt")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # TorchScript deprecation notes
        for module, path in zip([OneScore(), ThreeScores()], paths, strict=True):
            torch.jit.save(
                torch.jit.script(module),
                str(path),
                _extra_files={"metadata.json": json.dumps(metadata)},
            )
    return paths


@pytest.fixture(scope="module")
def fx(tmp_path_factory: pytest.TempPathFactory) -> Fixtures:
    from PIL import Image

    folder = tmp_path_factory.mktemp("cli_errors")
    mcap = folder / "two.mcap"
    proc = regrasp(["collect", *COLLECT_ARGS, "--threads", "1", "--out", mcap], folder)
    assert proc.returncode == 0, proc.stderr
    assert len(read_grasps_quietly(mcap)["label"]) == 2
    model, wrong_shape_model = _write_models(folder)
    rng = np.random.default_rng(0)
    pngs = {}
    for name, shape in [("L.png", (96, 128, 3)), ("R.png", (96, 128, 3)), ("S.png", (90, 128, 3))]:
        pngs[name] = folder / name
        Image.fromarray(rng.integers(0, 256, shape, dtype=np.uint8)).save(pngs[name])
    return Fixtures(
        folder=folder,
        mcap=mcap,
        truncated=_one_grasp_cut(mcap, folder / "cut.mcap"),
        left_png=pngs["L.png"],
        right_png=pngs["R.png"],
        small_png=pngs["S.png"],
        random_model=write_bytes(
            folder / "random.pt", rng.integers(0, 256, 4096, dtype=np.uint8).tobytes()
        ),
        model=model,
        wrong_shape_model=wrong_shape_model,
    )


# --- --help of every subcommand ------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        [],
        ["collect"],
        ["objects"],
        ["show"],
        ["train"],
        ["plan"],
        ["eval"],
        ["eval", "quality"],
        ["eval", "regrasp"],
        ["eval", "choice"],
        ["eval", "model"],
        ["cam"],
        ["demo"],
    ],
    ids=lambda a: "-".join(a) or "regrasp",
)
def test_help(args: list[str], tmp_path: Path) -> None:
    proc = regrasp([*args, "--help"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "usage" in proc.stdout.lower(), proc.stdout  # clap "Usage:", argparse "usage:"
    assert "Traceback" not in proc.stderr and "panicked" not in proc.stderr


# --- collect: URDFs, objects, parameters, output ------------------------------------------


@pytest.fixture
def existing_out(fx: Fixtures, tmp_path: Path) -> Path:
    """A complete grasp log at the ``--out`` path of a failing collect: it must survive."""
    out = tmp_path / "out.mcap"
    shutil.copyfile(fx.mcap, out)
    return out


def collect_fails(
    fx: Fixtures, out: Path, extra: Sequence[str | Path], names: Sequence[str | Path], problem: str
) -> str:
    """Runs a collect that must fail on ``extra``; the existing ``out`` must be left as it was."""
    before = out.read_bytes()
    count = [] if "--grasps-per-object" in extra else ["--grasps-per-object", "1"]
    proc = regrasp(["collect", *count, *extra, "--out", out.name], out.parent)
    line = assert_error(proc, names, problem)
    assert out.read_bytes() == before, f"collect failed ({line}) but changed {out}"
    return line


def test_collect_missing_object_urdf(fx: Fixtures, existing_out: Path) -> None:
    collect_fails(fx, existing_out, ["--object-urdf", "absent.urdf"], ["absent.urdf"], MISSING)


def test_collect_malformed_object_urdf(fx: Fixtures, existing_out: Path) -> None:
    write_bytes(existing_out.parent / "broken.urdf", b'<robot name="x"><link name="a">')
    collect_fails(
        fx, existing_out, ["--object-urdf", "broken.urdf"], ["broken.urdf"], MALFORMED_XML
    )


def test_collect_missing_gripper_urdf(fx: Fixtures, existing_out: Path) -> None:
    collect_fails(
        fx,
        existing_out,
        ["--objects", "blue_tube", "--gripper-urdf", "absent_gripper.urdf"],
        ["absent_gripper.urdf"],
        MISSING,
    )


def test_collect_malformed_gripper_urdf(fx: Fixtures, existing_out: Path) -> None:
    gripper_copy(existing_out.parent / "gripper.urdf", '<robot name="g"><link name="hand">')
    collect_fails(
        fx,
        existing_out,
        ["--objects", "blue_tube", "--gripper-urdf", "gripper.urdf"],
        ["gripper.urdf"],
        MALFORMED_XML,
    )


@pytest.mark.parametrize("mass", ["-0.056", "0", "nan"])
def test_collect_object_urdf_with_impossible_mass(
    fx: Fixtures, existing_out: Path, mass: str
) -> None:
    edited(OBJECT_URDF, existing_out.parent / "heavy.urdf", 'value="0.056"', f'value="{mass}"')
    collect_fails(fx, existing_out, ["--object-urdf", "heavy.urdf"], ["heavy.urdf"], r"mass")


def test_collect_gripper_urdf_with_negative_finger_mass(fx: Fixtures, existing_out: Path) -> None:
    text = GRIPPER_URDF.read_text()
    finger_mass = '<mass value="0.08"/>'
    assert finger_mass in text, "the shipped gripper changed: update the test"
    gripper_copy(
        existing_out.parent / "gripper.urdf", text.replace(finger_mass, '<mass value="-0.08"/>', 1)
    )
    collect_fails(
        fx,
        existing_out,
        ["--objects", "blue_tube", "--gripper-urdf", "gripper.urdf"],
        ["gripper.urdf"],
        r"mass",
    )


def test_collect_object_urdf_with_missing_mesh(fx: Fixtures, existing_out: Path) -> None:
    edited(
        OBJECT_URDF,
        existing_out.parent / "meshy.urdf",
        '<geometry><box size="0.0400 0.0500 0.0060"/></geometry>',
        '<geometry><mesh filename="absent_part.obj"/></geometry>',
    )
    collect_fails(
        fx,
        existing_out,
        ["--object-urdf", "meshy.urdf"],
        ["meshy.urdf", "absent_part.obj"],
        MISSING,
    )


def test_collect_unknown_object(fx: Fixtures, existing_out: Path) -> None:
    collect_fails(
        fx, existing_out, ["--objects", "blue_tube,no_such_object"], ["no_such_object"], "unknown"
    )


def test_collect_zero_grasps_per_object(fx: Fixtures, existing_out: Path) -> None:
    collect_fails(
        fx,
        existing_out,
        ["--objects", "blue_tube", "--grasps-per-object", "0"],
        ["--grasps-per-object"],
        r"positive|at least 1|> ?0",
    )


def test_collect_non_numeric_grasps_per_object(fx: Fixtures, existing_out: Path) -> None:
    collect_fails(
        fx,
        existing_out,
        ["--objects", "blue_tube", "--grasps-per-object", "many"],
        ["--grasps-per-object", "many"],
        r"invalid|not a number|integer",
    )


@pytest.mark.parametrize(
    "extra",
    [
        ["--random-regrasp-mm", "30", "--random-regrasp-step-mm", "40"],
        ["--random-regrasp-mm", "nan"],
        ["--random-regrasp-mm=-6"],
    ],
)
def test_collect_impossible_exploration_motions(
    fx: Fixtures, existing_out: Path, extra: list[str]
) -> None:
    collect_fails(
        fx, existing_out, ["--objects", "blue_tube", *extra], ["--random-regrasp-mm"], r"step|max"
    )


def test_collect_out_under_a_regular_file(tmp_path: Path) -> None:
    plain = write_bytes(tmp_path / "plain_file", b"a regular file, not a folder\n")
    proc = regrasp(
        ["collect", "--objects", "blue_tube", "--grasps-per-object", "1", "--out", "plain_file/x"],
        tmp_path,
    )
    assert_error(proc, ["plain_file/x"], UNWRITABLE)
    assert plain.read_bytes() == b"a regular file, not a folder\n"


# --- collect --resume on damaged or foreign files ------------------------------------------


def _corrupt_after_first_grasp(fx: Fixtures, dst: Path) -> Path:
    """``fx.mcap`` with random bytes written over the region after its first complete grasp
    (same length): a file damaged mid-way, not merely cut."""
    data = bytearray(fx.mcap.read_bytes())
    start = fx.truncated.stat().st_size
    garbage = np.random.default_rng(7).integers(0, 256, 4096, dtype=np.uint8).tobytes()
    data[start : start + len(garbage)] = garbage
    dst.write_bytes(bytes(data))
    assert len(read_grasps_quietly(dst)["label"]) == 1, "the damage should leave one grasp"
    return dst


def test_collect_resume_keeps_the_complete_grasps_of_a_corrupt_file(
    fx: Fixtures, tmp_path: Path
) -> None:
    damaged = _corrupt_after_first_grasp(fx, tmp_path / "damaged.mcap")
    first = read_grasps_quietly(fx.mcap)
    proc = regrasp(["collect", *COLLECT_ARGS, "--out", damaged.name, "--resume"], tmp_path)
    if proc.returncode != 0:
        error_line(proc)
    after = read_grasps_quietly(damaged)
    assert len(after["label"]) == (2 if proc.returncode == 0 else 1), proc.stdout
    assert after["grasp_name"][0] == first["grasp_name"][0]
    np.testing.assert_array_equal(after["left"][0], first["left"][0])
    np.testing.assert_array_equal(after["right"][0], first["right"][0])
    assert after["label"][0] == first["label"][0]


def test_collect_resume_of_another_run_leaves_the_corrupt_file_alone(
    fx: Fixtures, tmp_path: Path
) -> None:
    damaged = _corrupt_after_first_grasp(fx, tmp_path / "damaged.mcap")
    before = damaged.read_bytes()
    args = ["--objects", "blue_tube", "--grasps-per-object", "2", "--seed", "6"]
    proc = regrasp(["collect", *args, "--out", damaged.name, "--resume"], tmp_path)
    assert_error(proc, ["damaged.mcap"], r"seed")
    assert damaged.read_bytes() == before


def test_collect_resume_of_a_non_mcap_file_leaves_it_alone(tmp_path: Path) -> None:
    notes = write_bytes(tmp_path / "notes.mcap", b"my lab notes, not a grasp log\n")
    proc = regrasp(["collect", *COLLECT_ARGS, "--out", notes.name, "--resume"], tmp_path)
    assert_error(proc, ["notes.mcap"], NOT_MCAP)
    assert notes.read_bytes() == b"my lab notes, not a grasp log\n"


# --- objects, demo -------------------------------------------------------------------------


def test_objects_unknown_set(tmp_path: Path) -> None:
    assert_error(regrasp(["objects", "--set", "bogus"], tmp_path), ["--set", "bogus"], "train")


def test_objects_malformed_urdf(tmp_path: Path) -> None:
    write_bytes(tmp_path / "broken.urdf", b"<robot")
    proc = regrasp(["objects", "--object-urdf", "broken.urdf"], tmp_path)
    assert_error(proc, ["broken.urdf"], MALFORMED_XML)


def test_demo_zero_grasps(tmp_path: Path) -> None:
    proc = regrasp(["demo", "--train-grasps-per-object", "0", "--out", "d"], tmp_path)
    assert_error(proc, ["--train-grasps-per-object"], r"positive|at least 1")


# --- show ----------------------------------------------------------------------------------


def test_show_missing_file(tmp_path: Path) -> None:
    proc = regrasp(["show", "absent.mcap", "--out", "k.png"], tmp_path)
    assert_error(proc, ["absent.mcap"], MISSING)
    assert not (tmp_path / "k.png").exists()


@pytest.mark.parametrize(
    "content",
    [b"", b"this is not an mcap file\n", b"\x89MCAP0\r\n"],
    ids=["empty", "text", "magic"],
)
def test_show_not_an_mcap(tmp_path: Path, content: bytes) -> None:
    write_bytes(tmp_path / "bad.mcap", content)
    proc = regrasp(["show", "bad.mcap", "--out", "k.png"], tmp_path)
    assert_error(proc, ["bad.mcap"], f"{NOT_MCAP}|{TRUNCATED}|0 complete grasps|no complete grasp")


def test_show_grasp_past_the_truncation(fx: Fixtures, tmp_path: Path) -> None:
    shutil.copyfile(fx.truncated, tmp_path / "cut.mcap")
    proc = regrasp(["show", "cut.mcap", "--grasp", "1", "--out", "k.png"], tmp_path)
    assert_error(proc, ["cut.mcap"], TRUNCATED)


def test_show_the_complete_grasp_of_a_truncated_file(fx: Fixtures, tmp_path: Path) -> None:
    shutil.copyfile(fx.truncated, tmp_path / "cut.mcap")
    proc = regrasp(["show", "cut.mcap", "--grasp", "0", "--out", "k.png"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "k.png").read_bytes()[1:4] == b"PNG"


def test_show_grasp_out_of_range(fx: Fixtures) -> None:
    proc = regrasp(["show", fx.mcap.name, "--grasp", "5", "--out", "k.png"], fx.folder)
    assert_error(proc, [fx.mcap.name, "5"], r"no grasp|out of range")


def test_show_out_under_a_regular_file(fx: Fixtures, tmp_path: Path) -> None:
    write_bytes(tmp_path / "plain_file", b"x")
    proc = regrasp(["show", fx.mcap, "--grasp", "0", "--out", "plain_file/k.png"], tmp_path)
    assert_error(proc, ["plain_file/k.png"], UNWRITABLE)


# --- train and eval quality (Python behind the binary) ------------------------------------

PYTHON_COMMANDS = {
    "train": ["train", "--out", "model.pt", "--quiet"],
    "eval-quality": ["eval", "quality", "--out", "table1"],
}


def python_command_fails(
    which: str, folder: Path, extra: Sequence[str | Path], names: Sequence[str], problem: str
) -> None:
    """Runs train / eval quality, which must fail; an existing ``--out`` must be left alone."""
    old_model = write_bytes(folder / "model.pt", b"an older model")
    (folder / "table1").mkdir()
    old_table = write_bytes(folder / "table1" / "table1.md", b"an older table")
    proc = regrasp([*PYTHON_COMMANDS[which], *extra], folder)
    assert_error(proc, names, problem)
    assert old_model.read_bytes() == b"an older model"
    assert old_table.read_bytes() == b"an older table"


@pytest.mark.parametrize("which", list(PYTHON_COMMANDS))
def test_python_command_missing_data(which: str, tmp_path: Path) -> None:
    python_command_fails(which, tmp_path, ["--data", "absent.mcap"], ["absent.mcap"], MISSING)


@pytest.mark.parametrize("which", list(PYTHON_COMMANDS))
def test_python_command_non_mcap_data(which: str, tmp_path: Path) -> None:
    write_bytes(tmp_path / "data.mcap", b"not an mcap\n")
    python_command_fails(which, tmp_path, ["--data", "data.mcap"], ["data.mcap"], NOT_MCAP)


@pytest.mark.parametrize("which", list(PYTHON_COMMANDS))
def test_python_command_unknown_backbone(which: str, fx: Fixtures, tmp_path: Path) -> None:
    python_command_fails(
        which, tmp_path, ["--data", fx.mcap, "--backbone", "resnet99"], ["resnet99"], "backbone"
    )


@pytest.mark.parametrize("which", list(PYTHON_COMMANDS))
def test_python_command_zero_epochs(which: str, fx: Fixtures, tmp_path: Path) -> None:
    python_command_fails(
        which, tmp_path, ["--data", fx.mcap, "--epochs", "0"], ["--epochs"], r"at least 1|positive"
    )


def test_train_nan_learning_rate(fx: Fixtures, tmp_path: Path) -> None:
    python_command_fails(
        "train", tmp_path, ["--data", fx.mcap, "--lr", "nan"], ["--lr"], r"nan|finite"
    )


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--pair-weight", "-1"], r">= 0"),
        (["--pair-weight", "nan"], r"finite"),
        (["--pair-weight", "1"], r"needs --regrasp-samples simulated"),
    ],
)
def test_train_impossible_pair_weight(
    extra: list[str], message: str, fx: Fixtures, tmp_path: Path
) -> None:
    python_command_fails("train", tmp_path, ["--data", fx.mcap, *extra], ["--pair-weight"], message)


@pytest.mark.parametrize(
    "device, message", [("tpu", r"unknown device"), ("cuda:x", r"unknown device")]
)
def test_train_unknown_device(device: str, message: str, fx: Fixtures, tmp_path: Path) -> None:
    python_command_fails(
        "train", tmp_path, ["--data", fx.mcap, "--device", device], ["--device"], message
    )


def test_train_cuda_without_a_gpu(fx: Fixtures, tmp_path: Path) -> None:
    import torch

    if torch.cuda.is_available():
        pytest.skip("this machine has a CUDA device")
    python_command_fails(
        "train", tmp_path, ["--data", fx.mcap, "--device", "cuda"], ["--device"], r"no CUDA device"
    )


def test_cam_random_bytes_model(fx: Fixtures, tmp_path: Path) -> None:
    proc = regrasp(
        ["cam", "--model", fx.random_model, "--data", fx.mcap, "--grasp", "0", "--out", "c.png"],
        tmp_path,
    )
    assert_error(proc, [fx.random_model.name], NOT_TORCHSCRIPT)
    assert not (tmp_path / "c.png").exists()


# --- eval choice, eval model ---------------------------------------------------------------


def eval_fails(
    which: str,
    fx: Fixtures,
    tmp_path: Path,
    model: Path,
    data: Path,
    names: Sequence[str | Path],
    problem: str,
) -> None:
    """An ``eval <which>`` of ``model`` on ``data`` that must fail on ``names`` and write nothing
    into its ``--out``."""
    proc = regrasp(
        ["eval", which, "--model", model, "--data", data, "--out", tmp_path / which], fx.folder
    )
    assert_error(proc, names, problem)
    assert not (tmp_path / which).exists()


SCORING_COMMANDS = ["choice", "model"]


@pytest.mark.parametrize("which", SCORING_COMMANDS)
def test_eval_scoring_random_bytes_model(which: str, fx: Fixtures, tmp_path: Path) -> None:
    eval_fails(
        which, fx, tmp_path, fx.random_model, fx.mcap, [fx.random_model.name], NOT_TORCHSCRIPT
    )


@pytest.mark.parametrize("which", SCORING_COMMANDS)
def test_eval_scoring_missing_model(which: str, fx: Fixtures, tmp_path: Path) -> None:
    eval_fails(which, fx, tmp_path, Path("absent.pt"), fx.mcap, ["absent.pt"], MISSING)


@pytest.mark.parametrize("which", SCORING_COMMANDS)
def test_eval_scoring_wrong_output_shape(which: str, fx: Fixtures, tmp_path: Path) -> None:
    model = fx.wrong_shape_model
    eval_fails(which, fx, tmp_path, model, fx.mcap, [model.name], r"shape|output")


@pytest.mark.parametrize("which", SCORING_COMMANDS)
def test_eval_scoring_missing_data(which: str, fx: Fixtures, tmp_path: Path) -> None:
    eval_fails(which, fx, tmp_path, fx.model, Path("absent.mcap"), ["absent.mcap"], MISSING)


@pytest.mark.parametrize("which", SCORING_COMMANDS)
def test_eval_scoring_non_mcap_data(which: str, fx: Fixtures, tmp_path: Path) -> None:
    data = fx.random_model
    eval_fails(which, fx, tmp_path, fx.model, data, [data.name], r"MCAP|mcap")


@pytest.mark.parametrize("which", SCORING_COMMANDS)
def test_eval_scoring_file_without_a_complete_grasp(
    which: str, fx: Fixtures, tmp_path: Path
) -> None:
    """Regression: the reader's message named the file and the wrapper named it again."""
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(fx.mcap.read_bytes()[:1000])
    proc = regrasp(
        ["eval", which, "--model", fx.model, "--data", cut, "--out", tmp_path / which], fx.folder
    )
    assert_error(proc, [cut.name], TRUNCATED)
    assert proc.stderr.count(cut.name) == 1, proc.stderr
    assert not (tmp_path / which).exists()


def test_eval_choice_data_without_dense_exploration(fx: Fixtures, tmp_path: Path) -> None:
    eval_fails(
        "choice", fx, tmp_path, fx.model, fx.mcap, [fx.mcap.name], r"no densely explored grasps"
    )


def test_eval_choice_impossible_min_gain(fx: Fixtures, tmp_path: Path) -> None:
    proc = regrasp(
        ["eval", "choice", "--model", fx.model, "--data", fx.mcap, "--min-gain", "1.5",
         "--out", tmp_path / "choice"],
        fx.folder,
    )  # fmt: skip
    assert_error(proc, ["--min-gain"], r"\[0, 1\)")
    assert not (tmp_path / "choice").exists()


@pytest.mark.parametrize("value", ["-1", "nan"])
def test_eval_choice_impossible_smoothing(fx: Fixtures, tmp_path: Path, value: str) -> None:
    proc = regrasp(
        ["eval", "choice", "--model", fx.model, "--data", fx.mcap, f"--smooth-mm={value}",
         "--out", tmp_path / "choice"],
        fx.folder,
    )  # fmt: skip
    assert_error(proc, ["--smooth-mm"], r">= 0|finite")
    assert not (tmp_path / "choice").exists()


# --- plan ----------------------------------------------------------------------------------


def plan_pngs(fx: Fixtures, model: Path, left: Path, right: Path, *extra: str | Path) -> list:
    return ["plan", "--model", model, "--left", left, "--right", right, *extra]


def test_plan_random_bytes_model(fx: Fixtures) -> None:
    proc = regrasp(plan_pngs(fx, fx.random_model, fx.left_png, fx.right_png), fx.folder)
    assert_error(proc, [fx.random_model.name], NOT_TORCHSCRIPT)


@pytest.mark.parametrize("value", ["-1", "nan", "inf"])
def test_plan_impossible_smoothing(fx: Fixtures, value: str) -> None:
    proc = regrasp(
        plan_pngs(fx, fx.model, fx.left_png, fx.right_png, f"--smooth-mm={value}"), fx.folder
    )
    assert_error(proc, ["--smooth-mm"], r"finite non-negative length")


def test_plan_missing_model(fx: Fixtures) -> None:
    proc = regrasp(plan_pngs(fx, Path("absent.pt"), fx.left_png, fx.right_png), fx.folder)
    assert_error(proc, ["absent.pt"], MISSING)


def test_plan_model_with_wrong_output_shape(fx: Fixtures) -> None:
    proc = regrasp(plan_pngs(fx, fx.wrong_shape_model, fx.left_png, fx.right_png), fx.folder)
    assert_error(proc, [fx.wrong_shape_model.name], r"shape|output")


def test_plan_left_and_right_of_different_sizes(fx: Fixtures) -> None:
    proc = regrasp(plan_pngs(fx, fx.model, fx.left_png, fx.small_png), fx.folder)
    assert_error(proc, [fx.small_png.name], r"\d+\s*[×x]\s*\d+|size|shape")


def test_plan_background_of_a_different_size(fx: Fixtures) -> None:
    proc = regrasp(
        plan_pngs(
            fx,
            fx.model,
            fx.left_png,
            fx.right_png,
            "--background-left",
            fx.left_png,
            "--background-right",
            fx.small_png,
        ),
        fx.folder,
    )
    assert_error(proc, [fx.small_png.name], r"\d+\s*[×x]\s*\d+|size|shape")


def test_plan_png_that_is_not_an_image(fx: Fixtures, tmp_path: Path) -> None:
    write_bytes(tmp_path / "L.png", fx.random_model.read_bytes()[:300])
    proc = regrasp(plan_pngs(fx, fx.model, Path("L.png"), fx.right_png), tmp_path)
    assert_error(proc, ["L.png"], r"image|png|decode|format")


def test_plan_missing_png(fx: Fixtures, tmp_path: Path) -> None:
    proc = regrasp(plan_pngs(fx, fx.model, fx.left_png, Path("absent.png")), tmp_path)
    assert_error(proc, ["absent.png"], MISSING)


def test_plan_grasp_out_of_range(fx: Fixtures) -> None:
    proc = regrasp(
        ["plan", "--model", fx.model, "--data", fx.mcap.name, "--grasp", "9"],
        fx.folder,
    )
    assert_error(proc, [fx.mcap.name, "9"], r"out of range|no grasp")


def test_plan_truncated_file_without_complete_grasp(fx: Fixtures, tmp_path: Path) -> None:
    data = fx.mcap.read_bytes()
    write_bytes(tmp_path / "stub.mcap", data[: len(data) // 5])
    proc = regrasp(["plan", "--model", fx.model, "--data", "stub.mcap", "--grasp", "0"], tmp_path)
    assert_error(proc, ["stub.mcap"], TRUNCATED)


# --- eval regrasp --------------------------------------------------------------------------


def eval_regrasp_fails(
    folder: Path, extra: Sequence[str | Path], names: Sequence[str], problem: str
) -> None:
    """Runs an eval regrasp that must fail; an existing ``--out`` folder is left as it was."""
    out = folder / "table2"
    out.mkdir()
    old = write_bytes(out / "table2.md", b"an older table")
    count = [] if "--grasps-per-object" in extra else ["--grasps-per-object", "1"]
    proc = regrasp(
        ["eval", "regrasp", "--objects", "blue_tube", *count, *extra, "--out", "table2"], folder
    )
    assert_error(proc, names, problem)
    assert old.read_bytes() == b"an older table"
    assert sorted(p.name for p in out.iterdir()) == ["table2.md"]


def test_eval_regrasp_model_with_wrong_output_shape(fx: Fixtures, tmp_path: Path) -> None:
    eval_regrasp_fails(
        tmp_path, ["--model", fx.wrong_shape_model], [fx.wrong_shape_model.name], r"shape|output"
    )


@pytest.mark.parametrize(
    "value", [["nan"], ["-1"], ["--floor-clearance-mm=-1"]], ids=["nan", "negative", "negative="]
)
def test_eval_regrasp_impossible_floor_clearance(
    fx: Fixtures, tmp_path: Path, value: list[str]
) -> None:
    extra = value if value[0].startswith("--") else ["--floor-clearance-mm", *value]
    eval_regrasp_fails(
        tmp_path,
        ["--model", fx.model, *extra],
        ["--floor-clearance-mm"],
        r"non-negative|finite|number|negative",
    )


def test_eval_regrasp_zero_grasps(fx: Fixtures, tmp_path: Path) -> None:
    eval_regrasp_fails(
        tmp_path,
        ["--model", fx.model, "--grasps-per-object", "0"],
        ["--grasps-per-object"],
        r"positive|at least 1",
    )


def test_eval_regrasp_unknown_policy(fx: Fixtures, tmp_path: Path) -> None:
    eval_regrasp_fails(
        tmp_path, ["--model", fx.model, "--policies", "none,magic"], ["magic"], "policy"
    )


# --- the Python reader under damaged files -------------------------------------------------

_MUTATION_CHILD = r"""
import sys, warnings
import numpy as np
import regrasp

data = open(sys.argv[1], "rb").read()
rng = np.random.default_rng(11)
cases = []
for _ in range(12):  # bit flips
    b = bytearray(data)
    i = int(rng.integers(8, len(b)))
    b[i] ^= 1 << int(rng.integers(0, 8))
    cases.append(bytes(b))
for _ in range(12):  # an 8-byte field overwritten with a huge or a negative number
    b = bytearray(data)
    i = int(rng.integers(8, len(b) - 8))
    b[i : i + 8] = (2**63 - 1 if rng.random() < 0.5 else -1).to_bytes(8, "little", signed=True)
    cases.append(bytes(b))
for _ in range(6):  # the file's tail spliced in at another offset (two writers interleaved)
    cut, tail = sorted(int(x) for x in rng.integers(8, len(data), 2))
    cases.append(data[:cut] + data[tail:])
outcomes = {"read": 0, "refused": 0}
for k, case in enumerate(cases):
    path = sys.argv[2] + f"/m{k}.mcap"
    open(path, "wb").write(case)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            regrasp.read_grasps(path)
        outcomes["read"] += 1
    except (regrasp.RegraspInputError, ValueError) as e:
        assert "\n" not in str(e).strip(), str(e)
        outcomes["refused"] += 1
print(outcomes["read"], outcomes["refused"])
"""


def test_python_reader_returns_or_refuses_every_mutated_file(fx: Fixtures, tmp_path: Path) -> None:
    """Bit flips, huge and negative 8-byte fields and splices of a valid log: the binding reads
    each or raises one clean error; an abort (the unbounded allocation of an interleaved file
    once killed the interpreter) shows as a signal exit of the child."""
    import sys

    proc = subprocess.run(
        [sys.executable, "-c", _MUTATION_CHILD, str(fx.mcap), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-2000:])
    read, refused = (int(x) for x in proc.stdout.split())
    assert read + refused == 30
