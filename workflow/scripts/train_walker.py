from quadpush.logs import job_logging
from quadpush.training.walker import train_walker

with job_logging(snakemake.log[0]):
    train_walker(
        snakemake.wildcards.robot,
        snakemake.params.walker,
        snakemake.params.simulation,
        out_dir=snakemake.output.policy.rsplit("/", 1)[0],
        threads=snakemake.threads,
        device=snakemake.params.simulation["device"],
        restart_on_reward_change=True,
    )
