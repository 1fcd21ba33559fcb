"""Atomic file writes: a temporary file beside the target, renamed into place.

An interrupted run leaves either the old file or none, never a truncated one, so Snakemake
resumes cleanly.  Every writer of the suite goes through :func:`atomic_path`.
"""
from __future__ import annotations

import glob
import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


def process_umask() -> int:
    """The process umask: read from /proc where it is shown (Linux), else by setting and
    restoring it (not thread-safe, but nothing here writes from threads)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except OSError:
        pass
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _temp_prefix(path: Path) -> str:
    return f".{path.name}."


#: what mkstemp adds between prefix and suffix: 8 characters of [a-z0-9_]
_RANDOM = "[a-z0-9_]" * 8


@contextmanager
def atomic_path(path: str | os.PathLike):
    """Yield a temporary path beside ``path``; on success rename it onto ``path``, else remove it.

    The written file gets the mode an ordinary ``open`` would give (0666 less the process umask,
    0644 under umask 0022), not mkstemp's private 0600, so results are readable by
    collaborators.  Temporary files of the same target left by a killed write are removed first
    (Snakemake never runs two jobs with the same output, so none of them is still being written).

    Args:
        path: the target file (its folder is created).
    Yields: the temporary :class:`~pathlib.Path` to write to.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for stale in path.parent.glob(glob.escape(_temp_prefix(path)) + _RANDOM + ".tmp"):
        stale.unlink(missing_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(path), suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o666 & ~process_umask())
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
