"""A run's ``progress.csv`` (SB3's CSV logger): reading it, and keeping its history when a run resumes."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from stable_baselines3.common.logger import CSVOutputFormat

def read_progress(path: Path) -> list[dict[str, float]]:
    """The rows of an SB3 ``progress.csv`` as floats, each row holding only the columns
    logged in it (SB3 leaves a cell empty when a key was not recorded that rollout);
    none when there is no log.  A cell that is no number (the last line of a log cut off by
    a kill) is left out."""
    def number(value: Any) -> float | None:
        try:
            return float(value)
        except (TypeError, ValueError):
            return None

    if not path.exists():
        return []
    with path.open(newline="") as fh:
        rows = [{k: number(v) for k, v in row.items() if isinstance(k, str) and v not in ("", None)}
                for row in csv.DictReader(fh)]
    return [{k: v for k, v in row.items() if v is not None} for row in rows]


def logged_rows(path: Path, up_to: int) -> list[dict[str, float]]:
    """The rows of an earlier ``progress.csv`` up to step ``up_to`` (SB3's logger truncates
    the file when a resumed run configures it)."""
    return [r for r in read_progress(path) if "time/total_timesteps" in r and r["time/total_timesteps"] <= up_to]


def replay(logger: Any, rows: list[dict[str, float]]) -> None:
    """Write ``rows`` into the logger's CSV file first, so that a resumed run's log keeps
    its history even if it is interrupted again."""
    for output in logger.output_formats:
        if isinstance(output, CSVOutputFormat):
            for row in rows:
                output.write(row, {})
            output.file.flush()

