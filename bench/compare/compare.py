"""Side-by-side comparison of holzer and openTorsion on the same seeded models (driven by `run`).

    python compare.py --holzer target/release/examples/compare --models DIR [--budget S] [--cases a,b]

For each case it runs holzer's timing program (crates/holzer/examples/compare.rs) on DIR/<case>.toml, builds
the identical openTorsion assembly from the same file, times openTorsion's analysis call, checks that both
give the same answers, and prints a table plus one line per case:

    RATIO <case> <openTorsion time / holzer time>

It exits with status 1 when any answer disagrees beyond its tolerance (the table says which), 2 on bad input.

What is timed, on both sides: the analysis call only (median of repeated runs, warm-up runs excluded, taken
in alternating turns of the two tools, one thread), not reading the file nor building the model (holzer: `Model::from_toml` and
`System::new`; openTorsion: `Assembly(...)`, which assembles its matrices, and the excitation objects).
Each run is measured in process CPU time (what the RATIO lines use: on a shared machine it leaves out the
time a process waits while others run) and in wall-clock time (printed beside it).
"""

import argparse
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

import numpy as np
import opentorsion as ot

# Timed runs are taken in this many turns of holzer then openTorsion, pooled for each tool's median.
ROUNDS = 3

CASES = ["modal_19", "modal_100", "modal_1000", "forced_19", "forced_100", "transient_19"]

# Tolerances of the answers check (see docs/benchmarks.md).
FREQUENCY_RTOL = 1e-8  # natural frequencies, relative, each mode
AMPLITUDE_RTOL = 1e-6  # forced amplitudes, relative to the largest amplitude at the same frequency
TRANSIENT_RTOL = 2e-7  # Richardson-extrapolated holzer traces against openTorsion, relative to the peak
TRANSIENT_ESTIMATE_FACTOR = 1.5  # holzer's raw traces: within 1.5x their own Richardson error estimate


class BadModel(Exception):
    pass


def number(table, key, where, default=None):
    v = table.get(key, default)
    if v is None:
        raise BadModel(f"{where}: '{key}' missing")
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise BadModel(f"{where}: '{key}' must be a bare SI number for this reader, got {v!r}")
    return float(v)


def read_model(path):
    """The holzer model file as plain arrays: inertias, absolute damping, shafts, ground springs."""
    data = tomllib.loads(Path(path).read_text())
    allowed = {"title", "inertia", "shaft", "excitation", "analysis", "simulation"}
    extra = set(data) - allowed
    if extra:
        raise BadModel(f"{path}: this reader does not translate {sorted(extra)} to openTorsion")
    names = [i["name"] for i in data["inertia"]]
    index = {n: k for k, n in enumerate(names)}
    inertia = [number(i, "inertia", f"inertia {i['name']}") for i in data["inertia"]]
    damping = [number(i, "damping", f"inertia {i['name']}", 0.0) for i in data["inertia"]]
    ground_k = [0.0] * len(names)
    ground_c = [0.0] * len(names)
    shafts = []  # (name, left index, right index, k, c)
    for s in data.get("shaft", []):
        a, b = s["between"]
        where = f"shaft {s.get('name', a + '-' + b)}"
        unknown = set(s) - {"name", "between", "stiffness", "damping"}
        if unknown:
            raise BadModel(f"{where}: this reader does not translate {sorted(unknown)}")
        k = number(s, "stiffness", where)
        c = number(s, "damping", where, 0.0)
        if "ground" in (a, b):
            node = index[b if a == "ground" else a]
            ground_k[node] += k
            ground_c[node] += c
        else:
            shafts.append((s.get("name", f"{a}-{b}"), index[a], index[b], k, c))
    return data, names, inertia, damping, ground_k, ground_c, shafts


def assembly(model):
    """The openTorsion assembly of the same system: massless shafts (I = 0), disks with their inertia,
    absolute damping and the spring to the ground (openTorsion's disk stiffness `k`)."""
    _, names, inertia, damping, ground_k, ground_c, shafts = model
    shaft_elements = [ot.Shaft(a, b, k=k, I=0.0, c=c) for (_, a, b, k, c) in shafts]
    disks = [ot.Disk(i, inertia[i], c=damping[i] + ground_c[i], k=ground_k[i]) for i in range(len(names))]
    return ot.Assembly(shaft_elements, disk_elements=disks)


def timed_runs(call, budget, min_runs):
    """Repeated runs of `call` (no warm-up here), at least `min_runs`, about `budget` s: a list of
    (process CPU seconds, wall seconds) per run."""
    runs = []
    start = time.perf_counter()
    while len(runs) < min_runs or (time.perf_counter() - start < budget and len(runs) < 1000):
        c, t = time.process_time(), time.perf_counter()
        call()
        runs.append((time.process_time() - c, time.perf_counter() - t))
    return runs


def median_time(call, budget, min_runs=3):
    """Median CPU time of `call` over repeated runs (one untimed warm-up, at least `min_runs`)."""
    call()
    runs = timed_runs(call, budget, min_runs)
    return statistics.median(c for c, _ in runs), len(runs)


def run_holzer(binary, model_path, kind, budget, threads=1):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    out = subprocess.run([binary, str(model_path), kind, "--budget", str(budget)], capture_output=True, text=True,
                         env=env)
    if out.returncode != 0:
        raise RuntimeError(f"holzer compare failed on {model_path}: {out.stderr.strip()}")
    return json.loads(out.stdout)


def modal_case(model, h, budget):
    asm = assembly(model)

    def call():
        return asm.modal_analysis()

    wn, wd, _ = call()
    # Undamped model: each mode is a pair +-i w; keep one of each pair.
    f_ot = np.sort(np.asarray(wn)[np.asarray(wd) > 0]) / (2 * math.pi)
    f_h = np.sort(np.array(h["frequencies_hz"]))
    if len(f_ot) != len(f_h):
        dev = math.inf
    else:
        dev = float(np.max(np.abs(f_h - f_ot) / f_ot))
    t_eig, _ = median_time(asm.undamped_modal_analysis, budget)
    return {
        "ot_call": "Assembly.modal_analysis()",
        "ot_fn": call,
        "deviation": dev,
        "tolerance": FREQUENCY_RTOL,
        "measure": "natural frequencies, max relative",
        "detail": f"{len(f_h)} elastic modes (holzer) / {len(f_ot)} (openTorsion), "
        f"{f_h[0]:.6g} .. {f_h[-1]:.6g} Hz; holzer method {h['method']}",
        "extra": f"openTorsion undamped_modal_analysis() (scipy eig(K, M), no damping): {fmt(t_eig)}",
    }


def forced_case(model, h, budget):
    data, names, *_ = model
    asm = assembly(model)
    (src,) = data["excitation"]
    if src.get("order", 1.0) != 1.0 or src.get("phase", 0.0) != 0.0 or "scaling" in src:
        raise BadModel("forced case: one [[excitation]] of order 1, phase 0, constant amplitude")
    node = names.index(src["at"])
    ws = np.array(h["frequencies_rad_s"])
    exc = ot.PeriodicExcitation(len(names), ws)
    exc.add_sines(node, ws, np.full(len(ws), number(src, "amplitude", "excitation")), np.zeros(len(ws)))
    u = exc.excitation_matrix()

    def call():
        return asm.ss_response(u, ws)

    q, _ = call()
    a_ot = np.abs(q).T  # [frequency][node]
    if h["nodes"] != names:
        raise BadModel("holzer's node order differs from the file's")
    scale = np.max(a_ot, axis=1, keepdims=True)
    dev = normalised = 0.0
    for key in ("amplitudes", "forced_response_amplitudes"):
        a_h = np.array(h[key])
        dev = max(dev, float(np.max(np.abs(a_h - a_ot) / a_ot)))
        normalised = max(normalised, float(np.max(np.abs(a_h - a_ot) / scale)))
    return {
        "ot_call": "Assembly.ss_response(U, omegas)",
        "ot_fn": call,
        "deviation": dev,
        "tolerance": AMPLITUDE_RTOL,
        "measure": "node amplitudes (kernel and forced_response), max relative, each node and frequency",
        "detail": f"{len(ws)} frequencies {ws[0]:.4g} .. {ws[-1]:.4g} rad/s, all {len(names)} nodes; "
        f"max |diff| / largest amplitude at that frequency {normalised:.1e}",
        "extra": f"holzer forced::forced_response (also every twist, torque and their synthesis, "
        f"{h['forced_response_series']} series): {fmt(h['forced_response_time_s'])}",
    }


def transient_case(model, h, budget):
    data, names, _, _, ground_k, _, shafts = model
    if any(ground_k) or [(a, b) for (_, a, b, _, _) in shafts] != [(i - 1, i) for i in range(1, len(names))]:
        raise BadModel("transient case: a free chain n0 - n1 - ... (openTorsion steps shaft torques and speeds)")
    sim = data["simulation"]
    for key in sim:
        if key not in ("duration", "step", "record", "load"):
            raise BadModel(f"transient case: [simulation] '{key}' is not translated")
    step = number(sim, "step", "[simulation]")
    t_h = np.array(h["time"])
    times = step * np.arange(len(t_h))
    if np.max(np.abs(times - t_h)) > 1e-9 * step or h["steps"] != len(t_h) - 1:
        raise BadModel("transient case: holzer's record times are not every step of a fixed step")
    asm = assembly(model)
    exc = ot.TransientExcitation(len(names), times)
    for load in sim.get("load", []):
        unknown = set(load) - {"node", "torque"}
        if unknown:
            raise BadModel(f"transient case: load keys {sorted(unknown)} are not translated")
        exc.add_transient(names.index(load["node"]), np.full(len(times), number(load, "torque", "load")))

    def call():
        return asm.dsim(exc)

    torques, speeds, _ = call()
    # openTorsion's state: the torque of the shaft whose left node is i (k twist + c twist rate), the speeds.
    ot_series = {}
    for i, (name, a, _, _, _) in enumerate(shafts):
        ot_series[("torque", name)] = torques[a]
    for i, n in enumerate(names):
        ot_series[("speed", n)] = speeds[i]
    worst = {"raw": 0.0, "estimate": 0.0, "extrapolated": 0.0}
    peak_of = {}
    compared = 0
    for s, f in zip(h["series"], h["half_step_series"]):
        ref = ot_series.get((s["quantity"], s["at"]))
        if ref is None:
            raise BadModel(f"transient case: openTorsion has no {s['quantity']}@{s['at']}")
        x_h, x_f = np.array(s["values"]), np.array(f["values"])
        peak = peak_of.setdefault(s["quantity"], max(float(np.max(np.abs(v))) for (q, _), v in ot_series.items() if q == s["quantity"]))
        estimate = np.abs(x_h - x_f) * 4 / 3  # Richardson: error of x_h for a second-order method
        extrapolated = (4 * x_f - x_h) / 3
        worst["raw"] = max(worst["raw"], float(np.max(np.abs(x_h - ref))) / peak)
        worst["estimate"] = max(worst["estimate"], float(np.max(estimate)) / peak)
        worst["extrapolated"] = max(worst["extrapolated"], float(np.max(np.abs(extrapolated - ref))) / peak)
        compared += 1
    if compared != len(ot_series):
        raise BadModel("transient case: record every shaft torque and node speed")
    raw_ok = worst["raw"] <= TRANSIENT_ESTIMATE_FACTOR * worst["estimate"] + 1e-12
    return {
        "ot_call": "Assembly.dsim(TransientExcitation)",
        "ot_fn": call,
        # The check: the extrapolated traces agree to the tolerance, and the raw traces lie within their
        # own discretisation-error estimate (otherwise the deviation is reported as infinite).
        "deviation": worst["extrapolated"] if raw_ok else math.inf,
        "tolerance": TRANSIENT_RTOL,
        "measure": "traces, max |diff| / peak of the quantity, holzer Richardson-extrapolated (h, h/2)",
        "detail": f"{compared} traces x {len(times)} times; holzer at step h: max |diff| / peak "
        f"{worst['raw']:.2e}, its Newmark error estimate (Richardson) {worst['estimate']:.2e}",
        "extra": None,
    }


def fmt(seconds):
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.3f} s"


def blas_info():
    try:
        from threadpoolctl import threadpool_info

        pools = threadpool_info()
        return "; ".join(
            f"{p.get('internal_api')} {p.get('version')} ({p.get('architecture')}), {p.get('num_threads')} thread(s)"
            for p in pools
        )
    except Exception as e:  # informational only
        return f"unknown ({e})"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--holzer", required=True, help="holzer's compare example binary")
    ap.add_argument("--models", required=True, help="folder of the generated <case>.toml files")
    ap.add_argument("--budget", type=float, default=3.0, help="seconds of timed runs per tool and case")
    ap.add_argument("--cases", default=",".join(CASES))
    args = ap.parse_args()
    cases = [c for c in args.cases.split(",") if c]

    print(f"openTorsion {ot.__version__ if hasattr(ot, '__version__') else version('opentorsion')}, "
          f"numpy {np.__version__}, scipy {scipy_version()}, Python {platform.python_version()}")
    print(f"BLAS: {blas_info()}")
    threads = {k: os.environ.get(k, "unset") for k in
               ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "RAYON_NUM_THREADS")}
    print("threads: " + ", ".join(f"{k}={v}" for k, v in threads.items())
          + "; holzer runs on one thread (RAYON_NUM_THREADS=1) for the ratios, and once more on two beside them")
    print(f"timing: median of repeated runs, warm-up runs excluded, about {args.budget:g} s of runs per tool "
          f"and case in {ROUNDS} alternating turns (at least {ROUNDS} openTorsion and {5 * ROUNDS} holzer runs); "
          "the analysis call only; process CPU time (RATIO lines), wall clock beside it")
    print()

    rows = []
    failed = False
    for case in cases:
        kind, _, n = case.partition("_")
        path = Path(args.models) / f"{case}.toml"
        share = args.budget / ROUNDS
        try:
            model = read_model(path)
            h = run_holzer(args.holzer, path, kind, share)
            # Checks the answers; its first openTorsion call is openTorsion's warm-up.
            r = {"modal": modal_case, "forced": forced_case, "transient": transient_case}[kind](model, h, share)
        except BadModel as e:
            print(f"compare: {e}", file=sys.stderr)
            sys.exit(2)
        # The two tools take turns, so that a change of load on the machine reaches both.
        h_cpu, h_wall = list(h["runs_s"]), list(h["wall_runs_s"])
        ot_runs = timed_runs(r["ot_fn"], share, 1)
        for _ in range(ROUNDS - 1):
            more = run_holzer(args.holzer, path, kind, share)
            h_cpu += more["runs_s"]
            h_wall += more["wall_runs_s"]
            ot_runs += timed_runs(r["ot_fn"], share, 1)
        # Beside it, holzer on two threads (wall clock: CPU time adds up over the threads).
        h2 = run_holzer(args.holzer, path, kind, share, threads=2)
        r.update(h2_wall=statistics.median(h2["wall_runs_s"]))
        r.update(case=case, dofs=h["dofs"], h_call=h["timed"], h_runs=len(h_cpu), ot_runs=len(ot_runs))
        r.update(h_time=statistics.median(h_cpu), h_wall=statistics.median(h_wall))
        r.update(ot_time=statistics.median(c for c, _ in ot_runs), ot_wall=statistics.median(w for _, w in ot_runs))
        r["ok"] = r["deviation"] <= r["tolerance"]
        failed |= not r["ok"]
        rows.append(r)
        print(f"{case}: {r['measure']}: {r['deviation']:.2e} (tolerance {r['tolerance']:.0e}) "
              f"{'ok' if r['ok'] else 'DISAGREE'}; {r['detail']}", flush=True)
        if r["extra"]:
            print(f"{case}: also: {r['extra']}", flush=True)

    print()
    head = (f"| {'case':<13} | {'DOF':>5} | {'openTorsion':>11} | {'holzer':>10} | {'ratio':>8} | "
            f"{'wall: openTorsion':>17} | {'holzer':>10} | {'ratio':>8} | {'holzer, 2 threads':>17} | {'ratio':>8} | "
            f"{'max deviation':>13} | {'tolerance':>9} | answers  |")
    print(head)
    print("|" + "|".join("-" * (len(c)) for c in head.split("|")[1:-1]) + "|")
    for r in rows:
        print(f"| {r['case']:<13} | {r['dofs']:>5} | {fmt(r['ot_time']):>11} | {fmt(r['h_time']):>10} | "
              f"{r['ot_time'] / r['h_time']:>7.1f}x | {fmt(r['ot_wall']):>17} | {fmt(r['h_wall']):>10} | "
              f"{r['ot_wall'] / r['h_wall']:>7.1f}x | {fmt(r['h2_wall']):>17} | {r['ot_wall'] / r['h2_wall']:>7.1f}x | "
              f"{r['deviation']:>13.1e} | {r['tolerance']:>9.0e} | "
              f"{'agree' if r['ok'] else 'DISAGREE':<8} |")
    print()
    for r in rows:
        print(f"  {r['case']}: openTorsion {r['ot_call']} ({r['ot_runs']} runs); holzer {r['h_call']} ({r['h_runs']} runs)")
    print()
    for r in rows:
        print(f"RATIO {r['case']} {r['ot_time'] / r['h_time']:.4g}")
    if failed:
        print("compare: answers disagree (see above)", file=sys.stderr)
        sys.exit(1)


def version(dist):
    from importlib.metadata import version as v

    return v(dist)


def scipy_version():
    import scipy

    return scipy.__version__


if __name__ == "__main__":
    main()
