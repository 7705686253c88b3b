#!/usr/bin/env python
"""Rewrite the generated tables of BENCHMARKS.md and README.md from benchmarks/results/.

    python benchmarks/update_docs.py

Each table sits between `<!-- BEGIN name -->` and `<!-- END name -->` markers and is printed
by `benchmarks/summarize.py` from the stored per-run JSON, so the documents never hold a
figure that no stored run produced.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TABLES = {
    "learning_final": ["1M"],
    "learning_last3": ["1M", "--last", "3"],
    "learning_fps": ["1M", "--fps"],
    "learning_compact": ["1M", "--compact"],
}


def table(args: list[str]) -> str:
    out = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "summarize.py"), *args],
                         capture_output=True, text=True, check=True)
    return out.stdout.strip()


def main() -> None:
    for doc in ("BENCHMARKS.md", "README.md"):
        path = ROOT / doc
        text = path.read_text()
        for name, args in TABLES.items():
            pattern = re.compile(rf"(<!-- BEGIN {name} -->).*?(<!-- END {name} -->)", re.S)
            text = pattern.sub(lambda m: m.group(1) + "\n" + table(args) + "\n" + m.group(2), text)
        path.write_text(text)
        print(f"updated {doc}")


if __name__ == "__main__":
    main()
