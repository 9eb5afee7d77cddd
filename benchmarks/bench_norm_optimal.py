"""Norm-optimal ILC update time against the trial length p, lifted and Riccati realizations.

``NormOptimalILC(model, rho, lam, method=...)`` on paper 000's eq. 12 (dt = 0.01 s) with
ρ = 1e-4, λ = 0.01. For each p the script times ``reset`` (the set-up: the Cholesky factor of
the dense p × p matrix ĜᵀĜ + μI for "lifted", the backward Riccati recursion for "riccati")
and ``update`` (one trial-to-trial step), and checks that both methods give the same update.
The floor is one ``scipy.signal.lfilter`` of the model over the p samples, the O(p) simulation
every update contains (ratio = Riccati update / floor). The lifted method stops at p = 4,000:
it stores two dense p × p float64 matrices (2·8·p² bytes, 256 MB at p = 4,000, 6.4 GB at
p = 20,000) and its set-up grows as p³. Run:

    .venv/bin/python benchmarks/bench_norm_optimal.py

On a machine shared with other jobs, multi-threaded BLAS makes the lifted set-up erratic (seconds
of spinning threads); ``OPENBLAS_NUM_THREADS=1`` in front of the command gives stable numbers.
"""

from __future__ import annotations

import time

import numpy as np
from scipy import signal

from ilc_gym import plants
from ilc_gym.agents import NormOptimalILC

LIFTED_MAX_P = 4000
RHO, LAM = 1e-4, 0.01


def _best(fn, repeats: int) -> float:
    """Best wall time of ``repeats`` calls of ``fn``, s."""
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def _timed(method: str, reference: np.ndarray, error: np.ndarray, dt: float):
    """(set-up s, update s, the first updated command) of one method."""
    agent = NormOptimalILC(plants.tt3000(), RHO, LAM, method=method)
    start = time.perf_counter()
    agent.reset(reference, dt)
    setup = time.perf_counter() - start
    command = agent.update(error)
    return setup, _best(lambda: agent.update(error), 3), command


def main() -> None:
    model = plants.to_discrete(plants.tt3000())
    dt = model.dt
    rng = np.random.default_rng(0)
    print(
        f"{'p':>7} {'lifted setup s':>15} {'lifted update ms':>17} {'riccati setup s':>16} "
        f"{'riccati update ms':>18} {'lfilter ms':>11} {'ratio':>7} {'max |Δ|/max|a|':>15}"
    )
    for p in (1000, 2000, 4000, 10000, 20000):
        reference = signal.lfilter([0.05], [1.0, -0.95], rng.standard_normal((p, 1)), axis=0)
        error = reference - 1.3 * model.simulate(reference)
        floor = _best(lambda e=error: signal.lfilter(model.b, model.a, e, axis=0), 20)
        r_setup, r_update, r_command = _timed("riccati", reference, error, dt)
        if p <= LIFTED_MAX_P:
            l_setup, l_update, l_command = _timed("lifted", reference, error, dt)
            learned = l_command - reference
            gap = np.max(np.abs(r_command - l_command)) / np.max(np.abs(learned))
            lifted = f"{l_setup:>15.3f} {1e3 * l_update:>17.2f}"
            agree = f"{gap:>15.1e}"
        else:
            lifted = f"{'—':>15} {'—':>17}"
            agree = f"{'—':>15}"
        print(
            f"{p:>7} {lifted} {r_setup:>16.3f} {1e3 * r_update:>18.2f} {1e3 * floor:>11.3f} "
            f"{r_update / floor:>7.0f} {agree}"
        )


if __name__ == "__main__":
    main()
