"""CSV tables of the sweeps (benchmark, stress, validation, gallery)."""

from __future__ import annotations

import csv
from pathlib import Path


def write_rows(rows, out_csv, first=None):
    """Write dict rows as a CSV (union of keys; ``first`` leads, the rest sorted)."""
    keys = sorted({k for r in rows for k in r}, key=lambda k: (k != first, k))
    Path(out_csv).parent.mkdir(parents=True, exist_ok=True)
    with open(out_csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
