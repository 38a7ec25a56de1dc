# Stage 5, paper: Figures 3-5. Figure 3 reads the training metrics, Figure 4 the
# teacher's evaluation records (tolerances from evaluation.criteria), Figure 5 re-simulates
# the first logged unseen-chair episode of the first configured robot and renders it
# offscreen (MUJOCO_GL: egl unless set, or osmesa; the job fails saying so without one).

FIGURE4_CELLS = [
    (r, s, f) for r in ROBOTS for s, f in suite_family_pairs() if s != UNSEEN_SUITE
]
FIGURE5_ROBOT = ROBOTS[0]


rule figure3:
    """Learning curves: total reward, position and yaw error per training iteration."""
    input:
        teacher=[f"{RESULTS}/pushing/{r}/teacher/metrics.csv" for r in ROBOTS],
        student=(
            [f"{RESULTS}/pushing/{r}/student/metrics.csv" for r in ROBOTS]
            if "student" in POLICIES
            else []
        ),
    output:
        pdf="paper/figure3.pdf",
        png=report(
            "paper/figure3.png", caption="../report/figure3.rst", category="Figures"
        ),
    log:
        f"{LOGS}/paper/figure3.log",
    benchmark:
        f"{BENCH}/paper/figure3.tsv"
    params:
        code=rule_params.source_hash("figures"),
        robots=ROBOTS,
    script:
        "../scripts/figure3.py"


rule figure4:
    """Final position and yaw error distributions per family and suite, per robot."""
    input:
        records=[
            f"{RESULTS}/eval/{r}/teacher/{s}/{f}/records.csv"
            for r, s, f in FIGURE4_CELLS
        ],
    output:
        pdf="paper/figure4.pdf",
        png=report(
            "paper/figure4.png", caption="../report/figure4.rst", category="Figures"
        ),
    log:
        f"{LOGS}/paper/figure4.log",
    benchmark:
        f"{BENCH}/paper/figure4.tsv"
    params:
        code=rule_params.source_hash("figures"),
        cells=[list(cell) for cell in FIGURE4_CELLS],
        evaluation={k: config["evaluation"][k] for k in ("criteria",)},
    script:
        "../scripts/figure4.py"


rule figure5:
    """Six snapshots of an unseen-chair rollout, re-simulated from its MCAP log's episode."""
    input:
        walker=f"{RESULTS}/walkers/{FIGURE5_ROBOT}/policy.pt",
        policy=f"{RESULTS}/pushing/{FIGURE5_ROBOT}/teacher/policy.pt",
        table=f"{RESULTS}/objects/{FIGURE5_ROBOT}/unseen/chair.csv",
        prototypes=rule_params.prototype_paths(config, "chair", RESULTS),
        mcap=f"{RESULTS}/eval/{FIGURE5_ROBOT}/teacher/unseen/chair/mcap",
    output:
        pdf="paper/figure5.pdf",
        png=report(
            "paper/figure5.png", caption="../report/figure5.rst", category="Figures"
        ),
    log:
        f"{LOGS}/paper/figure5.log",
    benchmark:
        f"{BENCH}/paper/figure5.tsv"
    threads: all_cores
    params:
        code=rule_params.source_hash("figure5"),
        robot=FIGURE5_ROBOT,
        cfg={
            k: v
            for k, v in rule_params.evaluation_params(config, FIGURE5_ROBOT).items()
            if k != "mcap_episodes"
        },
    script:
        "../scripts/figure5.py"


rule figures:
    """Figures 3-5 (Figure 5 only while the unseen shapes include the chair)."""
    input:
        rules.figure3.output,
        rules.figure4.output,
        rules.figure5.output if "chair" in UNSEEN_FAMILIES else [],
