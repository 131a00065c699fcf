"""The background Ray session (ltlmon_rl.sweep.ray_session); the private Ray that ``--backend ray`` starts."""

import importlib.util
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from ltlmon_rl.sweep import ray_session
from ltlmon_rl.sweep.ray_session import RaySession

ROOT = Path(__file__).resolve().parents[2]


class FakeRay:
    """Records which thread called init and shutdown; init may fail or take a while."""

    def __init__(self, fail: Exception | None = None, init_seconds: float = 0.0):
        self.fail, self.init_seconds = fail, init_seconds
        self.calls: list[tuple[str, str]] = []

    def init(self, **options):
        time.sleep(self.init_seconds)
        self.calls.append(("init", threading.current_thread().name))
        if self.fail is not None:
            raise self.fail
        self.options = options

    def shutdown(self):
        time.sleep(0.05)
        self.calls.append(("shutdown", threading.current_thread().name))


def test_init_and_shutdown_run_in_one_background_thread_that_lives_in_between():
    ray = FakeRay(init_seconds=0.2)
    started = time.perf_counter()
    session = RaySession(ray, {"num_cpus": 2})
    assert time.perf_counter() - started < 0.1          # the caller does not wait for init
    session.wait_ready()
    assert ray.calls == [("init", "ray-session")] and ray.options == {"num_cpus": 2}
    assert session._thread.is_alive()                    # Ray's daemons die with the thread that forked them
    session.stop()
    session.join()
    assert ray.calls == [("init", "ray-session"), ("shutdown", "ray-session")]
    assert threading.current_thread().name != "ray-session"


def test_a_failed_init_is_raised_in_the_waiting_thread():
    session = RaySession(FakeRay(fail=ConnectionError("no Ray at 10.0.0.1:6379")), {})
    with pytest.raises(ConnectionError, match="no Ray at 10.0.0.1:6379"):
        session.wait_ready()
    session.join()


def test_a_new_session_waits_for_the_last_ones_shutdown():
    first_ray, second_ray = FakeRay(), FakeRay()
    first = RaySession(first_ray, {})
    first.wait_ready()
    first.stop()
    RaySession(second_ray, {}).join()
    assert first_ray.calls[-1][0] == "shutdown"          # finished before the second init began
    assert ray_session._previous is not first


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="Ray not installed")
def test_backend_ray_starts_and_stops_its_own_ray_from_the_command_line(tmp_path):
    """The real thing, in a process with no Ray yet: the command starts a private Ray in the
    background, trains both runs on it, writes the table while Ray stops, and exits."""
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("matplotlib")
    from test_experiments import CONFIG

    (tmp_path / "tiny.toml").write_text(CONFIG)
    done = subprocess.run([sys.executable, "-m", "ltlmon_rl", "experiment", str(tmp_path / "tiny.toml"),
                           "--backend", "ray", "--no-cache", "--out", str(tmp_path / "out")],
                          capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert "ray (in-process, 2 CPUs): 2 runs in" in done.stdout
    assert done.stdout.count("trained and evaluated") == 2
    assert "| PPO-LTL-strict | PPO |" in (tmp_path / "out" / "table.md").read_text()
    assert "Traceback" not in done.stderr
