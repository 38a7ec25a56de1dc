"""Job logging: the log file keeps a failed job's traceback; the terminal sees it once."""

from __future__ import annotations

import logging

import pytest

from quadpush.logs import job_logging


def test_a_failed_job_leaves_its_traceback_in_the_log_and_not_twice_on_the_terminal(tmp_path, capsys):
    log = tmp_path / "logs" / "job.log"
    with pytest.raises(ValueError, match="bad row 3"):
        with job_logging(log):
            logging.getLogger("quadpush.test").info("started")
            raise ValueError("bad row 3")
    text = log.read_text()
    assert "started" in text and "job failed:" in text and "ValueError: bad row 3" in text
    err = capsys.readouterr().err
    assert "started" in err and "job failed" not in err  # Python prints the propagating traceback itself
    assert not logging.getLogger("quadpush").handlers  # nothing left attached after the job
