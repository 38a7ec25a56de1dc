from quadpush.logs import job_logging
from quadpush.training.launch import run_job

with job_logging(snakemake.log[0]):
    run_job(
        "walker",
        dict(
            robot_name=snakemake.wildcards.robot,
            walker_cfg=snakemake.params.walker,
            sim_cfg=snakemake.params.simulation,
            out_dir=snakemake.output.policy.rsplit("/", 1)[0],
            threads=snakemake.threads,
            device=snakemake.params.simulation["device"],
            restart_on_reward_change=True,
        ),
        processes=snakemake.resources.training_processes,
        log_path=snakemake.log[0],
    )
