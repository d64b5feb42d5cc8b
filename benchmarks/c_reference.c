/* The batched RK4 sweep of Eq. 13 in C: the same work as gearmbs._kernel.rk4_batch.
 *
 * Same stage tables (k, right-hand side, e at the 2N stage phases, read from files the
 * benchmark writes), same operation order, same statistics and Poincare sections; lanes
 * of LANES members side by side (the loop the compiler vectorises), members spread over
 * the cores with OpenMP. Built by benchmarks/bench_sweep.py with
 *   gcc -O3 -march=native -ffp-contract=off -fopenmp
 * (no fused multiply-adds, so the results can be compared bit for bit).
 *
 * usage: c_reference DIR REPEATS   (DIR holds meta.txt, the tables and writes poinc.bin)
 */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define LANES 16

static double dz(double x, double b) {
    double c = x > -b ? x : -b;
    c = c < b ? c : b;
    return x - c;
}

static double *load(const char *dir, const char *name, size_t n) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "rb");
    if (!f) { perror(path); exit(2); }
    double *a = malloc(n * sizeof(double));
    if (fread(a, sizeof(double), n, f) != n) { fprintf(stderr, "short read %s\n", path); exit(2); }
    fclose(f);
    return a;
}

int main(int argc, char **argv) {
    if (argc < 3) { fprintf(stderr, "usage: %s DIR REPEATS\n", argv[0]); return 2; }
    const char *dir = argv[1];
    int repeats = atoi(argv[2]);
    char path[4096];
    snprintf(path, sizeof path, "%s/meta.txt", dir);
    FILE *mf = fopen(path, "r");
    if (!mf) { perror(path); return 2; }
    long B, N, n_skip, n_rec;
    if (fscanf(mf, "%ld %ld %ld %ld", &B, &N, &n_skip, &n_rec) != 4) return 2;
    fclose(mf);
    long M = 2 * N, P = n_rec / N + 1;
    double *kt = load(dir, "ktab.bin", B * M), *gt = load(dir, "gtab.bin", B * M);
    double *et = load(dir, "etab.bin", B * M), *u0 = load(dir, "u0.bin", B);
    double *du0 = load(dir, "du0.bin", B), *zeta = load(dir, "zeta.bin", B);
    double *bb = load(dir, "b.bin", B), *h = load(dir, "h.bin", B);
    double *poinc = malloc(B * P * 2 * sizeof(double));
    double *stats = malloc(B * 8 * sizeof(double));
    long groups = (B + LANES - 1) / LANES;
    for (int rep = 0; rep < repeats; rep++) {
        double t0 = omp_get_wtime();
#pragma omp parallel for schedule(dynamic)
        for (long g = 0; g < groups; g++) {
            long i0 = g * LANES, used = B - i0 < LANES ? B - i0 : LANES;
            double u[LANES], v[LANES], z2[LANES], b[LANES], hh[LANES];
            double umin[LANES], umax[LANES], usum[LANES], usq[LANES];
            double xsum[LANES], xsq[LANES], fmax[LANES], gaps[LANES];
            double *K = malloc(M * LANES * sizeof(double)), *G = malloc(M * LANES * sizeof(double));
            double *E = malloc(M * LANES * sizeof(double));
            for (int l = 0; l < LANES; l++) {
                long i = i0 + (l < used ? l : used - 1);
                for (long m = 0; m < M; m++) {
                    K[m * LANES + l] = kt[i * M + m];
                    G[m * LANES + l] = gt[i * M + m];
                    E[m * LANES + l] = et[i * M + m];
                }
                u[l] = u0[i]; v[l] = du0[i]; z2[l] = 2.0 * zeta[i]; b[l] = bb[i]; hh[l] = h[i];
                umin[l] = INFINITY; umax[l] = -INFINITY; usum[l] = usq[l] = 0.0;
                xsum[l] = xsq[l] = 0.0; fmax[l] = -INFINITY; gaps[l] = 0.0;
            }
            for (long n = 0; n <= n_skip + n_rec; n++) {
                long j = n - n_skip, m0 = 2 * (n % N);
                if (j >= 0) {
                    for (int l = 0; l < LANES; l++) {
                        double x = u[l] + E[m0 * LANES + l];
                        double force = K[m0 * LANES + l] * dz(u[l], b[l]) + z2[l] * v[l];
                        umin[l] = umin[l] < u[l] ? umin[l] : u[l];
                        umax[l] = umax[l] > u[l] ? umax[l] : u[l];
                        usum[l] += u[l]; usq[l] += u[l] * u[l];
                        xsum[l] += x; xsq[l] += x * x;
                        fmax[l] = fmax[l] > force ? fmax[l] : force;
                        gaps[l] += (u[l] <= b[l]) & (u[l] >= -b[l]);
                    }
                    if (j % N == 0)
                        for (int l = 0; l < used; l++) {
                            poinc[((i0 + l) * P + j / N) * 2] = u[l];
                            poinc[((i0 + l) * P + j / N) * 2 + 1] = v[l];
                        }
                }
                if (n == n_skip + n_rec) break;
                long m = n % N, a = 2 * m, c = 2 * m + 1, d = 2 * ((m + 1) % N);
                for (int l = 0; l < LANES; l++) {
                    double H = hh[l], half = 0.5 * H, sixth = H / 6.0, Z = z2[l], Bk = b[l];
                    double k0 = K[a * LANES + l], g0 = G[a * LANES + l], k1 = K[c * LANES + l];
                    double g1 = G[c * LANES + l], k2 = K[d * LANES + l], g2 = G[d * LANES + l];
                    double U = u[l], V = v[l];
                    double a1 = g0 - Z * V - k0 * dz(U, Bk);
                    double u2 = U + half * V, v2 = V + half * a1;
                    double a2 = g1 - Z * v2 - k1 * dz(u2, Bk);
                    double u3 = U + half * v2, v3 = V + half * a2;
                    double a3 = g1 - Z * v3 - k1 * dz(u3, Bk);
                    double u4 = U + H * v3, v4 = V + H * a3;
                    double a4 = g2 - Z * v4 - k2 * dz(u4, Bk);
                    u[l] = U + sixth * (V + 2.0 * v2 + 2.0 * v3 + v4);
                    v[l] = V + sixth * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
                }
            }
            for (int l = 0; l < used; l++) {
                double *s = stats + (i0 + l) * 8;
                s[0] = umin[l]; s[1] = umax[l]; s[2] = usum[l]; s[3] = usq[l];
                s[4] = xsum[l]; s[5] = xsq[l]; s[6] = fmax[l]; s[7] = gaps[l];
            }
            free(K); free(G); free(E);
        }
        printf("%.6f\n", omp_get_wtime() - t0);
    }
    snprintf(path, sizeof path, "%s/poinc.bin", dir);
    FILE *of = fopen(path, "wb");
    fwrite(poinc, sizeof(double), B * P * 2, of);
    fclose(of);
    snprintf(path, sizeof path, "%s/stats.bin", dir);
    of = fopen(path, "wb");
    fwrite(stats, sizeof(double), B * 8, of);
    fclose(of);
    return 0;
}
