"""``python -m ltlmon_rl.sweep``: run one sweep job read as JSON from stdin (the local backend's worker)."""

import sys

from .job import main

sys.exit(main())
