"""Command line: ``mobman paper`` (the paper's study).

The CLI is a thin shell over the library. Errors print one line on stderr
and exit with status 2; warnings print one line each and do not change the
status.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path

from mobman.errors import MobmanError, MobmanWarning
from mobman.results import csv_text, result_columns, write_files
from mobman.study import PLATFORMS, run_paper_study, summary_table


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be positive and finite, got {text}")
    return value


def _cmd_paper(args: argparse.Namespace) -> int:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MobmanWarning)
        study = run_paper_study(dt=args.dt, platform=args.platform)
    out = Path(args.out)
    files = {out / f"{name}.csv": csv_text(result_columns(res)) for name, res in study.results.items()}
    table = summary_table(study)
    files[out / "summary.txt"] = table + "\n"
    write_files(files)
    n = len(next(iter(study.results.values())).motion.t)
    print(f"mobman paper: {args.platform} platform motion, dt={args.dt} s, {n} samples over 3.5 s")
    print(table)
    for w in caught:
        if issubclass(w.category, MobmanWarning):
            print(f"warning: {w.message}", file=sys.stderr)
    print(f"wrote {', '.join(str(p) for p in files)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mobman",
        description="Dynamics and jerk-bounded planning of non-holonomic mobile manipulators.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    paper = sub.add_parser("paper", help="reproduce the paper's study: wheel and hub torques of both trajectories")
    paper.add_argument("--out", default="paper-results", help="output directory (default: paper-results)")
    paper.add_argument("--dt", type=_positive_float, default=0.01, help="time step [s] (default: 0.01)")
    paper.add_argument(
        "--platform",
        choices=PLATFORMS,
        default="published",
        help="published: the paper's x=y=0.1t, phi=0.15t^2 (slips); feasible: heading from Eq. (1)",
    )
    paper.set_defaults(func=_cmd_paper)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except MobmanError as exc:
        print(f"mobman: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
