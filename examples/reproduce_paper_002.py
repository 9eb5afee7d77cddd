"""Rerun paper 002's experiments (Ye, Tayebi, Liu: all-pass filtering in ILC).

The same as ``ilc-gym reproduce paper-002``: Figs. 1–4, 5/6, 7/8, 9, 10, 11 and Table 1 on the
identified CRS465 joints (eq. 21), the three D-type laws on ILCScara-v0, and ``claims.md``.
Here with a larger measurement noise, as an example of changing one open choice.

    python examples/reproduce_paper_002.py [--noise 1e-4] [--quick]
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from ilc_gym.reproduce import paper_002


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--noise", type=float, default=1e-4, help="measurement noise std, rad")
    parser.add_argument("--quick", action="store_true", help="short runs, no simulator")
    args = parser.parse_args()
    settings = replace(paper_002.Settings(), noise_std=args.noise)
    if args.quick:
        settings = settings.quick()
    claims = paper_002.run(f"results/reproduce-paper-002-noise{args.noise:g}", settings)
    print(claims.read_text())


if __name__ == "__main__":
    main()
