# Stage 2, walkers: one velocity-tracking policy per robot (PPO, rsl-rl-lib), frozen and
# exported to TorchScript; a tracking report per walker. Robots with a walker shipped in
# assets/pretrained/<robot>/walker/ use it unless config.walker.retrain lists them.

TRAIN_WALKERS, SHIPPED_WALKERS = rule_params.shipped_sources(
    config, PRETRAINED, "walker", config["walker"]["retrain"]
)

if TRAIN_WALKERS:

    rule walker:
        """Train (or resume) one robot's walker."""
        output:
            policy=f"{RESULTS}/walkers/{{robot}}/policy.pt",
            checkpoint=f"{RESULTS}/walkers/{{robot}}/checkpoint.pt",
            metrics=f"{RESULTS}/walkers/{{robot}}/metrics.csv",
        log:
            f"{LOGS}/walkers/{{robot}}.log",
        benchmark:
            f"{BENCH}/walkers/{{robot}}.tsv"
        wildcard_constraints:
            robot="|".join(TRAIN_WALKERS),
        threads: all_cores
        resources:
            gpu=GPU_JOB * TRAINING_PROCESSES,
            training_processes=TRAINING_PROCESSES,
        params:
            code=rule_params.source_hash("walker"),
            walker=lambda wc: rule_params.walker_params(config, wc.robot),
            simulation=config["simulation"],
        script:
            "../scripts/train_walker.py"


if SHIPPED_WALKERS:

    rule walker_shipped:
        """Use the walker shipped with the repository (no training)."""
        input:
            [f"{PRETRAINED}/{{robot}}/walker/{name}" for name in POLICY_FILES],
        output:
            [f"{RESULTS}/walkers/{{robot}}/{name}" for name in POLICY_FILES],
        log:
            f"{LOGS}/walkers/{{robot}}.log",
        benchmark:
            f"{BENCH}/walkers/{{robot}}.tsv"
        wildcard_constraints:
            robot="|".join(SHIPPED_WALKERS),
        shell:
            "for f in {input}; do cp $f {RESULTS}/walkers/{wildcards.robot}/; done > {log} 2>&1"


rule walker_report:
    """Tracking errors and fall rate of a walker on fixed seeded commands with pushes."""
    input:
        policy=f"{RESULTS}/walkers/{{robot}}/policy.pt",
    output:
        json=f"{RESULTS}/walkers/{{robot}}/report.json",
        plot=f"{RESULTS}/walkers/{{robot}}/report.png",
    log:
        f"{LOGS}/walkers/{{robot}}_report.log",
    benchmark:
        f"{BENCH}/walkers/{{robot}}_report.tsv"
    threads: all_cores
    resources:
        gpu=GPU_JOB,
    params:
        code=rule_params.source_hash("walker_report"),
        walker=lambda wc: rule_params.walker_params(config, wc.robot),
        simulation=config["simulation"],
        report=config["walker"]["report"],
    script:
        "../scripts/walker_report.py"


rule walkers:
    """Every configured robot's walker and its report."""
    input:
        [f"{RESULTS}/walkers/{robot}/report.json" for robot in ROBOTS],
