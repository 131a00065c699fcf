"""The Ray backend on a real local Ray started in this process (``ray.init(num_cpus=2)``).

Not collected by the suite (the name does not match ``test_*.py``): pytest runs this
file in a process of its own, from ``test_sweep.py`` (the test named
``test_the_in_process_ray_cases_pass_in_a_process_of_their_own``).
Ray's core worker, once started in a process, installs its own handler for SIGABRT and
SIGSEGV over Python's faulthandler (a native crash later in that process then prints
no stack at all, as one CI run that aborted in tests/test_ldba.py did) and leaves
threads behind after ``ray.shutdown()``.  The rest of the suite must not share that.

Run alone: ``python -m pytest tests/rl/ray_backend_cases.py``.
"""

import json

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("matplotlib")

from ltlmon_rl.cli import main  # noqa: E402
from ltlmon_rl.experiments import RunFailed, aggregate, run_dir, run_experiment, untimed  # noqa: E402
from ltlmon_rl.sweep.backends import RayBackend  # noqa: E402

from test_sweep import FAILING, _assert_cancelled, _cancel_a_sweep_while_it_trains, _experiment  # noqa: E402


@pytest.fixture(scope="module")
def ray():
    ray = pytest.importorskip("ray")
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, logging_level="WARNING")
    yield ray
    ray.shutdown()


def test_the_ray_backend_gives_the_local_backends_table(tmp_path, ray, capsys):
    exp = _experiment(tmp_path)
    run_experiment(exp, tmp_path / "local", jobs=2, cache=False)
    assert main(["experiment", str(tmp_path / "tiny.toml"), "--out", str(tmp_path / "ray"), "--backend", "ray",
                 "--no-cache"]) == 0
    out = capsys.readouterr().out
    assert out.count("trained and evaluated") == 4 and "ray (in-process, 2 CPUs): 2 runs in" in out
    aggregate(exp, tmp_path / "local")
    local, on_ray = ((tmp_path / d / "table.md").read_text() for d in ("local", "ray"))
    assert untimed(local) == untimed(on_ray) and "| PPO-LTL-strict | PPO |" in local
    for entry in exp.methods:          # the same run directories, whichever backend made them
        first, second = run_dir(tmp_path / "local", entry, 0), run_dir(tmp_path / "ray", entry, 0)
        assert {p.name for p in first.iterdir()} == {p.name for p in second.iterdir()}
        a, b = (json.loads((d / "eval.json").read_text()) for d in (first, second))
        assert a["run_key"] == b["run_key"] and a["per_episode"] == b["per_episode"]
        assert f"training {entry.method} on gridworld" in (second / "train.log").read_text()


def test_a_cached_run_is_reused_not_retrained_and_force_retrains(tmp_path, ray, capsys):
    exp = _experiment(tmp_path)
    run_experiment(exp, tmp_path / "first", backend=RayBackend())
    capsys.readouterr()
    run_experiment(exp, tmp_path / "second", backend=RayBackend())
    out = capsys.readouterr().out
    assert out.count("reused ") == 2 and "trained and evaluated" not in out and "runs in" not in out  # Ray unused
    directory = run_dir(tmp_path / "second", exp.methods[0], 0)
    result = json.loads((directory / "eval.json").read_text())
    source = run_dir(tmp_path / "first", exp.methods[0], 0).resolve()
    assert result["cached_from"] == {"run": str(source), "run_key": result["run_key"]}
    assert result["run"] == str(directory.resolve()) and (directory / "model.zip").exists()
    aggregate(exp, tmp_path / "first")
    aggregate(exp, tmp_path / "second")
    first, second = ((tmp_path / d / "table.md").read_text() for d in ("first", "second"))
    assert first == second       # the copies' training times too: their train.log and progress.csv came along
    run_experiment(exp, tmp_path / "second", backend=RayBackend(), force=True, labels=["PPO"])
    assert "PPO-s0: trained and evaluated" in capsys.readouterr().out
    assert "cached_from" not in json.loads((directory / "eval.json").read_text())


def test_a_failing_run_does_not_stop_a_ray_sweep(tmp_path, ray, capsys):
    exp = _experiment(tmp_path, FAILING)
    with pytest.raises(RunFailed, match="1 of 2 runs failed"):
        run_experiment(exp, tmp_path / "out", backend=RayBackend())
    out = capsys.readouterr().out
    log = run_dir(tmp_path / "out", exp.methods[0], 0).resolve() / "train.log"
    assert f"PPO-s0: FAILED (train), see {log}" in out and "PPO-LTL-strict-s0: trained and evaluated" in out
    assert "Traceback" in log.read_text()


def test_cancelling_a_ray_sweep_lets_the_running_run_save_a_checkpoint(tmp_path, ray):
    # 2 CPUs per run on the fixture's 2-CPU Ray: one run at a time, the other queued
    _assert_cancelled(_cancel_a_sweep_while_it_trains(tmp_path, RayBackend(cpus_per_run=2)))
