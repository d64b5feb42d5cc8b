"""Bifurcation diagrams in Omega (up and down sweeps) and sigma, which the paper does not show.

Writes bifurcation.png, its data (.npz) and claims.md (the paper's claims and what gearmbs finds)
to the folder given (default: gearmbs-output)::

    python examples/bifurcation.py [OUT]
"""

import sys

from gearmbs.reproduce import claims_markdown, run

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output"
    claims = run(["bifurcation"], out)
    if claims:
        print(claims_markdown(claims))
