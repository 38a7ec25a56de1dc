"""Does this machine reproduce a reference machine's episodes bit for bit?

    python -m quadpush.benchmarks.kernel_reproduction
    python -m quadpush.benchmarks.kernel_reproduction --write-reference   # on the reference machine

Reruns the Go1 walker's tracking report as config.yaml's `walker.report` sets it, at 64
worlds (64 seeded 20 s episodes with pushes, MuJoCo C, about 40 s on 2 cores), and
compares it world by world with the reference report made on the development machine
under the kernel pins of `quadpush.numerics` (assets/pretrained/go1/walker/
report_reference.json, which also names that machine's CPU). Equal errors in every world
mean the same trajectories; a machine whose CPU kernels round otherwise drifts into other
episodes (docs/benchmarks.md, "Outcomes depend on the CPU's kernels"). Prints both CPUs
and the comparison; the result does not depend on `--threads` (1, 2 and 4 checked).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from quadpush import rule_params
from quadpush.config import load_config
from quadpush.evaluation.walker_report import tracking_report
from quadpush.numerics import cpu_description

REFERENCE = Path("assets/pretrained/go1/walker/report_reference.json")
PER_WORLD = ("per_world_planar_speed_error", "per_world_yaw_rate_error")
WORLDS = 64


def compare_reports(here: dict, reference: dict) -> dict:
    """World-by-world agreement of two tracking reports of the same commands."""
    if here["commands"] != reference["commands"]:
        raise ValueError("the reports were made on different commands (another seed or world count)")
    worlds = range(len(here["fell"]))
    same = [here["fell"][i] == reference["fell"][i] and all(here[k][i] == reference[k][i] for k in PER_WORLD)
            for i in worlds]
    return {
        "worlds": len(same),
        "identical_worlds": sum(same),
        "max_error_difference": max(abs(here[k][i] - reference[k][i]) for k in PER_WORLD for i in worlds),
        "falls_here": [i for i, fell in enumerate(here["fell"]) if fell],
        "falls_reference": [i for i, fell in enumerate(reference["fell"]) if fell],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default="config.yaml")
    parser.add_argument("--policy", default="assets/pretrained/go1/walker/policy.pt")
    parser.add_argument("--reference", type=Path, default=REFERENCE)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--write-reference", action="store_true", help="make this machine's report the reference")
    args = parser.parse_args()
    config = load_config(args.config)
    report = tracking_report("go1", args.policy, rule_params.walker_params(config, "go1"), config["simulation"],
                             {**config["walker"]["report"], "num_envs": WORLDS}, threads=args.threads)
    report["cpu"] = cpu_description()
    if args.write_reference:
        args.reference.write_text(json.dumps(report, indent=1))
        print(f"wrote {args.reference}")
        return
    reference = json.loads(args.reference.read_text())
    result = compare_reports(report, reference)
    print(f"this machine: {report['cpu']}")
    print(f"reference:    {reference['cpu']}")
    print(f"identical worlds: {result['identical_worlds']} of {result['worlds']}; largest per-world error "
          f"difference {result['max_error_difference']:.3g}; falls here {result['falls_here']}, "
          f"in the reference {result['falls_reference']}")
    print("REPRODUCED bit for bit" if result["identical_worlds"] == result["worlds"] else "NOT reproduced")


if __name__ == "__main__":
    main()
