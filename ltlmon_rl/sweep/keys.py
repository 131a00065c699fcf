"""What identifies a run: its key, and the code version that is part of it.

:func:`run_key` is the run cache's key (:mod:`ltlmon_rl.sweep.cache`);
:func:`code_version` (:mod:`ltlmon_rl.runs.provenance`) names the sources and libraries that trained a run.  The
driver computes both; a worker whose code version differs (sources edited during
the sweep, another install on a cluster node) says so in the run's log and
records the run under its own key.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict

from ..runs.config import RunConfig, identity_values
from ..runs.provenance import code_version  # noqa: F401  (the sweep's name for it)

def run_key(config: RunConfig, episodes: int, code: str, continued_from: str = "") -> str:
    """The cache key of a run (see the module docstring): 24 hex digits.  ``continued_from``
    names the run it continues (that run's key, or its path and steps when it has none)."""
    identity = identity_values(config)      # paths by contents, unset and the method's choice: one run
    identity |= {"settings": asdict(config.settings()), "episodes": episodes, "code": code,
                 "continued_from": continued_from}
    text = json.dumps(identity, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:24]
