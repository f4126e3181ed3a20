"""A seeded hostile probe of samm's entry points (issue 30): what a careless or hostile user
types, counted by outcome.

Run in one process where it can (cheap on a small machine): a few thousand generated command
lines through :func:`samm.cli.main` (stdout and stderr captured, ``SystemExit`` caught), for
every subcommand's flags and for ``--set`` keys taken from the presets' own study keys, with
numbers of every kind (NaN, infinities, -0, 1e308, 1e-308, subnormals, 400- and 5000-digit
integers, strings); a few hundred calls of the Python API with the same values; and study
files (a preset's text with one value mutated). The command ``explore`` is given only
directories that are not runs (it would serve a run until interrupted).

Each case is one of:

``success``
    Exit status 0 (with ``--json``: stdout is strict JSON).
``error``
    A clean refusal: exit status 1 or 2 and one ``error:`` line (a usage error, a bad value
    named by its key, a damaged run); for the API, a ``ValueError``/``TypeError``/``SammError``
    whose message is one line.
``failure``
    Anything else: a Python traceback or an exception escaping ``main``, an exit status other
    than 0/1/2, a raw Python warning line (``RuntimeWarning: ...``), non-strict JSON under
    ``--json``, a file written outside the case's directory (or a ``--out`` case writing beside
    its ``--out``), a leftover ``samm-report-PID-*`` task folder of this process, or the
    process's peak memory past ``--memory-bound``. Failures are printed with their argument vector.

Work is bounded: ``SAMM_MEMORY_LIMIT`` is set low (``--memory-limit``, default 256 MiB), so
that a value that asks for much work is refused by samm's own budget rather than run, and
``--allow-large`` is never generated; ``optimize`` runs only small presets with
``--no-report``.

Usage::

    PYTHONPATH=src python benchmarks/probe_hostile.py --seed 30 --cli 3000 --api 400 \\
        --studies 200
"""

from __future__ import annotations

import argparse
import contextlib
import faulthandler
import io
import json
import os
import random
import re
import resource
import shutil
import sys
import tempfile
import time
import tomllib
import traceback
import warnings
from pathlib import Path

NUMBERS = ["nan", "NaN", "inf", "-inf", "Infinity", "-0", "-0.0", "0", "1e308", "-1e308",
           "1e309", "1e-308", "5e-324", "2.2250738585072014e-308", "1e15", "1e16", "-1",
           "0.5", "3", "1e300", "1e-300", "12345678901234567890123456789", "9" * 400,
           "9" * 5000, "abc", "", " ", "0x10", "1_000", "True", "[1, 2]", "{}", "1e", "--1",
           "\u0661", "1,5", "2**64", "18446744073709551617", "-9223372036854775809", "1e-6",
           "100000", "0.000001"]
SMALL_PRESETS = ("serial2r-demo", "rrr3-demo", "prr3-demo")
_TRACE = re.compile(r"^Traceback \(most recent call last\)|^\s+File \"", re.M)
_RAW_WARNING = re.compile(r"^\S.*:\d+: \w*Warning: |^\w*Warning: ", re.M)


# ----------------------------------------------------------------------------------- inputs
def _study_keys() -> list[tuple[str, str, object]]:
    """(preset, dotted key, value) of every scalar numeric key of every preset."""
    from samm.study import preset_names, preset_text

    keys = []

    def walk(preset, prefix, table):
        for k, v in table.items():
            name = f"{prefix}{k}"
            if isinstance(v, dict):
                walk(preset, name + ".", v)
            elif isinstance(v, int | float) and not isinstance(v, bool):
                keys.append((preset, name, v))

    for p in preset_names():
        walk(p, "", tomllib.loads(preset_text(p)))
    return keys


def _toml_value(text: str) -> str:
    """A hostile number as it may be written in TOML (some are invalid TOML on purpose)."""
    low = text.strip().lower()
    if low in ("nan", "inf", "-inf"):
        return low
    if low == "infinity":
        return "inf"
    return text


def _num(rng: random.Random) -> str:
    if rng.random() < 0.7:
        return rng.choice(NUMBERS)
    return repr(rng.choice([rng.uniform(-10, 10), rng.uniform(0, 1e-3), 10 ** rng.uniform(-8, 8),
                            rng.randint(-3, 300)]))


def _nums(rng, n):
    return [_num(rng) for _ in range(n)]


# ----------------------------------------------------------------------------------- the CLI
class Case:
    def __init__(self, argv, *, out=None, cwd_files=()):
        self.argv = argv
        self.out = out            # the --out path given (files may go there)
        self.cwd_files = cwd_files  # names the case prepared in its directory


def _cli_case(rng: random.Random, keys, run_dir: Path, damaged: list[Path], work: Path) -> Case:
    """One generated command line, run in the directory ``work``."""
    cmd = rng.choice(["ik", "fk", "jacobian", "force", "conditioning", "haptics", "evaluate",
                      "aspects", "map", "optimize", "compare", "explore", "report", "export",
                      "datasheet", "ik", "fk", "jacobian", "force", "map", "evaluate"])
    preset = rng.choice(sorted({k[0] for k in keys}))
    if cmd in ("optimize", "aspects"):
        preset = rng.choice(SMALL_PRESETS)
    argv = [cmd]
    out = None
    if cmd in ("report", "export", "datasheet", "explore"):
        if cmd == "explore" or rng.random() < 0.4:
            src = rng.choice([*damaged, work / "no-such-run", work / "a-file"])
        else:
            src = run_dir
        target = work / "run"
        if src.is_dir():
            shutil.copytree(src, target)
        elif src.name == "a-file":
            target.write_text("not a run\n")
        else:
            target = src
        argv.append(str(target))
        if cmd == "explore":
            argv += rng.choice([[], ["--port", _num(rng)], ["--host", rng.choice(
                ["127.0.0.1", "::1", "no.such.host.invalid", "", "999.1.1.1"])]])
        elif cmd == "report":
            argv += rng.choice([["--no-figures"], ["--no-figures", "--shared-scale"]])
        else:
            argv += ["--design", rng.choice([_num(rng), "0", "1", "3", "8"])]
            if cmd == "export":
                out = work / "export"
                argv += ["--no-dxf", "--out", str(out),
                         *rng.choice([[], ["--code", "c"], ["--force"]])]
            elif rng.random() < 0.5:
                argv += ["--max-poses", rng.choice([_num(rng), "10", "200"])]
        if rng.random() < 0.5 and cmd in ("export", "datasheet"):
            argv.append("--json")
        return Case(argv, out=out)
    argv += ["--preset", preset]
    n_sets = rng.choice([0, 0, 1, 1, 1, 2])
    own = [k for k in keys if k[0] == preset]
    for _ in range(n_sets):
        _, key, _ = rng.choice(own if own and rng.random() < 0.8 else keys)
        argv += ["--set", f"{key}={_toml_value(_num(rng))}"]
    if cmd in ("ik", "jacobian", "force", "haptics", "conditioning") and rng.random() < 0.9:
        argv += ["--pose", *_nums(rng, rng.choice([1, 2, 3, 3, 3, 4]))]
    if cmd == "fk":
        argv += ["--actuators", *_nums(rng, rng.choice([2, 3, 3, 4]))]
    if cmd == "jacobian" and rng.random() < 0.5:
        argv += [rng.choice(["--forces", "--wrench"]), *_nums(rng, rng.choice([2, 3]))]
    if cmd == "force" and rng.random() < 0.7:
        argv += ["--direction", *_nums(rng, 2)]
    if cmd == "conditioning":
        argv += rng.choice([[], ["--step", _num(rng)], ["--bounds", *_nums(rng, 2)]])
    if cmd == "evaluate" and rng.random() < 0.7:
        argv += ["--step", _num(rng)]
    if cmd == "aspects":
        argv += rng.choice([["--step", _num(rng)], ["--phi-step", _num(rng)],
                            ["--phi-range", *_nums(rng, 2)],
                            ["--lengths-per-leg", _num(rng)]])
        for flag, coarse in (("--lengths-per-leg", "6"), ("--step", "1.0"),
                             ("--phi-step", "10")):
            if flag not in argv:  # the others coarse: the case's work stays small
                argv += [flag, coarse]
    if cmd == "map":
        argv += rng.choice([[], ["--step", _num(rng)], ["--phi", _num(rng)],
                            ["--layer", rng.choice(["wrench", "force", "x", "", "area"])]])
    if cmd == "compare":
        argv = ["compare", "--preset", preset, "--preset", rng.choice(SMALL_PRESETS)]
        argv += rng.choice([["--step", _num(rng)], ["--length", _num(rng)], []])
        out = work / "compare"
        argv += ["--out", str(out), "--no-figures"]
    if cmd == "optimize":
        out = work / "out"
        argv += ["--out", str(out), "--no-report", "--no-progress"]
        argv += rng.choice([[], ["--threads", _num(rng)], ["--chunk-size", _num(rng)],
                            ["--convergence", _num(rng)], ["--workers", _num(rng)]])
        if n_sets == 0 and "--threads" not in argv and "--chunk-size" not in argv:
            argv += ["--set", f"workspace.h_step={_toml_value(_num(rng))}"]
    if rng.random() < 0.5:
        argv.append("--json")
    return Case(argv, out=out)


def _run_cli(case: Case, work: Path) -> tuple[str, str]:
    """Run one case in ``work``; return (outcome, detail)."""
    from samm.cli import main

    mine = f"samm-report-{os.getpid()}-"  # the report's task folders (others' are not ours)
    before_tmp = {p for p in os.listdir(tempfile.gettempdir()) if p.startswith(mine)}
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(work)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(case.argv)
            except SystemExit as exc:  # argparse
                code = exc.code if isinstance(exc.code, int) else 2
            except BaseException:
                return "failure", "escaped main: " + traceback.format_exc(limit=3)
    finally:
        os.chdir(cwd)
    so, se = out.getvalue(), err.getvalue()
    if _TRACE.search(se) or _TRACE.search(so):
        return "failure", "traceback: " + se[-600:]
    if code not in (0, 1, 2):
        return "failure", f"exit status {code}: {se[-300:]}"
    if _RAW_WARNING.search(se):
        return "failure", "raw warning: " + _RAW_WARNING.search(se).group(0) + se[-300:]
    if code == 0 and "--json" in case.argv:
        from samm.io.jsonio import loads

        try:
            loads(so)
        except ValueError as exc:
            return "failure", f"not strict JSON ({exc}): {so[:200]}"
    if code != 0:
        lines = [ln for ln in se.splitlines() if "error:" in ln]
        if not lines:
            return "failure", f"exit {code} without an error line: {se[-300:]}"
    allowed = {"run", "a-file"} | ({case.out.name} if case.out is not None else set())
    if case.argv[0] == "optimize" and case.out is None:
        allowed.add("results")
    extra = sorted(set(os.listdir(work)) - allowed)
    if extra:
        return "failure", f"wrote outside its --out: {extra}"
    leftover = {p for p in os.listdir(tempfile.gettempdir())
                if p.startswith(mine)} - before_tmp
    if leftover:
        return "failure", f"left temporary folders {sorted(leftover)}"
    return ("success" if code == 0 else "error"), f"exit {code}"


# ----------------------------------------------------------------------------------- the API
def _api_case(rng: random.Random):
    """One API call with hostile values: (description, callable)."""
    import numpy as np

    import samm

    def val():
        s = rng.choice([*NUMBERS[:22], "x", None, [1.0], (), np.nan, 10 ** 400])
        if isinstance(s, str):
            try:
                return float(s)
            except ValueError:
                return s
        return s

    base = {samm.Rpr3: {"base_q": (10.0, 0.0), "base_r": (5.0, 8.0)},
            samm.Rrr3: {"base_radius": 6.0, "plate_radius": 1.15, "l1": 4.0, "l2": 4.0},
            samm.Prr3: {"base_radius": 6.0, "plate_radius": 1.15, "l": 4.0},
            samm.FiveBar: {"d": 2.0, "l1": 3.0, "l2": 3.0, "L1": 4.0, "L2": 4.0},
            samm.Serial2R: {"a1": 2.0, "a2": 1.5}}
    mechs = [lambda c=c, kw=kw: c(**kw) for c, kw in base.items()]
    kind = rng.choice(["ctor", "ik", "fk", "jac", "manip", "wrench", "forces", "study",
                       "track", "tracker", "workspace"])
    if kind == "ctor":
        cls = rng.choice(list(base))
        kw = {**base[cls]}
        kw[rng.choice([k for k in kw if not isinstance(kw[k], tuple)] + {
            samm.Rpr3: ["h1", "h2", "d_max", "beta", "e"], samm.Rrr3: ["min_transmission"],
            samm.Prr3: ["rho_max"], samm.FiveBar: ["min_transmission"],
            samm.Serial2R: []}[cls])] = val()
        return f"{cls.__name__}(**{kw!r:.80})", lambda: cls(**kw)
    if kind == "study":
        from samm.study import load_study

        keys = _KEYS
        _, key, _ = rng.choice(keys)
        ov = f"{key}={_toml_value(str(val()))}"
        return f"load_study(overrides={ov!r:.80})", lambda: load_study(
            preset=rng.choice(SMALL_PRESETS), overrides=[ov])
    if kind == "workspace":
        w = {rng.choice(["h_step", "final_h_step", "phi_min", "phi_max", "phi_step",
                         "threshold"]): val()}
        return f"WorkspaceSettings(**{w!r:.80})", lambda: samm.WorkspaceSettings(**w)
    mech = rng.choice(mechs)()
    point = rng.choice([[val(), val(), val()], [val(), val()], val(), [val()],
                        np.array([val(), 0.1, 0.2], dtype=object)])
    if kind == "ik":
        return f"inverse_kinematics({point!r:.80})", lambda: samm.inverse_kinematics(mech, point)
    if kind == "fk":
        return f"forward_kinematics({point!r:.80})", lambda: samm.forward_kinematics(mech, point)
    if kind == "jac":
        return f"jacobian({point!r:.80})", lambda: samm.jacobian(mech, point)
    if kind == "manip":
        return f"manipulability_at({point!r:.80})", lambda: samm.manipulability_at(mech, point)
    if kind == "wrench":
        return (f"handle_wrench({point!r:.60}, ...)",
                lambda: samm.handle_wrench(mech, point, [val(), val(), val()]))
    if kind == "forces":
        return (f"actuator_forces({point!r:.60}, ...)",
                lambda: samm.actuator_forces(mech, point, [val(), val(), val()]))
    if kind == "track":
        kw = {"max_iter": rng.choice([val(), 10 ** 30, -1, 0])}
        return (f"track(..., **{kw!r:.60})",
                lambda: samm.track(mechs[0](), [6.0, 6.0, 6.0], [0.1, 0.1, 0.0], **kw))
    kw = {rng.choice(["uniqueness", "max_iter"]): rng.choice([val(), 5, 10 ** 30])}
    return (f"Tracker(**{kw!r:.60})",
            lambda: samm.Tracker(mechs[0](), [0.1, 0.1, 0.0], **kw))


def _run_api(fn) -> tuple[str, str]:
    from samm.errors import SammError

    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        warnings.simplefilter("ignore", UserWarning)  # samm's warnings (angles) are notes
        try:
            fn()
        except (ValueError, TypeError, SammError) as exc:
            if isinstance(exc, RuntimeWarning | FloatingPointError):
                return "failure", f"{type(exc).__name__}: {exc}"
            msg = str(exc)
            if not msg or "\n" in msg.strip():
                return "failure", f"{type(exc).__name__} without a one-line message: {msg!r:.200}"
            return "error", type(exc).__name__
        except Exception as exc:
            return "failure", f"{type(exc).__name__}: {str(exc)[:200]}"
    return "success", ""


# ----------------------------------------------------------------------------------- studies
def _study_case(rng: random.Random, work: Path) -> Case:
    """A preset's text with one numeric value replaced, run by a cheap command."""
    from samm.study import preset_text

    preset, key, _ = rng.choice(_KEYS)
    text = preset_text(preset)
    leaf = key.rsplit(".", 1)[-1]
    lines = text.splitlines()
    hits = [i for i, ln in enumerate(lines) if re.match(rf"\s*{re.escape(leaf)}\s*=", ln)]
    if hits:
        i = rng.choice(hits)
        lines[i] = f"{leaf} = {_toml_value(_num(rng))}"
    path = work / "study.toml"
    path.write_text("\n".join(lines) + "\n")
    cmd = rng.choice(["evaluate", "map", "ik", "conditioning"])
    argv = [cmd, str(path)]
    if cmd in ("ik", "conditioning"):
        argv += ["--pose", "0.1", "0.2", "0"]
    if rng.random() < 0.5:
        argv.append("--json")
    case = Case(argv)
    case.cwd_files = ("study.toml",)
    return case


_KEYS: list = []


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seed", type=int, default=30)
    p.add_argument("--cli", type=int, default=3000, help="command lines")
    p.add_argument("--api", type=int, default=400, help="API calls")
    p.add_argument("--studies", type=int, default=200, help="mutated study files")
    p.add_argument("--memory-limit", default="256MiB", help="SAMM_MEMORY_LIMIT for the probe")
    p.add_argument("--memory-bound", type=float, default=3.0,
                   help="peak RSS (GiB) past which a case is a failure")
    p.add_argument("--json", metavar="FILE", help="write the figures as JSON")
    p.add_argument("--hang-s", type=float, default=120.0,
                   help="dump every thread's stack when one case runs this long")
    p.add_argument("--hang-exit", action="store_true", help="and end the probe then")
    args = p.parse_args(argv)
    os.environ["SAMM_MEMORY_LIMIT"] = args.memory_limit
    os.environ.setdefault("SAMM_NO_NOTICE", "1")
    rng = random.Random(args.seed)
    t0 = time.perf_counter()
    cpu0 = time.process_time()
    from samm.runs import run_study
    from samm.study import load_study

    _KEYS[:] = _study_keys()
    root = Path(tempfile.mkdtemp(prefix="probe-hostile-"))
    try:
        return _probe(args, rng, root, t0, cpu0, run_study, load_study)
    finally:
        shutil.rmtree(root, ignore_errors=True)


def _probe(args, rng, root, t0, cpu0, run_study, load_study) -> int:
    run_dir = root / "fixture-run"
    run_study(load_study(preset="serial2r-demo"), run_dir, chunk_size=2, progress=False)
    damaged = []
    for name, damage in (("smart-replaced", lambda d: shutil.copyfile(d / "pareto.parquet",
                                                                       d / "smart.parquet")),
                         ("summary-garbage", lambda d: (d / "summary.json").write_text("[")),
                         ("manifest-gone", lambda d: (d / "manifest.json").unlink()),
                         ("candidates-cut", lambda d: (d / "candidates.parquet").write_bytes(
                             (d / "candidates.parquet").read_bytes()[:100]))):
        d = root / f"damaged-{name}"
        shutil.copytree(run_dir, d)
        damage(d)
        damaged.append(d)
    counts = {"cli": {}, "api": {}, "studies": {}}
    failures: list[tuple[str, str, str]] = []
    rss_peak = 0.0

    slowest: list[tuple[float, str]] = []

    def tally(group, outcome, what, detail, seconds=0.0):
        nonlocal rss_peak
        slowest.append((seconds, what))
        slowest.sort(reverse=True)
        del slowest[5:]
        counts[group][outcome] = counts[group].get(outcome, 0) + 1
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2 ** 20  # KiB -> GiB
        if rss > args.memory_bound and rss > rss_peak:
            failures.append((group, what, f"peak RSS {rss:.2f} GiB"))
        rss_peak = max(rss_peak, rss)
        if outcome == "failure":
            failures.append((group, what, detail))

    for n in range(args.cli + args.studies):
        work = root / f"case-{n}"
        work.mkdir()
        group = "cli" if n < args.cli else "studies"
        case = (_cli_case(rng, _KEYS, run_dir, damaged, work) if group == "cli"
                else _study_case(rng, work))
        t = time.perf_counter()
        # a case past --hang-s: every thread's stack to the real stderr (it cannot be stopped
        # in-process; the line shows where it hangs)
        faulthandler.dump_traceback_later(args.hang_s, exit=args.hang_exit)
        outcome, detail = _run_cli(case, work) if not case.cwd_files else _run_study(case, work)
        faulthandler.cancel_dump_traceback_later()
        tally(group, outcome, " ".join(case.argv)[:300], detail, time.perf_counter() - t)
        shutil.rmtree(work, ignore_errors=True)
    for _ in range(args.api):
        what, fn = _api_case(rng)
        outcome, detail = _run_api(fn)
        tally("api", outcome, what, detail)
    seconds = time.perf_counter() - t0
    cpu = time.process_time() - cpu0
    total = {k: sum(c.get(k, 0) for c in counts.values()) for k in ("success", "error",
                                                                    "failure")}
    figures = {"seed": args.seed, "cases": {g: sum(c.values()) for g, c in counts.items()},
               "outcomes": counts, "total": total, "seconds": round(seconds, 1),
               "cpu_seconds": round(cpu, 1), "peak_rss_gib": round(rss_peak, 2),
               "memory_limit": args.memory_limit}
    for seconds, what in slowest:
        print(f"slow: {seconds:.1f} s  {what}")
    for group, what, detail in failures[:60]:
        print(f"FAILURE [{group}] {what}\n    {detail.strip()[:400]}")
    print(json.dumps(figures, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps({**figures, "failures": failures}, indent=2))
    return 1 if failures else 0


def _run_study(case: Case, work: Path) -> tuple[str, str]:
    """:func:`_run_cli` for a case that prepared files in its directory."""
    case.out = work / case.cwd_files[0]
    return _run_cli(case, work)


if __name__ == "__main__":
    sys.exit(main())
