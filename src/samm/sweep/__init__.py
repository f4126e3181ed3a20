"""Evaluating many designs: the engine (:mod:`.engine`), runs in this process (:mod:`.local`),
on a Dask cluster (:mod:`.dask`), and the progress line (:mod:`.progress`)."""

from .engine import CHARACTERISTICS, DEFAULT_CHUNK_SIZE, candidate_columns, sweep_designs
from .local import SWEEP_INDEPENDENT, SweepResult, open_run, run_sweep, sweep_into

__all__ = ["CHARACTERISTICS", "DEFAULT_CHUNK_SIZE", "SWEEP_INDEPENDENT", "SweepResult",
           "candidate_columns", "open_run", "run_sweep", "sweep_designs", "sweep_into"]
