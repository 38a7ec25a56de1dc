# Stage 5, paper: Table III (Markdown, LaTeX, CSV) from the evaluation records. The
# success criteria enter here, so editing a tolerance reruns only this stage.


rule table3:
    """Success rates of every robot, policy, suite and family beside the paper's."""
    input:
        records=cell_files("records.csv"),
        traces=cell_files("traces.npz"),
    output:
        md="paper/table3.md",
        tex="paper/table3.tex",
        csv=report(
            "paper/table3.csv", caption="../report/table3.rst", category="Table III"
        ),
    log:
        f"{LOGS}/paper/table3.log",
    benchmark:
        f"{BENCH}/paper/table3.tsv"
    params:
        code=rule_params.source_hash("table3"),
        cells=[list(cell) for cell in evaluation_cells()],
        evaluation={k: config["evaluation"][k] for k in ("criteria",)},
        objects={k: config["objects"][k] for k in ("families", "robot_scale")},
    script:
        "../scripts/table3.py"
