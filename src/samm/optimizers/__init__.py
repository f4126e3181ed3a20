"""Continuous design search over the sweep's evaluator (reserved; the grid sweep is in
:mod:`samm.sweep`).

An optimizer proposes batches of designs, has them evaluated by the same compiled kernels as
the grid sweep (:func:`samm.sweep.sweep_designs`) and writes every evaluated design as rows of
the candidate table, so selection, the report and the explorer work unchanged.
"""
