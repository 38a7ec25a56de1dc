# Names and wildcards shared by every stage.
from quadpush import rule_params
from quadpush.objects.families import PRIMITIVE_FAMILIES, PRIMITIVE_SUITES, UNSEEN_SUITE

RESULTS = "results"
LOGS = f"{RESULTS}/logs"
BENCH = f"{RESULTS}/benchmarks"
ROBOTS = config["robots"]
UNSEEN_FAMILIES = rule_params.unseen_families(config)
# Shipped policies live in the repository, wherever the working directory is.
PRETRAINED = f"{workflow.basedir}/assets/pretrained"
# GPU rules hold one `gpu` resource when the backend is MuJoCo Warp (use --resources gpu=N).
GPU_JOB = 1 if config["simulation"]["backend"] == "warp" else 0
# Processes per training job (torchrun ranks, one GPU each); a resource, not a param, so
# that changing it reruns nothing (README, "Training on several GPUs").
TRAINING_PROCESSES = config.get("training_processes", 1)
# What every trained policy stage writes (and what a shipped one holds).
POLICY_FILES = ("policy.pt", "checkpoint.pt", "metrics.csv")
POLICIES = config["evaluation"]["policies"]


def all_cores(wildcards):
    """A job's threads: every core Snakemake was given. A function, read only when a job
    is scheduled, so that commands given no --cores (--unlock after a kill) still run."""
    return workflow.cores


wildcard_constraints:
    robot="|".join(ROBOTS),
    suite="|".join((*PRIMITIVE_SUITES, UNSEEN_SUITE)),
    family="[a-z0-9_]+",
    shape="[a-z0-9_]+",
    k=r"\d+",
    policy="teacher|student",


def suite_family_pairs():
    """(suite, family) of every variant table: primitive suites, then unseen shapes."""
    pairs = [(s, f) for f in PRIMITIVE_FAMILIES for s in PRIMITIVE_SUITES]
    return pairs + [(UNSEEN_SUITE, f) for f in UNSEEN_FAMILIES]


def evaluation_cells():
    """(robot, policy, suite, family) of every cell Table III and the figures read."""
    return [
        (robot, policy, suite, family)
        for robot in ROBOTS
        for policy in POLICIES
        for suite, family in suite_family_pairs()
    ]


def cell_files(kind):
    return [
        f"{RESULTS}/eval/{r}/{p}/{s}/{f}/{kind}" for r, p, s, f in evaluation_cells()
    ]
