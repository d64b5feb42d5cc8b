"""Search for a parameter set (zeta, F0, b, sigma) under which the paper's claims hold.

The paper states neither zeta, F0 nor b (and not sigma for Figs. 5-7, nor Omega for
Fig. 4). This script grids them, classifies every response with gearmbs.classify_many
(the paper's Table 1 error harmonics throughout), and scores each set by the number
of claims of Figs. 4, 5 and 7 it reproduces. Fig. 4's Omega is searched too.

    python -m validation.search_parameters --out validation/search.json

Takes about 80 s on 2 cores.
"""

import argparse
import itertools
import json
import math
import time

import numpy as np

import gearmbs as gm
from gearmbs.analysis import classify_many
from gearmbs.io import save_text

ERROR = [(3.45, 0.0), (0.26, math.pi), (0.45, 0.0)]
FIG7 = {
    0.8: ("periodic", 1),
    1.15: ("chaotic", None),
    1.85: ("periodic", 2),
    2.35: ("quasi-periodic", None),
    3.0: ("chaotic", None),
    3.5: ("periodic", 1),
}
FIG4 = {0.0: ("periodic", 1), 0.4: ("quasi-periodic", None), 0.6: ("chaotic", None)}
FIG5_B = (0.25, 0.5, 1.0, 2.0, 5.0, 10.0)

ZETAS = (0.01, 0.02, 0.05, 0.1)
F0S = (0.1, 0.3, 0.5, 1.0, 1.6, 3.0, 5.0)
BS = (0.5, 1.0, 2.0, 5.0, 10.0, 20.0)
SIGMAS = (0.0, 0.2, 0.4, 0.6)
FIG4_OMEGAS = tuple(np.round(np.arange(0.5, 3.51, 0.1), 2))


def matches(c, claim):
    kind, period = claim
    return c.kind == kind and (period is None or c.period == period)


def params(zeta, F0, b, sigma, Omega):
    return gm.DimensionlessParams(
        zeta=zeta, Omega=Omega, F0=F0, b=b, stiffness=[(sigma, 0.0)] if sigma else [], error=ERROR
    )


def run(settings):
    t0 = time.perf_counter()
    base = list(itertools.product(ZETAS, F0S, BS))
    # Fig. 7: all (zeta, F0, b, sigma) at the six Omega values
    fig7_sets = [(z, F, b, s) for (z, F, b) in base for s in SIGMAS]
    plist = [params(*k, w) for k in fig7_sets for w in FIG7]
    cs = classify_many(plist, **settings)
    fig7 = {}
    for i, k in enumerate(fig7_sets):
        row = cs[i * len(FIG7) : (i + 1) * len(FIG7)]
        fig7[k] = [matches(c, cl) for c, cl in zip(row, FIG7.values())]
    # Fig. 4: sigma = 0, 0.4, 0.6 at each Omega, per (zeta, F0, b)
    fig4_keys = [(z, F, b, w) for (z, F, b) in base for w in FIG4_OMEGAS]
    plist = [params(z, F, b, s, w) for (z, F, b, w) in fig4_keys for s in FIG4]
    cs = classify_many(plist, **settings)
    fig4 = {}
    for i, k in enumerate(fig4_keys):
        row = cs[i * 3 : (i + 1) * 3]
        ok = [matches(c, cl) for c, cl in zip(row, FIG4.values())]
        fig4[k] = ok
    # Fig. 5: Omega = 0.85, constant stiffness, b varied: periodic for small b, chaotic
    # for large b (a single switch from periodic to chaotic as b grows)
    fig5_keys = [(z, F) for z in ZETAS for F in F0S]
    plist = [params(z, F, b, 0.0, 0.85) for (z, F) in fig5_keys for b in FIG5_B]
    cs = classify_many(plist, **settings)
    fig5 = {}
    for i, k in enumerate(fig5_keys):
        kinds = [c.kind for c in cs[i * len(FIG5_B) : (i + 1) * len(FIG5_B)]]
        fig5[k] = kinds
    return fig4, fig5, fig7, time.perf_counter() - t0


def search_fig4_quasi_periodic(settings):
    """Second stage: every (zeta, F0, b) with Omega in steps of 0.05, sigma = 0.4 first.

    The quasi-periodic response at sigma = 0.4 is the rare one; only the sets that show
    it are checked at sigma = 0 and 0.6.
    """
    keys = list(itertools.product(ZETAS, F0S, BS, np.round(np.arange(0.5, 3.51, 0.05), 2)))
    cs = classify_many([params(z, F, b, 0.4, w) for z, F, b, w in keys], **settings)
    qp = [k for k, c in zip(keys, cs) if c.kind == "quasi-periodic"]
    c0 = classify_many([params(z, F, b, 0.0, w) for z, F, b, w in qp], **settings) if qp else []
    c6 = classify_many([params(z, F, b, 0.6, w) for z, F, b, w in qp], **settings) if qp else []
    return dict(
        sets_tried=len(keys),
        quasi_periodic_at_sigma_0_4=[
            dict(
                zeta=z,
                F0=F,
                b=b,
                Omega=w,
                sigma0=f"{a.kind} {a.period}",
                sigma06=f"{c.kind} {c.period}",
                all_three=bool(matches(a, FIG4[0.0]) and matches(c, FIG4[0.6])),
            )
            for (z, F, b, w), a, c in zip(qp, c0, c6)
        ],
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="validation/search.json")
    args = ap.parse_args()
    settings = dict(transient=300, periods=400, steps_per_period=256)
    t_start = time.perf_counter()
    fig4, fig5, fig7, wall = run(settings)
    rows = []
    for (z, F, b, s), ok7 in fig7.items():
        best4 = max(
            ((sum(v), w) for (z4, F4, b4, w), v in fig4.items() if (z4, F4, b4) == (z, F, b))
        )
        kinds5 = fig5[(z, F)]
        periodic_small = kinds5[0] == "periodic"
        chaotic_large = "chaotic" in kinds5
        rows.append(
            dict(
                zeta=z,
                F0=F,
                b=b,
                sigma=s,
                fig7_claims=sum(ok7),
                fig7=ok7,
                fig4_claims=best4[0],
                fig4_Omega=best4[1],
                fig5=kinds5,
                fig5_claim=bool(periodic_small and chaotic_large),
            )
        )
    rows.sort(key=lambda r: -(r["fig7_claims"] + r["fig4_claims"] + r["fig5_claim"]))
    fig4_qp = search_fig4_quasi_periodic(settings)
    summary = dict(
        settings=settings,
        wall_time_s=wall,
        grid=dict(zeta=ZETAS, F0=F0S, b=BS, sigma=SIGMAS, fig4_Omega=FIG4_OMEGAS, fig5_b=FIG5_B),
        best=rows[:40],
        fig7_max=max(r["fig7_claims"] for r in rows),
        fig4_max=max(r["fig4_claims"] for r in rows),
        fig7_per_claim=[sum(r["fig7"][i] for r in rows) for i in range(6)],
        fig4_quasi_periodic_search=fig4_qp,
        wall_time_total_s=time.perf_counter() - t_start,
    )
    save_text(args.out, json.dumps(summary, indent=1, default=float))
    for r in rows[:15]:
        print(r)
    print("sets reproducing each Fig. 7 claim:", summary["fig7_per_claim"], "of", len(rows))
    print("Fig. 4 quasi-periodic search:", fig4_qp)
    print(f"{wall:.0f} s")


if __name__ == "__main__":
    main()
