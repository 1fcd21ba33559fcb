"""Logging, threads and cost bookkeeping shared by the Snakemake scripts."""
from __future__ import annotations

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


def progress(log, label: str):
    """A progress callback that logs packings done, elapsed and estimated remaining time.

    Args:
        log: the logger.
        label: prefix of every line (e.g. the output file).
    Returns: callable(done, total), done >= 1.
    """
    t0 = time.perf_counter()

    def report(done, total):
        el = time.perf_counter() - t0
        log.info("%s: %d/%d packings (%.0f%%), %.1f s elapsed, ~%.1f s left", label, done, total,
                 100 * done / total, el, el / done * (total - done))
    return report
