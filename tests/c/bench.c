/* Timing table of the C ABI (not a test): `make bench-ffi`.
 * A flat triangular lattice (equilateral, edge 1, rest lengths 1, flat rest
 * hinges) perturbed out of plane, at about 1k, 10k and 100k nodes. For each
 * call: wall time per call and per element (bonds + dihedrals), best of
 * several repetitions. The dense Hessian only at the smallest size. */
#include <dsm.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

typedef struct {
    int nnode, nb, nd;
    int32_t *bl, *dl;
    double *x;
} lattice_t;

static int id(int i, int j, int nx) { return j * (nx + 1) + i + 1; }

static lattice_t lattice(int nx, int ny) {
    lattice_t L;
    L.nnode = (nx + 1) * (ny + 1);
    int nbmax = 3 * nx * ny + nx + ny, ndmax = 3 * nx * ny;
    int32_t *b = malloc(sizeof(int32_t) * 3 * nbmax), *d = malloc(sizeof(int32_t) * 5 * ndmax);
    int nb = 0, nd = 0;
#define BOND(a, c, t) (b[3 * nb] = (a), b[3 * nb + 1] = (c), b[3 * nb + 2] = (t), nb++)
#define HINGE(p, q, r, s) (d[5 * nd] = (p), d[5 * nd + 1] = (q), d[5 * nd + 2] = (r), d[5 * nd + 3] = (s), d[5 * nd + 4] = 1, nd++)
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            if (i < nx) BOND(id(i, j, nx), id(i + 1, j, nx), 1);
            if (j < ny) BOND(id(i, j, nx), id(i, j + 1, nx), 1);
            if (i < nx && j < ny) BOND(id(i + 1, j, nx), id(i, j + 1, nx), 1);
            if (i < nx && j > 0 && j < ny) HINGE(id(i, j + 1, nx), id(i, j, nx), id(i + 1, j, nx), id(i + 1, j - 1, nx));
            if (j < ny && i >= 1 && i <= nx - 1) HINGE(id(i + 1, j, nx), id(i, j, nx), id(i, j + 1, nx), id(i - 1, j + 1, nx));
            if (i < nx && j < ny) HINGE(id(i, j, nx), id(i + 1, j, nx), id(i, j + 1, nx), id(i + 1, j + 1, nx));
        }
    /* row-major (element, column) -> column-major (Fortran) lists */
    L.bl = malloc(sizeof(int32_t) * 3 * nb);
    L.dl = malloc(sizeof(int32_t) * 5 * nd);
    for (int e = 0; e < nb; e++) for (int c = 0; c < 3; c++) L.bl[e + nb * c] = b[3 * e + c];
    for (int e = 0; e < nd; e++) for (int c = 0; c < 5; c++) L.dl[e + nd * c] = d[5 * e + c];
    free(b);
    free(d);
    L.nb = nb;
    L.nd = nd;
    L.x = malloc(sizeof(double) * 3 * L.nnode);
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            double *p = L.x + 3 * (id(i, j, nx) - 1);
            p[0] = i + 0.5 * j;
            p[1] = j * sqrt(3.0) / 2;
            p[2] = 0.05 * sin(0.3 * i) * cos(0.2 * j);
        }
    return L;
}

#define TIME(label, reps, call)                                                         \
    do {                                                                                \
        double best = 1e30;                                                             \
        for (int r_ = 0; r_ < (reps); r_++) {                                           \
            double t0_ = now();                                                         \
            int32_t st_ = (call);                                                       \
            double t_ = now() - t0_;                                                    \
            if (st_ != DSM_OK) { fprintf(stderr, "%s failed: %d\n", label, st_); exit(1); } \
            if (t_ < best) best = t_;                                                   \
        }                                                                               \
        printf("| %7d | %8d | %-26s | %12.3f | %10.1f |\n", L.nnode, L.nb + L.nd, label, 1e3 * best, \
               1e9 * best / (L.nb + L.nd));                                             \
    } while (0)

int main(void) {
    const int sizes[3][2] = {{31, 31}, {99, 99}, {315, 315}};
    double S = 2.0, R0 = 1.0, B = 0.5, PHI0 = 0.0;
    printf("| nnode   | elements | call                       | ms per call  | ns per el. |\n");
    printf("|---------|----------|----------------------------|--------------|------------|\n");
    for (int k = 0; k < 3; k++) {
        lattice_t L = lattice(sizes[k][0], sizes[k][1]);
        size_t n = 3 * (size_t)L.nnode, nnz = 0;
        DsmModel *m = NULL;
        double t0 = now();
        if (dsm_model_new_legacy(L.bl, L.nb, 3, L.dl, L.nd, 5, &S, 1, &R0, 1, &B, 1, &PHI0, 1, L.nnode, &m)) return 1;
        printf("| %7d | %8d | %-26s | %12.3f | %10.1f |\n", L.nnode, L.nb + L.nd, "dsm_model_new_legacy",
               1e3 * (now() - t0), 1e9 * (now() - t0) / (L.nb + L.nd));
        double e, *g = malloc(sizeof(double) * n), *v = malloc(sizeof(double) * n), *hv = malloc(sizeof(double) * n);
        for (size_t i = 0; i < n; i++) v[i] = cos(0.1 * i);
        int reps = k < 2 ? 20 : 5, hreps = k == 0 ? 5 : 1; /* Hessians are slow: fewer repetitions */
        TIME("dsm_model_energy", reps, dsm_model_energy(m, L.x, n, &e));
        TIME("dsm_model_energy_gradient", reps, dsm_model_energy_gradient(m, L.x, n, &e, g, n));
        TIME("dsm_model_hvp", hreps, dsm_model_hvp(m, DSM_HESSIAN_FASTEST, L.x, n, v, n, hv, n));
        dsm_model_sparse_nnz(m, &nnz);
        double *val = malloc(sizeof(double) * nnz);
        TIME("dsm_model_sparse_values", hreps, dsm_model_sparse_values(m, DSM_HESSIAN_FASTEST, L.x, n, val, nnz));
        TIME("  (hyper-dual)", hreps, dsm_model_sparse_values(m, DSM_HESSIAN_HYPER_DUAL, L.x, n, val, nnz));
        if (k == 0) {
            double *h = malloc(sizeof(double) * n * n);
            TIME("dsm_model_hessian (dense)", 5, dsm_model_hessian(m, DSM_HESSIAN_FASTEST, L.x, n, h, n * n));
            TIME("dsm_model_hessian_fd", 1, dsm_model_hessian_fd(m, L.x, n, 1e-5, h, n * n));
            free(h);
        }
        free(val);
        free(g);
        free(v);
        free(hv);
        dsm_model_free(m);
        free(L.bl);
        free(L.dl);
        free(L.x);
    }
    return 0;
}
