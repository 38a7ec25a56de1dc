from quadpush.logs import job_logging
from quadpush.training.pushing import train_policy

with job_logging(snakemake.log[0]):
    train_policy(
        snakemake.wildcards.robot,
        snakemake.wildcards.policy,
        snakemake.input.walker,
        snakemake.params.cfg,
        out_dir=snakemake.output[0].rsplit("/", 1)[0],
        teacher_checkpoint=snakemake.input.teacher[0] if snakemake.input.teacher else None,
        threads=snakemake.threads,
        restart_on_reward_change=True,
    )
