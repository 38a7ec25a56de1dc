from quadpush.logs import job_logging
from quadpush.paper.figures import make_figure3

with job_logging(snakemake.log[0]):
    make_figure3(
        snakemake.params.robots,
        snakemake.input.teacher,
        snakemake.input.student,
        snakemake.output.pdf,
        snakemake.output.png,
    )
