# Stage 6, archive: one tar.gz for reviewers with every checkpoint, evaluation record,
# training log, MCAP log and paper output, the resolved config, provenance and a SHA-256
# manifest. Check one with `quadpush verify ARCHIVE`.


rule archive:
    """Pack the reviewer archive."""
    input:
        paper=rules.table3.output,
        figures=rules.figures.input,
        policies=[f"{RESULTS}/walkers/{r}/{n}" for r in ROBOTS for n in POLICY_FILES]
        + [
            f"{RESULTS}/pushing/{r}/{p}/{n}"
            for r in ROBOTS
            for p in ("teacher", "student")
            for n in POLICY_FILES
        ],
        reports=[f"{RESULTS}/walkers/{r}/report.json" for r in ROBOTS],
        records=cell_files("records.csv"),
        traces=cell_files("traces.npz"),
        mcap=cell_files("mcap"),
    output:
        f"{RESULTS}/archive/quadpush-artifacts.tar.gz",
    log:
        f"{LOGS}/archive.log",
    benchmark:
        f"{BENCH}/archive.tsv"
    params:
        code=rule_params.source_hash("archive"),
        config=config,
        cells=[list(cell) for cell in evaluation_cells()],
        logs=[f"{RESULTS}/walkers", f"{RESULTS}/pushing", LOGS],
    script:
        "../scripts/archive.py"
