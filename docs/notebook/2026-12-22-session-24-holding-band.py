"""Where heavy training objects hold (session 24 notebook): success against a fixed lateral
offset from the proposal (the border noise replaced), in the default cell.

    .venv/bin/python docs/notebook/2026-12-22-session-24-holding-band.py \
        dorcy_flashlight,glucose_bottle,tennis_container,extension_cord,dog_bone,elmers_glue
"""

from __future__ import annotations

import sys
from concurrent.futures import ThreadPoolExecutor

from regrasp.sim import Cell, NoGraspError

OFFSETS_MM = [0, 10, 20, 30, 40, 50, 60, 70, 80]
PER_OFFSET = 8
SEED = 41
PAD_HALF_WIDTH_MM = 16


def run(job: tuple[str, int, int]) -> tuple[str, int, bool | None, float | None]:
    """One grasp of ``object`` at ``offset_mm``: whether it held, and the nearer end's distance
    from the proposal (metres)."""
    name, offset_mm, index = job
    cell = Cell({"fixed_offset_m": offset_mm / 1000.0})
    try:
        episode = cell.episode(name, seed=SEED, index=index)
    except NoGraspError:
        return name, offset_mm, None, None
    nearest_end_m = min(abs(e) for e in episode.proposal.lateral_ends_m)
    return name, offset_mm, episode.lift_and_shake().success, nearest_end_m


def main(objects: list[str]) -> None:
    jobs = [(o, mm, i) for o in objects for mm in OFFSETS_MM for i in range(PER_OFFSET)]
    with ThreadPoolExecutor(2) as pool:
        results = list(pool.map(run, jobs))
    for name in objects:
        rows = [r for r in results if r[0] == name and r[2] is not None]
        ends_mm = [1000 * r[3] for r in rows if r[3] is not None]
        print(
            f"{name}: nearer end {min(ends_mm):.0f}-{max(ends_mm):.0f} mm from the proposal; "
            f"the pad's centre at a border grasp {min(ends_mm) - PAD_HALF_WIDTH_MM:.0f}+ mm"
        )
        print("  offset mm: " + " ".join(f"{mm:>3}" for mm in OFFSETS_MM))
        held = [sum(bool(r[2]) for r in rows if r[1] == mm) for mm in OFFSETS_MM]
        print("  held     : " + " ".join(f"{n:>3}" for n in held) + f"  (of {PER_OFFSET})")


if __name__ == "__main__":
    main(sys.argv[1].split(","))
