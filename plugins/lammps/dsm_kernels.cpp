#include "dsm_kernels.h"

#include "atom.h"
#include "error.h"
#include "utils.h"

#include "dsm.h"

#include <string>

namespace LAMMPS_NS {
namespace dsm_lammps {

double element(LAMMPS *lmp, Kind kind, const double *rest, const double *x, const double *mat,
               double weight, double *gradient)
{
  double e = 0.0;
  int32_t st = DSM_OK;
  switch (kind) {
    case MEMBRANE:
      st = dsm_element_membrane(rest, 9, x, 9, mat[0], mat[1], mat[2], &e, gradient, 9);
      break;
    case HINGE:
      st = dsm_element_hinge(rest, 12, x, 12, mat[0], mat[1], mat[2], &e, gradient, 12);
      break;
    case AVERAGED:
      st = dsm_element_averaged(rest, 18, x, 18, mat[0], mat[1], mat[2], weight, &e, gradient,
                                18);
      break;
    case QUADFIT:
      st = dsm_element_quadfit(rest, 18, x, 18, mat[0], mat[1], mat[2], weight, &e, gradient, 18);
      break;
  }
  if (st != DSM_OK) {
    char buf[512];
    dsm_last_error_message(buf, sizeof(buf));
    lmp->error->one(FLERR, std::string("dsm element kernel failed: ") + buf);
  }
  return e;
}

double **rest_coordinates(LAMMPS *lmp)
{
  int flag = -1, cols = -1, ghost = 0;
  int idx = lmp->atom->find_custom_ghost("dsm_rest", flag, cols, ghost);
  if (idx < 0 || flag != 1 || cols != 3)
    lmp->error->all(FLERR,
                    "dsm styles need the rest coordinates: fix ID all property/atom d2_dsm_rest 3 "
                    "ghost yes, read with read_data ... fix ID NULL Rest");
  if (!ghost) lmp->error->all(FLERR, "fix property/atom d2_dsm_rest needs 'ghost yes'");
  return lmp->atom->darray[idx];
}

void parse_material(LAMMPS *lmp, int narg, char **arg, int ntypes, double *mat, int *setflag)
{
  if (narg != 4) lmp->error->all(FLERR, "dsm coeff: expected 'type E nu t'");
  int ilo, ihi;
  utils::bounds(FLERR, arg[0], 1, ntypes, ilo, ihi, lmp->error);
  double young = utils::numeric(FLERR, arg[1], false, lmp);
  double nu = utils::numeric(FLERR, arg[2], false, lmp);
  double t = utils::numeric(FLERR, arg[3], false, lmp);
  if (!(young > 0.0) || !(t > 0.0) || !(nu > -1.0 && nu <= 0.5))
    lmp->error->all(FLERR, "dsm coeff: need E > 0, -1 < nu <= 0.5, t > 0");
  for (int i = ilo; i <= ihi; i++) {
    mat[3 * i] = young;
    mat[3 * i + 1] = nu;
    mat[3 * i + 2] = t;
    setflag[i] = 1;
  }
}

}    // namespace dsm_lammps
}    // namespace LAMMPS_NS
