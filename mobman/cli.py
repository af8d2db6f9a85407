"""Command line: ``mobman paper`` (the paper's study) and ``mobman view`` (animate a result file).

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
from mobman.report import paper_files
from mobman.results import read_csv, write_files
from mobman.robot import load_robot
from mobman.study import PLATFORMS, run_paper_study, summary_table
from mobman.viewer import VIEW_COLUMNS, view_result


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be positive and finite, got {text}")
    return value


def _cmd_paper(args: argparse.Namespace) -> int:
    robot = load_robot()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", MobmanWarning)
        study = run_paper_study(dt=args.dt, platform=args.platform, robot=robot)
    by_platform = {args.platform: study}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MobmanWarning)  # the comparison study's own slip is shown in its figure
        for other in PLATFORMS:
            if other != args.platform:
                by_platform[other] = run_paper_study(dt=args.dt, platform=other, robot=robot)
    by_platform = {name: by_platform[name] for name in PLATFORMS}
    out = Path(args.out)
    files = {out / name: content for name, content in paper_files(study, by_platform, robot).items()}
    write_files(files)
    n = len(next(iter(study.results.values())).motion.t)
    print(f"mobman paper: {args.platform} platform motion, dt={args.dt} s, {n} samples over 3.5 s")
    print(summary_table(study))
    for w in caught:
        if issubclass(w.category, MobmanWarning):
            print(f"warning: {w.message}", file=sys.stderr)
    print(f"wrote {len(files)} files to {out}/: open {out / 'index.html'}")
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    robot = load_robot()
    columns = read_csv(Path(args.result), VIEW_COLUMNS)
    page = view_result(robot, columns, str(args.result))
    write_files({Path(args.out): page})
    print(f"wrote {args.out}")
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
    view = sub.add_parser("view", help="write a self-contained HTML animation of a result file")
    view.add_argument("result", help="a result CSV written by mobman (t, x_F, y_F, phi, theta_1, theta_2, ...)")
    view.add_argument("--out", required=True, help="the HTML file to write")
    view.set_defaults(func=_cmd_view)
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
