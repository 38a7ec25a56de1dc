# Whole-body quadrupedal pushing, reproduced: the workflow's root.
# Stages live in workflow/rules/, one file each; the code they run is the quadpush
# package (src/quadpush), imported by the thin scripts in workflow/scripts/.
from pathlib import Path

from quadpush.config import validate_config


configfile: "config.yaml"


report: "workflow/report/workflow.rst"


validate_config(
    config, Path(workflow.basedir) / "workflow" / "schemas" / "config.schema.yaml"
)


include: "workflow/rules/common.smk"
include: "workflow/rules/objects.smk"
include: "workflow/rules/walkers.smk"
include: "workflow/rules/pushing.smk"
include: "workflow/rules/evaluate.smk"
include: "workflow/rules/paper.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/archive.smk"


rule all:
    default_target: True
    input:
        rules.objects.input,
        rules.walkers.input,
        rules.table3.output,
        rules.figures.input,
