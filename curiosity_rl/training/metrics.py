"""metrics.csv: one row per iteration, safe to resume."""
from __future__ import annotations

import csv
import math
import os
from pathlib import Path

__all__ = ["MetricsWriter"]


class MetricsWriter:
    """Append rows with a fixed header to ``path``.

    On resume, ``keep_rows`` is the number of rows the checkpoint accounts for: rows
    written after that checkpoint (by a run that was then killed) are dropped, so the
    resumed run rewrites them once and the file stays contiguous.
    """

    def __init__(self, path: str | os.PathLike, columns: list[str], keep_rows: int | None = None):
        self.path = Path(path)
        self.columns = list(columns)
        if keep_rows is None or not self.path.exists():
            with open(self.path, "w", newline="") as f:
                csv.writer(f).writerow(self.columns)
        else:
            with open(self.path, newline="") as f:
                rows = list(csv.reader(f))
            header, body = rows[0], rows[1:]
            if header != self.columns:
                raise ValueError(f"{self.path} has columns {header}, expected {self.columns}")
            tmp = self.path.with_name(self.path.name + ".tmp")
            with open(tmp, "w", newline="") as f:
                writer = csv.writer(f)
                writer.writerow(header)
                writer.writerows(body[:keep_rows])
            os.replace(tmp, self.path)

    def write(self, row: dict) -> None:
        unknown = set(row) - set(self.columns)
        if unknown:
            raise KeyError(f"metrics row has unknown columns {sorted(unknown)}")
        values = []
        for c in self.columns:
            v = row.get(c, "")
            if isinstance(v, float) and not math.isfinite(v):
                v = ""
            values.append(v)
        with open(self.path, "a", newline="") as f:
            csv.writer(f).writerow(values)
            f.flush()
            os.fsync(f.fileno())
