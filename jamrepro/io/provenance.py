"""Provenance attributes for every dataset: version, git hash, time, parameters."""
from __future__ import annotations

import datetime as _dt
import json
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path


def package_version() -> str:
    """jamrepro's version from the installed package metadata ("unknown" if not installed)."""
    try:
        return version("jamrepro")
    except PackageNotFoundError:
        return "unknown"


def git_hash() -> str:
    """Commit of the source tree jamrepro runs from ("unknown" outside a git checkout)."""
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True,
                             timeout=10)
        h = out.stdout.strip()
        if out.returncode != 0 or not h:
            return "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return h + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance(parameters: dict) -> dict:
    """Global attributes: CF convention, jamrepro version, git hash, creation time, parameters (JSON).

    Args:
        parameters: what made the dataset (JSON-able; stored with sorted keys, other numbers as
            floats).
    Returns: {"Conventions", "jamrepro_version", "git_hash", "creation_time" (UTC, ISO 8601),
        "parameters"}.
    """
    return {
        "Conventions": "CF-1.10",
        "jamrepro_version": package_version(),
        "git_hash": git_hash(),
        "creation_time": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "parameters": json.dumps(parameters, sort_keys=True, default=float),
    }
