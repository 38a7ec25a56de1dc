from quadpush.logs import job_logging
from quadpush.paper.figures import make_figure4

with job_logging(snakemake.log[0]):
    make_figure4(
        snakemake.params.cells,
        snakemake.input.records,
        snakemake.params.evaluation,
        snakemake.output.pdf,
        snakemake.output.png,
    )
