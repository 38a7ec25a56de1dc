from pathlib import Path

from quadpush.archive import archive_files, build_archive, detailed_summary
from quadpush.logs import job_logging

with job_logging(snakemake.log[0]) as log:
    files = archive_files(snakemake.input, snakemake.params.logs)
    snakefile = Path(snakemake.scriptdir).parents[1] / "Snakefile"
    summary = detailed_summary(snakefile, snakemake.params.config)
    count = build_archive(files, snakemake.params.config, snakemake.params.cells, summary, snakemake.output[0])
    log.info("archived %d files into %s", count, snakemake.output[0])
