# One GPU machine (MuJoCo Warp backend): training rules hold the single `gpu` resource,
# so they run one at a time while CPU rules (objects, evaluation) run beside them.
#   snakemake --workflow-profile workflow/profiles/gpu all
cores: 16
resources: [gpu=1]
configfiles: [config.yaml, workflow/profiles/gpu/simulation.yaml]
printshellcmds: true
rerun-triggers: [mtime, params, input, code, software-env]
