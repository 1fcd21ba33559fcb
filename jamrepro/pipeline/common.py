"""Logging, threads and cost bookkeeping shared by the Snakemake scripts."""
from __future__ import annotations

import json
import logging
import sys
import time


def setup_logging(snakemake) -> logging.Logger:
    """Log to the rule's log file, tracebacks of uncaught exceptions included.

    Args:
        snakemake: the ``snakemake`` object of a rule's script (its ``log``).
    Returns: the "jamrepro.pipeline" logger.
    """
    log_file = snakemake.log[0] if len(snakemake.log) else None
    logging.basicConfig(filename=log_file, level=logging.INFO, force=True,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")
    log = logging.getLogger("jamrepro.pipeline")
    previous = sys.excepthook

    def log_uncaught(kind, value, tb):
        log.error("rule %s failed", snakemake.rule, exc_info=(kind, value, tb))
        previous(kind, value, tb)

    sys.excepthook = log_uncaught
    return log


def setup(snakemake) -> logging.Logger:
    """:func:`setup_logging`, and numba's threads from the rule's ``threads``.

    Args:
        snakemake: the ``snakemake`` object of a rule's script (log, threads, rule, params).
    Returns: the "jamrepro.pipeline" logger.
    """
    import numba
    log = setup_logging(snakemake)
    numba.set_num_threads(max(1, min(int(snakemake.threads), numba.config.NUMBA_NUM_THREADS)))
    log.info("rule %s, threads %s, params %s", snakemake.rule, snakemake.threads, dict(snakemake.params))
    return log


class Progress:
    """The progress callback of a chunk: logs packings done, elapsed and estimated remaining time,
    and keeps the process CPU seconds of every seed for the cost model (``benchmarks/cost_table.py``).

    Snakemake's own ``cpu_time`` is sampled and its wall time ``s`` counts waiting on a busy
    machine; the process's own CPU clock (``time.process_time``) counts neither.  ``setup`` is the
    CPU the process spent before this callback was made (imports, numba's cache), ``seeds`` each
    seed's share after it (reading the input falls in the first; a seed that is skipped is counted
    in the next one's; the dataset's assembly and write after the last seed are not counted).
    The first seed of a fresh clone also carries numba's compilation.

    Args:
        log: the logger.
        label: prefix of every line (e.g. the output file).
    """

    def __init__(self, log, label: str):
        self.log, self.label = log, label
        self.t0 = time.perf_counter()
        self.setup = time.process_time()
        self.seeds: list[float] = []
        self._last = self.setup

    def __call__(self, done: int, total: int):
        now = time.process_time()
        self.seeds.append(now - self._last)
        self._last = now
        el = time.perf_counter() - self.t0
        self.log.info("%s: %d/%d packings (%.0f%%), %.1f s elapsed, ~%.1f s left, %.1f CPU s", self.label, done,
                      total, 100 * done / total, el, el / done * (total - done), now - self.setup)

    def stamp(self, ds):
        """``ds`` with its chunk's CPU record as the attribute ``cpu_seconds`` (JSON: setup, seeds; s)."""
        ds.attrs["cpu_seconds"] = json.dumps({"setup": self.setup, "seeds": self.seeds})
        return ds


def progress(log, label: str) -> Progress:
    """The :class:`Progress` callback of a chunk, callable(done, total) with done >= 1."""
    return Progress(log, label)
