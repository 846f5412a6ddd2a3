/* dsm_kernels.h — what the dsm LAMMPS styles share: the per-atom rest
 * coordinates and stencil tables (fix property/atom), the per-type Koiter
 * material, and the calls into dsm's C ABI (include/dsm.h, dsm_element_*).
 *
 * The physics lives in dsm (Rust); these styles only gather the coordinates
 * of each element's atoms, call dsm, and scatter forces / tally energy and
 * virial as LAMMPS expects.
 */
#ifndef DSM_LAMMPS_KERNELS_H
#define DSM_LAMMPS_KERNELS_H

#include "pointers.h"

namespace LAMMPS_NS {
namespace dsm_lammps {

/* Element kinds, in the order of dsm::shell::element::ElementKind. */
enum Kind { MEMBRANE = 0, HINGE = 1, AVERAGED = 2, QUADFIT = 3 };

/* Energy and gradient of one element of `kind` (3 * nnode coordinates each);
 * `weight` is the stencil area of the 6-node kinds. On a dsm error this calls
 * error->one with dsm's message (never returns). */
double element(LAMMPS *lmp, Kind kind, const double *rest, const double *x, const double *mat,
               double weight, double *gradient);

/* The per-atom rest coordinates (fix property/atom d2_dsm_rest 3 ghost yes):
 * rest[i][0..2] for owned and ghost atom i. Errors when missing. */
double **rest_coordinates(LAMMPS *lmp);

/* Per-type material E, nu, t: parses "coeff N E nu t" into mat[3*type]. */
void parse_material(LAMMPS *lmp, int narg, char **arg, int ntypes, double *mat, int *setflag);

}    // namespace dsm_lammps
}    // namespace LAMMPS_NS

#endif
