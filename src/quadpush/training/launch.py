"""Run one training job (a walker, a teacher or a student) in this process, or in several
processes of one host under torchrun: what Snakemake's training rules call.

With `processes` above 1, `run_job` writes the job's arguments to `<out_dir>/job.json`
and launches

    python -m torch.distributed.run --standalone --nproc_per_node N -m quadpush.training.launch <out_dir>/job.json

whose ranks each call the same training function with the same arguments;
`quadpush.training.distributed` then gives each rank its share of the worlds, its own seed
and device (cuda:LOCAL_RANK), and leaves logging and checkpoints to rank 0. The job's
cores are split between the ranks.
"""

from __future__ import annotations

import json
import logging
import subprocess
import sys
from pathlib import Path

from quadpush.logs import job_logging
from quadpush.training.distributed import current_rank, torchrun_command


def _trainer(stage: str):
    if stage == "walker":
        from quadpush.training.walker import train_walker

        return train_walker
    if stage == "pushing":
        from quadpush.training.pushing import train_policy

        return train_policy
    raise ValueError(f"no training stage {stage!r} (walker, pushing)")


def run_job(stage: str, kwargs: dict, processes: int, log_path: str | Path) -> None:
    """Train `stage` with `kwargs` (JSON values; `out_dir` and `threads` among them) here,
    or across `processes` torchrun ranks; a failed launch raises, naming the job log."""
    if processes == 1:
        _trainer(stage)(**kwargs)
        return
    _trainer(stage)  # an unknown stage stops here, before anything is launched
    job_file = Path(kwargs["out_dir"]) / "job.json"
    job_file.parent.mkdir(parents=True, exist_ok=True)
    ranks_kwargs = {**kwargs, "threads": max(1, kwargs.get("threads", 1) // processes)}
    job_file.write_text(json.dumps({"stage": stage, "kwargs": ranks_kwargs, "log": str(log_path)}, indent=1))
    command = [*torchrun_command(processes), "-m", "quadpush.training.launch", str(job_file)]
    status = subprocess.run(command).returncode
    if status:
        raise RuntimeError(f"{stage} training in {processes} processes exited with status {status}; "
                           f"the job's log is {log_path}")


def main(job_file: str) -> None:
    """One rank of a job `run_job` launched. Rank 0 logs to the job's log; the others only
    their failure: the first rank to fail ends the job (torchrun stops the others), so
    rank 0 may never reach the error itself."""
    job = json.loads(Path(job_file).read_text())
    train = _trainer(job["stage"])
    level = logging.INFO if current_rank().is_main else logging.ERROR
    with job_logging(job["log"], level=level, append=True):
        train(**job["kwargs"])


if __name__ == "__main__":
    main(sys.argv[1])
