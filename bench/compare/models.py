"""Seeded models of the side-by-side comparison, written once as holzer model files (TOML, SI numbers).

    python3 models.py OUTDIR

Each case is one file OUTDIR/<case>.toml; both tools read the same file (holzer through its model loader,
the Python side through `compare.py`, which builds the identical openTorsion assembly from it). Values are
drawn from Python's `random.Random(seed)` (Mersenne Twister; its `random()` sequence is stable across Python
versions) and written with `repr`, which round-trips every double exactly, so both tools see bit-identical
inputs. Only bare numbers (SI units) are written, so the Python reader needs no unit parser.

The models:

- `modal_<N>`: a chain of N inertias (0.5 .. 1.5 kg m^2) joined by N - 1 shafts (1e5 .. 2e5 N m/rad), the
  first inertia held to the ground by one more spring, so that every natural frequency is positive (no
  rigid-body mode, whose numerical zero would have no relative accuracy). Undamped.
- `forced_<N>`: the same kind of grounded chain with viscous damping: relative 0.5 .. 1.5 N m s/rad in each
  shaft, absolute 0.01 .. 0.03 N m s/rad on each inertia, and a harmonic torque of 100 N m (order 1) at the
  last inertia; `[analysis] speed_range` is the band of excitation frequencies (rad/s): from 1 rad/s to 1.2
  times a Gershgorin bound on the highest natural frequency, so the sweep crosses every resonance.
- `transient_19`: a free-free damped chain of 19 inertias (openTorsion's time stepping works on shaft
  torques and speeds, which needs a chain with no spring to the ground), at rest, loaded from t = 0 by
  +100 N m on the first inertia and -100 N m on the last (a constant load, which openTorsion's zero-order
  hold represents exactly); 10,000 steps of 20 us (10,001 time points), every shaft torque and node speed
  recorded at every step.
"""

import math
import random
import sys
from pathlib import Path

SEED = 20261213


def chain(rng, n, grounded, damped):
    inertias = [0.5 + rng.random() for _ in range(n)]
    stiffness = [1e5 * (1.0 + rng.random()) for _ in range(n - 1)]
    ground_k = 1e5 * (1.0 + rng.random()) if grounded else None
    shaft_c = [0.5 + rng.random() for _ in range(n - 1)] if damped else [0.0] * (n - 1)
    inertia_c = [0.01 + 0.02 * rng.random() for _ in range(n)] if damped else [0.0] * n
    return inertias, stiffness, ground_k, shaft_c, inertia_c


def toml_chain(title, inertias, stiffness, ground_k, shaft_c, inertia_c):
    lines = [f'title = "{title}"', ""]
    for i, (j, c) in enumerate(zip(inertias, inertia_c)):
        lines += ["[[inertia]]", f'name = "n{i}"', f"inertia = {j!r}"]
        if c:
            lines.append(f"damping = {c!r}")
        lines.append("")
    if ground_k is not None:
        lines += ["[[shaft]]", 'name = "s0"', 'between = ["n0", "ground"]', f"stiffness = {ground_k!r}", ""]
    for i, (k, c) in enumerate(zip(stiffness, shaft_c), start=1):
        lines += ["[[shaft]]", f'name = "s{i}"', f'between = ["n{i - 1}", "n{i}"]', f"stiffness = {k!r}"]
        if c:
            lines.append(f"damping = {c!r}")
        lines.append("")
    return lines


def highest_frequency_bound(inertias, stiffness, ground_k):
    """Gershgorin: w_max^2 <= max_i (sum_j |K_ij|) / J_i."""
    n = len(inertias)
    row = [0.0] * n
    for i, k in enumerate(stiffness, start=1):
        row[i - 1] += 2 * k
        row[i] += 2 * k
    if ground_k is not None:
        row[0] += ground_k
    return math.sqrt(max(r / j for r, j in zip(row, inertias)))


def main():
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    rng = random.Random(SEED)
    for n in (19, 100, 1000):
        parts = chain(rng, n, grounded=True, damped=False)
        lines = toml_chain(f"modal comparison, grounded chain of {n} (seed {SEED})", *parts)
        (out / f"modal_{n}.toml").write_text("\n".join(lines))
    for n in (19, 100):
        parts = chain(rng, n, grounded=True, damped=True)
        lines = toml_chain(f"forced-response comparison, damped grounded chain of {n} (seed {SEED})", *parts)
        w_hi = 1.2 * highest_frequency_bound(parts[0], parts[1], parts[2])
        lines += [
            "[[excitation]]",
            f'at = "n{n - 1}"',
            "order = 1.0",
            "amplitude = 100.0",
            "",
            "[analysis]",
            f"speed_range = [1.0, {w_hi!r}]",
            "",
        ]
        (out / f"forced_{n}.toml").write_text("\n".join(lines))
    n, steps, h = 19, 10_000, 2e-5
    parts = chain(rng, n, grounded=False, damped=True)
    lines = toml_chain(f"time-domain comparison, damped free chain of {n} (seed {SEED})", *parts)
    record = [f"torque@s{i}" for i in range(1, n)] + [f"speed@n{i}" for i in range(n)]
    lines += [
        "[simulation]",
        f"duration = {steps * h!r}",
        f"step = {h!r}",
        "record = [" + ", ".join(f'"{r}"' for r in record) + "]",
        "",
        "[[simulation.load]]",
        'node = "n0"',
        "torque = 100.0",
        "",
        "[[simulation.load]]",
        f'node = "n{n - 1}"',
        "torque = -100.0",
        "",
    ]
    (out / f"transient_{n}.toml").write_text("\n".join(lines))


if __name__ == "__main__":
    main()
