"""Command line: ``exoopt run CONFIG``, ``exoopt check CONFIG``, ``exoopt report DIR``.

Exit status: 0 all cases ok; 1 some cases failed or timed out (recorded in the
tables); 2 invalid configuration (nothing was run or written).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _positive(kind):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {kind.__name__}, got {text!r}") from None
        if not value > 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
        return value
    return parse


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="exoopt", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="validate and run a study")
    run.add_argument("config")
    run.add_argument("--out", default="results", help="results root; the study writes <out>/<study>/")
    run.add_argument("--resume", action="store_true", help="keep cases finished for this same config")
    run.add_argument("--quiet", action="store_true", help="no progress lines (CI)")
    run.add_argument("--workers", type=_positive(int), help="local worker processes (default: all cores; 1: serial)")
    run.add_argument("--dask", metavar="ADDRESS", help="run the cases on this Dask scheduler")
    run.add_argument("--case-timeout", type=_positive(float), metavar="SECONDS", help="per-case time limit")
    run.add_argument("--no-report", action="store_true", help="skip report.md/.html and the plots")
    check = sub.add_parser("check", help="validate a study without running it")
    check.add_argument("config")
    rep = sub.add_parser("report", help="write report.md/.html, plots/ and tables/ of a results folder")
    rep.add_argument("results_dir")
    args = parser.parse_args(argv)
    if args.command == "run" and args.workers != 1 and not args.dask:
        from .study import fork

        fork.start()  # the workers' fork server imports exoopt while this process does
    from .study.config import ConfigError, load_study

    try:
        if args.command == "report":
            from .report import build_report

            if not (Path(args.results_dir) / "manifest.json").is_file():
                raise ConfigError(f"{args.results_dir}: not a results folder of exoopt run (no manifest.json)")
            files = build_report(Path(args.results_dir))
            print(f"{args.results_dir}: {len(files)} report files")
            return 0
        if args.command == "check":
            _, cases = load_study(args.config)
            print(f"{args.config}: ok, {len(cases)} cases")
            return 0
        from .study.runner import run_study

        failed = run_study(args.config, args.out, resume=args.resume, quiet=args.quiet, workers=args.workers,
                           dask=args.dask, case_timeout=args.case_timeout, report=not args.no_report)
        return 1 if failed else 0
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # unreachable Dask scheduler, unreadable results folder, ...
        print(f"error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
