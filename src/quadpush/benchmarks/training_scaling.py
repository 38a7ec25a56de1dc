"""Training samples per second at 1 and N processes of one host (torchrun), and the scaling.

    python -m quadpush.benchmarks.training_scaling --processes 1 2 4 --iterations 30 \\
        --set simulation.backend=warp --set simulation.device=cuda walker go1
    python -m quadpush.benchmarks.training_scaling --processes 1 4 --weak --set simulation.backend=warp \\
        --set simulation.device=cuda teacher go1 --walker assets/pretrained/go1/walker/policy.pt

Each process count trains afresh, in a folder of its own under `--out`, for `--iterations`
through the CLI (`quadpush train-walker`, `train-policy`), under torchrun above one
process, so that the figures are of the code Snakemake runs. rsl-rl-lib's
`Perf/total_fps` counts the samples of every rank over an iteration's collection and
update. Prints the median over the iterations from `--skip` on (MuJoCo Warp compiles its
kernels in the first) and its ratio to the first count's. The config's `num_envs` is the
total, split between the ranks (strong scaling); with `--weak` each process simulates that
many worlds, as when every GPU is filled.
"""

from __future__ import annotations

import argparse
import csv
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from quadpush.cli import apply_overrides
from quadpush.config import load_config
from quadpush.training.distributed import torchrun_command

FPS_COLUMN = "Perf/total_fps"
SECTION = {"walker": "walker", "teacher": "pushing"}


def samples_per_second(metrics_csv: Path, skip: int) -> float:
    """Median of `Perf/total_fps` over the iterations numbered `skip` and later."""
    with open(metrics_csv, newline="") as f:
        values = [float(row[FPS_COLUMN]) for row in csv.DictReader(f) if int(row["iteration"]) >= skip]
    if not values:
        raise SystemExit(f"{metrics_csv}: no iteration from {skip} on; train more --iterations or --skip fewer")
    return statistics.median(values)


def train_command(args: argparse.Namespace, processes: int, out: Path) -> list[str]:
    """The CLI command that trains `args.stage` in `processes` ranks into `out`."""
    section = SECTION[args.stage]
    base_envs = apply_overrides(load_config(args.config), args.set)[section]["train"]["num_envs"]
    num_envs = base_envs * processes if args.weak else base_envs
    launcher = [sys.executable] if processes == 1 else torchrun_command(processes)
    overrides = [*args.set, f"{section}.train.num_envs={num_envs}", f"{section}.train.iterations={args.iterations}",
                 f"{section}.train.save_interval={args.iterations}"]
    stage = ["train-walker", args.robot] if args.stage == "walker" else \
        ["train-policy", args.robot, "teacher", "--walker", str(args.walker)]
    return [*launcher, "-m", "quadpush.cli", "--config", str(args.config), "--threads", str(args.threads),
            *(f"--set={item}" for item in overrides), *stage, "--out", str(out)]


def scaling_rows(args: argparse.Namespace, root: Path) -> list[tuple[int, float]]:
    """(processes, samples per second) of every count, each trained in `root/p<N>`."""
    rows = []
    for processes in args.processes:
        out = root / f"p{processes}"
        if out.exists():  # the CLI would resume it, and time nothing new
            raise SystemExit(f"{out} exists: give a new --out")
        result = subprocess.run(train_command(args, processes, out))
        if result.returncode:
            raise SystemExit(f"{processes} processes: training exited with status {result.returncode} "
                             f"(its log: {out}/{'train-walker' if args.stage == 'walker' else 'train-policy'}.log)")
        rows.append((processes, samples_per_second(out / "metrics.csv", args.skip)))
    return rows


def scaling_table(rows: list[tuple[int, float]]) -> str:
    """Markdown: samples per second per count, speed-up over the first and per-process efficiency."""
    first_processes, first_fps = rows[0]
    lines = ["| processes | samples/s | speed-up | efficiency |", "| --- | --- | --- | --- |"]
    for processes, fps in rows:
        speedup = fps / first_fps
        lines.append(f"| {processes} | {fps:,.0f} | {speedup:.2f}x | {speedup * first_processes / processes:.0%} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("stage", choices=sorted(SECTION))
    parser.add_argument("robot")
    parser.add_argument("--walker", type=Path, help="the frozen walker's policy.pt (teacher only)")
    parser.add_argument("--processes", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--skip", type=int, default=2, help="iterations left out of the median (compilation)")
    parser.add_argument("--weak", action="store_true", help="num_envs worlds per process rather than in all")
    parser.add_argument("--config", type=Path, default=Path("config.yaml"))
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--threads", type=int, default=1, help="CPU threads of each process")
    parser.add_argument("--out", type=Path, help="where the runs train (default: a temporary folder)")
    args = parser.parse_args(argv)
    if (args.stage == "teacher") != (args.walker is not None):
        parser.error("--walker is required for the teacher and only for it")
    if args.iterations <= args.skip:
        parser.error("--iterations must exceed --skip")
    if args.out is not None:
        rows = scaling_rows(args, args.out)
    else:
        with tempfile.TemporaryDirectory() as root:
            rows = scaling_rows(args, Path(root))
    print(scaling_table(rows))


if __name__ == "__main__":
    main()
