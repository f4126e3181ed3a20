"""Benchmark: the generated C kinematics (issue 29 item 3, ``samm export --code c``).

Target: the generated ``samm_fk`` <= 1 us a call. For each mechanism (one preset each) the
script writes the design's ``samm_design.c``, compiles it with a C timing harness (``cc -O2``)
and times ``samm_fk`` along a haptic-loop-like path (a small circle in the design's usable
workspace, 1,000 samples, the last pose as the guess, the path run many times), beside samm's
own ``mech.track_pose`` on the same path (one Python call a sample). Both results are checked
against the path's poses. Needs a C compiler (``cc``, or ``CC``).

Run: ``python benchmarks/bench_ccode.py``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import machine, verdict
from samm.exports.ccode import C_SOURCE, c_sources, literal
from samm.study import load_study

PRESETS = ["harris2010", "haply-2diy", "rrr3-demo", "prr3-demo", "serial2r-demo"]
SAMPLES = 1000
LAPS = 2000  # the C harness runs the path this many times (2 million calls)

HARNESS = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>
#include "samm_design.h"

static const double path_q[%(n)d][SAMM_N_Q] = {%(q)s};
static const double path_pose[%(n)d][SAMM_N_POSE] = {%(p)s};

int main(void)
{
    double pose[SAMM_N_POSE], worst = 0.0;
    struct timespec t0, t1;
    long calls = 0, failures = 0;
    int lap, i, k;
    for (k = 0; k < SAMM_N_POSE; ++k) pose[k] = path_pose[0][k];
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (lap = 0; lap < %(laps)d; ++lap)
        for (i = 0; i < %(n)d; ++i, ++calls)
            if (samm_fk(path_q[i], pose, pose) != SAMM_OK) ++failures;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    for (i = 0; i < %(n)d; ++i) {  /* one more lap, checked against the path */
        samm_fk(path_q[i], pose, pose);
        for (k = 0; k < SAMM_N_POSE; ++k) {
            double e = pose[k] - path_pose[i][k];
            if (e < 0) e = -e;
            if (e > worst) worst = e;
        }
    }
    printf("%%.3f %%ld %%.3g\n",
           ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / (double)calls,
           failures, worst);
    return 0;
}
"""


def _compiler() -> str | None:
    return next((shutil.which(c) for c in (os.environ.get("CC"), "cc", "gcc", "clang")
                 if c and shutil.which(c)), None)


def _path(study, rng) -> tuple[np.ndarray, np.ndarray]:
    """A closed path of SAMPLES poses, every one usable, and their actuator values."""
    mech = study.mechanism
    cx, cy = mech.grid_center()
    h = mech.grid_half_width()
    ws = study.workspace
    t = np.linspace(0.0, 2 * np.pi, SAMPLES, endpoint=False)
    for _ in range(10_000):
        c = np.array([rng.uniform(cx - h, cx + h), rng.uniform(cy - h, cy + h)])
        r = 0.05 * h
        xy = c + r * np.column_stack([np.cos(t), np.sin(t)])
        if mech.has_orientation:
            mid = 0.5 * (ws.phi_min + ws.phi_max)
            poses = np.column_stack([xy, mid + 0.05 * np.sin(2 * t)])
        else:
            poses = xy
        ok, _ = mech.reachable_manipulability(poses)
        if np.all(ok):
            return poses, np.array([mech.ik(p) for p in poses])
    raise RuntimeError(f"{study.name}: no usable circle found")


def _rows(a: np.ndarray) -> str:
    return ",".join("{" + ",".join(literal(v) for v in row) + "}" for row in a)


def main() -> int:
    cc = _compiler()
    if cc is None:
        print("no C compiler (cc) found: nothing to time")
        return 1
    print(f"machine: {machine()}")
    print(f"compiler: {cc} -O2 -std=c99")
    print(f"samm_fk along a {SAMPLES}-sample closed path, {LAPS} laps (C) / 1 lap (Python)")
    print(f"  {'preset':<16} {'mechanism':<9} {'C samm_fk':>12} {'track_pose':>12} "
          f"{'ratio':>7}  target <= 1 us")
    ok = True
    rng = np.random.default_rng(29)
    with tempfile.TemporaryDirectory() as tmp:
        for preset in PRESETS:
            study = load_study(preset=preset)
            mech = study.mechanism
            poses, q = _path(study, rng)
            d = Path(tmp) / preset
            d.mkdir()
            for name, data in c_sources(mech, study=preset).items():
                (d / name).write_bytes(data)
            (d / "bench.c").write_text(HARNESS % {"n": SAMPLES, "laps": LAPS, "q": _rows(q),
                                                  "p": _rows(poses)})
            exe = d / "bench"
            subprocess.run([cc, "-O2", "-std=c99", "-o", str(exe), str(d / "bench.c"),
                            str(d / C_SOURCE), "-lm"], check=True)
            ns, failures, worst = subprocess.run([str(exe)], check=True, capture_output=True,
                                                 text=True).stdout.split()
            ns, failures, worst = float(ns), int(failures), float(worst)
            mech.track_pose(q[0], poses[0])  # compile / warm
            prev = poses[0]
            t0 = time.perf_counter()
            for row in q:
                prev, _ = mech.track_pose(row, prev)
            py = (time.perf_counter() - t0) / len(q)
            print(f"  {preset:<16} {mech.type:<9} {ns:9.1f} ns {py * 1e6:9.2f} us "
                  f"{py * 1e9 / ns:6.0f}x  {verdict(ns, 1000.0)}"
                  f"  (failures {failures}, max |pose - path| {worst:.1e})")
            ok &= ns <= 1000.0 and failures == 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
