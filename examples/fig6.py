"""Fig. 6: frequency response for error amplitudes e_1 = 3.45 and 6.5 (and at Omega = 0.85).

Writes fig6.png, its data (.npz) and claims.md (the paper's claims and what gearmbs finds)
to the folder given (default: gearmbs-output)::

    python examples/fig6.py [OUT]
"""

import sys

from gearmbs.reproduce import claims_markdown, run

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "gearmbs-output"
    claims = run(["fig6"], out)
    if claims:
        print(claims_markdown(claims))
