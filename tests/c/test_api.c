/* C link test for dsm.h: calls every function of the header.
 *
 * Oracles (none of them is a value produced by dsm itself):
 * - energies: an independent C implementation of the thesis formulas below
 *   (bond ks (r - r0)^2 with ks = S sqrt(3)/4; dihedral kb (1 + cos(phi - phi0)),
 *   kb = B 2/sqrt(3), phi from atan2 of the LAMMPS/charmm cos and sin);
 * - gradients: central finite differences of dsm_model_energy;
 * - Hessians: central differences of the gradient (dsm_model_hessian_fd), the
 *   two exact methods against each other, sparse and HVP against dense;
 * - bad input: the exact status and message, outputs untouched (sentinels).
 * Exit status 0 only if every check passes. */
#include <dsm.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

/* ---- the test mesh: two triangles sharing edge 2-3, plus a third triangle 3-4-5 ---- */
enum { NNODE = 5, NDOF = 3 * NNODE, NB = 7, ND = 2 };
/* column-major nb x 3, 1-based */
static const int32_t BLIST[NB * 3] = {
    1, 1, 2, 2, 3, 3, 4, /* node 1 */
    2, 3, 3, 4, 4, 5, 5, /* node 2 */
    1, 2, 1, 2, 1, 2, 1, /* type */
};
/* column-major nd x 5: hinge (1,2,3,4) over edge 2-3, hinge (2,3,4,5) over edge 3-4 */
static const int32_t DLIST[ND * 5] = {1, 2, 2, 3, 3, 4, 4, 5, 1, 2};
static const double S[2] = {2.0, 3.5}, R0[2] = {1.0, 0.9};
static const double B[2] = {0.4, 0.7}, PHI0[2] = {0.3, -0.2};
static const double X[NDOF] = {
    0.5, 0.8, 0.1,  /* node 1 */
    0.0, 0.0, 0.0,  /* node 2 */
    1.0, 0.05, 0.0, /* node 3 */
    0.4, -0.9, 0.3, /* node 4 */
    1.3, -0.8, -0.2 /* node 5 */
};

static void sub(const double *a, const double *b, double *c) { for (int k = 0; k < 3; k++) c[k] = a[k] - b[k]; }
static void cross(const double *a, const double *b, double *c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Independent energy from the legacy formulas (README, Conventions). */
static double reference_energy(const double *x, int with_bonds, int with_dihedrals) {
    double e = 0.0;
    if (with_bonds)
        for (int n = 0; n < NB; n++) {
            const double *xi = x + 3 * (BLIST[n] - 1), *xj = x + 3 * (BLIST[n + NB] - 1);
            int t = BLIST[n + 2 * NB] - 1;
            double d[3];
            sub(xi, xj, d);
            double r = sqrt(dot(d, d));
            e += S[t] * sqrt(3.0) / 4.0 * (r - R0[t]) * (r - R0[t]);
        }
    if (with_dihedrals)
        for (int n = 0; n < ND; n++) {
            const double *p[4];
            for (int k = 0; k < 4; k++) p[k] = x + 3 * (DLIST[n + k * ND] - 1);
            int t = DLIST[n + 4 * ND] - 1;
            double vb1[3], vb2[3], vb3[3], mvb2[3], a[3], b[3];
            sub(p[0], p[1], vb1);
            sub(p[2], p[1], vb2);
            sub(p[3], p[2], vb3);
            for (int k = 0; k < 3; k++) mvb2[k] = -vb2[k];
            cross(vb1, mvb2, a);
            cross(vb3, mvb2, b);
            double na = sqrt(dot(a, a)), nb = sqrt(dot(b, b));
            double c = dot(a, b) / (na * nb);
            double s = sqrt(dot(vb2, vb2)) * dot(a, vb3) / (na * nb);
            double phi = atan2(s, c);
            e += B[t] * 2.0 / sqrt(3.0) * (1.0 + cos(phi - PHI0[t]));
        }
    return e;
}

static double max_abs_diff(const double *a, const double *b, size_t n) {
    double m = 0.0;
    for (size_t i = 0; i < n; i++) m = fmax(m, fabs(a[i] - b[i]));
    return m;
}

static DsmModel *new_model(void) {
    DsmModel *m = NULL;
    int32_t st = dsm_model_new_legacy(BLIST, NB, 3, DLIST, ND, 5, S, 2, R0, 2, B, 2, PHI0, 2, NNODE, &m);
    CHECK(st == DSM_OK && m != NULL, "dsm_model_new_legacy: %d %s", st, last_msg());
    return m;
}

/* ---- threads: many evaluations of one handle at once ---- */
typedef struct {
    const DsmModel *m;
    double e, g[NDOF], h[NDOF * NDOF];
    double *values;
    size_t nnz;
    int32_t st;
} job_t;

static void *worker(void *arg) {
    job_t *j = arg;
    j->st = 0;
    for (int rep = 0; rep < 20; rep++) {
        j->st |= dsm_model_energy_gradient(j->m, X, NDOF, &j->e, j->g, NDOF);
        j->st |= dsm_model_hessian(j->m, rep % 2, X, NDOF, j->h, NDOF * NDOF);
        j->st |= dsm_model_sparse_values(j->m, DSM_HESSIAN_FASTEST, X, NDOF, j->values, j->nnz);
    }
    return NULL;
}

static void test_handle_api(void) {
    DsmModel *m = new_model();
    size_t ndof = 0;
    CHECK(dsm_model_ndof(m, &ndof) == DSM_OK && ndof == NDOF, "ndof %zu", ndof);

    /* energy vs the independent C formulas */
    double e = 0.0, eref = reference_energy(X, 1, 1);
    CHECK(dsm_model_energy(m, X, NDOF, &e) == DSM_OK, "energy: %s", last_msg());
    CHECK(fabs(e - eref) <= 1e-13 * fabs(eref), "energy %.17g vs reference %.17g", e, eref);

    /* gradient vs central differences of the energy */
    double e2 = 0.0, g[NDOF];
    CHECK(dsm_model_energy_gradient(m, X, NDOF, &e2, g, NDOF) == DSM_OK, "energy_gradient: %s", last_msg());
    /* energy() and energy_gradient() sum in different orders: equal to rounding */
    CHECK(fabs(e2 - e) <= 1e-15 * fabs(e), "energy_gradient energy %.17g vs energy %.17g", e2, e);
    double gmax = 0.0;
    for (int i = 0; i < NDOF; i++) gmax = fmax(gmax, fabs(g[i]));
    for (int i = 0; i < NDOF; i++) {
        double xp[NDOF], ep, em, step = 1e-6;
        memcpy(xp, X, sizeof xp);
        xp[i] += step;
        dsm_model_energy(m, xp, NDOF, &ep);
        xp[i] -= 2 * step;
        dsm_model_energy(m, xp, NDOF, &em);
        double fd = (ep - em) / (2 * step);
        CHECK(fabs(fd - g[i]) <= 1e-7 * gmax, "gradient %d: %.12g vs fd %.12g", i, g[i], fd);
    }

    /* exact Hessians: both methods agree, match FD of the gradient, are symmetric */
    static double hf[NDOF * NDOF], hh[NDOF * NDOF], hd[NDOF * NDOF];
    CHECK(dsm_model_hessian(m, DSM_HESSIAN_FASTEST, X, NDOF, hf, NDOF * NDOF) == DSM_OK, "%s", last_msg());
    CHECK(dsm_model_hessian(m, DSM_HESSIAN_HYPER_DUAL, X, NDOF, hh, NDOF * NDOF) == DSM_OK, "%s", last_msg());
    CHECK(dsm_model_hessian_fd(m, X, NDOF, 1e-5, hd, NDOF * NDOF) == DSM_OK, "%s", last_msg());
    double hmax = 0.0;
    for (int i = 0; i < NDOF * NDOF; i++) hmax = fmax(hmax, fabs(hf[i]));
    CHECK(max_abs_diff(hf, hh, NDOF * NDOF) <= 1e-12 * hmax, "fastest vs hyper-dual %.3g",
          max_abs_diff(hf, hh, NDOF * NDOF));
    CHECK(max_abs_diff(hf, hd, NDOF * NDOF) <= 1e-6 * hmax, "exact vs fd %.3g", max_abs_diff(hf, hd, NDOF * NDOF));
    for (int r = 0; r < NDOF; r++)
        for (int c = 0; c < NDOF; c++)
            CHECK(fabs(hf[r + NDOF * c] - hf[c + NDOF * r]) <= 1e-14 * hmax, "asymmetric (%d,%d)", r, c);

    /* sparse Hessian (both index bases) reproduces the dense one */
    size_t nnz = 0;
    CHECK(dsm_model_sparse_nnz(m, &nnz) == DSM_OK && nnz > 0 && nnz <= NDOF * NDOF, "nnz %zu", nnz);
    int64_t colptr[NDOF + 1], colptr1[NDOF + 1];
    int64_t *rowidx = malloc(nnz * sizeof *rowidx), *rowidx1 = malloc(nnz * sizeof *rowidx1);
    double *values = malloc(nnz * sizeof *values);
    CHECK(dsm_model_sparse_pattern(m, 0, colptr, NDOF + 1, rowidx, nnz) == DSM_OK, "%s", last_msg());
    CHECK(dsm_model_sparse_pattern(m, 1, colptr1, NDOF + 1, rowidx1, nnz) == DSM_OK, "%s", last_msg());
    CHECK(dsm_model_sparse_values(m, DSM_HESSIAN_HYPER_DUAL, X, NDOF, values, nnz) == DSM_OK, "%s", last_msg());
    CHECK(colptr[0] == 0 && colptr[NDOF] == (int64_t)nnz, "col_ptr ends %lld %lld", (long long)colptr[0],
          (long long)colptr[NDOF]);
    static double dense[NDOF * NDOF];
    memset(dense, 0, sizeof dense);
    for (int c = 0; c < NDOF; c++) {
        CHECK(colptr1[c] == colptr[c] + 1, "1-based col_ptr");
        for (int64_t k = colptr[c]; k < colptr[c + 1]; k++) {
            CHECK(rowidx1[k] == rowidx[k] + 1, "1-based row_idx");
            CHECK(k == colptr[c] || rowidx[k] > rowidx[k - 1], "rows sorted in column %d", c);
            dense[rowidx[k] + NDOF * c] = values[k];
        }
    }
    CHECK(max_abs_diff(dense, hh, NDOF * NDOF) <= 1e-14 * hmax, "sparse vs dense %.3g",
          max_abs_diff(dense, hh, NDOF * NDOF));

    /* Hessian-vector product = dense H times v */
    double v[NDOF], hv[NDOF], hvref[NDOF];
    for (int i = 0; i < NDOF; i++) v[i] = sin(1.0 + i);
    for (int method = 0; method <= 1; method++) {
        CHECK(dsm_model_hvp(m, method, X, NDOF, v, NDOF, hv, NDOF) == DSM_OK, "%s", last_msg());
        for (int r = 0; r < NDOF; r++) {
            hvref[r] = 0.0;
            for (int c = 0; c < NDOF; c++) hvref[r] += hf[r + NDOF * c] * v[c];
        }
        CHECK(max_abs_diff(hv, hvref, NDOF) <= 1e-13 * hmax * NDOF, "hvp method %d", method);
    }

    /* degenerate elements: none here; node 3 moved onto node 2 makes bond 3 (2-3)
     * zero-length and both hinges (shared edge 2-3 / wing triangle 2-3-4) degenerate */
    size_t count = 99;
    CHECK(dsm_model_degenerate_count(m, X, NDOF, &count) == DSM_OK && count == 0, "count %zu", count);
    double xd[NDOF];
    memcpy(xd, X, sizeof xd);
    xd[6] = xd[3]; xd[7] = xd[4]; xd[8] = xd[5];
    CHECK(dsm_model_degenerate_count(m, xd, NDOF, &count) == DSM_OK && count == 3, "degenerate count %zu", count);
    int32_t terms[4] = {-7, -7, -7, -7};
    int64_t elems[4] = {-7, -7, -7, -7};
    size_t written = 0;
    EXPECT_ERR(dsm_model_degenerate_list(m, xd, NDOF, 1, terms, elems, 2, &written), DSM_BUFFER_TOO_SMALL,
               "cap = 2 but there are 3 degenerate elements");
    CHECK(terms[0] == -7 && elems[0] == -7 && written == 0, "outputs touched on BUFFER_TOO_SMALL");
    CHECK(dsm_model_degenerate_list(m, xd, NDOF, 1, terms, elems, 4, &written) == DSM_OK && written == 3, "%s",
          last_msg());
    CHECK(terms[0] == 1 && elems[0] == 3 && terms[1] == 2 && elems[1] == 1 && terms[2] == 2 && elems[2] == 2,
          "degenerate list (%d,%lld) (%d,%lld) (%d,%lld)", terms[0], (long long)elems[0], terms[1],
          (long long)elems[1], terms[2], (long long)elems[2]);
    /* the degenerate point still gives finite energy, gradient and Hessian */
    CHECK(dsm_model_energy_gradient(m, xd, NDOF, &e2, g, NDOF) == DSM_OK, "degenerate gradient: %s", last_msg());
    CHECK(dsm_model_hessian(m, 0, xd, NDOF, hd, NDOF * NDOF) == DSM_OK, "degenerate hessian: %s", last_msg());
    for (int i = 0; i < NDOF * NDOF; i++) CHECK(isfinite(hd[i]), "non-finite degenerate Hessian entry %d", i);

    /* threads: 4 threads on one handle give bitwise the serial results */
    pthread_t th[4];
    job_t jobs[4];
    for (int t = 0; t < 4; t++) {
        jobs[t].m = m;
        jobs[t].nnz = nnz;
        jobs[t].values = malloc(nnz * sizeof(double));
        pthread_create(&th[t], NULL, worker, &jobs[t]);
    }
    double gs[NDOF];
    dsm_model_energy_gradient(m, X, NDOF, &e2, gs, NDOF);
    dsm_model_sparse_values(m, DSM_HESSIAN_FASTEST, X, NDOF, values, nnz);
    for (int t = 0; t < 4; t++) {
        pthread_join(th[t], NULL);
        CHECK(jobs[t].st == DSM_OK, "thread %d status", t);
        CHECK(jobs[t].e == e2 && memcmp(jobs[t].g, gs, sizeof gs) == 0, "thread %d gradient differs", t);
        CHECK(memcmp(jobs[t].h, hh, sizeof hh) == 0 || memcmp(jobs[t].h, hf, sizeof hf) == 0, "thread %d hessian", t);
        CHECK(memcmp(jobs[t].values, values, nnz * sizeof(double)) == 0, "thread %d sparse values", t);
        free(jobs[t].values);
    }

    /* zero bonds and zero dihedrals are legal (NULL allowed for empty arrays) */
    DsmModel *only_d = NULL, *only_b = NULL;
    CHECK(dsm_model_new_legacy(NULL, 0, 3, DLIST, ND, 5, NULL, 0, NULL, 0, B, 2, PHI0, 2, NNODE, &only_d) == DSM_OK,
          "zero bonds: %s", last_msg());
    CHECK(dsm_model_new_legacy(BLIST, NB, 3, NULL, 0, 5, S, 2, R0, 2, NULL, 0, NULL, 0, NNODE, &only_b) == DSM_OK,
          "zero dihedrals: %s", last_msg());
    double ed = 0, eb = 0;
    dsm_model_energy(only_d, X, NDOF, &ed);
    dsm_model_energy(only_b, X, NDOF, &eb);
    CHECK(fabs(ed - reference_energy(X, 0, 1)) <= 1e-13 * fabs(eref), "dihedral-only energy");
    CHECK(fabs(eb - reference_energy(X, 1, 0)) <= 1e-13 * fabs(eref), "bond-only energy");
    dsm_model_free(only_d);
    dsm_model_free(only_b);
    dsm_model_free(NULL);

    free(rowidx);
    free(rowidx1);
    free(values);
    dsm_model_free(m);
}

/* ---- bad input: exact status and message; outputs untouched ---- */
static void test_bad_input(void) {
    DsmModel *sent = (DsmModel *)(void *)&failures; /* a recognisable non-NULL value */
    DsmModel *out = sent;
    int32_t bl[NB * 3], dl[ND * 5];
    double s[2], r0[2], b[2], phi0[2];
#define RESET()                                    \
    do {                                           \
        memcpy(bl, BLIST, sizeof bl);              \
        memcpy(dl, DLIST, sizeof dl);              \
        memcpy(s, S, sizeof s);                    \
        memcpy(r0, R0, sizeof r0);                 \
        memcpy(b, B, sizeof b);                    \
        memcpy(phi0, PHI0, sizeof phi0);           \
        out = sent;                                \
    } while (0)
#define NEW(nnode) dsm_model_new_legacy(bl, NB, 3, dl, ND, 5, s, 2, r0, 2, b, 2, phi0, 2, (nnode), &out)

    RESET(); bl[1] = 9; /* blist(2,1) */
    EXPECT_ERR(NEW(NNODE), DSM_INVALID_ARGUMENT, "blist(2,1) = 9 is outside 1..nnode = 5");
    CHECK(out == sent, "out written on failure");
    RESET(); dl[ND * 3] = 0; /* dlist(1,4) */
    EXPECT_ERR(NEW(NNODE), DSM_INVALID_ARGUMENT, "dlist(1,4) = 0 is outside 1..nnode = 5");
    RESET(); bl[2 + 2 * NB] = 3; /* blist(3,3): type 3 of 2 */
    EXPECT_ERR(NEW(NNODE), DSM_INVALID_ARGUMENT, "blist(3,3) = 3 is not a type: size(S) = 2");
    RESET(); dl[1 + 4 * ND] = 5; /* dlist(2,5) */
    EXPECT_ERR(NEW(NNODE), DSM_INVALID_ARGUMENT, "dlist(2,5) = 5 is not a type: size(B) = 2");
    RESET();
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, dl, ND, 5, s, 2, r0, 1, b, 2, phi0, 2, NNODE, &out),
               DSM_SHAPE_MISMATCH, "size(S) = 2 but size(r0_) = 1; they must match (one entry per type)");
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, dl, ND, 5, s, 2, r0, 2, b, 1, phi0, 2, NNODE, &out),
               DSM_SHAPE_MISMATCH, "size(B) = 1 but size(phi0_) = 2; they must match (one entry per type)");
    EXPECT_ERR(dsm_model_new_legacy(bl, 5, 4, dl, ND, 5, s, 2, r0, 2, b, 2, phi0, 2, NNODE, &out),
               DSM_SHAPE_MISMATCH, "size(blist, 2) = 4, expected 3");
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, dl, 2, 4, s, 2, r0, 2, b, 2, phi0, 2, NNODE, &out),
               DSM_SHAPE_MISMATCH, "size(dlist, 2) = 4, expected 5");
    EXPECT_ERR(NEW(0), DSM_INVALID_ARGUMENT, "nnode = 0 must be positive");
    EXPECT_ERR(NEW(-3), DSM_INVALID_ARGUMENT, "nnode = -3 must be positive");
    RESET(); s[1] = NAN;
    EXPECT_ERR(NEW(NNODE), DSM_NON_FINITE, "S(2) = NaN is not finite");
    RESET(); phi0[0] = INFINITY;
    EXPECT_ERR(NEW(NNODE), DSM_NON_FINITE, "phi0_(1) = inf is not finite");
    RESET(); r0[0] = -INFINITY;
    EXPECT_ERR(NEW(NNODE), DSM_NON_FINITE, "r0_(1) = -inf is not finite");
    RESET(); b[1] = NAN;
    EXPECT_ERR(NEW(NNODE), DSM_NON_FINITE, "B(2) = NaN is not finite");
    EXPECT_ERR(dsm_model_new_legacy(NULL, NB, 3, dl, ND, 5, s, 2, r0, 2, b, 2, phi0, 2, NNODE, &out),
               DSM_NULL_POINTER, "blist is NULL");
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, dl, ND, 5, s, 2, r0, 2, b, 2, phi0, 2, NNODE, NULL),
               DSM_NULL_POINTER, "out is NULL");
    CHECK(out == sent, "out written on failure");

    /* evaluation with bad coordinates / lengths / pointers / methods */
    DsmModel *m = new_model();
    double x[NDOF], e = SENTINEL, g[NDOF];
    static double h[NDOF * NDOF];
    memcpy(x, X, sizeof x);
    x[4] = NAN; /* x(5) */
    fill(g, NDOF);
    fill(h, NDOF * NDOF);
    EXPECT_ERR(dsm_model_energy(m, x, NDOF, &e), DSM_NON_FINITE, "x(5) = NaN is not finite");
    EXPECT_ERR(dsm_model_energy_gradient(m, x, NDOF, &e, g, NDOF), DSM_NON_FINITE, "x(5) = NaN is not finite");
    EXPECT_ERR(dsm_model_hessian(m, 0, x, NDOF, h, NDOF * NDOF), DSM_NON_FINITE, "x(5) = NaN is not finite");
    x[4] = INFINITY;
    EXPECT_ERR(dsm_model_hessian_fd(m, x, NDOF, 1e-5, h, NDOF * NDOF), DSM_NON_FINITE, "x(5) = inf is not finite");
    memcpy(x, X, sizeof x);
    EXPECT_ERR(dsm_model_energy_gradient(m, x, NDOF - 1, &e, g, NDOF), DSM_SHAPE_MISMATCH,
               "x has 14 entries, expected ndof = 3 * nnode = 15");
    EXPECT_ERR(dsm_model_energy_gradient(m, x, NDOF, &e, g, NDOF + 1), DSM_SHAPE_MISMATCH,
               "gradient has 16 entries, expected ndof = 15");
    EXPECT_ERR(dsm_model_hessian(m, 0, x, NDOF, h, NDOF), DSM_SHAPE_MISMATCH,
               "h has 15 entries, expected ndof * ndof = 225");
    EXPECT_ERR(dsm_model_hessian(m, 7, x, NDOF, h, NDOF * NDOF), DSM_INVALID_ARGUMENT,
               "method = 7 is not a Hessian method (0 = DSM_HESSIAN_FASTEST, 1 = DSM_HESSIAN_HYPER_DUAL)");
    EXPECT_ERR(dsm_model_hessian_fd(m, x, NDOF, 0.0, h, NDOF * NDOF), DSM_INVALID_ARGUMENT,
               "eps = 0 must be positive and finite");
    EXPECT_ERR(dsm_model_energy(m, NULL, NDOF, &e), DSM_NULL_POINTER, "x is NULL");
    EXPECT_ERR(dsm_model_energy(m, x, NDOF, NULL), DSM_NULL_POINTER, "e is NULL");
    EXPECT_ERR(dsm_model_energy(NULL, x, NDOF, &e), DSM_NULL_POINTER, "model is NULL");
    int64_t cp[NDOF + 1], ri[4];
    EXPECT_ERR(dsm_model_sparse_pattern(m, 2, cp, NDOF + 1, ri, 4), DSM_INVALID_ARGUMENT,
               "index_base = 2 must be 0 or 1");
    CHECK(e == SENTINEL && untouched(g, NDOF) && untouched(h, NDOF * NDOF), "outputs touched on failure");
    dsm_model_free(m);

    /* the message query: length, truncation, clearing on success */
    EXPECT_ERR(dsm_model_energy(NULL, x, NDOF, &e), DSM_NULL_POINTER, "model is NULL");
    char small[6] = "xxxxx";
    size_t need = dsm_last_error_message(NULL, 0);
    CHECK(need == strlen("model is NULL"), "needed length %zu", need);
    CHECK(dsm_last_error_message(small, sizeof small) == need && strcmp(small, "model") == 0, "truncated \"%s\"",
          small);
    size_t nd = 0;
    m = new_model();
    CHECK(dsm_model_ndof(m, &nd) == DSM_OK && dsm_last_error_message(NULL, 0) == 0, "message not cleared");
    dsm_model_free(m);
    CHECK(strcmp(dsm_status_name(DSM_NON_FINITE), "DSM_NON_FINITE") == 0 &&
              strcmp(dsm_status_name(12345), "DSM_UNKNOWN_STATUS") == 0,
          "status names");
}

/* ---- the global-state (Fortran) calls ---- */
static void test_legacy(void) {
    double x[NDOF], e = SENTINEL, v[NDOF];
    static double h[NDOF * NDOF], hm[NDOF * NDOF];
    memcpy(x, X, sizeof x);
    fill(v, NDOF);
    fill(h, NDOF * NDOF);
    size_t n = 77;
    const char *noinit = "no model: call init (C: dsm_legacy_init) first";
    EXPECT_ERR(dsm_legacy_compev(x, NDOF, &e, v, NDOF), DSM_NOT_INITIALIZED, noinit);
    EXPECT_ERR(dsm_legacy_comph(x, NDOF, h, NDOF * NDOF), DSM_NOT_INITIALIZED, noinit);
    EXPECT_ERR(dsm_legacy_comphdiff(x, NDOF, h, NDOF * NDOF), DSM_NOT_INITIALIZED, noinit);
    EXPECT_ERR(dsm_legacy_compe(x, NDOF, &e), DSM_NOT_INITIALIZED, noinit);
    EXPECT_ERR(dsm_legacy_ndof(&n), DSM_NOT_INITIALIZED, noinit);
    CHECK(e == SENTINEL && untouched(v, NDOF) && untouched(h, NDOF * NDOF) && n == 77, "outputs touched before init");

    /* init with a smaller mesh first (first triangle only), then re-init with the full one */
    static const int32_t bl3[3 * 3] = {1, 1, 2, 2, 3, 3, 1, 1, 1};
    CHECK(dsm_legacy_init(bl3, 3, 3, NULL, 0, 5, S, 2, R0, 2, NULL, 0, NULL, 0, 3) == DSM_OK, "%s", last_msg());
    CHECK(dsm_legacy_ndof(&n) == DSM_OK && n == 9, "ndof after first init %zu", n);
    CHECK(dsm_legacy_init(BLIST, NB, 3, DLIST, ND, 5, S, 2, R0, 2, B, 2, PHI0, 2, NNODE) == DSM_OK, "%s", last_msg());
    /* a failed init keeps the previous model */
    EXPECT_ERR(dsm_legacy_init(BLIST, NB, 3, DLIST, ND, 5, S, 2, R0, 2, B, 2, PHI0, 2, 0), DSM_INVALID_ARGUMENT,
               "nnode = 0 must be positive");
    CHECK(dsm_legacy_ndof(&n) == DSM_OK && n == NDOF, "ndof after failed re-init %zu", n);

    DsmModel *m = new_model();
    double em, gm[NDOF];
    dsm_model_energy_gradient(m, X, NDOF, &em, gm, NDOF);
    CHECK(dsm_legacy_compev(x, NDOF, &e, v, NDOF) == DSM_OK && e == em && memcmp(v, gm, sizeof v) == 0,
          "compev vs handle: %s", last_msg());
    double e1 = 0;
    double eh = 0;
    dsm_model_energy(m, X, NDOF, &eh);
    CHECK(dsm_legacy_compe(x, NDOF, &e1) == DSM_OK && e1 == eh, "compe vs handle energy");
    dsm_model_hessian(m, 0, X, NDOF, hm, NDOF * NDOF);
    CHECK(dsm_legacy_comph(x, NDOF, h, NDOF * NDOF) == DSM_OK && memcmp(h, hm, sizeof h) == 0, "comph vs handle");
    dsm_model_hessian_fd(m, X, NDOF, 1e-5, hm, NDOF * NDOF);
    CHECK(dsm_legacy_comphdiff(x, NDOF, h, NDOF * NDOF) == DSM_OK && memcmp(h, hm, sizeof h) == 0,
          "comphdiff vs handle fd with eps 1e-5");
    size_t nnz = 0, nnzm = 0;
    dsm_model_sparse_nnz(m, &nnzm);
    CHECK(dsm_legacy_sparse_nnz(&nnz) == DSM_OK && nnz == nnzm, "legacy nnz");
    int64_t cp[NDOF + 1], *ri = malloc(nnz * sizeof *ri);
    double *val = malloc(nnz * sizeof *val), *valm = malloc(nnz * sizeof *valm);
    CHECK(dsm_legacy_sparse_pattern(1, cp, NDOF + 1, ri, nnz) == DSM_OK && cp[0] == 1, "legacy pattern");
    CHECK(dsm_legacy_sparse_values(x, NDOF, val, nnz) == DSM_OK, "legacy values");
    dsm_model_sparse_values(m, 0, X, NDOF, valm, nnz);
    CHECK(memcmp(val, valm, nnz * sizeof *val) == 0, "legacy sparse values vs handle");
    double p[NDOF], hp[NDOF], hpm[NDOF];
    for (int i = 0; i < NDOF; i++) p[i] = cos(0.3 * i);
    dsm_model_hvp(m, 0, X, NDOF, p, NDOF, hpm, NDOF);
    CHECK(dsm_legacy_hvp(x, NDOF, p, NDOF, hp, NDOF) == DSM_OK && memcmp(hp, hpm, sizeof hp) == 0, "legacy hvp");
    size_t cnt = 9;
    CHECK(dsm_legacy_degenerate_count(x, NDOF, &cnt) == DSM_OK && cnt == 0, "legacy degenerate count");
    free(ri);
    free(val);
    free(valm);
    dsm_model_free(m);

    CHECK(dsm_legacy_free() == DSM_OK, "free");
    EXPECT_ERR(dsm_legacy_compev(x, NDOF, &e, v, NDOF), DSM_NOT_INITIALIZED, noinit);
}

/* dsm_element_membrane on an isotropically stretched triangle (x = (1+s) X),
 * analytic oracle: strain eps = ((1+s)^2 - 1)/2 on both axes, so
 * W = Y/2 [(1-nu) 2 eps^2 + nu 4 eps^2] = Y (1+nu) eps^2 with Y = E t/(1-nu^2),
 * and E = A W. The gradient is checked through dE/ds = sum_i g_i X_i. */
static void test_element(void) {
    const double rest[9] = {0, 0, 0, 1.3, 0, 0, 0.4, 0.9, 0};
    const double s = 0.01, young = 7.0, nu = 0.3, t = 0.05;
    double x[9], g[9], e = -1.0;
    for (int k = 0; k < 9; k++) x[k] = (1.0 + s) * rest[k];
    CHECK(dsm_element_membrane(rest, 9, x, 9, young, nu, t, &e, g, 9) == DSM_OK, "element: %s", last_msg());
    const double eps = ((1.0 + s) * (1.0 + s) - 1.0) / 2.0, area = 0.5 * 1.3 * 0.9;
    const double want = area * young * t / (1.0 - nu * nu) * (1.0 + nu) * eps * eps;
    CHECK(fabs(e - want) <= 1e-13 * want, "membrane energy %.17g, analytic %.17g", e, want);
    /* dE/ds = sum_i g_i X_i, and E = A Y (1+nu) eps^2 gives dE/ds = 2 A Y (1+nu) eps (1+s) */
    double dg = 0.0;
    for (int k = 0; k < 9; k++) dg += g[k] * rest[k];
    const double dwant = 2.0 * want / eps * (1.0 + s);
    CHECK(fabs(dg - dwant) <= 1e-12 * dwant, "membrane dE/ds %.17g, analytic %.17g", dg, dwant);
    double e2 = 42.0;
    CHECK(dsm_element_hinge(rest, 9, x, 9, young, nu, t, &e2, NULL, 0) == DSM_SHAPE_MISMATCH && e2 == 42.0,
          "hinge with 9 coordinates: %s", last_msg());
}

int main(void) {
    test_legacy(); /* first: it checks the calls before any init */
    test_element();
    test_handle_api();
    test_bad_input();
    printf("test_api: %d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
