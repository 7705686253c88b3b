#!/usr/bin/env python
"""Tables (mean, std, IQM with 95% bootstrap CIs, % improvement of Dual over TRPO) and PNG
learning curves from every run directory under a root, e.g. a sweep's --out.

    python scripts/report.py runs/sweep1          # -> runs/sweep1/report.md, report.csv, curves_*.png
    python scripts/report.py runs/sweep1 --out docs/results --reps 50000

See curiosity_rl/experiments/report.py for the statistics.
"""
from __future__ import annotations

import sys

if __name__ == "__main__":
    from curiosity_rl.experiments.report import main

    sys.exit(main())
