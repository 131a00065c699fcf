import faulthandler
import os
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

sys.path.insert(0, str(Path(__file__).parent))
# MuJoCo picks its GL backend when first imported, whichever test imports it first
os.environ.setdefault("MUJOCO_GL", "egl")

# Deadlines are off: timing belongs in benchmarks/, not in tests on shared machines.
settings.register_profile("default", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("thorough", deadline=None, max_examples=2000,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))

DATA = Path(__file__).resolve().parent / "data"  # the literature set, shared with benchmarks/
#: the 164 literature formulas (also the benchmarks' set), one per line
LITERATURE = [line.strip() for line in (DATA / "literature.ltl").read_text().splitlines() if line.strip()]


# The crash handlers that pytest's faulthandler installs must survive every test: a
# library that replaces them and later restores the default (Ray's core worker does,
# on ray.shutdown()) turns a native crash anywhere later in the suite into a bare
# "Aborted" with no stack.  Tests that need such a library run it in a subprocess.
_CRASH_SIGNALS = {6: "SIGABRT", 11: "SIGSEGV"}


def _caught_signals() -> set[int] | None:
    """The signals this process has a handler for (Linux's /proc), or None elsewhere."""
    try:
        with open("/proc/self/status") as status:
            mask = next(int(line.split()[1], 16) for line in status if line.startswith("SigCgt:"))
    except (OSError, StopIteration):
        return None
    return {number for number in _CRASH_SIGNALS if mask >> (number - 1) & 1}


@pytest.fixture(scope="session")
def _crash_handlers_at_start() -> set[int] | None:
    return _caught_signals()       # after pytest_configure, where faulthandler is enabled


@pytest.fixture(autouse=True)
def _crash_handlers_survive(_crash_handlers_at_start):
    yield
    now = _caught_signals()
    if _crash_handlers_at_start is not None and now is not None and _crash_handlers_at_start - now:
        lost = ", ".join(_CRASH_SIGNALS[n] for n in sorted(_crash_handlers_at_start - now))
        faulthandler.disable()             # it still counts itself enabled: off, then on again,
        faulthandler.enable(file=sys.__stderr__)     # for the tests that follow (this one is named)
        pytest.fail(f"this test left the process without its {lost} handler (faulthandler's): a native "
                    "crash later in the suite would print no stack; run what it starts in a subprocess",
                    pytrace=False)
