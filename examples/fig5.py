"""Fig. 5: phase portraits for growing backlash at Omega = 0.85, constant stiffness.

Writes fig5.png, its data (.npz) and claims.md (the paper's claims and what gearmbs finds)
to the folder given (default: gearmbs-output)::

    python examples/fig5.py [OUT]
"""

import sys

from gearmbs.reproduce import claims_markdown, run

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output"
    claims = run(["fig5"], out)
    if claims:
        print(claims_markdown(claims))
