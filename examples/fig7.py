"""Fig. 7: phase portraits at Omega = 0.8, 1.15, 1.85, 2.35, 3.0, 3.5.

Writes fig7.png, its data (.npz) and claims.md (the paper's claims and what gearmbs finds)
to the folder given (default: gearmbs-output)::

    python examples/fig7.py [OUT]
"""

import sys

from gearmbs.reproduce import claims_markdown, run

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output"
    claims = run(["fig7"], out)
    if claims:
        print(claims_markdown(claims))
