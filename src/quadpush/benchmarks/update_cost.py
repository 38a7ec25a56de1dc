"""What the kernel pins cost a PPO update on the CPU.

    python -m quadpush.benchmarks.update_cost
    python -m quadpush.benchmarks.update_cost --setting MKL_CBWR=AUTO --setting MKL_CBWR=AVX2

Times the network work of one walker PPO update as config.yaml's `walker.train` sizes it:
actor and critic MLPs (rsl-rl-lib's `MLP`, `hidden_dims`, ELU) over the walker's
observation, Adam steps on `num_envs * num_steps_per_env / num_mini_batches` samples,
`num_learning_epochs * num_mini_batches` of them. Each setting runs in a fresh process,
because the math libraries read their variables when they load: first under the pins of
`quadpush.numerics` alone, then with each `--setting` (NAME=VALUE[,NAME=VALUE...]) in the
environment, which wins over a pin. Prints seconds per update and the speed-up over the
pinned run. The update is most of a CPU walker iteration, so this is what `MKL_CBWR=AUTO`
buys CPU training, at the price of rounding that differs between CPUs (docs/benchmarks.md,
"Kernel pins and training speed").
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

import torch
from rsl_rl.modules import MLP

from quadpush.config import load_config
from quadpush.envs.locomotion_terms import WALKER_ACTION_DIM, WALKER_OBS_DIM
from quadpush.numerics import KERNEL_PINS


def time_update(train_cfg: dict, threads: int, repeats: int) -> float:
    """Median seconds of one update's network work, after one warm-up update."""
    torch.set_num_threads(threads)
    torch.manual_seed(0)
    actor = MLP(WALKER_OBS_DIM, WALKER_ACTION_DIM, train_cfg["hidden_dims"])
    critic = MLP(WALKER_OBS_DIM, 1, train_cfg["hidden_dims"])
    optimizer = torch.optim.Adam([*actor.parameters(), *critic.parameters()], lr=train_cfg["learning_rate"])
    batch = train_cfg["num_envs"] * train_cfg["num_steps_per_env"] // train_cfg["num_mini_batches"]
    steps = train_cfg["num_learning_epochs"] * train_cfg["num_mini_batches"]
    obs = torch.randn(batch, WALKER_OBS_DIM)

    def update() -> None:
        for _ in range(steps):
            optimizer.zero_grad()
            loss = actor(obs).square().mean() + critic(obs).square().mean()
            loss.backward()
            optimizer.step()

    update()
    seconds = []
    for _ in range(repeats):
        began = time.perf_counter()
        update()
        seconds.append(time.perf_counter() - began)
    return sorted(seconds)[len(seconds) // 2]


def parse_setting(text: str) -> dict[str, str]:
    """'A=1,B=2' -> {'A': '1', 'B': '2'}."""
    pairs = [item.split("=", 1) for item in text.split(",") if item]
    if any(len(pair) != 2 for pair in pairs):
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE[,NAME=VALUE...], got {text!r}")
    return dict(pairs)


def run_setting(setting: dict[str, str], args: argparse.Namespace) -> dict:
    """One child process under `setting`; returns its kernel variables and timing."""
    command = [sys.executable, "-m", "quadpush.benchmarks.update_cost", "--child", "--config", args.config,
               "--threads", str(args.threads), "--repeats", str(args.repeats)]
    done = subprocess.run(command, env={**os.environ, **setting}, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--setting", type=parse_setting, action="append", default=[],
                        help="environment variables for one more run, NAME=VALUE[,NAME=VALUE...]")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    train_cfg = load_config(args.config)["walker"]["train"]
    if args.child:
        kernels = {name: os.environ.get(name, "") for name in KERNEL_PINS}
        print(json.dumps({"kernels": kernels, "seconds": time_update(train_cfg, args.threads, args.repeats)}))
        return
    print(f"walker PPO update, {train_cfg['num_envs']} worlds x {train_cfg['num_steps_per_env']} steps, "
          f"{train_cfg['num_learning_epochs']} epochs x {train_cfg['num_mini_batches']} mini-batches, "
          f"MLP {train_cfg['hidden_dims']}, {args.threads} threads, median of {args.repeats}\n")
    print("| setting | kernels | s per update | speed-up over the pins |")
    print("| --- | --- | --- | --- |")
    pinned = None  # the first row's seconds: the pins alone
    for setting in [{}, *args.setting]:
        result = run_setting(setting, args)
        if pinned is None:
            pinned = result["seconds"]
        label = ",".join(f"{k}={v}" for k, v in setting.items()) or "pins only"
        kernels = " ".join(f"{k}={v}" for k, v in result["kernels"].items() if v)
        print(f"| {label} | {kernels} | {result['seconds']:.2f} | {pinned / result['seconds']:.2f}x |", flush=True)


if __name__ == "__main__":
    main()
