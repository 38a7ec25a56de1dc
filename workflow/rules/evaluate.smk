# Stage 4, evaluate: each policy on each suite's variant table (500 episodes by default),
# one record per episode, error traces, MCAP logs of the first few episodes.


rule evaluate:
    """Roll one policy out on every row of one suite's variant table."""
    input:
        walker=f"{RESULTS}/walkers/{{robot}}/policy.pt",
        policy=f"{RESULTS}/pushing/{{robot}}/{{policy}}/policy.pt",
        table=f"{RESULTS}/objects/{{robot}}/{{suite}}/{{family}}.csv",
        prototypes=lambda wc: rule_params.table_prototypes(
            config, wc.suite, wc.family, RESULTS
        ),
    output:
        records=f"{RESULTS}/eval/{{robot}}/{{policy}}/{{suite}}/{{family}}/records.csv",
        traces=f"{RESULTS}/eval/{{robot}}/{{policy}}/{{suite}}/{{family}}/traces.npz",
        mcap=directory(f"{RESULTS}/eval/{{robot}}/{{policy}}/{{suite}}/{{family}}/mcap"),
    log:
        f"{LOGS}/eval/{{robot}}/{{policy}}/{{suite}}/{{family}}.log",
    benchmark:
        f"{BENCH}/eval/{{robot}}/{{policy}}/{{suite}}/{{family}}.tsv"
    threads: all_cores
    params:
        code=rule_params.source_hash("evaluate"),
        cfg=lambda wc: rule_params.evaluation_params(config, wc.robot),
    script:
        "../scripts/evaluate.py"
