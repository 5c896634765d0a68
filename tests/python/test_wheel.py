"""The pip-installable package: ``maturin sdist``, a wheel built from that source package, installed
into a new venv outside the repository, then ``regrasp objects``, a two-grasp ``collect`` and
``plan`` with the shipped model, run from a folder outside the repository.

The slow test of the suite (one module-scoped fixture): the first build compiles the workspace
crates from the unpacked source package, about 4 min on 2 cores; later runs rebuild only what
changed. The source package is unpacked at a fixed path (``target/wheel/src``, files rewritten
only when their content changed, because the sdist's files all carry one old timestamp) and built
with ``CARGO_TARGET_DIR=target``, the target dir of ``maturin develop`` and of the workspace, so
that the registry dependencies are compiled once for all of them.

The new venv has none of the registry's packages installed: the wheel is installed with
``--no-deps`` and a ``.pth`` file appends this interpreter's site-packages (torch, numpy, ...)
after the venv's own, so that nothing is downloaded; the package itself (``regrasp``, its
extension, its model) comes from the wheel alone, as the test checks.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import time
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD_ROOT = REPO / "target" / "wheel"
# Files that crates/sim and crates/cli embed at compile time, and the shipped model.
SDIST_ASSETS = (
    "assets/objects/library.json",
    "assets/objects/metal_bar.urdf",
    "assets/gripper/wsg50_gelslim.urdf",
    "assets/gripper/wsg50_gelslim.sensor.json",
    "assets/fonts/DejaVuSans.ttf",
    "assets/models/default.pt",
)


def _maturin() -> str:
    found = Path(sys.executable).with_name("maturin")
    if found.is_file():
        return str(found)
    which = shutil.which("maturin")
    if which is None:
        pytest.skip("maturin is not installed (make setup installs it)")
    return which


def _sync_tree(src: Path, dst: Path) -> int:
    """Makes ``dst`` hold exactly the files of ``src``, rewriting only the files whose content
    differs (so that cargo's timestamps see only real changes). Returns the files rewritten."""
    rewritten = 0
    wanted = set()
    for path in src.rglob("*"):
        rel = path.relative_to(src)
        target = dst / rel
        if path.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            continue
        wanted.add(rel)
        data = path.read_bytes()
        if target.is_file() and target.read_bytes() == data:
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
        rewritten += 1
    if dst.exists():
        for path in sorted(dst.rglob("*"), reverse=True):
            rel = path.relative_to(dst)
            if path.is_file() and rel not in wanted:
                path.unlink()
            elif path.is_dir() and not any(path.iterdir()):
                path.rmdir()
    return rewritten


def _clean_env(venv: Path) -> dict[str, str]:
    """An environment that knows nothing of the repository or its .venv."""
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith(("REGRASP_", "PYO3_", "VIRTUAL_ENV", "CARGO", "MATURIN"))
    }
    env["PATH"] = f"{venv / 'bin'}:/usr/local/bin:/usr/bin:/bin"
    env.pop("PYTHONPATH", None)
    return env


class Installed:
    """The wheel installed into a fresh venv, and how long each step took."""

    def __init__(self, venv: Path, wheel: Path, sdist: Path, seconds: dict[str, float]) -> None:
        self.venv = venv
        self.wheel = wheel
        self.sdist = sdist
        self.seconds = seconds

    def run(self, *args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
        """Runs the venv's ``regrasp`` command with ``args`` in ``cwd``."""
        return subprocess.run(
            [str(self.venv / "bin" / "regrasp"), *args],
            cwd=cwd,
            env=_clean_env(self.venv),
            capture_output=True,
            text=True,
            timeout=600,
        )


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Installed]:
    maturin = _maturin()
    tmp = tmp_path_factory.mktemp("wheel")
    seconds: dict[str, float] = {}
    BUILD_ROOT.mkdir(parents=True, exist_ok=True)
    # One build at a time in the shared folders.
    with open(BUILD_ROOT / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        t0 = time.monotonic()
        subprocess.run(
            [maturin, "sdist", "--out", str(tmp / "sdist")],
            cwd=REPO,
            check=True,
            capture_output=True,
        )
        (sdist,) = (tmp / "sdist").glob("regrasp-*.tar.gz")
        unpacked = tmp / "unpacked"
        with tarfile.open(sdist) as tar:
            tar.extractall(unpacked, filter="data")
        (root,) = unpacked.iterdir()
        src = BUILD_ROOT / "src" / root.name
        rewritten = _sync_tree(root, src)
        seconds["sdist"] = time.monotonic() - t0

        t0 = time.monotonic()
        env = {k: v for k, v in os.environ.items() if not k.startswith("VIRTUAL_ENV")}
        env["CARGO_TARGET_DIR"] = str(REPO / "target")
        build = subprocess.run(
            [maturin, "build", "--release", "-i", sys.executable, "--out", str(tmp / "dist")],
            cwd=src,
            env=env,
            capture_output=True,
            text=True,
        )
        assert build.returncode == 0, build.stderr[-4000:]
        seconds["build"] = time.monotonic() - t0
        seconds["files_rewritten"] = rewritten
    (wheel,) = (tmp / "dist").glob("regrasp-*.whl")

    t0 = time.monotonic()
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install"]
        + ["--quiet", "--no-deps", "--no-index", str(wheel)],
        check=True,
    )
    (site,) = (venv / "lib").glob("python*/site-packages")
    # The heavy registry packages (torch, numpy, ...) from this interpreter, after the venv's own.
    (site / "zz_registry_packages.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    seconds["install"] = time.monotonic() - t0
    print(f"\nwheel test timings (s): {json.dumps(seconds)}")
    yield Installed(venv, wheel, sdist, seconds)


def test_the_source_package_carries_the_assets_the_crates_embed(installed: Installed) -> None:
    with tarfile.open(installed.sdist) as tar:
        names = {n.split("/", 1)[1] for n in tar.getnames() if "/" in n}
    missing = [a for a in SDIST_ASSETS if a not in names]
    assert not missing, missing
    assert {"LICENSE-MIT", "LICENSE-APACHE", "README.md", "pyproject.toml"} <= names


def test_the_wheel_carries_the_model_the_licences_and_the_command(installed: Installed) -> None:
    with zipfile.ZipFile(installed.wheel) as whl:
        names = set(whl.namelist())
        entry_points = next(n for n in names if n.endswith("entry_points.txt"))
        assert "regrasp=regrasp.command:main" in whl.read(entry_points).decode().replace(" ", "")
        meta = whl.read(next(n for n in names if n.endswith("METADATA"))).decode()
    assert "regrasp/models/default.pt" in names
    assert "regrasp/_native.pyi" in names
    for licence in ("LICENSE-MIT", "LICENSE-APACHE"):
        assert any(n.endswith(f"licenses/{licence}") for n in names), licence
    assert "License-Expression: MIT OR Apache-2.0" in meta
    assert "Project-URL: Repository" in meta
    assert "Provides-Extra: ray" in meta
    assert meta.count("\n\n") >= 1  # the README as the long description


def test_import_and_version_come_from_the_installed_package(installed: Installed) -> None:
    probe = (
        "import json, regrasp, regrasp.choice as c; "
        "print(json.dumps([regrasp.__version__, regrasp.__file__, str(c.default_model())]))"
    )
    out = subprocess.run(
        [str(installed.venv / "bin" / "python"), "-c", probe],
        cwd=installed.venv.parent,
        env=_clean_env(installed.venv),
        capture_output=True,
        text=True,
        check=True,
    )
    version, module, model = json.loads(out.stdout)
    assert version == "0.1.0"
    assert module.startswith(str(installed.venv)), module
    assert model.startswith(str(installed.venv)) and Path(model).is_file(), model


def test_the_installed_command_collects_and_plans_with_the_shipped_model(
    installed: Installed, tmp_path: Path
) -> None:
    objects = installed.run("objects", cwd=tmp_path)
    assert objects.returncode == 0, objects.stderr
    assert "metal_bar" in objects.stdout and "dog_bone" in objects.stdout

    collect = installed.run(
        *("collect", "--objects", "metal_bar", "--grasps-per-object", "2", "--seed", "3"),
        *("--out", "two.mcap"),
        cwd=tmp_path,
    )
    assert collect.returncode == 0, collect.stderr
    assert "two.mcap: 2 grasps" in collect.stdout

    plan = installed.run("plan", "--data", "two.mcap", "--grasp", "0", "--json", cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    report = json.loads(plan.stdout)
    assert report["model"].startswith(str(installed.venv)), report["model"]
    assert len(report["ranked"]) == 11

    bad = installed.run("collect", "--objects", "nope", "--out", "x.mcap", cwd=tmp_path)
    assert bad.returncode == 2
    assert bad.stderr.count("\n") == 1 and "unknown object 'nope'" in bad.stderr


def test_sigint_stops_the_installed_command_cleanly(installed: Installed, tmp_path: Path) -> None:
    # Python's own SIGINT handler is out of the way: the Rust side's clean stop, as the binary's.
    import signal

    args = ["collect", "--objects", "metal_bar", "--grasps-per-object", "200", "--threads", "1"]
    run = subprocess.Popen(
        [str(installed.venv / "bin" / "regrasp"), *args, "--out", "run.mcap"],
        cwd=tmp_path,
        env=_clean_env(installed.venv),
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while not (tmp_path / "run.mcap").is_file() or (tmp_path / "run.mcap").stat().st_size < 2e5:
        assert time.monotonic() < deadline and run.poll() is None
        time.sleep(0.2)
    run.send_signal(signal.SIGINT)
    _, stderr = run.communicate(timeout=120)
    assert run.returncode == 130, stderr
    last = stderr.strip().splitlines()[-1]
    assert last.startswith("regrasp: interrupted by SIGINT: run.mcap holds "), stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr
    assert last.endswith("--resume") and "regrasp collect" in last
