"""One trainer per run directory (ltlmon_rl/run_lock.py)."""

import os
import socket
import subprocess
import sys

import pytest

from ltlmon_rl.runs.run_lock import LOCK_NAME, RunLocked, holder, run_lock


def _sleeper():
    return subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])


def test_a_live_holder_refuses_a_second_trainer_and_the_lock_goes_with_the_block(tmp_path):
    other = _sleeper()
    try:
        (tmp_path / LOCK_NAME).write_text(f"{other.pid}\n")
        assert holder(tmp_path) == other.pid
        with pytest.raises(RunLocked, match=f"being trained by process {other.pid}"):
            with run_lock(tmp_path):
                pass
    finally:
        other.kill()
        other.wait()
    # the holder is gone: its lock is stale and taken over, then released
    assert holder(tmp_path) is None
    with run_lock(tmp_path):
        assert (tmp_path / LOCK_NAME).exists()
    assert not (tmp_path / LOCK_NAME).exists()


def test_the_lock_is_released_when_training_fails(tmp_path):
    with pytest.raises(ZeroDivisionError):
        with run_lock(tmp_path):
            1 / 0
    assert not (tmp_path / LOCK_NAME).exists()


def test_cli_train_refuses_a_locked_directory(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    from ltlmon_rl.cli import main as rl_main

    other = _sleeper()
    try:
        (tmp_path / LOCK_NAME).write_text(f"{other.pid}\n")
        code = rl_main(["train", "--env", "gridworld", "--steps", "64", "--out", str(tmp_path)])
    finally:
        other.kill()
        other.wait()
    assert code == 2
    assert f"being trained by process {other.pid}" in capsys.readouterr().err
    assert not (tmp_path / "config.json").exists()     # nothing of the other trainer's was overwritten


def test_cli_train_refuses_an_out_that_is_a_file(tmp_path, capsys):
    pytest.importorskip("stable_baselines3")
    from ltlmon_rl.cli import main as rl_main

    target = tmp_path / "model"
    target.write_text("")
    assert rl_main(["train", "--env", "gridworld", "--steps", "64", "--out", str(target)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_a_lock_taken_on_another_host_counts_as_held(tmp_path):
    (tmp_path / LOCK_NAME).write_text("4242 some-other-node\n")     # a cluster worker, not checkable here
    assert holder(tmp_path) == 4242
    with pytest.raises(RunLocked, match="being trained by process 4242 on some-other-node"):
        with run_lock(tmp_path):
            pass
    (tmp_path / LOCK_NAME).write_text(f"{2 ** 22 + 7} {socket.gethostname()}\n")   # this host, no such process
    assert holder(tmp_path) is None
    with run_lock(tmp_path):
        assert (tmp_path / LOCK_NAME).read_text() == f"{os.getpid()} {socket.gethostname()}\n"


def test_the_lock_is_reentrant_within_one_process(tmp_path):
    # a sweep worker locks the run, then train() locks it again: the inner block must
    # neither refuse nor release it
    with run_lock(tmp_path):
        with run_lock(tmp_path):
            pass
        assert (tmp_path / LOCK_NAME).read_text() == f"{os.getpid()} {socket.gethostname()}\n"
    assert not (tmp_path / LOCK_NAME).exists()
