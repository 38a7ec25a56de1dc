from quadpush.logs import job_logging
from quadpush.training.launch import run_job

with job_logging(snakemake.log[0]):
    run_job(
        "pushing",
        dict(
            robot=snakemake.wildcards.robot,
            policy=snakemake.wildcards.policy,
            walker_path=snakemake.input.walker,
            cfg=snakemake.params.cfg,
            out_dir=snakemake.output[0].rsplit("/", 1)[0],
            teacher_checkpoint=snakemake.input.teacher[0] if snakemake.input.teacher else None,
            threads=snakemake.threads,
            restart_on_reward_change=True,
        ),
        processes=snakemake.resources.training_processes,
        log_path=snakemake.log[0],
    )
