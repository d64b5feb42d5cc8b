"""Fig. 4a-c: stiffness fluctuation sigma = 0, 0.4, 0.6 (time history, spectrum, phase portrait).

Writes fig4.png, its data (.npz) and claims.md (the paper's claims and what gearmbs finds)
to the folder given (default: gearmbs-output)::

    python examples/fig4.py [OUT]
"""

import sys

from gearmbs.reproduce import claims_markdown, run

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output"
    claims = run(["fig4"], out)
    if claims:
        print(claims_markdown(claims))
