# Stage 3, pushing: per robot, the ROA teacher on the frozen walker, then the student.
# Shipped policies (assets/pretrained/<robot>/{teacher,student}/) are used unless
# config.pushing.retrain lists the robot or its walker trains: a shipped pushing policy
# was trained on the shipped walker and means nothing on another one.

TRAIN_PUSHING, SHIPPED_PUSHING = rule_params.shipped_sources(
    config, PRETRAINED, "teacher", config["pushing"]["retrain"] + TRAIN_WALKERS
)

if TRAIN_PUSHING:

    rule pushing_policy:
        """Train (or resume) one robot's teacher, or its student from the teacher."""
        input:
            walker=f"{RESULTS}/walkers/{{robot}}/policy.pt",
            teacher=lambda wc: (
                [f"{RESULTS}/pushing/{wc.robot}/teacher/checkpoint.pt"]
                if wc.policy == "student"
                else []
            ),
        output:
            [f"{RESULTS}/pushing/{{robot}}/{{policy}}/{name}" for name in POLICY_FILES],
        log:
            f"{LOGS}/pushing/{{robot}}_{{policy}}.log",
        benchmark:
            f"{BENCH}/pushing/{{robot}}_{{policy}}.tsv"
        wildcard_constraints:
            robot="|".join(TRAIN_PUSHING),
        threads: all_cores
        resources:
            gpu=GPU_JOB * TRAINING_PROCESSES,
            training_processes=TRAINING_PROCESSES,
        params:
            code=rule_params.source_hash("pushing"),
            cfg=lambda wc: rule_params.pushing_params(config, wc.robot),
        script:
            "../scripts/train_pushing.py"


if SHIPPED_PUSHING:

    rule pushing_shipped:
        """Use the teacher or student shipped with the repository (no training)."""
        input:
            [f"{PRETRAINED}/{{robot}}/{{policy}}/{name}" for name in POLICY_FILES],
        output:
            [f"{RESULTS}/pushing/{{robot}}/{{policy}}/{name}" for name in POLICY_FILES],
        log:
            f"{LOGS}/pushing/{{robot}}_{{policy}}.log",
        benchmark:
            f"{BENCH}/pushing/{{robot}}_{{policy}}.tsv"
        wildcard_constraints:
            robot="|".join(SHIPPED_PUSHING),
        shell:
            "for f in {input}; do cp $f {RESULTS}/pushing/{wildcards.robot}/{wildcards.policy}/; done > {log} 2>&1"


rule pushing:
    """Every configured robot's teacher and student."""
    input:
        [
            f"{RESULTS}/pushing/{robot}/{policy}/policy.pt"
            for robot in ROBOTS
            for policy in ("teacher", "student")
        ],
