import os
import sys
from pathlib import Path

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
