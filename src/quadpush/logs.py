"""Logging for workflow scripts: one log file per job, mirrored on the terminal."""

from __future__ import annotations

import contextlib
import logging
import sys
import traceback
from collections.abc import Iterator
from pathlib import Path

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


@contextlib.contextmanager
def job_logging(log_path: str | Path, level: int = logging.INFO, append: bool = False) -> Iterator[logging.Logger]:
    """Send the `quadpush` loggers to `log_path` and stderr for the duration of a job.

    `append` keeps what earlier runs wrote: the CLI resumes training by rerunning the
    same command, and each run's log is part of the record. Snakemake jobs start afresh.

    An exception is written to the log file with its traceback before it propagates, so
    the log Snakemake points at says what failed and where; the terminal gets it once,
    from Python, as it propagates.
    """
    log_path = Path(log_path)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    root = logging.getLogger("quadpush")
    terminal = logging.StreamHandler(sys.stderr)
    handlers = [logging.FileHandler(log_path, mode="a" if append else "w"), terminal]
    for handler in handlers:
        handler.setFormatter(logging.Formatter(FORMAT))
        root.addHandler(handler)
    root.setLevel(level)
    try:
        yield root
    except BaseException:
        root.removeHandler(terminal)
        root.error("job failed:\n%s", traceback.format_exc())
        raise
    finally:
        for handler in handlers:
            root.removeHandler(handler)
            handler.close()
