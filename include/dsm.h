/*
 * dsm.h — C interface of dsm (discrete thin-shell mechanics).
 *
 * Hand-written; capi/tests/ffi_header.rs fails when this header and the
 * `extern "C"` functions in capi/src drift (names, argument names and types).
 *
 * Conventions
 * - Every function returning int32_t returns a status (DSM_OK = 0 on success).
 *   On failure a message naming the argument and the offending entry is kept
 *   per thread: dsm_last_error_message(). A successful call clears it.
 * - Outputs are written only on success: on failure no output is touched.
 * - NULL is rejected (DSM_NULL_POINTER) except for an array of length 0.
 * - Inputs and outputs must not overlap.
 * - Lengths are passed with every array; a wrong length gives
 *   DSM_SHAPE_MISMATCH, never an out-of-bounds access. Every size and shape
 *   argument (and products of them) is checked before any array is read.
 * - No input aborts the process: sizes are bounded (nnode <= 715827882, so
 *   that ndof = 3 * nnode fits a 32-bit integer), and a buffer that cannot be
 *   allocated gives DSM_OUT_OF_MEMORY.
 * - A success never returns NaN or Inf: a non-finite result is DSM_NON_FINITE.
 * - Nothing is printed: a caught Rust panic (DSM_INTERNAL) puts its message
 *   and location into dsm_last_error_message().
 * - Legacy lists (blist, dlist) are 1-based, column-major (Fortran order).
 * - Coordinates x[3*i + d] (node-major, node i 0-based here, i.e. the
 *   Fortran x(3*i-2:3*i) for 1-based i); ndof = 3 * nnode.
 * - Dense matrices are ndof x ndof, column-major: h[r + ndof*c].
 * - Sparse Hessians are CSC with both triangles stored; the caller chooses the
 *   index base (0 or 1) of col_ptr / row_idx.
 * - Energies are in the caller's units (S * length^2, B); angles in radians.
 * - A DsmModel is immutable after creation: any number of threads may call
 *   dsm_model_* on the same handle at once (only dsm_model_free is exclusive).
 * - The dsm_legacy_* calls act on one global model (the Fortran module's
 *   state), guarded by a lock; init replaces it only on success.
 */
#ifndef DSM_H
#define DSM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Stable status codes (never renumbered). */
#define DSM_OK 0
#define DSM_INVALID_ARGUMENT 1  /* out-of-range id, wrong count, nnode <= 0, bad method/base */
#define DSM_SHAPE_MISMATCH 2    /* array length or number of columns wrong */
#define DSM_NON_FINITE 3        /* NaN or Inf in a parameter, coordinate or result */
#define DSM_NOT_INITIALIZED 4   /* dsm_legacy_* call before dsm_legacy_init */
#define DSM_NULL_POINTER 5      /* a required pointer was NULL */
#define DSM_NUMERICAL_FAILURE 6 /* a numerical method failed */
#define DSM_BUFFER_TOO_SMALL 7  /* an output buffer is too short */
#define DSM_OUT_OF_MEMORY 8     /* valid sizes, but a buffer they need could not be allocated */
#define DSM_IO 9                /* reading or writing a file failed (the message names the path) */
#define DSM_INTERNAL 99         /* internal error (caught Rust panic); please report */

/* Hessian methods (argument `method`). Both are exact. */
#define DSM_HESSIAN_FASTEST 0    /* closed form where a term has one */
#define DSM_HESSIAN_HYPER_DUAL 1 /* hyper-dual numbers on each element energy */

/* Minimizers (argument `method` of dsm_minimize / dsm_model_minimize). */
#define DSM_MIN_LBFGS 0  /* L-BFGS, strong-Wolfe line search */
#define DSM_MIN_CG 1     /* Polak-Ribiere+ conjugate gradients with restarts */
#define DSM_MIN_FIRE 2   /* FIRE damped dynamics */
#define DSM_MIN_NEWTON 3 /* Newton, exact sparse Hessian (shifted Cholesky) */

/* Why a minimizer stopped (DsmMinResult.reason); never renumbered. */
#define DSM_STOP_GRAD_MAX 1           /* max |g_i| <= grad_max (converged) */
#define DSM_STOP_GRAD_NORM 2          /* |g|_2 <= grad_norm (converged) */
#define DSM_STOP_ENERGY_CHANGE 3      /* relative energy change <= energy_change (converged) */
#define DSM_STOP_MAX_ITERATIONS 4     /* iteration limit (not converged) */
#define DSM_STOP_MAX_EVALUATIONS 5    /* evaluation limit (not converged) */
#define DSM_STOP_LINE_SEARCH_FAILED 6 /* no acceptable step, often at rounding level (not converged) */
#define DSM_STOP_STAGNATED 7          /* no progress at the rounding floor over 100 steps (not converged) */

/* How NEB / string images move (DsmPathOptions.optimizer). */
#define DSM_PATH_FIRE 0  /* FIRE on the projected forces */
#define DSM_PATH_LBFGS 1 /* force-based L-BFGS (no line search) */
#define DSM_PATH_NEWTON 2 /* Hessian-preconditioned image steps (one sparse Cholesky per image and iteration) */

/* Opaque model handle. */
typedef struct DsmModel DsmModel;

/* Opaque scene: a model plus fixed DOFs, prescribed values, point forces and
 * an optional indenter. Shares the model: it stays valid after dsm_model_free. */
typedef struct DsmProblem DsmProblem;

/* Options of dsm_minimize; fill with dsm_min_options_default, then change fields.
 * Tolerances are on the free DOFs; a tolerance of 0 is off. */
typedef struct DsmMinOptions {
    double grad_max;        /* stop when max |g_i| <= grad_max (energy / length); default 1e-8 */
    double grad_norm;       /* stop when |g|_2 <= grad_norm; default 0 (off) */
    double energy_change;   /* stop on a relative energy change <= this; default 0 (off) */
    size_t max_iterations;  /* default 10000 */
    size_t max_evaluations; /* default 100000 */
    size_t memory;          /* L-BFGS pairs, >= 1 (checked for every method); default 10 */
    double max_step;        /* largest change of a variable per step (length); 0 = solver default
                               (unbounded for L-BFGS, CG, Newton; 0.1 for FIRE); default 0 */
} DsmMinOptions;

/* Outcome of dsm_minimize. */
typedef struct DsmMinResult {
    double energy;      /* total energy (elastic + loads + indenter) at x_out */
    double grad_max;    /* max |g_i| over the free DOFs at x_out */
    double grad_norm;   /* |g|_2 over the free DOFs at x_out */
    size_t iterations;  /* iterations performed */
    size_t evaluations; /* energy + gradient evaluations */
    int32_t reason;     /* DSM_STOP_* */
    int32_t converged;  /* 1 if a convergence criterion stopped the run, else 0 */
} DsmMinResult;

/* Options of dsm_neb / dsm_string; fill with dsm_path_options_default. */
typedef struct DsmPathOptions {
    double tol;             /* converged when the largest force component <= tol (> 0); default 1e-6 */
    size_t max_iterations;  /* string: for the relaxation and, separately, the climbing step; default 20000 */
    double spring;          /* NEB spring constant (energy / length^2, > 0); default 1 */
    double climb_threshold; /* NEB: climbing starts when the largest force component < this
                               (>= 0; INFINITY = from the start); default INFINITY */
    size_t reparam_every;   /* string: iterations between spline reparametrisations (>= 1); default 10 */
    int32_t climbing;       /* 1: climbing image / final climbing step, 0: none; default 1 */
    int32_t optimizer;      /* DSM_PATH_FIRE, DSM_PATH_LBFGS or DSM_PATH_NEWTON; default DSM_PATH_FIRE */
    size_t memory;          /* L-BFGS pairs of the path optimizer (>= 1); default 10 */
    double max_step;        /* largest change of a variable per step (length); 0 = 0.1; default 0 */
} DsmPathOptions;

/* Outcome of dsm_neb / dsm_string. */
typedef struct DsmPathResult {
    double barrier;    /* E[ts_index] - E[0] */
    double max_force;  /* largest perpendicular-force component at the last iteration */
    size_t ts_index;   /* 0-based index of the highest-energy (climbing) image */
    size_t iterations; /* iterations performed */
    int32_t converged; /* 1 if the force tolerance was reached, else 0 */
} DsmPathResult;

/* ---- errors -------------------------------------------------------------- */

/* Copies this thread's last error message into buf (len bytes, always
 * NUL-terminated when len > 0, truncated if needed; nothing written when buf
 * is NULL or len == 0). Returns the full message length without the NUL
 * (like snprintf): call with (NULL, 0), then with a buffer of returned + 1. */
size_t dsm_last_error_message(char *buf /* [len] bytes, or NULL */, size_t len);

/* Static name of a status code, e.g. "DSM_SHAPE_MISMATCH". Never NULL, never free it. */
const char *dsm_status_name(int32_t status);

/* ---- handle-based calls -------------------------------------------------- */

/* Builds a model from the legacy init arrays (the same as the Fortran init).
 * Bond (i, j, t): E = S(t) sqrt(3)/4 (|x_i - x_j| - r0(t))^2.
 * Dihedral (i1, i2, i3, i4, t): E = B(t) 2/sqrt(3) (1 + cos(phi - phi0(t))).
 * Rejected (DSM_INVALID_ARGUMENT, the message names the 1-based entry): a
 * bond (i, i), a dihedral naming a node twice, a negative S, r0 or B.
 * *out is set only on success; free it with dsm_model_free. */
int32_t dsm_model_new_legacy(
    const int32_t *blist /* [blist_cols][blist_rows] column-major, 1-based: node1, node2, type */,
    size_t blist_rows /* number of bonds (may be 0) */,
    size_t blist_cols /* must be 3 */,
    const int32_t *dlist /* [dlist_cols][dlist_rows] column-major, 1-based: n1, n2, n3, n4, type */,
    size_t dlist_rows /* number of dihedrals (may be 0) */,
    size_t dlist_cols /* must be 5 */,
    const double *s /* [ns] 2-D Young's modulus per bond type */,
    size_t ns,
    const double *r0 /* [nr0] rest length per bond type; nr0 == ns */,
    size_t nr0,
    const double *b /* [nb] bending rigidity per dihedral type */,
    size_t nb,
    const double *phi0 /* [nphi0] phase per dihedral type, radians; nphi0 == nb */,
    size_t nphi0,
    int64_t nnode /* number of nodes, 1 <= nnode <= 715827882 */,
    DsmModel **out /* [1] receives the new handle */);

/* Frees a handle (NULL is a no-op). No other thread may be using it. */
void dsm_model_free(DsmModel *m /* handle or NULL */);

/* Number of degrees of freedom, 3 * nnode. */
int32_t dsm_model_ndof(const DsmModel *m, size_t *ndof /* [1] */);

/* Total energy at x. */
int32_t dsm_model_energy(
    const DsmModel *m,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    double *e /* [1] energy */);

/* Energy and gradient at x. */
int32_t dsm_model_energy_gradient(
    const DsmModel *m,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    double *e /* [1] energy */,
    double *g /* [ng] gradient dE/dx, node-major, ng == ndof */,
    size_t ng);

/* Exact dense Hessian at x (method: DSM_HESSIAN_FASTEST or DSM_HESSIAN_HYPER_DUAL). */
int32_t dsm_model_hessian(
    const DsmModel *m,
    int32_t method,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    double *h /* [nh] ndof x ndof column-major, nh == ndof * ndof */,
    size_t nh);

/* The legacy central-difference Hessian: column i = (g(x + eps e_i) - g(x - eps e_i)) / (2 eps),
 * not symmetrised (the thesis's comphdiff uses eps = 1e-5). An eps below the
 * rounding of some x[i] (x[i] + eps == x[i]) is DSM_INVALID_ARGUMENT. */
int32_t dsm_model_hessian_fd(
    const DsmModel *m,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    double eps /* step, > 0 */,
    double *h /* [nh] ndof x ndof column-major, nh == ndof * ndof */,
    size_t nh);

/* Number of stored entries of the sparse Hessian (CSC, both triangles). */
int32_t dsm_model_sparse_nnz(const DsmModel *m, size_t *nnz /* [1] */);

/* Copies the sparse Hessian's CSC pattern; rows sorted within each column. */
int32_t dsm_model_sparse_pattern(
    const DsmModel *m,
    int32_t index_base /* 0 or 1: added to every col_ptr and row_idx entry */,
    int64_t *col_ptr /* [ncol_ptr] column pointers, ncol_ptr == ndof + 1 */,
    size_t ncol_ptr,
    int64_t *row_idx /* [nrow_idx] row indices, nrow_idx == nnz */,
    size_t nrow_idx);

/* Sparse Hessian values at x, aligned with row_idx of dsm_model_sparse_pattern. */
int32_t dsm_model_sparse_values(
    const DsmModel *m,
    int32_t method,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    double *values /* [nvalues] nvalues == nnz */,
    size_t nvalues);

/* Hessian-vector product out = H(x) v without forming H. */
int32_t dsm_model_hvp(
    const DsmModel *m,
    int32_t method,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    const double *v /* [nv] nv == ndof */,
    size_t nv,
    double *out /* [nout] nout == ndof */,
    size_t nout);

/* Number of elements that hit their degenerate-geometry guard at x
 * (zero-length bond; zero-length hinge edge or collinear wing triangle). */
int32_t dsm_model_degenerate_count(
    const DsmModel *m,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    size_t *count /* [1] */);

/* Lists the degenerate elements: terms[k] is index_base + 0 for a bond,
 * index_base + 1 for a dihedral; elements[k] its row in blist / dlist
 * (shifted by index_base). DSM_BUFFER_TOO_SMALL (nothing written) if cap < count. */
int32_t dsm_model_degenerate_list(
    const DsmModel *m,
    const double *x /* [nx] node-major coordinates, nx == ndof */,
    size_t nx,
    int32_t index_base /* 0 or 1 */,
    int32_t *terms /* [cap] */,
    int64_t *elements /* [cap] */,
    size_t cap,
    size_t *count /* [1] number written */);

/* ---- global-state (legacy Fortran module) calls -------------------------- */

/* The legacy init (arguments as dsm_model_new_legacy). Replaces the global
 * model on success; on failure the previous model (if any) stays. The new model
 * evaluates with DSM_NUM_THREADS threads (environment variable, read here;
 * unset or empty = 1, 0 = all cores; anything else gives DSM_INVALID_ARGUMENT).
 * Results for a given thread count are deterministic. */
int32_t dsm_legacy_init(
    const int32_t *blist /* [blist_cols][blist_rows] column-major, 1-based */,
    size_t blist_rows,
    size_t blist_cols /* must be 3 */,
    const int32_t *dlist /* [dlist_cols][dlist_rows] column-major, 1-based */,
    size_t dlist_rows,
    size_t dlist_cols /* must be 5 */,
    const double *s /* [ns] */,
    size_t ns,
    const double *r0 /* [nr0] */,
    size_t nr0,
    const double *b /* [nb] */,
    size_t nb,
    const double *phi0 /* [nphi0] radians */,
    size_t nphi0,
    int64_t nnode /* 1 <= nnode <= 715827882 */);

/* Frees the global model; later calls give DSM_NOT_INITIALIZED until the next init. */
int32_t dsm_legacy_free(void);

/* ndof of the global model. */
int32_t dsm_legacy_ndof(size_t *ndof /* [1] */);

/* Number of threads the global model evaluates with (Fortran: dsm_ext's dsm_threads). */
int32_t dsm_legacy_threads(size_t *n /* [1] */);

/* Energy only (Fortran: compe). */
int32_t dsm_legacy_compe(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    double *e /* [1] */);

/* Energy and gradient (Fortran: compev). */
int32_t dsm_legacy_compev(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    double *e /* [1] */,
    double *v /* [nv] gradient, nv == ndof */,
    size_t nv);

/* Exact dense Hessian (Fortran: comph). */
int32_t dsm_legacy_comph(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    double *h /* [nh] ndof x ndof column-major, nh == ndof * ndof */,
    size_t nh);

/* Central-difference Hessian with eps = 1e-5 (Fortran: comphdiff). */
int32_t dsm_legacy_comphdiff(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    double *h /* [nh] ndof x ndof column-major, nh == ndof * ndof */,
    size_t nh);

/* Sparse Hessian of the global model: entry count, pattern, values. */
int32_t dsm_legacy_sparse_nnz(size_t *nnz /* [1] */);
int32_t dsm_legacy_sparse_pattern(
    int32_t index_base /* 0 or 1 */,
    int64_t *col_ptr /* [ncol_ptr] ncol_ptr == ndof + 1 */,
    size_t ncol_ptr,
    int64_t *row_idx /* [nrow_idx] nrow_idx == nnz */,
    size_t nrow_idx);
int32_t dsm_legacy_sparse_values(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    double *values /* [nvalues] nvalues == nnz */,
    size_t nvalues);

/* Hessian-vector product of the global model. */
int32_t dsm_legacy_hvp(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    const double *v /* [nv] nv == ndof */,
    size_t nv,
    double *out /* [nout] nout == ndof */,
    size_t nout);

/* Number of degenerate elements of the global model at x. */
int32_t dsm_legacy_degenerate_count(
    const double *x /* [nx] node-major, nx == ndof */,
    size_t nx,
    size_t *count /* [1] */);

/* Minimises the global model from x0, every DOF free, no loads (Fortran:
 * minimize); as dsm_model_minimize (method DSM_MIN_*, opt NULL = defaults). */
int32_t dsm_legacy_minimize(
    int32_t method,
    const DsmMinOptions *opt /* [1] or NULL */,
    const double *x0 /* [ndof] node-major start */,
    size_t ndof,
    double *x_out /* [ndof] minimiser */,
    DsmMinResult *res /* [1] */);

/* ------------------------------------------------------------------------
 * Topology builder (Fortran: build_topology): from a triangle mesh and a
 * material to the legacy init arrays, without the MATLAB preprocessor.
 * One bond per edge, one dihedral per interior edge (kernel node order),
 * r0 and phi0 = phi_rest - pi measured on the mesh, so the mesh is the
 * stress-free rest state. S = E t, B = E t^3 / (12 (1 - nu^2)).
 * Rejected (DSM_INVALID_ARGUMENT, message names the 1-based triangle): node
 * ids out of range, repeated nodes, degenerate triangles (area <= 1e-12 *
 * longest edge^2), duplicates, non-manifold edges, and (reorient == 0)
 * inconsistent orientation. dsm_build_topology checks every output pointer
 * before it builds or writes anything. r0_tol / phi0_tol >= 0 merge types whose values
 * differ by at most that (length / radians); a negative value keeps one type
 * per bond / dihedral. Call _sizes first, allocate, then build.
 * ------------------------------------------------------------------------ */
int32_t dsm_build_topology_sizes(
    const int32_t *tri /* [ntri] ntriangle x 3 column-major, 1-based node ids, ntri == 3 * ntriangle */,
    size_t ntri,
    const double *x /* [nx] rest coordinates, node-major x[3*i + d], nx == 3 * nnode */,
    size_t nx,
    double r0_tol /* < 0: no merging */,
    double phi0_tol /* < 0: no merging */,
    int32_t reorient /* 0: reject inconsistent orientation, 1: re-orient by BFS */,
    size_t *nbond /* [1] */,
    size_t *nbond_type /* [1] */,
    size_t *ndihedral /* [1] */,
    size_t *ndihedral_type /* [1] */);
int32_t dsm_build_topology(
    const int32_t *tri /* [ntri] ntriangle x 3 column-major, 1-based, ntri == 3 * ntriangle */,
    size_t ntri,
    const double *x /* [nx] node-major, nx == 3 * nnode */,
    size_t nx,
    double young /* E > 0 */,
    double poisson /* nu in (-1, 0.5) */,
    double thickness /* t > 0 */,
    double r0_tol,
    double phi0_tol,
    int32_t reorient,
    int32_t *blist /* [nblist] nbond x 3 column-major, 1-based, nblist == 3 * nbond */,
    size_t nblist,
    int32_t *dlist /* [ndlist] ndihedral x 5 column-major, 1-based, ndlist == 5 * ndihedral */,
    size_t ndlist,
    double *s /* [ns] per bond type, ns == nbond_type */,
    size_t ns,
    double *r0 /* [nr0] per bond type, nr0 == nbond_type */,
    size_t nr0,
    double *b /* [nb] per dihedral type, nb == ndihedral_type */,
    size_t nb,
    double *phi0 /* [nphi0] radians, per dihedral type, nphi0 == ndihedral_type */,
    size_t nphi0);

/* ------------------------------------------------------------------------
 * Scenes, minimizers, paths (thesis Chapter 3)
 *
 * Every coordinate array here is a FULL vector x[3*i + d] of ndof = 3 * nnode
 * values (the model's ndof; a different ndof is DSM_SHAPE_MISMATCH). On input
 * the entries of fixed DOFs are ignored: the problem's reference (or
 * prescribed) values are used, and outputs carry those values, bit for bit.
 * NaN / Inf anywhere in an input vector is DSM_NON_FINITE. Gradients are full
 * vectors with zeros at fixed DOFs. Node and component arguments follow
 * index_base (0 or 1), like every index in this header: with index_base 1,
 * node is 1..nnode and comp 1..3 (x, y, z); with 0, 0..nnode-1 and 0..2.
 * Calls taking `const DsmProblem *` may run concurrently on one problem;
 * the others (fix, prescribe, forces, indenter, free) need exclusive use.
 * Not converging within the limits is not an error: status DSM_OK with
 * converged == 0. Nothing is printed (no progress output).
 * ------------------------------------------------------------------------ */

/* Writes the default options (so C callers never guess them). */
int32_t dsm_min_options_default(DsmMinOptions *opt /* [1] */);
int32_t dsm_path_options_default(DsmPathOptions *opt /* [1] */);

/* A scene on model m with every DOF free. *out set only on success; free it
 * with dsm_problem_free (in any order relative to dsm_model_free). */
int32_t dsm_problem_new(
    const DsmModel *m,
    const double *x_ref /* [ndof] reference (initial) full coordinates, node-major */,
    size_t ndof,
    DsmProblem **out /* [1] receives the new problem */);

/* Frees a problem (NULL is a no-op). No other thread may be using it. */
void dsm_problem_free(DsmProblem *p /* problem or NULL */);

/* Number of free DOFs (the dimension the solvers see). */
int32_t dsm_problem_nfree(const DsmProblem *p, size_t *nfree /* [1] */);

/* The full reference coordinates, with prescribed values at prescribed DOFs. */
int32_t dsm_problem_reference(
    const DsmProblem *p,
    double *x /* [ndof] full, node-major */,
    size_t ndof);

/* Fixes component comp of node at its reference value (node, comp in index_base). */
int32_t dsm_problem_fix_dof(DsmProblem *p, int64_t node, int32_t comp, int32_t index_base /* 0 or 1 */);

/* Fixes all three components of node (in index_base). */
int32_t dsm_problem_fix_node(DsmProblem *p, int64_t node, int32_t index_base /* 0 or 1 */);

/* Fixes component comp of node at value (rigid loading; may be called again to move it). */
int32_t dsm_problem_prescribe(
    DsmProblem *p,
    int64_t node,
    int32_t comp,
    double value /* position, length units */,
    int32_t index_base /* 0 or 1 */);

/* Adds a constant force on node (energy -f . x_node); forces on one node add up. */
int32_t dsm_problem_add_point_force(
    DsmProblem *p,
    int64_t node,
    const double *f /* [3] force (fx, fy, fz) */,
    int32_t index_base /* 0 or 1 */);

/* Removes all point forces. */
int32_t dsm_problem_clear_forces(DsmProblem *p);

/* Sets or moves the spherical indenter (LAMMPS fix indent): every node at
 * distance r < radius from centre gets energy k (radius - r)^3 / 3. */
int32_t dsm_problem_set_indenter(
    DsmProblem *p,
    const double *centre /* [3] */,
    double radius /* > 0 */,
    double k /* > 0, energy / length^3 */);

/* Removes the indenter. */
int32_t dsm_problem_clear_indenter(DsmProblem *p);

/* Total force the indenter exerts on the nodes at x (zeros without an indenter).
 * DSM_NON_FINITE (f untouched) when it overflows, e.g. for a huge k. */
int32_t dsm_problem_indenter_force(
    const DsmProblem *p,
    const double *x /* [ndof] full */,
    size_t ndof,
    double *f /* [3] */);

/* Total energy (elastic + forces + indenter) and gradient at x. */
int32_t dsm_problem_energy_gradient(
    const DsmProblem *p,
    const double *x /* [ndof] full */,
    size_t ndof,
    double *e /* [1] */,
    double *g /* [ndof] full gradient, 0 at fixed DOFs */);

/* Minimises the scene from x0 with method DSM_MIN_* (opt NULL = defaults).
 * x_out and *res are written only on success. x_out may be x0 (in place; the
 * one exception to "inputs and outputs must not overlap"). */
int32_t dsm_minimize(
    const DsmProblem *p,
    int32_t method,
    const DsmMinOptions *opt /* [1] or NULL */,
    const double *x0 /* [ndof] full start */,
    size_t ndof,
    double *x_out /* [ndof] full minimiser */,
    DsmMinResult *res /* [1] */);

/* As dsm_minimize on the model alone: every DOF free, no loads. */
int32_t dsm_model_minimize(
    const DsmModel *m,
    int32_t method,
    const DsmMinOptions *opt /* [1] or NULL */,
    const double *x0 /* [ndof] */,
    size_t ndof,
    double *x_out /* [ndof] */,
    DsmMinResult *res /* [1] */);

/* Nudged elastic band (improved tangent, climbing image) on the scene.
 * images[k * ndof + j]: entry j of image k (image-major); images 0 and
 * nimages - 1 are the fixed end states; nimages >= 3. images_out may be
 * images (in place). */
int32_t dsm_neb(
    const DsmProblem *p,
    const DsmPathOptions *opt /* [1] or NULL */,
    const double *images /* [nimages * ndof] image-major, full coordinates */,
    size_t nimages,
    size_t ndof,
    double *images_out /* [nimages * ndof] the relaxed path, same layout */,
    double *energies_out /* [nimages] total energy of every image */,
    DsmPathResult *res /* [1] */);

/* The string method (cubic-spline reparametrisation, final climbing step); as dsm_neb. */
int32_t dsm_string(
    const DsmProblem *p,
    const DsmPathOptions *opt /* [1] or NULL */,
    const double *images /* [nimages * ndof] image-major, full coordinates */,
    size_t nimages,
    size_t ndof,
    double *images_out /* [nimages * ndof] */,
    double *energies_out /* [nimages] */,
    DsmPathResult *res /* [1] */);

/* Number of negative Hessian eigenvalues on the free DOFs at x (lambda <
 * -1e-8 max |lambda|; dense up to 3000 free DOFs, shift-invert Lanczos above):
 * 1 at a first-order saddle. Optionally the nlowest lowest eigenvalues. */
int32_t dsm_saddle_check(
    const DsmProblem *p,
    const double *x /* [ndof] full */,
    size_t ndof,
    size_t *negative /* [1] */,
    double *lowest /* [nlowest] ascending, or NULL with nlowest == 0; nlowest <= 6 and <= nfree */,
    size_t nlowest);

/* ---- Single elements of the Koiter shell models (dsm::shell::element) ----
 * One element from the rest and current coordinates of its own nodes, as a
 * distributed engine evaluates it (the LAMMPS plugin, plugins/lammps/).
 * Coordinates are node-major (x0, y0, z0, x1, ...); young > 0 (force/length^2),
 * -1 < poisson <= 0.5, thickness > 0 (length). Outputs: the energy and,
 * unless gradient is NULL with ngradient == 0, its gradient with respect to x
 * (energy/length; the force is minus it). Node orders:
 *   membrane  [n0, n1, n2]                     (9 coordinates)
 *   hinge     [wing1, i, j, wing2]             (12): triangles (wing1, i, j), (wing2, j, i)
 *   averaged, quadfit  [c0, c1, c2, o0, o1, o2] (18): central triangle (c0, c1, c2),
 *             o_k opposite edge k = (c_{k+1}, c_{k+2}) in the neighbour triangle;
 *             weight = the rest area the stencil carries (own + borrowed, > 0).
 * A degenerate rest element (a zero-area rest triangle; for averaged and
 * quadfit also a zero-area neighbour triangle (c_{k+1}, c_{k+2}, o_k)) is
 * DSM_INVALID_ARGUMENT, NaN/Inf DSM_NON_FINITE. */
int32_t dsm_element_membrane(
    const double *rest /* [nrest = 9] rest coordinates */,
    size_t nrest,
    const double *x /* [nx = 9] current coordinates */,
    size_t nx,
    double young,
    double poisson,
    double thickness,
    double *energy /* [1] */,
    double *gradient /* [ngradient = 9], or NULL with ngradient == 0 */,
    size_t ngradient);

int32_t dsm_element_hinge(
    const double *rest /* [nrest = 12] */,
    size_t nrest,
    const double *x /* [nx = 12] */,
    size_t nx,
    double young,
    double poisson,
    double thickness,
    double *energy /* [1] */,
    double *gradient /* [ngradient = 12], or NULL with ngradient == 0 */,
    size_t ngradient);

int32_t dsm_element_averaged(
    const double *rest /* [nrest = 18] */,
    size_t nrest,
    const double *x /* [nx = 18] */,
    size_t nx,
    double young,
    double poisson,
    double thickness,
    double weight /* area the stencil carries (length^2) */,
    double *energy /* [1] */,
    double *gradient /* [ngradient = 18], or NULL with ngradient == 0 */,
    size_t ngradient);

int32_t dsm_element_quadfit(
    const double *rest /* [nrest = 18] */,
    size_t nrest,
    const double *x /* [nx = 18] */,
    size_t nx,
    double young,
    double poisson,
    double thickness,
    double weight /* area the stencil carries (length^2) */,
    double *energy /* [1] */,
    double *gradient /* [ngradient = 18], or NULL with ngradient == 0 */,
    size_t ngradient);

#ifdef __cplusplus
}
#endif

#endif /* DSM_H */
