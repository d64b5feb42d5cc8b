"""Layout of the per-member statistics array of the compiled SDOF kernel (no numba here,
so that importing gearmbs stays fast)."""

# indices into the per-member statistics array
STAT_UMIN, STAT_UMAX, STAT_USUM, STAT_USQ, STAT_FMAX, STAT_FMIN = 0, 1, 2, 3, 4, 5
STAT_SEPARATIONS, STAT_BACKSIDE, STAT_GAPSTEPS, STAT_BACKSTEPS, STAT_LOGSUM = 6, 7, 8, 9, 10
# the dynamic transmission error x = u + e (its mean e_m left out)
STAT_XMIN, STAT_XMAX, STAT_XSUM, STAT_XSQ = 11, 12, 13, 14
N_STATS = 15
