from quadpush.evaluation.pushing_eval import evaluate_cell
from quadpush.logs import job_logging

with job_logging(snakemake.log[0]):
    evaluate_cell(
        snakemake.wildcards.robot,
        snakemake.wildcards.policy,
        snakemake.input.policy,
        snakemake.input.walker,
        snakemake.input.table,
        snakemake.input.prototypes,
        snakemake.params.cfg,
        snakemake.output.records,
        snakemake.output.traces,
        snakemake.output.mcap,
        threads=snakemake.threads,
    )
