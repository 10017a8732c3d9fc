"""The command line's edges: which errors are one line, and its logging."""

import logging
import sys

import pytest

from replication import cli, executor


def test_only_validation_errors_are_one_line_bad_input(monkeypatch, capsys):
    from replication.tables import TablesError

    def bad_tables(_):
        raise TablesError("experiments.A.L: must be > 0 cm, got -1")

    monkeypatch.setattr(cli, "_cmd_check_tables", bad_tables)
    assert cli.main(["check-tables"]) == cli.EXIT_BAD_INPUT
    assert capsys.readouterr().err == "error: experiments.A.L: must be > 0 cm, got -1\n"

    def bug(_):
        raise ValueError("a bug, not a bad input")

    monkeypatch.setattr(cli, "_cmd_check_tables", bug)
    with pytest.raises(ValueError, match="a bug"):  # a traceback, not "bad input"
        cli.main(["check-tables"])


def test_a_failed_scene_is_one_error_and_exit_4(monkeypatch, capsys):
    from replication.dem.runner import SceneFailed

    def failed(_):
        raise SceneFailed("walking small: yade exited with 1 in /x; last output:\nboom")

    monkeypatch.setattr(cli, "_cmd_check_tables", failed)
    assert cli.main(["check-tables"]) == cli.EXIT_FAILED
    assert capsys.readouterr().err.startswith("error: walking small: yade exited with 1")


def test_scheduler_without_dask_names_the_cluster_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    with pytest.raises(executor.ExecutorError, match=r"granular-scaling-replication\[cluster\]"):
        executor.make_executor(scheduler="tcp://127.0.0.1:8786")


def test_log_lines_have_timestamps_and_quiet_hides_info(capsys):
    cli.logs.configure(0)
    logging.getLogger("replication.test").info("reused something")
    err = capsys.readouterr().err
    assert err.endswith("INFO    reused something\n") and err[:4].isdigit()
    cli.logs.configure(-1)
    logging.getLogger("replication.test").info("reused something")
    assert capsys.readouterr().err == ""
    cli.logs.configure(0)
