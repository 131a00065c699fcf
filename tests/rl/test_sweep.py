"""Sweeps (ltlmon_rl.sweep): backends, the run cache, the progress line, on the tiny grid-world experiment.

The tests that need a real Ray in the test process live in ``ray_backend_cases.py``, which
one test here runs in a process of its own (that module's docstring says why); they skip
when Ray is not installed.
"""

import importlib.util
import io
import shutil
import signal
import subprocess
import sys
import threading
import time
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("matplotlib")

from ltlmon_rl.cli import main  # noqa: E402
from ltlmon_rl.experiments import (  # noqa: E402
    Experiment, RunFailed, jobs_of, run_experiment)
from ltlmon_rl.sweep import progress as progress_module  # noqa: E402
from ltlmon_rl.sweep.backends import (  # noqa: E402
    CANCEL, CANCELLED, INSTALL_HINT, LocalBackend, clear_cancel, request_cancel, run_in_process)
from ltlmon_rl.sweep.keys import run_key  # noqa: E402
from ltlmon_rl.sweep.job import RunJob, read_status, write_status  # noqa: E402
from ltlmon_rl.sweep.progress import SweepProgress  # noqa: E402
from ltlmon_rl.sweep.runner import run_sweep  # noqa: E402
from ltlmon_rl.runs.config import RunConfig  # noqa: E402

from test_experiments import CONFIG  # noqa: E402  (tests/rl is on the path: pytest prepends it)

ROOT = Path(__file__).resolve().parents[2]

#: n_steps=0 makes SB3 fail at construction: the first method's run fails, the second still trains
FAILING = CONFIG.replace("algo = { n_steps = 64, batch_size = 64, n_epochs = 1 }",
                         "algo = { n_steps = 0, batch_size = 64, n_epochs = 1 }", 1)


def _experiment(tmp_path: Path, text: str = CONFIG) -> Experiment:
    path = tmp_path / "tiny.toml"
    path.write_text(text)
    return Experiment.load(path)


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="Ray not installed")
def test_the_in_process_ray_cases_pass_in_a_process_of_their_own():
    cases = Path(__file__).with_name("ray_backend_cases.py")
    command = [sys.executable, "-X", "faulthandler", "-m", "pytest", "-q", "-p", "no:cacheprovider", str(cases)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stdout[-6000:] + done.stderr[-3000:]
    assert "4 passed" in done.stdout, done.stdout[-2000:]    # none skipped: Ray is installed


def test_backend_ray_without_ray_says_how_to_install_it(tmp_path, monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "ray", None)       # import ray raises ImportError
    (tmp_path / "tiny.toml").write_text(CONFIG)
    assert main(["experiment", str(tmp_path / "tiny.toml"), "--out", str(tmp_path / "out"), "--backend", "ray"]) == 2
    err = capsys.readouterr().err
    assert err == f"ltlmon-rl: error: {INSTALL_HINT}\n" and "pip install 'ltlmon[cluster]'" in err
    assert not (tmp_path / "out").exists()


def test_address_is_for_the_ray_backend(tmp_path, capsys):
    (tmp_path / "tiny.toml").write_text(CONFIG)
    assert main(["experiment", str(tmp_path / "tiny.toml"), "--address", "auto"]) == 2
    assert capsys.readouterr().err == "ltlmon-rl: error: --address is for --backend ray\n"


def test_the_run_key_follows_the_configuration_spec_contents_and_code(tmp_path):
    spec = Path("specs/gridworld.toml")
    config = RunConfig("gridworld", "ppo", str(spec), 512, seed=0, algo={"n_steps": 64})
    key = run_key(config, 2, "0.1.0+a")
    copy = tmp_path / "renamed.toml"
    shutil.copy(spec, copy)
    assert run_key(replace(config, spec=str(copy)), 2, "0.1.0+a") == key       # the contents, not the path
    copy.write_text(copy.read_text().replace("weight = 1.0", "weight = 2.0") + "\n# edited\n")
    others = [run_key(replace(config, spec=str(copy)), 2, "0.1.0+a"), run_key(config, 3, "0.1.0+a"),
              run_key(config, 2, "0.1.0+b"), run_key(config, 2, "0.1.0+a", continued_from="abc")]
    others += [run_key(replace(config, **change), 2, "0.1.0+a") for change in (
        {"seed": 1}, {"steps": 1024}, {"algo": {"n_steps": 32}}, {"limits": {"blue-until-green": 0.5}},
        {"drop_rules": ["blue-until-green"]}, {"n_envs": 2}, {"method": "ppo-ltl"}, {"preset": "zones"},
        {"observe_automaton": True})]
    assert len(set(others)) == len(others) and key not in others
    # the method's choice named or left unset is one run
    assert run_key(replace(config, observe_automaton=False), 2, "0.1.0+a") == key


def test_a_worker_that_cannot_see_the_run_directory_says_so(tmp_path):
    job = RunJob("PPO-s0", "tiny's 'PPO'", RunConfig("gridworld", "ppo"), str(tmp_path / "elsewhere"), 2)
    status = run_in_process(job)
    assert status["state"] == "failed" and status["stage"] == "setup"
    assert "filesystem every node mounts at the same path" in status["error"]


def test_a_crashed_local_worker_is_reported_and_the_sweep_goes_on(tmp_path, monkeypatch, capsys):
    exp = _experiment(tmp_path)
    jobs = jobs_of(exp, tmp_path / "out")
    monkeypatch.setattr(sys, "executable", shutil.which("false"))    # every worker process exits 1 at once
    with pytest.raises(RunFailed, match="2 of 2 runs failed"):
        run_sweep(jobs, LocalBackend(2))
    out = capsys.readouterr().out
    assert "PPO-s0: FAILED (setup): the worker process exited with code 1" in out
    assert "PPO-LTL-strict-s0: FAILED (setup)" in out


def test_the_progress_line_counts_runs_and_estimates_the_time_left(tmp_path, monkeypatch):
    clock = [100.0]
    monkeypatch.setattr(progress_module.time, "monotonic", lambda: clock[0])
    jobs = [RunJob(f"r{i}", "x", RunConfig("gridworld", "ppo", steps=1000), str(tmp_path / f"r{i}"), 2)
            for i in range(4)]
    stream = io.StringIO()
    progress = SweepProgress("local (2 jobs)", stream=stream, every=10)
    for job in jobs:
        Path(job.directory).mkdir()
        write_status(job.directory, state="queued")
        progress.submitted(job)
    progress.done(jobs[0], "done")
    write_status(jobs[1].directory, state="training", steps=200, start_steps=0, total=1000)
    assert progress.line() == "local (2 jobs): 1 done, 1 running, 2 queued | 0s so far"
    clock[0] += 2
    write_status(jobs[1].directory, state="training", steps=600, start_steps=0, total=1000)
    # 400 steps in 2 s; left: 400 of the running run and 2 x 1000 queued, at 200 steps/s
    assert progress.line() == "local (2 jobs): 1 done, 1 running, 2 queued | 200 steps/s | 12s left | 2s so far"
    progress.done(jobs[2], "failed")
    progress.update()                  # not due yet: every 10 s
    assert progress.steps[jobs[1].directory] == 600
    progress.done(jobs[1], "done")     # its last rollouts count, seen or not
    assert progress.steps[jobs[1].directory] == 1000
    assert stream.getvalue() == ""
    clock[0] += 10
    progress.update()
    assert stream.getvalue().startswith("local (2 jobs): 2 done, 0 running, 1 queued, 1 failed or skipped |")


def _cancel_a_sweep_while_it_trains(tmp_path: Path, backend) -> dict[str, tuple[RunJob, dict]]:
    """Submit two long runs to ``backend`` (which runs one at a time), cancel once the
    first has trained a rollout, and return each run's job and final status by name."""
    exp = _experiment(tmp_path, CONFIG.replace("steps = 512", "steps = 10000000"))
    jobs = jobs_of(exp, tmp_path / "out")
    for job in jobs:
        Path(job.directory).mkdir(parents=True)
        write_status(job.directory, state="queued")
    backend.start()
    finished = []
    try:
        for job in jobs:
            backend.submit(job)
        deadline = time.monotonic() + 180
        while not any(read_status(job.directory).get("steps", 0) for job in jobs):   # no rollout trained yet
            assert time.monotonic() < deadline, "no run started training"
            time.sleep(0.2)
        backend.cancel()
        # A lost cancel trains on for 10M steps: the bound only has to tell that apart
        # from a checkpoint saved on a loaded machine.
        deadline = time.monotonic() + 300
        while backend.pending():
            assert time.monotonic() < deadline, "a run went on after the cancel"
            finished += backend.wait(1.0)
    finally:
        backend.close()
    return {job.name: (job, status) for job, status in finished}


def _assert_cancelled(runs: dict[str, tuple[RunJob, dict]]) -> None:
    """One run was stopped in training with a checkpoint, the other never started."""
    (trained, stopped), (queued, dropped) = sorted(runs.values(), key=lambda run: run[1]["stage"] != "train")
    assert stopped["state"] == "interrupted" and stopped["stage"] == "train"
    assert list((Path(trained.directory) / "checkpoints").glob("model_*_steps.zip"))
    assert "continue with --resume" in trained.log.read_text()
    assert dropped == CANCELLED
    assert not (Path(queued.directory) / "checkpoints").exists()


def test_cancelling_a_local_sweep_lets_the_running_run_save_a_checkpoint(tmp_path):
    _assert_cancelled(_cancel_a_sweep_while_it_trains(tmp_path, LocalBackend(1)))


def test_a_run_cancelled_before_it_starts_returns_without_starting_a_worker(tmp_path, monkeypatch):
    job = RunJob("PPO-s0", "tiny's 'PPO'", RunConfig("gridworld", "ppo"), str(tmp_path), 2)
    request_cancel(job)
    monkeypatch.setattr(sys, "executable", "/nonexistent/python")    # starting a worker would fail
    assert run_in_process(job) == CANCELLED
    clear_cancel(job)                                 # a later sweep submits it again
    assert not (tmp_path / CANCEL).exists()
    assert run_in_process(job)["error"].startswith("cannot start a worker process")



def test_a_worker_that_loses_the_race_for_a_run_leaves_the_holder_alone_and_says_skipped(tmp_path):
    # another sweep took the run between this driver's look and its worker's start: the
    # worker must not overwrite the holder's status or write into its log (it reported
    # "FAILED (train)" from the holder's status before)
    job = _one_long_job(tmp_path, steps=512)
    directory = Path(job.directory)
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (directory / ".lock").write_text(f"{holder.pid}\n")
        write_status(directory, state="training", steps=64, total=512, pid=holder.pid)
        job.log.write_text("the holder's log\n")
        status = run_in_process(job)
        assert status == {"state": "skipped", "error": f"being trained by process {holder.pid}"}
        assert read_status(directory)["state"] == "training" and read_status(directory)["pid"] == holder.pid
        assert job.log.read_text() == "the holder's log\n"
        assert not (directory / "config.json").exists()
    finally:
        holder.kill()
        holder.wait()


def _one_long_job(tmp_path: Path, steps: int = 60000) -> RunJob:
    """The tiny experiment's first run with ``steps`` (tens of seconds: a lost cancel ends
    "done", and the test fails instead of hanging), its directory made."""
    exp = _experiment(tmp_path, CONFIG.replace("steps = 512", f"steps = {steps}"))
    job = jobs_of(exp, tmp_path / "out")[0]
    Path(job.directory).mkdir(parents=True)
    write_status(job.directory, state="queued")
    return job


def test_a_cancel_while_the_worker_still_imports_stops_it_even_where_sigint_is_ignored(tmp_path, monkeypatch):
    """A sweep under nohup ignores SIGINT, and so does its worker until main() installs the
    handler: the one SIGINT sent while the worker imports is lost.  The worker's own look at
    the marker must stop it before it trains (before the fix it trained on)."""
    job = _one_long_job(tmp_path)
    spawn = subprocess.Popen

    def spawn_then_cancel(*args, **kwargs):      # the marker appears while the worker imports torch & co.
        process = spawn(*args, **kwargs)
        request_cancel(job)
        return process

    monkeypatch.setattr("ltlmon_rl.sweep.backends.subprocess.Popen", spawn_then_cancel)
    before = signal.signal(signal.SIGINT, signal.SIG_IGN)    # inherited by the worker, as under nohup
    try:
        status = run_in_process(job)
    finally:
        signal.signal(signal.SIGINT, before)
    assert status["state"] == "interrupted" and status["stage"] == "setup", status
    assert "cancel requested" in status["error"]
    assert not (Path(job.directory) / "checkpoints").exists() and not (Path(job.directory) / CANCEL).exists()


def test_a_worker_that_gets_no_sigint_still_stops_at_its_marker_with_a_checkpoint(tmp_path, monkeypatch):
    """The worker looks for its marker after every rollout, so a lost SIGINT at any later
    moment cannot keep it training either."""
    job = _one_long_job(tmp_path)

    class Deaf(subprocess.Popen):                # the supervisor's SIGINT never arrives
        def send_signal(self, sig):
            pass

    monkeypatch.setattr("ltlmon_rl.sweep.backends.subprocess.Popen", Deaf)

    def cancel_once_it_trains():
        deadline = time.monotonic() + 180
        while not read_status(job.directory).get("steps") and time.monotonic() < deadline:
            time.sleep(0.1)
        request_cancel(job)

    canceller = threading.Thread(target=cancel_once_it_trains)
    canceller.start()
    status = run_in_process(job)
    canceller.join()
    assert status["state"] == "interrupted" and status["stage"] == "train", status
    assert list((Path(job.directory) / "checkpoints").glob("model_*_steps.zip"))
    assert "continue with --resume" in job.log.read_text()


def test_a_sweep_cancelled_by_its_markers_reports_interrupted_runs_not_failures(tmp_path, capsys,
                                                                              monkeypatch):
    """The markers are how a sweep running in the background (which ignores SIGINT) is
    stopped: its runs end interrupted, and the sweep says they resume, not that they failed."""
    exp = _experiment(tmp_path)
    for job in jobs_of(exp, tmp_path / "out"):
        Path(job.directory).mkdir(parents=True)
        request_cancel(job)                         # cancelled before the sweep starts them
    monkeypatch.setattr("ltlmon_rl.sweep.backends.clear_cancel", lambda job: None)   # submit would clear them
    with pytest.raises(RunFailed, match=r"^2 of 2 runs interrupted \(run the same command again"):
        run_experiment(exp, tmp_path / "out", backend=LocalBackend(1), cache=False)
    out = capsys.readouterr().out
    assert "PPO-s0: INTERRUPTED (setup): cancelled before it started" in out and "FAILED" not in out
