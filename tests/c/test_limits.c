/* Hostile-caller tests of dsm.h (issue 15): shape and size arguments are
 * checked before any caller memory is read, sizes are bounded, a success never
 * carries NaN, and no output is written by a failing call.
 *
 * tests/c/run.sh builds this program with -fsanitize=address: every buffer
 * below is malloc'ed with exactly the size a correct caller would pass, so a
 * read past it (e.g. copying rows * cols entries before checking cols) is a
 * heap-buffer-overflow report and a failed run.
 *
 * `test_limits --oom` runs only the allocation-failure checks; run.sh runs it
 * without ASan under `ulimit -v` (a memory cap), where a model of 715827882
 * nodes has no room for its sparse pattern.
 *
 * Oracles: the statuses and messages the header documents; "untouched" means
 * the sentinel values are still there. Exit status 0 only if every check passes. */
#include <dsm.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

/* Two triangles (1,2,3), (2,4,3) sharing edge 2-3: 5 bonds, 1 dihedral, one type each. */
enum { NNODE = 4, NDOF = 12, NB = 5, ND = 1 };
static const int32_t BLIST[NB * 3] = {1, 2, 3, 2, 4, /**/ 2, 3, 1, 4, 3, /**/ 1, 1, 1, 1, 1};
static const int32_t DLIST[ND * 5] = {1, 2, 3, 4, 1};
static const double S1[1] = {2.0}, R01[1] = {1.0}, B1[1] = {0.5}, PHI01[1] = {0.0};
static const double X[NDOF] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0.1};

/* A heap copy of exactly n ints / doubles (ASan catches any read past it). */
static int32_t *heap_ints(const int32_t *src, size_t n) {
    int32_t *p = malloc(n * sizeof *p);
    memcpy(p, src, n * sizeof *p);
    return p;
}
static double *heap_doubles(const double *src, size_t n) {
    double *p = malloc(n * sizeof *p);
    memcpy(p, src, n * sizeof *p);
    return p;
}

static DsmModel *good_model(void) {
    DsmModel *m = NULL;
    int32_t st = dsm_model_new_legacy(BLIST, NB, 3, DLIST, ND, 5, S1, 1, R01, 1, B1, 1, PHI01, 1,
                                      NNODE, &m);
    CHECK(st == DSM_OK && m, "good model: %s", last_msg());
    return m;
}

/* Item 1: every shape argument is checked before the arrays are read. */
static void shapes_before_reads(void) {
    int32_t *bl = heap_ints(BLIST, NB * 3); /* a 5 x 3 buffer */
    int32_t *dl = heap_ints(DLIST, ND * 5);
    double *s = heap_doubles(S1, 1), *r0 = heap_doubles(R01, 1), *b = heap_doubles(B1, 1),
           *phi0 = heap_doubles(PHI01, 1);
    DsmModel *m = (DsmModel *)0x1; /* sentinel: must stay untouched */
    /* 5 rows x 4 columns for a 5 x 3 buffer: reading 20 ints would overflow */
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 4, dl, ND, 5, s, 1, r0, 1, b, 1, phi0, 1, NNODE, &m),
               DSM_SHAPE_MISMATCH, "size(blist, 2) = 4, expected 3");
    EXPECT_ERR(dsm_legacy_init(bl, NB, 4, dl, ND, 5, s, 1, r0, 1, b, 1, phi0, 1, NNODE),
               DSM_SHAPE_MISMATCH, "size(blist, 2) = 4, expected 3");
    /* 1 row x 10^6 columns (was a segfault) */
    EXPECT_ERR(dsm_model_new_legacy(bl, 1, 1000000, dl, ND, 5, s, 1, r0, 1, b, 1, phi0, 1, NNODE, &m),
               DSM_SHAPE_MISMATCH, "size(blist, 2) = 1000000, expected 3");
    /* dlist_cols = SIZE_MAX (was a "capacity overflow" panic) */
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, dl, ND, SIZE_MAX, s, 1, r0, 1, b, 1, phi0, 1, NNODE, &m),
               DSM_SHAPE_MISMATCH, "size(dlist, 2) = 18446744073709551615, expected 5");
    EXPECT_ERR(dsm_legacy_init(bl, NB, 3, dl, ND, SIZE_MAX, s, 1, r0, 1, b, 1, phi0, 1, NNODE),
               DSM_SHAPE_MISMATCH, "size(dlist, 2) = 18446744073709551615, expected 5");
    /* rows * cols that no array can have */
    EXPECT_ERR(dsm_model_new_legacy(bl, SIZE_MAX / 3 + 1, 3, dl, ND, 5, s, 1, r0, 1, b, 1, phi0, 1,
                                    NNODE, &m),
               DSM_SHAPE_MISMATCH, "size(blist, 1) = 6148914691236517206 is larger than any array can be");
    /* size(r0_) = 3 with a 1-entry buffer: rejected before r0 is read */
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, dl, ND, 5, s, 1, r0, 3, b, 1, phi0, 1, NNODE, &m),
               DSM_SHAPE_MISMATCH, "size(S) = 1 but size(r0_) = 3; they must match (one entry per type)");
    CHECK(m == (DsmModel *)0x1, "out written on failure");

    /* evaluation calls: lengths are checked before a slice is formed */
    DsmModel *g = good_model();
    double *x = heap_doubles(X, NDOF);
    double e = SENTINEL, grad[NDOF + 1];
    fill(grad, NDOF + 1);
    EXPECT_ERR(dsm_model_energy(g, x, NDOF + 1, &e), DSM_SHAPE_MISMATCH,
               "x has 13 entries, expected ndof = 3 * nnode = 12");
    EXPECT_ERR(dsm_model_energy(g, x, SIZE_MAX, &e), DSM_SHAPE_MISMATCH,
               "x has 18446744073709551615 entries, expected ndof = 3 * nnode = 12");
    EXPECT_ERR(dsm_model_energy_gradient(g, x, NDOF, &e, grad, NDOF + 1), DSM_SHAPE_MISMATCH,
               "gradient has 13 entries, expected ndof = 12");
    double *h = malloc(NDOF * NDOF * sizeof *h);
    fill(h, NDOF * NDOF);
    EXPECT_ERR(dsm_model_hessian(g, DSM_HESSIAN_FASTEST, x, NDOF, h, NDOF * NDOF + 1),
               DSM_SHAPE_MISMATCH, "h has 145 entries, expected ndof * ndof = 144");
    CHECK(e == SENTINEL && untouched(grad, NDOF + 1) && untouched(h, NDOF * NDOF),
          "outputs written on a shape error");
    free(h);
    free(x);
    dsm_model_free(g);
    free(bl), free(dl), free(s), free(r0), free(b), free(phi0);
}

/* Item 2: nnode is bounded so that ndof = 3 * nnode fits a 32-bit integer. */
static void nnode_is_bounded(void) {
    DsmModel *m = (DsmModel *)0x1;
    EXPECT_ERR(dsm_model_new_legacy(NULL, 0, 3, NULL, 0, 5, NULL, 0, NULL, 0, NULL, 0, NULL, 0,
                                    INT64_C(6148914691236517206), &m),
               DSM_INVALID_ARGUMENT,
               "nnode = 6148914691236517206 is too large: at most 715827882, so that ndof = 3 * nnode fits a 32-bit integer");
    EXPECT_ERR(dsm_legacy_init(NULL, 0, 3, NULL, 0, 5, NULL, 0, NULL, 0, NULL, 0, NULL, 0,
                               INT64_C(100000000000)),
               DSM_INVALID_ARGUMENT,
               "nnode = 100000000000 is too large: at most 715827882, so that ndof = 3 * nnode fits a 32-bit integer");
    /* the Fortran init's overflow case (3 * 800000000 > 2^31 - 1) */
    EXPECT_ERR(dsm_legacy_init(NULL, 0, 3, NULL, 0, 5, NULL, 0, NULL, 0, NULL, 0, NULL, 0,
                               INT64_C(800000000)),
               DSM_INVALID_ARGUMENT,
               "nnode = 800000000 is too large: at most 715827882, so that ndof = 3 * nnode fits a 32-bit integer");
    CHECK(m == (DsmModel *)0x1, "out written on failure");
    /* the bound itself is accepted, and its ndof fits an int32 */
    int32_t st = dsm_model_new_legacy(NULL, 0, 3, NULL, 0, 5, NULL, 0, NULL, 0, NULL, 0, NULL, 0,
                                      INT64_C(715827882), &m);
    size_t ndof = 0;
    CHECK(st == DSM_OK && dsm_model_ndof(m, &ndof) == DSM_OK && ndof == 2147483646u &&
              ndof <= (size_t)INT32_MAX,
          "nnode = 715827882: %d %s, ndof %zu", st, last_msg(), ndof);
    if (st == DSM_OK) dsm_model_free(m);
}

/* Item 3: an output-producing call never returns NaN with DSM_OK. */
static void no_nan_through_success(void) {
    DsmModel *m = good_model();
    DsmProblem *p = NULL;
    CHECK(dsm_problem_new(m, X, NDOF, &p) == DSM_OK, "problem: %s", last_msg());
    const double c[3] = {0.3, 0.3, 0.5};
    CHECK(dsm_problem_set_indenter(p, c, 1e5, 1e300) == DSM_OK, "indenter: %s", last_msg());
    double f[3];
    fill(f, 3);
    EXPECT_ERR(dsm_problem_indenter_force(p, X, NDOF, f), DSM_NON_FINITE,
               "indenter force (x, y, z) = (NaN, NaN, -inf) is not finite (overflow: the indenter's K or radius is too large for these coordinates)");
    CHECK(untouched(f, 3), "f written on failure");
    double e = SENTINEL, g[NDOF];
    fill(g, NDOF);
    int32_t st = dsm_problem_energy_gradient(p, X, NDOF, &e, g);
    CHECK(st == DSM_NON_FINITE && e == SENTINEL && untouched(g, NDOF),
          "energy_gradient: %d %s", st, last_msg());
    dsm_problem_free(p);
    dsm_model_free(m);
}

/* Item 4: a call with several outputs checks all of them before writing any. */
static void no_partial_outputs(void) {
    /* the two-triangle mesh of the model above */
    const int32_t tri[6] = {1, 2, 2, 4, 3, 3};
    size_t nbond = 0, nbt = 0, ndih = 0, ndt = 0;
    CHECK(dsm_build_topology_sizes(tri, 6, X, NDOF, -1, -1, 0, &nbond, &nbt, &ndih, &ndt) == DSM_OK &&
              nbond == 5 && ndih == 1,
          "sizes: %s", last_msg());
    size_t sz[4] = {777, 777, 777, 777};
    EXPECT_ERR(dsm_build_topology_sizes(tri, 6, X, NDOF, -1, -1, 0, &sz[0], &sz[1], &sz[2], NULL),
               DSM_NULL_POINTER, "ndihedral_type is NULL");
    CHECK(sz[0] == 777 && sz[1] == 777 && sz[2] == 777, "sizes written on failure");

    int32_t *bl = malloc(3 * nbond * sizeof *bl), *dl = malloc(5 * ndih * sizeof *dl);
    double s[5], r0[5], b[1], phi0[2];
    for (size_t i = 0; i < 3 * nbond; i++) bl[i] = -7;
    for (size_t i = 0; i < 5 * ndih; i++) dl[i] = -7;
    fill(s, 5), fill(r0, 5), fill(b, 1), fill(phi0, 2);
    /* NULL dlist: blist used to be written before the NULL was seen */
    EXPECT_ERR(dsm_build_topology(tri, 6, X, NDOF, 100, 0.3, 0.1, -1, -1, 0, bl, 3 * nbond, NULL,
                                  5 * ndih, s, nbt, r0, nbt, b, ndt, phi0, ndt),
               DSM_NULL_POINTER, "dlist is NULL");
    /* a misaligned phi0 (the last output) */
    double *bad = (double *)((char *)phi0 + 1);
    EXPECT_ERR(dsm_build_topology(tri, 6, X, NDOF, 100, 0.3, 0.1, -1, -1, 0, bl, 3 * nbond, dl,
                                  5 * ndih, s, nbt, r0, nbt, b, ndt, bad, ndt),
               DSM_INVALID_ARGUMENT, "phi0_ is not aligned");
    int ok = 1;
    for (size_t i = 0; i < 3 * nbond; i++) ok &= bl[i] == -7;
    for (size_t i = 0; i < 5 * ndih; i++) ok &= dl[i] == -7;
    CHECK(ok && untouched(s, nbt) && untouched(r0, nbt) && untouched(b, ndt), "partial output");
    free(bl), free(dl);

    DsmModel *m = good_model();
    double e = SENTINEL, g[NDOF];
    fill(g, NDOF);
    EXPECT_ERR(dsm_model_energy_gradient(m, X, NDOF, NULL, g, NDOF), DSM_NULL_POINTER, "e is NULL");
    CHECK(untouched(g, NDOF), "g written when e is NULL");
    int32_t terms[4] = {-7, -7, -7, -7};
    int64_t elems[4] = {-7, -7, -7, -7};
    double flat[NDOF];
    memcpy(flat, X, sizeof flat);
    flat[3] = flat[6] = 0.0, flat[4] = flat[7] = 0.0; /* nodes 2 and 3 coincide: degenerate */
    EXPECT_ERR(dsm_model_degenerate_list(m, flat, NDOF, 1, terms, elems, 4, NULL), DSM_NULL_POINTER,
               "count is NULL");
    CHECK(terms[0] == -7 && elems[0] == -7, "degenerate list written when count is NULL");
    double xo[NDOF];
    fill(xo, NDOF);
    EXPECT_ERR(dsm_model_minimize(m, DSM_MIN_LBFGS, NULL, X, NDOF, xo, NULL), DSM_NULL_POINTER,
               "res is NULL");
    CHECK(untouched(xo, NDOF), "x_out written when res is NULL");
    DsmProblem *p = NULL;
    CHECK(dsm_problem_new(m, X, NDOF, &p) == DSM_OK, "problem: %s", last_msg());
    double low[2];
    fill(low, 2);
    EXPECT_ERR(dsm_saddle_check(p, X, NDOF, NULL, low, 2), DSM_NULL_POINTER, "negative is NULL");
    CHECK(untouched(low, 2), "lowest written when negative is NULL");
    (void)e;
    dsm_problem_free(p);
    dsm_model_free(m);
}

/* Accepted-but-meaningless input, now rejected naming the 1-based entry. */
static void meaningless_elements(void) {
    int32_t bl[NB * 3], dl[ND * 5];
    double neg[1] = {-1.0};
    DsmModel *m = (DsmModel *)0x1;
    memcpy(bl, BLIST, sizeof bl);
    bl[NB + 3] = bl[3]; /* blist(4,2) = blist(4,1) = 2 */
    EXPECT_ERR(dsm_model_new_legacy(bl, NB, 3, DLIST, ND, 5, S1, 1, R01, 1, B1, 1, PHI01, 1, NNODE, &m),
               DSM_INVALID_ARGUMENT, "blist(4,2) = 2 repeats blist(4,1): a bond needs two different nodes");
    memcpy(dl, DLIST, sizeof dl);
    dl[3] = 1; /* dlist(1,4) = dlist(1,1) */
    EXPECT_ERR(dsm_model_new_legacy(BLIST, NB, 3, dl, ND, 5, S1, 1, R01, 1, B1, 1, PHI01, 1, NNODE, &m),
               DSM_INVALID_ARGUMENT, "dlist(1,4) = 1 repeats dlist(1,1): a dihedral needs four different nodes");
    EXPECT_ERR(dsm_model_new_legacy(BLIST, NB, 3, DLIST, ND, 5, neg, 1, R01, 1, B1, 1, PHI01, 1, NNODE, &m),
               DSM_INVALID_ARGUMENT, "S(1) = -1 is negative: a 2-D Young's modulus must be >= 0");
    EXPECT_ERR(dsm_legacy_init(BLIST, NB, 3, DLIST, ND, 5, S1, 1, neg, 1, B1, 1, PHI01, 1, NNODE),
               DSM_INVALID_ARGUMENT, "r0_(1) = -1 is negative: a rest length must be >= 0");
    EXPECT_ERR(dsm_model_new_legacy(BLIST, NB, 3, DLIST, ND, 5, S1, 1, R01, 1, neg, 1, PHI01, 1, NNODE, &m),
               DSM_INVALID_ARGUMENT, "B(1) = -1 is negative: a bending rigidity must be >= 0");
    CHECK(m == (DsmModel *)0x1, "out written on failure");
}

/* hessian_fd: a step below the rounding of x is rejected, h untouched. */
static void fd_step_below_rounding(void) {
    DsmModel *m = good_model();
    double h[NDOF * NDOF];
    fill(h, NDOF * NDOF);
    EXPECT_ERR(dsm_model_hessian_fd(m, X, NDOF, 5e-324, h, NDOF * NDOF), DSM_INVALID_ARGUMENT,
               "eps = 5e-324 is below the rounding of x[3] = 1e0: x \xc2\xb1 eps == x");
    CHECK(untouched(h, NDOF * NDOF), "h written on failure");
    CHECK(dsm_model_hessian_fd(m, X, NDOF, 1e-5, h, NDOF * NDOF) == DSM_OK, "eps 1e-5: %s", last_msg());
    dsm_model_free(m);
}

/* An unreachable gradient tolerance with unlimited iterations stops at the
 * rounding floor (DSM_STOP_STAGNATED) instead of running forever. */
static void rounding_floor_stops(void) {
    DsmModel *m = good_model();
    DsmMinOptions o;
    dsm_min_options_default(&o);
    o.grad_max = 1e-300;
    o.max_iterations = SIZE_MAX;
    o.max_evaluations = SIZE_MAX;
    double x0[NDOF], xo[NDOF];
    memcpy(x0, X, sizeof x0);
    x0[11] = 0.4; /* away from the rest state */
    for (int method = DSM_MIN_LBFGS; method <= DSM_MIN_CG; method++) {
        DsmMinResult r;
        int32_t st = dsm_model_minimize(m, method, &o, x0, NDOF, xo, &r);
        CHECK(st == DSM_OK && r.reason == DSM_STOP_STAGNATED && r.converged == 0 &&
                  r.iterations < 100000 && r.grad_max < 1e-6,
              "method %d: %d %s reason %d after %zu iterations, |g| %g", method, st, last_msg(),
              r.reason, r.iterations, r.grad_max);
    }
    dsm_model_free(m);
}

/* Allocation failure is a status, not an abort (run under `ulimit -v`). */
static void out_of_memory(void) {
    DsmModel *m = NULL;
    int32_t st = dsm_model_new_legacy(NULL, 0, 3, NULL, 0, 5, NULL, 0, NULL, 0, NULL, 0, NULL, 0,
                                      INT64_C(715827882), &m);
    CHECK(st == DSM_OK, "nnode = 715827882: %s", last_msg());
    size_t nnz = 777;
    EXPECT_ERR(dsm_model_sparse_nnz(m, &nnz), DSM_OUT_OF_MEMORY,
               "cannot allocate the sparse pattern (node incidences): 715827883 entries (5726623064 bytes)");
    CHECK(nnz == 777, "nnz written on failure");
    dsm_model_free(m);
    CHECK(dsm_legacy_init(NULL, 0, 3, NULL, 0, 5, NULL, 0, NULL, 0, NULL, 0, NULL, 0,
                          INT64_C(715827882)) == DSM_OK,
          "legacy init: %s", last_msg());
    EXPECT_ERR(dsm_legacy_sparse_nnz(&nnz), DSM_OUT_OF_MEMORY,
               "cannot allocate the sparse pattern (node incidences): 715827883 entries (5726623064 bytes)");
    dsm_legacy_free();
}

int main(int argc, char **argv) {
    if (argc > 1 && strcmp(argv[1], "--oom") == 0) {
        out_of_memory();
    } else {
        shapes_before_reads();
        nnode_is_bounded();
        no_nan_through_success();
        no_partial_outputs();
        meaningless_elements();
        fd_step_below_rounding();
        rounding_floor_stops();
        dsm_legacy_free();
    }
    printf("test_limits%s: %d checks, %d failures\n", argc > 1 ? " --oom" : "", checks, failures);
    return failures != 0;
}
