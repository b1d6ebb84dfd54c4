"""Throughput of pipeline.algebra.quaternion against scipy.spatial.transform.Rotation.

Run from the repository root::

    .venv/bin/python bench/bench_algebra.py            # 10**6 quaternions, best of 7
    .venv/bin/python bench/bench_algebra.py --n 200000 --repeat 5

Both sides get the same random unit quaternions (seeded).  scipy's objects are built before
timing (``Rotation.from_quat`` is not timed; ours takes plain arrays).  Rows:

* multiply    -- ``quaternion.multiply(p, q)``  vs ``Rotation.__mul__`` (``rp * rq``)
* to_matrix   -- ``quaternion.to_matrix(p)``    vs ``rp.as_matrix()``
* from_matrix -- ``quaternion.from_matrix(M)``  vs ``Rotation.from_matrix(M)`` (both validate:
  ours checks orthonormality and the determinant, scipy re-orthogonalizes)
* slerp       -- ``quaternion.slerp(p, q, t)`` (one t per pair) vs scipy's vectorized path
  ``rp * Rotation.from_rotvec(t * (rp.inv() * rq).as_rotvec())``.  That expression is exactly
  what ``scipy.spatial.transform.Slerp.__call__`` evaluates per interval; ``Slerp`` itself
  interpolates *one* key sequence, so for independent pairs it needs interleaved keys -- that
  variant is printed as an extra reference line (it also pays for building the Slerp object).

ratio = scipy time / our time (> 1 means ours is faster); verdict PASS when ratio >= 1.
``--strict`` makes the exit status 1 when any row is SLOWER (timings on shared machines are noisy).

``to_matrix`` ends in a small BLAS product; OpenBLAS may split it over cores, which scipy's
loop does not.  So that the comparison is one core against one core, the benchmark sets
``OPENBLAS_NUM_THREADS=1`` unless the caller already set it (the header prints the value).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads OpenBLAS

import numpy as np  # noqa: E402

_ROOT = str(Path(__file__).resolve().parents[1])
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from scipy.spatial.transform import Rotation, Slerp  # noqa: E402

from pipeline.algebra import quaternion as Q  # noqa: E402


def best_time(fn, repeat: int) -> float:
    fn()  # warm-up (page cache, lazy imports)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def max_dev_up_to_sign(a, b) -> float:
    a = np.asarray(a).reshape(len(a), -1)
    b = np.asarray(b).reshape(len(b), -1)
    return float(np.minimum(np.abs(a - b).max(axis=1), np.abs(a + b).max(axis=1)).max())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10**6, help="number of quaternions (default 1e6)")
    ap.add_argument("--repeat", type=int, default=7, help="timed repeats, best is reported")
    ap.add_argument("--seed", type=int, default=20010812)
    ap.add_argument("--strict", action="store_true", help="exit with status 1 if any row is SLOWER")
    ap.add_argument("--sizes", default="1000,10000,100000",
                    help="comma-separated smaller n for an extra to_matrix table ('' for none); "
                         "informational, not counted by --strict")
    args = ap.parse_args(argv)
    n = args.n

    rng = np.random.default_rng(args.seed)
    p = Q.normalize(rng.normal(size=(n, 4)))
    q = Q.normalize(rng.normal(size=(n, 4)))
    t = rng.random(n)
    m = Q.to_matrix(p)
    rp = Rotation.from_quat(p[:, [1, 2, 3, 0]])  # scipy is scalar-last
    rq = Rotation.from_quat(q[:, [1, 2, 3, 0]])

    def sp_slerp():
        return rp * Rotation.from_rotvec((rp.inv() * rq).as_rotvec() * t[:, None])

    keys = Rotation.from_quat(np.stack([p, q], axis=1).reshape(-1, 4)[:, [1, 2, 3, 0]])

    def sp_slerp_class():
        return Slerp(np.arange(2 * n, dtype=float), keys)(2.0 * np.arange(n) + t)

    def to_ours(r):
        return r.as_quat()[:, [3, 0, 1, 2]]

    rows = [
        ("multiply", lambda: Q.multiply(p, q), lambda: rp * rq,
         lambda: max_dev_up_to_sign(Q.multiply(p, q), to_ours(rp * rq))),
        ("to_matrix", lambda: Q.to_matrix(p), lambda: rp.as_matrix(),
         lambda: float(np.abs(Q.to_matrix(p) - rp.as_matrix()).max())),
        ("from_matrix", lambda: Q.from_matrix(m), lambda: Rotation.from_matrix(m),
         lambda: max_dev_up_to_sign(Q.from_matrix(m), to_ours(Rotation.from_matrix(m)))),
        ("slerp", lambda: Q.slerp(p, q, t), sp_slerp,
         lambda: max_dev_up_to_sign(Q.slerp(p, q, t), to_ours(sp_slerp()))),
    ]

    print(f"n = {n:,} random unit quaternions, best of {args.repeat}; numpy {np.__version__}, "
          f"scipy {__import__('scipy').__version__}; OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")
    head = (f"{'op':<12} {'ours [s]':>9} {'ours [M/s]':>10} {'scipy [s]':>10} {'scipy [M/s]':>11} "
            f"{'ratio':>7}  {'verdict':<7} {'max|diff|':>9}")
    print(head)
    print("-" * len(head))
    slower = 0
    for name, ours, theirs, dev in rows:
        to = best_time(ours, args.repeat)
        ts = best_time(theirs, args.repeat)
        ratio = ts / to
        verdict = "PASS" if ratio >= 1.0 else "SLOWER"
        slower += verdict != "PASS"
        print(f"{name:<12} {to:9.4f} {n / to / 1e6:10.2f} {ts:10.4f} {n / ts / 1e6:11.2f} "
              f"{ratio:7.2f}  {verdict:<7} {dev():9.1e}")
    ts = best_time(sp_slerp_class, max(1, args.repeat // 3))
    print(f"(reference) scipy Slerp on {2 * n:,} interleaved keys: {ts:.4f} s, {n / ts / 1e6:.2f} M/s")
    sizes = [int(float(x)) for x in args.sizes.split(",") if x.strip()]
    if sizes:
        print("to_matrix by size (output in cache below ~10^6: scipy's fused loop leads there)")
        for k in sizes:
            pk, rk = p[:k], Rotation.from_quat(p[:k, [1, 2, 3, 0]])
            reps = max(args.repeat, 10**6 // max(k, 1) // 10)
            to = best_time(lambda pk=pk: Q.to_matrix(pk), reps)
            ts = best_time(rk.as_matrix, reps)
            print(f"  n = {k:>9,}: ours {to * 1e3:8.3f} ms, scipy {ts * 1e3:8.3f} ms, ratio {ts / to:5.2f}")
    return 1 if (slower and args.strict) else 0


if __name__ == "__main__":
    sys.exit(main())
