"""The command line shared by the validation reports that return a list of checks."""

import argparse


def report_main(prog, doc, default_out, run, argv=None):
    """``--out``/``--quick``, run the checks, print one line each; exit 0 if all pass."""
    ap = argparse.ArgumentParser(prog=prog, description=doc)
    ap.add_argument("--out", default=default_out)
    ap.add_argument("--quick", action="store_true", help="shorter time histories")
    args = ap.parse_args(argv)
    checks = run(args.out, args.quick)
    for c in checks:
        print(f"{'ok  ' if c.passed else 'FAIL'} {c.measured:.2e} <= {c.tolerance:.0e}  {c.name}")
    return 0 if all(c.passed for c in checks) else 1
