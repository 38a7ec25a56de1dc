from quadpush.logs import job_logging
from quadpush.objects.build import make_prototype

with job_logging(snakemake.log[0]):
    make_prototype(
        snakemake.wildcards.shape,
        int(snakemake.wildcards.k),
        snakemake.params.shape,
        snakemake.params.coacd,
        snakemake.output[0],
    )
