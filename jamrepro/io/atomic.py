"""Atomic file writes: a temporary file beside the target, renamed into place.

An interrupted run leaves either the old file or none, never a truncated one, so Snakemake
resumes cleanly.  Every writer of the suite goes through :func:`atomic_path`.
"""
from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; on success rename it onto ``path``, else remove it.

    Args:
        path: the target file (its folder is created).
    Yields: the temporary :class:`~pathlib.Path` to write to.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_text(text: str, path: str | os.PathLike) -> Path:
    """Write ``text`` to ``path`` atomically.

    Args:
        text: the content.
        path: the target file.
    Returns: ``Path(path)``.
    """
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json(doc, path: str | os.PathLike) -> Path:
    """Write ``doc`` as indented JSON to ``path`` atomically (numpy scalars as floats).

    Args:
        doc: a JSON-able object (values JSON does not know are written through ``float``).
        path: the target file.
    Returns: ``Path(path)``.
    """
    return write_text(json.dumps(doc, indent=2, default=float), path)


def write_checks(checks: list[dict], path, figure: str, cost: dict | None = None) -> Path:
    """Write a figure's check summary JSON atomically.

    Args:
        checks: records of ``analysis.checks.make_check``.
        path: the target file (``results/<figure>.check.json``).
        figure: the figure name.
        cost: cost record (analysis CPU s, ensemble minimization wall s, scale); default {}.
    Returns: ``Path(path)``; the file holds {"figure", "checks", "all_passed", "cost"}.
    """
    doc = {"figure": figure, "checks": checks, "all_passed": all(c["passed"] for c in checks),
           "cost": cost or {}}
    return write_json(doc, path)
