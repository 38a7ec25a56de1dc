"""Does a push at a given height slide an object or tip it over? Per Table III row, per friction rule.

    python -m quadpush.benchmarks.tip_or_slide --robot go1 --family cylinder --height 0.22

Each of the ID rows of Table III's cell (same seed, same objects) stands alone on the floor
while a horizontal force along +x, through the object's centre line at `--height` above
the floor (capped at the object's top), ramps up from zero by m g every `--ramp-s`
seconds. The row *tips* if the object tilts past `--tilt` before the centre of its base
has slid `--slide` metres, and *slides* otherwise. Quasi-statically it tips first when the
force that lifts it about its far bottom edge, m g (a - c_x) / h (a: the half extent along
the push, c_x: the centre of mass offset, h: the push height), is below the force that
slides it, mu m g: when (a - c_x) / h < mu. Under `simulation.object_friction: max` mu is
the larger of the object's and the floor's coefficients (the floor's 1.0 for every ID
row); under `own` it is the row's. Prints, per rule, how many rows tip first in
simulation and by that forecast, and how often the two agree; `--out FILE` writes one
line per row and rule.

The default ramp, m g in 0.1 s, stands for a push that loads the object within a walking
step. The outcome depends on it: with 2 s, the objects slid under `max` at a median 0.88
m g, below the floor's 1.0, and few tipped first (docs/benchmarks.md, "Tip or slide").

Go1's teacher pushes its ID cylinders with its trunk at 0.20-0.24 m (docs/training_log.md,
"Twenty-third step"), hence the example's 0.22.
"""

from __future__ import annotations

import argparse
import csv
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import mujoco
import numpy as np

from quadpush.config import load_config
from quadpush.objects.variants import ObjectVariant, sample_variant_table
from quadpush.scene import FLOOR_FRICTION, OBJECT_BODY, object_scene

RULES = ("max", "own")


@dataclass(frozen=True)
class PushOutcome:
    """One row under one friction rule: what the ramped push did first, and the forecast."""

    index: int
    rule: str
    tipped: bool
    predicted_tip: bool
    force_ratio: float  # push force at the outcome over m g
    lever_ratio: float  # (a - c_x) / h: the force over m g that tips it, quasi-statically
    friction: float  # the coefficient the object slides on the floor with under the rule


def half_extent(row: ObjectVariant) -> float:
    """Half the object's extent along the push (+x in its own frame)."""
    return row.hx if row.kind == "box" else row.radius


def object_height(row: ObjectVariant) -> float:
    return 2.0 * (row.hz if row.kind == "box" else row.half_height)


def sliding_friction(row: ObjectVariant, rule: str) -> float:
    return max(row.friction, FLOOR_FRICTION) if rule == "max" else row.friction


def push_height(row: ObjectVariant, height: float) -> float:
    """The push's height above the floor, capped at the object's top."""
    return min(height, object_height(row))


def lever_ratio(row: ObjectVariant, height: float) -> float:
    """(a - c_x) / h: the push over m g that lifts the object about its far bottom edge."""
    return (half_extent(row) - row.cx) / push_height(row, height)


def world_point(data: mujoco.MjData, body: int, local: np.ndarray) -> np.ndarray:
    """A point fixed in the body's frame, in world coordinates."""
    return data.xpos[body] + data.xmat[body].reshape(3, 3) @ local


def push_until_moved(row: ObjectVariant, rule: str, height: float, ramp_s: float, tilt: float, slide: float,
                     timestep: float) -> PushOutcome:
    """Ramp the push by m g every `ramp_s` seconds until the object tilts or slides."""
    model = object_scene(row, timestep, rule).compile()
    data = mujoco.MjData(model)
    body = model.body(OBJECT_BODY).id
    mujoco.mj_forward(model, data)
    for _ in range(int(0.5 / timestep)):  # settle on the floor first
        mujoco.mj_step(model, data)
    # body frame, origin at the centre: the base's centre slides, and barely moves when the object tips
    bottom_local = np.array([0.0, 0.0, -object_height(row) / 2.0])
    start = world_point(data, body, bottom_local)
    point_local = np.array([-half_extent(row), 0.0, push_height(row, height) - object_height(row) / 2.0])
    weight = row.mass * -model.opt.gravity[2]
    ratio, tipped = 0.0, False
    for step in range(int(3.0 * ramp_s / timestep)):
        ratio = step * timestep / ramp_s
        point = world_point(data, body, point_local)
        force = np.array([ratio * weight, 0.0, 0.0])
        data.xfrc_applied[body, :3] = force
        data.xfrc_applied[body, 3:] = np.cross(point - data.xipos[body], force)
        mujoco.mj_step(model, data)
        up = float(np.clip(data.xmat[body][8], -1.0, 1.0))
        if math.acos(up) > tilt:
            tipped = True
            break
        if np.linalg.norm((world_point(data, body, bottom_local) - start)[:2]) > slide:
            break
    mu = sliding_friction(row, rule)
    lever = lever_ratio(row, height)
    return PushOutcome(row.index, rule, tipped, lever < mu, ratio, lever, mu)


def summary_rows(outcomes: Sequence[PushOutcome]) -> list[str]:
    """One Markdown row per rule: tipped first in simulation, by the forecast, agreement."""
    lines = []
    for rule in RULES:
        mine = [o for o in outcomes if o.rule == rule]
        if not mine:
            continue
        n = len(mine)
        tipped = sum(o.tipped for o in mine)
        predicted = sum(o.predicted_tip for o in mine)
        agree = sum(o.tipped == o.predicted_tip for o in mine)
        lines.append(f"| {rule} | {n} | {tipped} ({100 * tipped / n:.1f}%) | {predicted} ({100 * predicted / n:.1f}%) "
                     f"| {100 * agree / n:.1f}% |")
    return lines


def write_outcomes(outcomes: Sequence[PushOutcome], path: str | Path) -> None:
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(asdict(outcomes[0])))
        writer.writeheader()
        writer.writerows(asdict(o) for o in outcomes)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--robot", default="go1")
    parser.add_argument("--family", default="cylinder", choices=["cuboid", "cylinder"])
    parser.add_argument("--rows", type=int, default=500)
    parser.add_argument("--height", type=float, default=0.22, help="push height above the floor [m]")
    parser.add_argument("--rules", nargs="+", default=list(RULES), choices=RULES)
    parser.add_argument("--ramp-s", type=float, default=0.1, help="seconds for the push to grow by m g")
    parser.add_argument("--tilt", type=float, default=0.1, help="tilt that counts as tipping [rad]")
    parser.add_argument("--slide", type=float, default=0.02, help="slide that counts as sliding [m]")
    parser.add_argument("--out", help="CSV of every row's outcome under each rule")
    args = parser.parse_args()
    config = load_config(args.config)
    rows = sample_variant_table(config["objects"], args.robot, "id", args.family, args.rows,
                                config["simulation"]["seed"])
    outcomes = [push_until_moved(row, rule, args.height, args.ramp_s, args.tilt, args.slide,
                                 config["simulation"]["timestep"])
                for rule in args.rules for row in rows]
    print(f"{args.robot} ID {args.family}, push at {args.height} m")
    print("| friction rule | rows | tipped first, simulated | tipped first, predicted | agreement |")
    print("| --- | --- | --- | --- | --- |")
    print("\n".join(summary_rows(outcomes)))
    if args.out:
        write_outcomes(outcomes, args.out)
        print(f"outcomes: {args.out}")


if __name__ == "__main__":
    main()
