from quadpush.logs import job_logging
from quadpush.paper.table3 import make_table3

with job_logging(snakemake.log[0]):
    make_table3(
        snakemake.params.cells,
        snakemake.input.records,
        snakemake.input.traces,
        snakemake.params.evaluation,
        snakemake.params.objects,
        snakemake.output.md,
        snakemake.output.tex,
        snakemake.output.csv,
    )
