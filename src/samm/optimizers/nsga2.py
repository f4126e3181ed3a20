"""NSGA-II over a mechanism's continuous design variables, evaluated by the sweep's kernels.

Each generation of pymoo's NSGA-II (Deb et al. 2002; pymoo: Blank & Deb 2020) is one chunk of
the run directory (:mod:`samm.io.store`): its ``population`` designs are mapped and
characterized as a batch by :func:`samm.sweep.sweep_designs` (the grid sweep's compiled kernels;
threads in this process, or Dask tasks with a client), and their rows are written as that
chunk's part. Design ``g * population + k`` is the ``k``-th design of generation ``g``; every
evaluated design is a row (one per workspace) of ``candidates.parquet``, so the selection, the
report and the explorer read a search's run as they read a sweep's.

Constraints (pymoo's G <= 0): the search space's shape (the 3-RPR's disc for R), the designer's
``[design.constraints]`` (:mod:`.constraints`) and the thresholds of ``[selection]`` (a design's
representative candidate must pass them). A design that violates the first two is not mapped
(it could not be kept; it has no rows); one whose geometry is invalid neither.

Resume: the run store is the search's only state. A resumed run replays the search from the
seed, reading each finished generation's rows from its part instead of mapping it again (the
stored design variables are checked against the replay's), so a run killed at any moment ends
with exactly the table of an uninterrupted run. pymoo is imported only here, in functions
(``pip install 'samm[search]'``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ..designs import DesignSpace
from ..errors import SammError
from ..io.store import RunDirectoryError, RunStore
from ..sweep.engine import sweep_designs
from ..sweep.local import SweepResult
from ..sweep.progress import Progress
from ..workspaces.characteristics import Units
from .constraints import (
    RECT_SCALE,
    base_violations,
    design_objectives,
    pivot_constrained,
    pivot_violations,
    rectangle_scales,
)
from .settings import SearchSettings

__all__ = ["Goals", "SearchRun", "import_pymoo", "search_into"]


def import_pymoo(strategy: str = "nsga2"):
    """Import the parts of pymoo the search uses, or say how to install it."""
    try:
        from pymoo.algorithms.moo.nsga2 import NSGA2
        from pymoo.core.evaluator import Evaluator
        from pymoo.core.population import Population
        from pymoo.core.problem import Problem
        from pymoo.problems.static import StaticProblem
    except ImportError:
        raise SammError(f'design.strategy = "{strategy}" needs pymoo: pip install'
                        " 'samm[search]'") from None
    return NSGA2, Evaluator, Population, Problem, StaticProblem


@dataclass(frozen=True)
class Goals:
    """What the search optimizes, from ``[selection]`` (the pipeline builds it).

    Attributes
    ----------
    objectives : tuple of (name, "max" | "min")
    thresholds : dict of str to (lo, hi)
    best_per_design : bool
        ``candidates = "best_per_design"``.
    """

    objectives: tuple[tuple[str, str], ...]
    thresholds: Mapping[str, tuple[float | None, float | None]] = field(default_factory=dict)
    best_per_design: bool = False


@dataclass
class SearchRun:
    """What a search produced.

    Attributes
    ----------
    space : DesignSpace
        Every evaluated design, by design id (row ``g * population + k``).
    sweep : SweepResult
        The run's candidate table and counts, as a sweep's.
    feasible : list of int
        Feasible designs evaluated in each generation.
    """

    space: DesignSpace
    sweep: SweepResult
    feasible: list = field(default_factory=list)


def _violations(study, search: SearchSettings, values: np.ndarray) -> tuple[np.ndarray, ...]:
    """(G of the space's shape and the designer's constraints, shape (n, k); invalid mask)."""
    cls = type(study.mechanism)
    params = cls.pack(study.mechanism, search.variables, values)
    cols = []
    if search.space_constraint:
        cols.append(study.mechanism.search_space().constraint(values))
    cols.extend(base_violations(cls, params, search.constraints).values())
    if pivot_constrained(study):  # issue 28: [build] joint_diameter, before the thresholds
        cols.append(pivot_violations(study, search.variables, values))
    G = np.column_stack(cols) if cols else np.empty((len(values), 0))
    return G, cls.invalid(params)


def _slice_task(space: DesignSpace, settings) -> dict[str, np.ndarray]:
    """Rows of every design of ``space``: a Dask task."""
    return sweep_designs(space, 0, len(space), settings)


def _evaluate(study, names: tuple[str, ...], values: np.ndarray, start: int, mapped: np.ndarray,
              client=None) -> dict[str, np.ndarray]:
    """The candidate rows of designs ``start + k`` for the ``k`` in ``mapped``."""
    idx = np.flatnonzero(mapped)
    sub = DesignSpace(names, np.ascontiguousarray(values[idx]), study.mechanism)
    if client is None or len(idx) < 2:
        rows = sweep_designs(sub, 0, len(sub), study.workspace)
    else:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        cuts = np.array_split(np.arange(len(idx)), min(len(idx), 2 * n_workers))
        futures = [client.submit(_slice_task, DesignSpace(names, sub.values[c], sub.base),
                                 study.workspace, pure=False, retries=3) for c in cuts if len(c)]
        parts = [f.result() for f in futures]
        offset = np.cumsum([0, *(len(c) for c in cuts if len(c))])
        rows = {k: np.concatenate([p[k] + (offset[i] if k == "design_id" else 0)
                                   for i, p in enumerate(parts)]) for k in parts[0]}
    rows["design_id"] = start + idx[rows["design_id"]]
    return rows


def search_into(store: RunStore, study, search: SearchSettings, goals: Goals, *,
                client=None, progress=None,
                on_generation: Callable[[int], None] | None = None) -> SearchRun:
    """Run (or resume) the NSGA-II search of ``study`` into ``store`` (whose lock the caller
    holds), generation by generation, and finalize the store's candidate table.

    Parameters
    ----------
    store : RunStore
        Created with ``n_designs = search.evaluations`` and ``chunk_size = search.population``.
    study : Study
    search : SearchSettings
    goals : Goals
    client : distributed.Client, optional
        Evaluate each generation as Dask tasks on its cluster.
    progress : bool or callable, optional
        Force the progress line on or off; or a callable ``progress(stage, done, total)``
        called instead after each generation (stage ``"search"``, ``done`` evaluations of
        ``total``, strictly increasing, ending at ``total``).
    on_generation : callable, optional
        Called with each generation's index after its part is written (tests, tools).

    Returns
    -------
    SearchRun
    """
    NSGA2, Evaluator, Population, Problem, StaticProblem = import_pymoo(search.strategy)
    pop_size, n_gen = search.population, search.generations
    if store.n_designs != search.evaluations or store.chunk_size != pop_size:
        raise RunDirectoryError(store.path, f"holds {store.n_designs} designs in chunks of"
                                f" {store.chunk_size}, not a search of {search.evaluations}"
                                f" evaluations in generations of {pop_size}")
    names = search.variables
    lo = np.array([b[0] for b in search.bounds.values()])
    hi = np.array([b[1] for b in search.bounds.values()])
    n_constr = len(search.constraint_names()) + pivot_constrained(study)
    problem = Problem(n_var=len(names), n_obj=len(goals.objectives), n_ieq_constr=n_constr,
                      xl=lo, xu=hi)
    if search.strategy == "nsga3":
        from .nsga3 import make_nsga3

        algorithm = make_nsga3(len(goals.objectives), pop_size)
    else:
        algorithm = NSGA2(pop_size=pop_size)
    algorithm.setup(problem, termination=("n_gen", n_gen), seed=search.seed, verbose=False)
    values = np.empty((search.evaluations, len(names)))
    resumed = len(store.finished)
    rect = search.constraints.get("workspace_rect")
    feasible = []
    t0 = time.perf_counter()
    warm = DesignSpace(names, ((lo + hi) / 2)[None, :], study.mechanism)
    sweep_designs(warm, 0, 1, study.workspace)  # compile (or load the cache) first
    compile_s = time.perf_counter() - t0
    bar = Progress(search.evaluations, progress, stage="search")
    bar.start(0)
    t0 = time.perf_counter()
    # Generation g's part is written (Parquet, fsync) by one background thread while pymoo
    # makes generation g + 1, which needs g's objectives, not its file; a kill before the write
    # ends leaves g unfinished, and the resumed run replays it.
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="samm-writer") as writer:
        pending = None
        for g in range(n_gen):
            pop = algorithm.ask()
            if pop is None:  # pymoo made no new offspring at all
                pop = Population.new(X=np.empty((0, len(names))))
            X = np.asarray(pop.get("X"), dtype=np.float64).reshape(-1, len(names))
            if len(X) < pop_size:  # pymoo could not make enough distinct offspring: top up
                extra = lo + algorithm.random_state.random((pop_size - len(X), len(names))) \
                    * (hi - lo)
                pop = Population.merge(pop, Population.new(X=extra))
                X = np.asarray(pop.get("X"), dtype=np.float64)
            X = X[:pop_size]
            pop = pop[:pop_size]
            start = g * pop_size
            values[start:start + pop_size] = X
            G_design, invalid = _violations(study, search, X)
            mapped = ~invalid & np.all(G_design <= 0, axis=1)
            if g in store.finished:
                rows = store.read_chunk(g)
                _check_replay(store, g, rows, names, X, start, mapped)
            else:
                rows = _evaluate(study, names, X, start, mapped, client)
                if pending is not None:
                    _finish_write(*pending, on_generation)
                pending = (writer.submit(store.write_chunk, g, rows), g)
            if rect is not None and RECT_SCALE not in rows:  # a run made before the column
                space_g = DesignSpace(names, values[:start + pop_size], study.mechanism)
                rows = {**rows, RECT_SCALE: rectangle_scales(space_g, study.workspace, rows,
                                                             rect)}
            F, G_goal = design_objectives(rows, start, pop_size, goals.objectives,
                                          goals.thresholds, goals.best_per_design)
            G = np.column_stack([G_design, G_goal])
            feasible.append(int(np.count_nonzero(np.all(G <= 0, axis=1))))
            Evaluator().eval(StaticProblem(problem, F=F, G=G), pop)
            algorithm.tell(infills=pop)
            bar.update(start + pop_size)
        if pending is not None:
            _finish_write(*pending, on_generation)
    candidates = store.finalize(Units.of_study(study).table_metadata(store.columns))
    sweep_s = time.perf_counter() - t0
    bar.update(search.evaluations, force=True)
    bar.close()
    import pyarrow.parquet as pq

    n_ws = pq.ParquetFile(candidates).metadata.num_rows
    space = DesignSpace(names, values, study.mechanism)
    result = SweepResult(store.path, candidates, search.evaluations, n_ws,
                         {"compile_s": compile_s, "sweep_s": sweep_s}, resumed,
                         tuple(store.redone))
    return SearchRun(space, result, feasible)


def _finish_write(future, g: int, on_generation) -> None:
    future.result()  # re-raises a failed write here
    if on_generation is not None:
        on_generation(g)


def _check_replay(store, g: int, rows: Mapping[str, np.ndarray], names: Sequence[str],
                  X: np.ndarray, start: int, mapped: np.ndarray) -> None:
    """A finished generation's stored rows must be those of the replayed designs."""
    local = np.asarray(rows["design_id"], dtype=np.int64) - start
    ok = bool(np.all(mapped[local])) if len(local) else True
    for j, name in enumerate(names):
        ok = ok and np.array_equal(np.asarray(rows[name], dtype=np.float64), X[local, j])
    if not ok:
        raise RunDirectoryError(store.path, f"generation {g}'s stored designs are not those the"
                                " search replays from its seed (another pymoo version?);"
                                " start a new run")
