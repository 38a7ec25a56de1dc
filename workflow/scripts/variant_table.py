from quadpush.logs import job_logging
from quadpush.objects.build import make_variant_table

with job_logging(snakemake.log[0]):
    make_variant_table(
        snakemake.params.objects,
        snakemake.wildcards.robot,
        snakemake.wildcards.suite,
        snakemake.wildcards.family,
        snakemake.params.seed,
        snakemake.input.prototypes,
        snakemake.output[0],
    )
