# A SLURM cluster through snakemake-executor-plugin-slurm: every job is a SLURM job;
# training jobs ask for one GPU (the plugin maps `gpu` to --gpus), CPU jobs for cores.
#   snakemake --workflow-profile workflow/profiles/slurm all
# Set slurm_partition / slurm_account for your site below or with --default-resources.
# Export WARP_CACHE_PATH=<shared folder> first so jobs share MuJoCo Warp's compiled kernels (README).
executor: slurm
jobs: 64
latency-wait: 60
configfiles: [config.yaml, workflow/profiles/gpu/simulation.yaml]
default-resources:
  slurm_partition: "cpu"
  runtime: 60
  mem_mb: 8000
  cpus_per_task: 4
set-threads:
  walker: 16
  pushing_policy: 16
  walker_report: 8
  evaluate: 8
set-resources:
  walker:  # gpu: the rule asks for training_processes GPUs (config.yaml)
    slurm_partition: "gpu"
    cpus_per_task: 16
    runtime: 120
    mem_mb: 64000
  pushing_policy:
    slurm_partition: "gpu"
    cpus_per_task: 16
    runtime: 240
    mem_mb: 64000
  walker_report:
    slurm_partition: "gpu"
    gpu: 1
    cpus_per_task: 8
    runtime: 30
  evaluate:
    cpus_per_task: 8
rerun-triggers: [mtime, params, input, code, software-env]
