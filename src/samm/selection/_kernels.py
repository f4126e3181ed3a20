"""The selection's Numba kernels: the Pareto front's prefilter and divide and conquer, and the
smart filter's walk. They validate nothing; :mod:`.pareto` and :mod:`.reduce` call them, and
:mod:`._reference` holds plain NumPy versions of what they compute."""

from __future__ import annotations

import numpy as np

from .._jit import jit


@jit
def _pivot_scores(F):
    """Sum over objectives of the value normalized to [0, 1] by the finite values' range; rows
    with a non-finite score get +inf (the score only guides the choice of pivots)."""
    n, m = F.shape
    lo = np.full(m, np.inf)
    hi = np.full(m, -np.inf)
    for t in range(n):
        for j in range(m):
            v = F[t, j]
            if np.isfinite(v):
                lo[j] = min(lo[j], v)
                hi[j] = max(hi[j], v)
    scale = np.ones(m)
    for j in range(m):
        if hi[j] > lo[j]:
            scale[j] = 1.0 / (hi[j] - lo[j])
        elif not np.isfinite(lo[j]):
            lo[j] = 0.0
    out = np.empty(n)
    for t in range(n):
        s = 0.0
        for j in range(m):
            s += (F[t, j] - lo[j]) * scale[j]
        out[t] = s if np.isfinite(s) else np.inf
    return out


@jit
def _cull_by_pivots(F, P, keep):
    """Clear ``keep[t]`` for every row of ``F`` that some row of ``P`` dominates."""
    n, m = F.shape
    k = P.shape[0]
    last = 0  # the last pivot that dominated is tried first
    for t in range(n):
        for s0 in range(k):
            if s0 == 0:
                s = last
            elif s0 == last:
                s = 0
            else:
                s = s0
            weak = True
            strict = False
            for j in range(m):
                a = P[s, j]
                b = F[t, j]
                if a > b:
                    weak = False
                    break
                if a < b:
                    strict = True
            if weak and strict:
                keep[t] = False
                last = s
                break


@jit
def _front_kernel(seq, role, k, R, dominated, fenwick, leaf):
    """Mark the rows dominated in objectives ``k..m-1`` by an earlier row of ``seq``.

    ``seq`` lists row numbers of the rank matrix ``R`` (distinct rows); ``role[t]`` says whether
    ``seq[t]`` may dominate (bit 0, an "inserter") and may be dominated (bit 1, a "query"). The
    order of ``seq`` stands for objectives ``0..k-1``: an inserter before a query is <= it there.
    Sets ``dominated[q] = 1`` for each query ``q`` with an inserter ``p`` before it and
    ``R[p, j] <= R[q, j]`` for every ``j >= k``. Rows already marked are skipped both ways (their
    dominator does their work). ``fenwick`` (size >= max rank + 2, 1-based) holds a value above
    every rank everywhere on entry and on return; ``fenwick[0]`` is that sentinel.
    """
    n = seq.size
    m = R.shape[1]
    big = fenwick[0]
    if m - k == 1:  # one objective left: a running minimum
        best = big
        for t in range(n):
            p = seq[t]
            if dominated[p]:
                continue
            if role[t] & 2 and best <= R[p, k]:
                dominated[p] = 1
                continue
            if role[t] & 1 and R[p, k] < best:
                best = R[p, k]
        return
    if m - k == 2:  # two left: Fenwick tree over the ranks of objective k, min rank of k + 1
        size = fenwick.size - 1
        for t in range(n):
            p = seq[t]
            if dominated[p]:
                continue
            a = R[p, k]
            b = R[p, k + 1]
            if role[t] & 2:
                i = a + 1
                best = big
                while i > 0:
                    if fenwick[i] < best:
                        best = fenwick[i]
                    i -= i & -i
                if best <= b:
                    dominated[p] = 1
                    continue
            if role[t] & 1:
                i = a + 1
                while i <= size:
                    if b < fenwick[i]:
                        fenwick[i] = b
                    i += i & -i
        for t in range(n):  # undo the insertions (paths merge: stop at a cleared entry)
            p = seq[t]
            if role[t] & 1 and not dominated[p]:
                i = R[p, k] + 1
                while i <= size and fenwick[i] != big:
                    fenwick[i] = big
                    i += i & -i
        return

    # Three or more left: bottom-up divide and conquer over the order of seq. Blocks of `leaf`
    # are compared pairwise; then each pair of neighbouring blocks (A before B) is merged by the
    # ranks of objective k, and A's inserters against B's queries is the same problem with
    # objective k settled by the merged order.
    order = seq.copy()
    orole = role.copy()
    for lo in range(0, n, leaf):
        hi = min(lo + leaf, n)
        for t in range(lo + 1, hi):
            q = seq[t]
            if not role[t] & 2 or dominated[q]:
                continue
            for s in range(lo, t):
                p = seq[s]
                if not role[s] & 1 or dominated[p]:
                    continue
                j = k
                while j < m and R[p, j] <= R[q, j]:
                    j += 1
                if j == m:
                    dominated[q] = 1
                    break
        for t in range(lo + 1, hi):  # stable insertion sort of the block by objective k
            x = order[t]
            xr = orole[t]
            key = R[x, k]
            s = t - 1
            while s >= lo and R[order[s], k] > key:
                order[s + 1] = order[s]
                orole[s + 1] = orole[s]
                s -= 1
            order[s + 1] = x
            orole[s + 1] = xr
    buf = np.empty_like(order)
    brole = np.empty_like(orole)
    cross = np.empty(n, dtype=np.int64)
    crole = np.empty(n, dtype=np.int8)
    width = leaf
    while width < n:
        for lo in range(0, n, 2 * width):
            mid = min(lo + width, n)
            hi = min(lo + 2 * width, n)
            i = lo
            j = mid
            o = lo
            c = 0
            n_ins = 0
            n_query = 0
            while i < mid or j < hi:
                # ties: A first, so that an inserter precedes the query it may dominate
                if j >= hi or (i < mid and R[order[i], k] <= R[order[j], k]):
                    x = order[i]
                    xr = orole[i]
                    i += 1
                    if xr & 1 and not dominated[x]:
                        cross[c] = x
                        crole[c] = 1
                        c += 1
                        n_ins += 1
                else:
                    x = order[j]
                    xr = orole[j]
                    j += 1
                    if xr & 2 and not dominated[x]:
                        cross[c] = x
                        crole[c] = 2
                        c += 1
                        n_query += 1
                buf[o] = x
                brole[o] = xr
                o += 1
            if n_ins > 0 and n_query > 0:
                _front_kernel(cross[:c].copy(), crole[:c].copy(), k + 1, R, dominated, fenwick,
                              leaf)
        order, buf = buf, order
        orole, brole = brole, orole
        width *= 2


@jit
def _smart_kernel(X, dt, dr):
    """Positions (rows of X, already in walk order) kept by the smart filter."""
    n, m = X.shape
    removed = np.zeros(n, dtype=np.bool_)
    kept = np.empty(n, dtype=np.int64)
    nk = 0
    for a in range(n):
        if removed[a]:
            continue
        kept[nk] = a
        nk += 1
        for b in range(a + 1, n):
            if removed[b]:
                continue
            n_r = 0  # objectives within delta_r
            for j in range(m):
                if abs(X[b, j] - X[a, j]) <= dr[j]:
                    n_r += 1
            for i in range(m):
                d = abs(X[b, i] - X[a, i])
                in_r = 1 if d <= dr[i] else 0
                if d <= dt[i] and n_r - in_r == m - 1:
                    removed[b] = True
                    break
    return kept[:nk].copy()
