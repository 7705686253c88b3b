"""Optional dependencies: a one-line message naming the extra to install when one is missing.

Examples:
    >>> missing("scripts/sweep.py", "json") is None
    True
    >>> missing("scripts/sweep.py", "no_such_module_xyz")
    "scripts/sweep.py needs 'no_such_module_xyz', which is not installed: pip install -e '.[experiments]'"
"""
from __future__ import annotations

import importlib

__all__ = ["missing"]


def missing(what: str, *modules: str, extra: str = "experiments") -> str | None:
    """``None`` if every module imports, else one line saying which package ``what`` needs and
    which extra of ``pyproject.toml`` installs it."""
    for module in modules:
        try:
            importlib.import_module(module)
        except ImportError:
            return f"{what} needs '{module}', which is not installed: pip install -e '.[{extra}]'"
    return None
