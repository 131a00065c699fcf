"""The specs shipped with ltlmon_rl (package data, found with importlib.resources)."""
