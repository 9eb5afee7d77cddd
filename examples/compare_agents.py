"""Compare learning laws on one env, as ``ilc-gym compare`` does, from Python.

Runs three agents of the catalogue (each with its paper's defaults for the env) on paper 000's
identified TT3000 loop, 3 seeds of 150 trials, prints the summary table and writes the plot,
the summaries and the histories to ``results/compare-example/``.

    python examples/compare_agents.py [--env ILCScara-v0] [--trials 150]
"""

from __future__ import annotations

import argparse

from ilc_gym.comparison import compare


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="ILCLinear-v0")
    parser.add_argument("--trials", type=int, default=150)
    args = parser.parse_args()
    result = compare(
        args.env,
        ["phase-lead", "wavelet-tuning", "unit-gain-d-type"],
        trials=args.trials,
        seeds=3,
        overrides={"phase-lead": {"cutoff_hz": 12.0}},  # any constructor argument
    )
    print(result.table())
    for name, path in result.write("results/compare-example").items():
        if not name.startswith("history_"):
            print("written", path)


if __name__ == "__main__":
    main()
