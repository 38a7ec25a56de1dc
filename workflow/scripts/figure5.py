import os

# MuJoCo binds its OpenGL backend when it is imported: EGL unless the caller chose one.
os.environ.setdefault("MUJOCO_GL", "egl")

from quadpush.logs import job_logging  # noqa: E402

with job_logging(snakemake.log[0]):
    from quadpush.paper.render import make_figure5  # without OpenGL, fails saying how to get it

    make_figure5(
        snakemake.params.robot,
        "teacher",
        snakemake.input.walker,
        snakemake.input.policy,
        snakemake.input.table,
        snakemake.input.prototypes,
        snakemake.input.mcap,
        snakemake.params.cfg,
        snakemake.output.pdf,
        snakemake.output.png,
        threads=snakemake.threads,
    )
