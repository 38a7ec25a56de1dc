# Local CPU runs (MuJoCo C backend): snakemake --workflow-profile workflow/profiles/default table3
cores: 2
printshellcmds: true
rerun-triggers: [mtime, params, input, code, software-env]
