"""Benchmark: the explorer's POST /api/select latency, against the 200 ms target.

Two runs are made in a temporary folder: the thesis's design space (harris2010 swept at 0.568,
~4,500 candidates, normalized objectives: the load this benchmark has always measured) and a
finer design space (design.q_step = 0.44, ~10^4 candidates). Each is served by a real uvicorn
server on a free loopback port; ~50 selections with varied thresholds (including none: every
candidate), objectives, methods and weights are posted over one keep-alive HTTP connection. The
round trip (request, recomputation with samm.selection, JSON answer, parsing) is what the app's
user waits for; the server's own compute time (``elapsed_ms``) is shown beside it. Also timed:
``/api/candidates`` (loaded once per page) and a design figure, first and cached.

Run: ``python benchmarks/bench_explorer.py`` (needs samm[explore] and httpx).
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import machine, verdict

TARGET_MS = 200.0
N_REQUESTS = 50
# Pinned, not the preset's: the sizes and settings this benchmark's history was measured with.
PINNED = ["workspace.h_step=0.5681818181818182", "selection.normalize=true",
          'selection.objectives=["area:max", "compactness:min", "mean:max", "std:min"]']
RUNS = {
    "thesis design space, sweep 0.568": PINNED,
    "finer design space (design.q_step=0.44)": [*PINNED, "design.q_step=0.44"],
}


def bodies(rng: np.random.Generator, n: int) -> list[dict]:
    """Varied selection requests: thresholds, objectives, methods, weights."""
    out = []
    objective_sets = [
        ["area:max", "compactness:min", "mean:max", "std:min"],
        ["area:max", "mean:max"],
        ["area:max", "compactness:min", "mean:max", "std:min", "median:max"],
        ["area:max", "std:min", "inscribed_radius:max"],
    ]
    methods = [{"method": "smart"}, {"method": "smart", "delta_t": 0.05},
               {"method": "epsilon_box", "eps": 0.05}, {"method": "farthest_point", "k": 8}]
    for i in range(n):
        thresholds = {}
        if i % 5:  # every fifth request has no threshold at all: every candidate goes on
            thresholds["area"] = {"min": float(rng.uniform(5, 35))}
            if rng.random() < 0.5:
                thresholds["mean"] = {"min": float(rng.uniform(0.1, 0.8))}
            if rng.random() < 0.3:
                thresholds["compactness"] = {"max": float(rng.uniform(12, 25))}
        body = {"thresholds": thresholds, "objectives": objective_sets[i % len(objective_sets)],
                **methods[(i // 2) % len(methods)]}
        if rng.random() < 0.4:
            body["weights"] = {"area": float(rng.uniform(0.5, 3))}
        if i % 7 == 3:
            body["candidates"] = "best_per_design"
        out.append(body)
    return out


def bench_run(name: str, run_dir: Path, rng: np.random.Generator) -> bool:
    import httpx

    from samm.explorer.server import serve_background

    t0 = time.perf_counter()
    with serve_background(run_dir) as server, httpx.Client(base_url=server.url,
                                                            timeout=30) as client:
        start_s = time.perf_counter() - t0
        info = client.get("/api/run").json()
        t = time.perf_counter()
        cand = client.get("/api/candidates")
        cand_ms = (time.perf_counter() - t) * 1e3
        client.post("/api/select", json={})  # warm
        round_trips, server_ms, sizes = [], [], []
        for body in bodies(rng, N_REQUESTS):
            t = time.perf_counter()
            r = client.post("/api/select", json=body)
            round_trips.append((time.perf_counter() - t) * 1e3)
            assert r.status_code == 200, r.text
            server_ms.append(r.json()["elapsed_ms"])
            sizes.append(len(r.content))
        design = info["run_result"][0]["design_id"] if info["run_result"] else 0
        t = time.perf_counter()
        client.get(f"/api/design/{design}/figure.png")
        fig_first = (time.perf_counter() - t) * 1e3
        t = time.perf_counter()
        client.get(f"/api/design/{design}/figure.png")
        fig_cached = (time.perf_counter() - t) * 1e3

    def p95(values):
        return float(np.percentile(values, 95))

    med, q95 = statistics.median(round_trips), p95(round_trips)
    print(f"\n{name}: {info['n_designs']:,} designs, {info['n_candidates']:,} candidates"
          f" (server start incl. reading the run and loading kernels {start_s:.2f} s)")
    print(f"  POST /api/select x {N_REQUESTS}: round trip median {med:.1f} ms, p95 {q95:.1f} ms,"
          f" max {max(round_trips):.1f} ms; server compute median"
          f" {statistics.median(server_ms):.1f} ms, p95 {p95(server_ms):.1f} ms;"
          f" answer {statistics.median(sizes) / 1e3:.0f} kB median")
    print(f"  GET /api/candidates: {cand_ms:.0f} ms, {len(cand.content) / 1e6:.2f} MB of JSON"
          f" ({cand.num_bytes_downloaded / 1e6:.2f} MB sent,"
          f" {cand.headers.get('content-encoding', 'identity')}), once per page load")
    print(f"  GET /api/design/{design}/figure.png: first {fig_first:.0f} ms (re-map at the final"
          f" step and draw), cached {fig_cached:.1f} ms")
    ok = q95 <= TARGET_MS
    print(f"  {verdict(q95, TARGET_MS)}: p95 round trip {q95:.1f} ms vs {TARGET_MS:.0f} ms")
    return ok


def main() -> int:
    from samm.runs import run_study
    from samm.study import load_study

    print(f"machine: {machine()}")
    rng = np.random.default_rng(20101213)
    with tempfile.TemporaryDirectory(prefix="bench-explorer-") as tmp:
        for name, overrides in RUNS.items():
            out = Path(tmp) / f"run{len(overrides)}"
            t = time.perf_counter()
            run_study(load_study(overrides=overrides), out, progress=False)
            print(f"\n[{name}: samm optimize took {time.perf_counter() - t:.1f} s]")
            bench_run(name, out, rng)
    return 0


if __name__ == "__main__":
    sys.exit(main())
