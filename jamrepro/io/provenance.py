"""Provenance attributes for every dataset: version, git hash, time, parameters, history, source,
references and the unit convention."""
from __future__ import annotations

import datetime as _dt
import json
import subprocess
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from ..analysis.published import REVIEW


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


UNITS_CONVENTION = ("reduced units: lengths in d_small (the small particle diameter), energies in eps, unit masses; "
                    "'1' marks a dimensionless quantity and 'rad' an angle. These are not UDUNITS strings, so the "
                    "files do not claim the CF conventions.")


def provenance(parameters: dict, references: list[str] | None = None) -> dict:
    """Global attributes of every dataset: version, git hash, time, parameters, history, source,
    references and the unit convention.

    Args:
        parameters: what made the dataset (JSON-able; stored with sorted keys, other numbers as
            floats).
        references: citations of the published values the dataset is compared with (the review
            is always first).
    Returns: {"jamrepro_version", "git_hash", "creation_time" (UTC, ISO 8601), "parameters",
        "history", "source", "references", "units_convention"}.
    """
    version, commit = package_version(), git_hash()
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    refs = [REVIEW] + [r for r in dict.fromkeys(references or []) if r != REVIEW]
    return {
        "jamrepro_version": version,
        "git_hash": commit,
        "creation_time": now,
        "parameters": json.dumps(parameters, sort_keys=True, default=float),
        "history": f"{now}: written by jamrepro {version} (git {commit})",
        "source": f"jamrepro {version}: numerical simulation of soft particles, frictionless and frictional (git {commit})",
        "references": "; ".join(refs),
        "units_convention": UNITS_CONVENTION,
    }
