from quadpush.evaluation.walker_report import tracking_report, write_report
from quadpush.logs import job_logging

with job_logging(snakemake.log[0]):
    report = tracking_report(
        snakemake.wildcards.robot,
        snakemake.input.policy,
        snakemake.params.walker,
        snakemake.params.simulation,
        snakemake.params.report,
        threads=snakemake.threads,
        device=snakemake.params.simulation["device"],
    )
    write_report(report, snakemake.output.json, snakemake.output.plot)
