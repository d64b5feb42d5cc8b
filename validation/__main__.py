"""Run the cross-validation suite: ``python -m validation --out validation/report``."""

import argparse
import sys

from gearmbs.crosscheck import run_suite


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m validation", description=__doc__)
    ap.add_argument(
        "--out",
        default="validation/report",
        help="folder for report.md, "
        "results.json and the overlay plots (default: validation/report)",
    )
    ap.add_argument("--quick", action="store_true", help="shorter runs")
    args = ap.parse_args(argv)
    results = run_suite(args.out, quick=args.quick)
    print(f"report written to {args.out}/report.md")
    return 0 if all(r.passed for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
