"""Command line: the stages' entry points outside Snakemake (GPU machines, clusters).

    quadpush train-walker go1 --out results/walkers/go1 --set simulation.backend=warp \\
        --set simulation.device=cuda:0 --set walker.train.num_envs=4096
    quadpush walker-report go1 --policy results/walkers/go1/policy.pt --out results/walkers/go1
    quadpush train-policy go1 teacher --walker results/walkers/go1/policy.pt --out results/pushing/go1/teacher
    quadpush train-policy go1 student --walker results/walkers/go1/policy.pt \\
        --teacher-checkpoint results/pushing/go1/teacher/checkpoint.pt --out results/pushing/go1/student
    quadpush export-policy go1 teacher --walker results/walkers/go1/policy.pt \\
        --checkpoint results/pushing/go1/teacher/train/model_250.pt --out results/pushing/go1/teacher_250

`--set key=value` overrides any config key (YAML value syntax); the result is validated
like config.yaml itself. `--config`, `--set`, `--threads` and `--max-minutes` go before
or after the command's name. Bad input (an unknown robot, a config error, a policy file
that is missing or not TorchScript, a checkpoint that does not load) stops with one line
naming it, before anything is written. `--max-minutes` stops training, checkpointed and exported, before
the next chunk of `save_interval` iterations would end past it; the same command resumes.
"""

from __future__ import annotations

import argparse
import copy
import logging
import sys
from pathlib import Path

import yaml

from quadpush import rule_params
from quadpush.config import ConfigError, load_config, validate_config
from quadpush.logs import job_logging
from quadpush.robots.registry import ROBOTS
from quadpush.training.reward_record import RewardChangedError


def apply_overrides(config: dict, overrides: list[str]) -> dict:
    config = copy.deepcopy(config)
    for item in overrides:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set {item!r}: expected key=value")
        node = config
        *parents, leaf = key.split(".")
        for part in parents:
            if part not in node or not isinstance(node[part], dict):
                raise SystemExit(f"--set {key}: no config section {part!r}")
            node = node[part]
        try:
            node[leaf] = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise SystemExit(f"--set {key}: {value!r} is not a YAML value ({exc.problem})") from None
    return validate_config(config)


def _existing_file(value: str) -> Path:
    """argparse type: a file that exists (checked while parsing, before any output)."""
    path = Path(value)
    if not path.is_file():
        raise argparse.ArgumentTypeError(f"{path}: no such file")
    return path


def _torchscript_file(value: str) -> Path:
    """argparse type: a file that loads as a TorchScript policy."""
    import torch

    path = _existing_file(value)
    try:
        torch.jit.load(str(path), map_location="cpu")
    except Exception as exc:  # torch raises RuntimeError or ValueError, by format
        raise argparse.ArgumentTypeError(
            f"{path}: not a TorchScript policy ({type(exc).__name__}: {str(exc).splitlines()[0]})") from None
    return path


def _checkpoint_file(value: str) -> Path:
    """argparse type: a file that loads as an rsl-rl checkpoint."""
    from quadpush.training.checkpoints import CheckpointError, read_checkpoint

    path = _existing_file(value)
    try:
        read_checkpoint(path)
    except CheckpointError as exc:
        raise argparse.ArgumentTypeError(str(exc).splitlines()[0]) from None
    return path


def _common_options(parser: argparse.ArgumentParser, after_command: bool) -> None:
    """The options of every command. After the command's name they default to nothing, so
    that they override only what they name; their --set items add to those given before."""
    def default(value):
        return argparse.SUPPRESS if after_command else value

    parser.add_argument("--config", default=default("config.yaml"))
    parser.add_argument("--set", action="append", default=default([]), metavar="KEY=VALUE",
                        dest="set_after" if after_command else "set")
    parser.add_argument("--threads", type=int, default=default(1))
    parser.add_argument("--max-minutes", type=float, default=default(None),
                        help="wall-clock budget of a training command (resume by rerunning it)")


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="quadpush", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    _common_options(parser, after_command=False)
    sub = parser.add_subparsers(dest="command", required=True)
    walker = sub.add_parser("train-walker", help="train (or resume) a robot's walker")
    walker.add_argument("robot", choices=sorted(ROBOTS))
    walker.add_argument("--out", required=True, type=Path)
    policy = sub.add_parser("train-policy", help="train (or resume) a robot's ROA teacher or its student")
    policy.add_argument("robot", choices=sorted(ROBOTS))
    policy.add_argument("policy", choices=["teacher", "student"])
    policy.add_argument("--walker", required=True, type=_torchscript_file, help="the frozen walker's policy.pt")
    policy.add_argument("--teacher-checkpoint", type=_existing_file, help="the teacher's checkpoint.pt (student only)")
    policy.add_argument("--out", required=True, type=Path)
    export = sub.add_parser("export-policy", help="write one checkpoint of a teacher or student run as its policy.pt")
    export.add_argument("robot", choices=sorted(ROBOTS))
    export.add_argument("policy", choices=["teacher", "student"])
    export.add_argument("--walker", required=True, type=_torchscript_file, help="the walker the run trained on")
    export.add_argument("--checkpoint", required=True, type=_checkpoint_file,
                        help="a run's train/model_<iteration>.pt or checkpoint.pt")
    export.add_argument("--out", required=True, type=Path, help="folder for policy.pt")
    report = sub.add_parser("walker-report", help="tracking report of a trained walker")
    report.add_argument("robot", choices=sorted(ROBOTS))
    report.add_argument("--policy", required=True, type=_torchscript_file)
    report.add_argument("--out", required=True, type=Path)
    for command in (walker, policy, export, report):
        _common_options(command, after_command=True)
    verify = sub.add_parser("verify", help="check a reviewer archive and recompute Table III from it")
    verify.add_argument("archive", type=Path)
    return parser


def main(argv: list[str] | None = None) -> None:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command == "verify":
        raise SystemExit(_verify(args.archive))
    if args.command == "train-policy" and (args.policy == "student") != (args.teacher_checkpoint is not None):
        parser.error("--teacher-checkpoint is required for the student and only for it")
    try:
        config = apply_overrides(load_config(args.config), args.set + getattr(args, "set_after", []))
    except ConfigError as exc:
        parser.exit(2, f"quadpush: {exc}\n")
    sim = config["simulation"]
    budget_s = None if args.max_minutes is None else 60.0 * args.max_minutes
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        with job_logging(args.out / f"{args.command}.log", append=True):
            logging.getLogger("quadpush").info("command: %s", " ".join(sys.argv))
            _run(args, config, sim, budget_s)
    except RewardChangedError as exc:  # the job log has it; the terminal gets one line
        parser.exit(2, f"quadpush: {exc}\n")


def _run(args: argparse.Namespace, config: dict, sim: dict, budget_s: float | None) -> None:
    """The training, export and report commands."""
    if args.command == "train-walker":
        from quadpush.training.walker import train_walker

        train_walker(args.robot, rule_params.walker_params(config, args.robot), sim, args.out,
                     threads=args.threads, device=sim["device"], time_budget_s=budget_s)
    elif args.command == "train-policy":
        from quadpush.training.pushing import train_policy

        train_policy(args.robot, args.policy, args.walker, rule_params.pushing_params(config, args.robot), args.out,
                     teacher_checkpoint=args.teacher_checkpoint, threads=args.threads, time_budget_s=budget_s)
    elif args.command == "export-policy":
        from quadpush.training.pushing import export_checkpoint

        export_checkpoint(args.robot, args.policy, args.walker, rule_params.pushing_params(config, args.robot),
                          args.checkpoint, args.out / "policy.pt")
    else:
        from quadpush.evaluation.walker_report import tracking_report, write_report

        result = tracking_report(args.robot, args.policy, rule_params.walker_params(config, args.robot), sim,
                                 config["walker"]["report"], threads=args.threads, device=sim["device"])
        write_report(result, args.out / "report.json", args.out / "report.png")


def _verify(archive: Path) -> int:
    from quadpush.archive import ArchiveError, verify_archive

    try:
        problems = verify_archive(archive)
    except ArchiveError as exc:
        print(f"FAILED: {exc}")
        return 2
    for problem in problems:
        print(f"FAILED: {problem}")
    print(f"{archive}: {'OK' if not problems else f'{len(problems)} problem(s)'}")
    return 1 if problems else 0


if __name__ == "__main__":
    main()
