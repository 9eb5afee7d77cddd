"""Rerun paper 000's experiments (Zhang, Wang, Ye: wavelet-packet cutoff tuning ILC).

The same as ``ilc-gym reproduce paper-000``: Figs. 6, 8, 9/10, 12 (with 13/14) on eq. 12 and
on ILCScara-v0, plus ``claims.md``. The open choices are the fields of
``paper_000.Settings`` — here the window is widened to N = 31 as an example of changing one.

    python examples/reproduce_paper_000.py [--quick]
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from ilc_gym.reproduce import paper_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs, no simulator")
    args = parser.parse_args()
    settings = replace(paper_000.Settings(), window=31)
    if args.quick:
        settings = settings.quick()
    claims = paper_000.run("results/reproduce-paper-000-n31", settings)
    print(claims.read_text())


if __name__ == "__main__":
    main()
