/* C link test for the solver part of dsm.h: scenes (DsmProblem), the four
 * minimizers, NEB, the string method and the saddle check.
 *
 * The scene is a von Mises truss: two bonds from fixed supports at
 * (-A, 0, 0) and (A, 0, 0) to an apex at (0, 0, H), rest length L0 =
 * sqrt(A^2 + H^2), bond constant ks = S sqrt(3)/4; the apex moves in x-z.
 * Oracles (none of them is a value produced by dsm itself):
 * - the loaded equilibrium: root of dE/dz = 4 ks (l - L0) z / l + F (l =
 *   sqrt(A^2 + z^2)) by bisection here, x = 0 by symmetry;
 * - the barrier between the up (z = H) and down (z = -H) states: the apex at
 *   z = 0, E = 2 ks (L0 - A)^2;
 * - the Hessian at that saddle: d2E/dz2 = 4 ks (A - L0) / A < 0 (one negative
 *   eigenvalue) and d2E/dx2 = 4 ks;
 * - the four minimizers against each other and NEB against the string;
 * - bad input: exact status and message, outputs untouched (sentinels).
 * Exit status 0 only if every check passes. */
#include <dsm.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"

enum { NNODE = 3, NDOF = 9, NIM = 9 };
#define A 1.0
#define H 0.3
/* S such that ks = S sqrt(3)/4 = 1 */
#define KS 1.0
static const int32_t BLIST[2 * 3] = {1, 2, /* node 1 */ 2, 3, /* node 2 */ 1, 1 /* type */};
static double S[1], R0[1];
static const double X_UP[NDOF] = {-A, 0, 0, 0, 0, H, A, 0, 0};

static double l0(void) { return sqrt(A * A + H * H); }

/* dE/dz of the loaded truss on the symmetry line x = 0 (force -F on the apex). */
static double dedz(double z, double F) {
    double l = sqrt(A * A + z * z);
    return 4.0 * KS * (l - l0()) * z / l + F;
}

static DsmModel *truss_model(void) {
    DsmModel *m = NULL;
    S[0] = 4.0 * KS / sqrt(3.0);
    R0[0] = l0();
    int32_t st = dsm_model_new_legacy(BLIST, 2, 3, NULL, 0, 5, S, 1, R0, 1, NULL, 0, NULL, 0,
                                      NNODE, &m);
    CHECK(st == DSM_OK && m != NULL, "dsm_model_new_legacy: %d %s", st, last_msg());
    return m;
}

/* The scene: supports fixed, apex in the x-z plane (1-based, as Fortran would). */
static DsmProblem *truss_problem(const DsmModel *m) {
    DsmProblem *p = NULL;
    int32_t st = dsm_problem_new(m, X_UP, NDOF, &p);
    CHECK(st == DSM_OK && p != NULL, "dsm_problem_new: %s", last_msg());
    CHECK(dsm_problem_fix_node(p, 1, 1) == DSM_OK, "fix_node 1: %s", last_msg());
    CHECK(dsm_problem_fix_node(p, 3, 1) == DSM_OK, "fix_node 3: %s", last_msg());
    CHECK(dsm_problem_fix_dof(p, 2, 2, 1) == DSM_OK, "fix_dof: %s", last_msg());
    size_t nfree = 0;
    CHECK(dsm_problem_nfree(p, &nfree) == DSM_OK && nfree == 2, "nfree = %zu", nfree);
    return p;
}

static void test_layout(void) {
    /* the same sizes as capi/src/{minimize,path}_api.rs assert for the repr(C) structs */
    CHECK(sizeof(DsmMinOptions) == 7 * 8, "sizeof(DsmMinOptions) = %zu", sizeof(DsmMinOptions));
    CHECK(sizeof(DsmMinResult) == 5 * 8 + 2 * 4, "sizeof(DsmMinResult) = %zu", sizeof(DsmMinResult));
    CHECK(sizeof(DsmPathOptions) == 7 * 8 + 2 * 4, "sizeof(DsmPathOptions) = %zu", sizeof(DsmPathOptions));
    CHECK(sizeof(DsmPathResult) == 5 * 8, "sizeof(DsmPathResult) = %zu", sizeof(DsmPathResult));
    CHECK(offsetof(DsmMinResult, reason) == 40 && offsetof(DsmPathOptions, climbing) == 40 &&
              offsetof(DsmPathOptions, memory) == 48 && offsetof(DsmPathResult, converged) == 32,
          "field offsets");
    DsmMinOptions o;
    CHECK(dsm_min_options_default(&o) == DSM_OK, "defaults");
    CHECK(o.grad_max == 1e-8 && o.grad_norm == 0 && o.max_iterations == 10000 &&
              o.max_evaluations == 100000 && o.memory == 10 && o.max_step == 0,
          "min defaults as documented in dsm.h");
    DsmPathOptions q;
    CHECK(dsm_path_options_default(&q) == DSM_OK, "defaults");
    CHECK(q.tol == 1e-6 && q.max_iterations == 20000 && q.spring == 1 && isinf(q.climb_threshold) &&
              q.reparam_every == 10 && q.climbing == 1 && q.optimizer == DSM_PATH_FIRE &&
              q.memory == 10 && q.max_step == 0,
          "path defaults as documented in dsm.h");
}

static void test_minimizers(void) {
    DsmModel *m = truss_model();
    const double F = 0.01;
    /* BEGIN README EXAMPLE */
    /* A scene on model m (3 nodes): supports fixed, the apex (node 2) kept in the
     * x-z plane and pushed down by a force F. Indices 1-based (index_base = 1). */
    DsmProblem *p = NULL;
    int32_t st = dsm_problem_new(m, X_UP, NDOF, &p); /* reference = rest coordinates */
    dsm_model_free(m);                              /* p keeps the model alive */
    st |= dsm_problem_fix_node(p, 1, 1);            /* node 1: all of x, y, z */
    st |= dsm_problem_fix_node(p, 3, 1);
    st |= dsm_problem_fix_dof(p, 2, 2, 1);          /* node 2, component 2 (y) */
    double f[3] = {0.0, 0.0, -F};
    st |= dsm_problem_add_point_force(p, 2, f, 1);

    DsmMinOptions opt;
    dsm_min_options_default(&opt);                  /* never guess the defaults */
    opt.grad_max = 1e-11;
    double x0[NDOF], x[NDOF];
    memcpy(x0, X_UP, sizeof x0);
    x0[3] = 0.02;                                   /* start: apex x and z moved */
    x0[5] = 0.28;
    DsmMinResult res;
    if (st == DSM_OK) st = dsm_minimize(p, DSM_MIN_LBFGS, &opt, x0, NDOF, x, &res);
    if (st != DSM_OK) fprintf(stderr, "dsm: %s\n", last_msg());
    /* res.converged == 1, res.reason == DSM_STOP_GRAD_MAX; x: full coordinates,
     * fixed DOFs exactly as in X_UP; x[5] = apex z at equilibrium */
    /* END README EXAMPLE */
    size_t nfree = 0;
    CHECK(dsm_problem_nfree(p, &nfree) == DSM_OK && nfree == 2, "nfree = %zu", nfree);
    CHECK(st == DSM_OK, "lbfgs: %s", last_msg());
    /* oracle: bisection of dE/dz on the stable upper branch */
    double lo = 0.2, hi = 0.3;
    CHECK(dedz(lo, F) < 0 && dedz(hi, F) > 0, "bracket");
    for (int k = 0; k < 200; k++) {
        double mid = 0.5 * (lo + hi);
        if (dedz(mid, F) > 0) hi = mid; else lo = mid;
    }
    double zeq = 0.5 * (lo + hi), leq = sqrt(A * A + zeq * zeq);
    double eeq = 2.0 * KS * (leq - l0()) * (leq - l0()) + F * zeq;
    const int methods[4] = {DSM_MIN_LBFGS, DSM_MIN_CG, DSM_MIN_FIRE, DSM_MIN_NEWTON};
    /* capped steps: an unbounded line search may jump over the barrier to the
     * (lower) inverted state, which CG does from this start */
    opt.max_step = 0.02;
    for (int k = 0; k < 4; k++) {
        fill(x, NDOF);
        st = dsm_minimize(p, methods[k], &opt, x0, NDOF, x, &res);
        CHECK(st == DSM_OK, "method %d: %s", methods[k], last_msg());
        CHECK(res.converged == 1 && res.reason == DSM_STOP_GRAD_MAX && res.grad_max <= 1e-11,
              "method %d: converged %d reason %d |g| %g after %zu iterations", methods[k],
              res.converged, res.reason, res.grad_max, res.iterations);
        CHECK(fabs(x[5] - zeq) <= 1e-9 && fabs(x[3]) <= 1e-9, "method %d: apex (%.12g, %.12g), expected (0, %.12g)",
              methods[k], x[3], x[5], zeq);
        CHECK(fabs(res.energy - eeq) <= 1e-12, "method %d: energy %.15g, expected %.15g", methods[k],
              res.energy, eeq);
        /* fixed DOFs bit-identical to the reference */
        int same = 1;
        for (int i = 0; i < NDOF; i++)
            if (i != 3 && i != 5 && x[i] != X_UP[i]) same = 0;
        CHECK(same, "method %d: a fixed DOF moved", methods[k]);
        /* the reported gradient recomputed by the scene call: zeros at fixed DOFs */
        double e, g[NDOF];
        CHECK(dsm_problem_energy_gradient(p, x, NDOF, &e, g) == DSM_OK, "energy_gradient");
        CHECK(e == res.energy && fmax(fabs(g[3]), fabs(g[5])) == res.grad_max && g[4] == 0 && g[0] == 0,
              "method %d: gradient of x_out", methods[k]);
    }
    /* a limit is not an error */
    opt.max_iterations = 1;
    st = dsm_minimize(p, DSM_MIN_CG, &opt, x0, NDOF, x, &res);
    CHECK(st == DSM_OK && res.converged == 0 && res.reason == DSM_STOP_MAX_ITERATIONS && res.iterations == 1,
          "limit: st %d converged %d reason %d", st, res.converged, res.reason);
    dsm_problem_free(p);

    /* the model alone: every DOF free, relaxes to zero energy (both rest lengths) */
    m = truss_model();
    double xs[NDOF] = {-A, 0.1, 0, 0.05, 0, 0.5 * H, A, -0.05, 0.1};
    dsm_min_options_default(&opt);
    opt.grad_max = 1e-12;
    st = dsm_model_minimize(m, DSM_MIN_NEWTON, &opt, xs, NDOF, x, &res);
    CHECK(st == DSM_OK && res.converged == 1, "model minimize: %s", last_msg());
    for (int b = 0; b < 2; b++) {
        const double *xi = x + 3 * (BLIST[b] - 1), *xj = x + 3 * (BLIST[b + 2] - 1);
        double d = sqrt((xi[0] - xj[0]) * (xi[0] - xj[0]) + (xi[1] - xj[1]) * (xi[1] - xj[1]) +
                        (xi[2] - xj[2]) * (xi[2] - xj[2]));
        CHECK(fabs(d - l0()) <= 1e-10, "bond %d length %.15g, rest %.15g", b, d, l0());
    }
    CHECK(res.energy <= 1e-20, "energy %g", res.energy);
    dsm_model_free(m);
}

static void test_paths(void) {
    DsmModel *m = truss_model();
    DsmProblem *p = truss_problem(m);
    /* band from up to down, bent sideways in x (the methods must straighten it) */
    double band[NIM * NDOF], out[NIM * NDOF], e[NIM];
    for (int k = 0; k < NIM; k++) {
        double s = (double)k / (NIM - 1);
        memcpy(band + k * NDOF, X_UP, sizeof X_UP);
        band[k * NDOF + 5] = H * (1.0 - 2.0 * s);
        band[k * NDOF + 3] = 0.1 * sin(3.141592653589793 * s);
    }
    double barrier = 2.0 * KS * (l0() - A) * (l0() - A);
    DsmPathOptions opt;
    dsm_path_options_default(&opt);
    opt.tol = 1e-9;
    opt.optimizer = DSM_PATH_LBFGS;
    opt.max_step = 0.02;
    DsmPathResult rn, rs;
    fill(out, NIM * NDOF);
    int32_t st = dsm_neb(p, &opt, band, NIM, NDOF, out, e, &rn);
    CHECK(st == DSM_OK && rn.converged == 1, "neb: %s (iterations %zu)", last_msg(), rn.iterations);
    CHECK(fabs(rn.barrier - barrier) <= 1e-9 * barrier, "NEB barrier %.15g, expected %.15g",
          rn.barrier, barrier);
    CHECK(rn.ts_index == NIM / 2 && rn.barrier == e[rn.ts_index] - e[0], "NEB ts %zu", rn.ts_index);
    double ts[NDOF];
    memcpy(ts, out + rn.ts_index * NDOF, sizeof ts);
    CHECK(fabs(ts[5]) <= 1e-8 && fabs(ts[3]) <= 1e-8, "NEB TS at (%g, %g)", ts[3], ts[5]);
    CHECK(out[0] == band[0] && out[(NIM - 1) * NDOF + 5] == -H, "end states kept");
    st = dsm_string(p, &opt, band, NIM, NDOF, out, e, &rs);
    CHECK(st == DSM_OK && rs.converged == 1, "string: %s", last_msg());
    CHECK(fabs(rs.barrier - barrier) <= 1e-9 * barrier, "string barrier %.15g, expected %.15g",
          rs.barrier, barrier);
    CHECK(fabs(rs.barrier - rn.barrier) <= 1e-2 * rn.barrier, "NEB vs string");
    /* saddle check at the climbing image: one negative eigenvalue, analytic values */
    size_t neg = 99;
    double low[2];
    st = dsm_saddle_check(p, ts, NDOF, &neg, low, 2);
    CHECK(st == DSM_OK && neg == 1, "saddle: st %d, %zu negative: %s", st, neg, last_msg());
    double lz = 4.0 * KS * (A - l0()) / A, lx = 4.0 * KS;
    CHECK(fabs(low[0] - lz) <= 1e-6 * lx && fabs(low[1] - lx) <= 1e-6 * lx,
          "eigenvalues %.10g %.10g, expected %.10g %.10g", low[0], low[1], lz, lx);
    st = dsm_saddle_check(p, X_UP, NDOF, &neg, NULL, 0);
    CHECK(st == DSM_OK && neg == 0, "the up state is a minimum");
    dsm_problem_free(p);
    dsm_model_free(m);
}

static void test_bad_input(void) {
    DsmModel *m = truss_model();
    DsmProblem *p = truss_problem(m);
    double x[NDOF], band[3 * NDOF], e[3];
    DsmMinResult res;
    memset(&res, 0, sizeof res);
    res.energy = SENTINEL;
    fill(x, NDOF);
    fill(band, 3 * NDOF);
    fill(e, 3);
    DsmPathResult pr;
    memset(&pr, 0, sizeof pr);
    pr.barrier = SENTINEL;
    double x0[NDOF], imgs[3 * NDOF];
    memcpy(x0, X_UP, sizeof x0);
    for (int k = 0; k < 3; k++) memcpy(imgs + k * NDOF, X_UP, sizeof X_UP);

    EXPECT_ERR(dsm_minimize(NULL, DSM_MIN_LBFGS, NULL, x0, NDOF, x, &res), DSM_NULL_POINTER,
               "problem is NULL");
    EXPECT_ERR(dsm_minimize(p, 4, NULL, x0, NDOF, x, &res), DSM_INVALID_ARGUMENT,
               "method = 4 is not a minimizer (0 = DSM_MIN_LBFGS, 1 = DSM_MIN_CG, 2 = DSM_MIN_FIRE, "
               "3 = DSM_MIN_NEWTON)");
    EXPECT_ERR(dsm_minimize(p, DSM_MIN_LBFGS, NULL, x0, NDOF - 1, x, &res), DSM_SHAPE_MISMATCH,
               "ndof = 8, expected ndof = 9 (3 * nnode)");
    DsmMinOptions o;
    dsm_min_options_default(&o);
    o.energy_change = -1e-3;
    EXPECT_ERR(dsm_minimize(p, DSM_MIN_FIRE, &o, x0, NDOF, x, &res), DSM_INVALID_ARGUMENT,
               "opt->energy_change = -0.001 must be finite and >= 0");
    x0[5] = NAN;
    EXPECT_ERR(dsm_minimize(p, DSM_MIN_NEWTON, NULL, x0, NDOF, x, &res), DSM_NON_FINITE,
               "x0[5] = NaN is not finite (0-based index)");
    x0[5] = H;
    EXPECT_ERR(dsm_minimize(p, DSM_MIN_NEWTON, NULL, x0, NDOF, NULL, &res), DSM_NULL_POINTER,
               "x_out is NULL");
    CHECK(untouched(x, NDOF) && res.energy == SENTINEL && res.iterations == 0, "outputs untouched");

    EXPECT_ERR(dsm_problem_fix_dof(p, 4, 1, 1), DSM_INVALID_ARGUMENT,
               "node = 4 is outside 1..=3 (nnode = 3, index_base = 1)");
    EXPECT_ERR(dsm_problem_fix_dof(p, -1, 0, 0), DSM_INVALID_ARGUMENT,
               "node = -1 is outside 0..=2 (nnode = 3, index_base = 0)");
    EXPECT_ERR(dsm_problem_fix_dof(p, 0, 3, 0), DSM_INVALID_ARGUMENT,
               "comp = 3 is outside 0..=2 (x, y, z; index_base = 0)");
    EXPECT_ERR(dsm_problem_prescribe(p, 1, 1, 0.0, -1), DSM_INVALID_ARGUMENT,
               "index_base = -1 must be 0 or 1");
    double f[3] = {0, INFINITY, 0};
    EXPECT_ERR(dsm_problem_add_point_force(p, 2, f, 1), DSM_NON_FINITE,
               "f[1] = inf is not finite (0-based index)");

    EXPECT_ERR(dsm_neb(p, NULL, imgs, 2, NDOF, band, e, &pr), DSM_INVALID_ARGUMENT,
               "nimages = 2: a path needs at least 3 images (two end states and one movable)");
    imgs[NDOF + 3] = NAN;
    EXPECT_ERR(dsm_string(p, NULL, imgs, 3, NDOF, band, e, &pr), DSM_NON_FINITE,
               "images[12] = NaN is not finite (0-based index)");
    imgs[NDOF + 3] = 0;
    DsmPathOptions q;
    dsm_path_options_default(&q);
    q.tol = -1;
    EXPECT_ERR(dsm_neb(p, &q, imgs, 3, NDOF, band, e, &pr), DSM_INVALID_ARGUMENT,
               "opt->tol = -1 must be finite and > 0");
    dsm_path_options_default(&q);
    q.reparam_every = 0;
    EXPECT_ERR(dsm_string(p, &q, imgs, 3, NDOF, band, e, &pr), DSM_INVALID_ARGUMENT,
               "opt->reparam_every = 0 must be >= 1");
    EXPECT_ERR(dsm_neb(p, NULL, imgs, 3, NDOF, band, e, NULL), DSM_NULL_POINTER, "res is NULL");
    CHECK(untouched(band, 3 * NDOF) && untouched(e, 3) && pr.barrier == SENTINEL, "path outputs untouched");
    size_t neg = 99;
    double low[3] = {SENTINEL, SENTINEL, SENTINEL};
    EXPECT_ERR(dsm_saddle_check(p, X_UP, NDOF, &neg, low, 3), DSM_INVALID_ARGUMENT,
               "nlowest = 3 must be <= 2 (at most 6 and at most nfree = 2)");
    CHECK(neg == 99 && untouched(low, 3), "saddle outputs untouched");
    dsm_problem_free(NULL);
    dsm_problem_free(p);
    dsm_model_free(m);
}

int main(void) {
    test_layout();
    test_minimizers();
    test_paths();
    test_bad_input();
    printf("test_solve: %d checks, %d failures\n", checks, failures);
    return failures == 0 ? 0 : 1;
}
