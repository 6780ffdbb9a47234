"""Rank-aware logging: rank 0 at INFO, the others at WARNING (set by the CLI)."""
import logging
import sys


def configure(rank, verbose=False):
    level = logging.DEBUG if verbose else logging.INFO
    root = logging.getLogger("parsph")
    root.handlers.clear()
    handler = logging.StreamHandler(sys.stderr)
    prefix = "" if rank == 0 else f"[rank {rank}] "
    handler.setFormatter(logging.Formatter(f"%(asctime)s {prefix}%(levelname).1s %(message)s",
                                           datefmt="%H:%M:%S"))
    root.addHandler(handler)
    root.setLevel(level if rank == 0 else logging.WARNING)
    root.propagate = False
