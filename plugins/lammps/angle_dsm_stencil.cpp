#include "angle_dsm_stencil.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"

#include <cmath>
#include <mpi.h>

using namespace LAMMPS_NS;

AngleDsmStencil::AngleDsmStencil(LAMMPS *lmp, dsm_lammps::Kind k) :
    Angle(lmp), kind(k), mat(nullptr)
{
  writedata = 1;
}

AngleDsmStencil::~AngleDsmStencil()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(mat);
  }
}

void AngleDsmStencil::allocate()
{
  allocated = 1;
  const int n = atom->nangletypes;
  memory->create(mat, 3 * (n + 1), "angle:dsm_mat");
  memory->create(setflag, n + 1, "angle:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
}

void AngleDsmStencil::coeff(int narg, char **arg)
{
  if (!allocated) allocate();
  dsm_lammps::parse_material(lmp, narg, arg, atom->nangletypes, mat, setflag);
}

static void stencil_tables(LAMMPS *lmp, int **&stencil, double **&weight, int &slots)
{
  int flag = -1, cols = -1, ghost = 0;
  int is = lmp->atom->find_custom_ghost("dsm_stencil", flag, cols, ghost);
  if (is < 0 || flag != 0 || cols % 4 != 0 || !ghost)
    lmp->error->all(FLERR, "dsm stencil styles need fix property/atom i2_dsm_stencil 4*S ghost "
                           "yes (read with read_data ... fix ID NULL Stencils)");
  slots = cols / 4;
  int iw = lmp->atom->find_custom_ghost("dsm_weight", flag, cols, ghost);
  if (iw < 0 || flag != 1 || cols != slots || !ghost)
    lmp->error->all(FLERR, "dsm stencil styles need fix property/atom d2_dsm_weight S ghost yes "
                           "with S = (columns of i2_dsm_stencil) / 4");
  stencil = lmp->atom->iarray[is];
  weight = lmp->atom->darray[iw];
}

void AngleDsmStencil::init_style()
{
  dsm_lammps::rest_coordinates(lmp);
  int **s;
  double **w;
  int slots;
  stencil_tables(lmp, s, w, slots);
  if (!force->newton_bond)
    error->all(FLERR, "angle styles dsm/averaged and dsm/quadfit require newton_bond on");
}

double AngleDsmStencil::equilibrium_angle(int /*type*/)
{
  return M_PI / 3.0;    // not used by dsm
}

double AngleDsmStencil::gather(int i1, int i2, int i3, int *idx, double *xl, double *rl)
{
  int **stencil;
  double **weight;
  int slots;
  stencil_tables(lmp, stencil, weight, slots);
  double **x = atom->x;
  double **rest = dsm_lammps::rest_coordinates(lmp);
  tagint *tag = atom->tag;
  int s = 0;
  const char *style = kind == dsm_lammps::AVERAGED ? "dsm/averaged" : "dsm/quadfit";
  while (s < slots && stencil[i1][4 * s] != tag[i2]) s++;
  if (s == slots)
    error->one(FLERR, "angle style {}: atom {} has no Stencils slot for angle ({} {} {})", style,
               tag[i1], tag[i1], tag[i2], tag[i3]);
  idx[0] = i1;
  idx[1] = i2;
  idx[2] = i3;
  // The outer atoms' ids come from the data file's Stencils section: check each
  // before mapping it (atom->map indexes an array by the id, unchecked).
  for (int k = 0; k < 3; k++) {
    const tagint t = stencil[i1][4 * s + 1 + k];
    if (t < 1 || t > atom->map_tag_max)
      error->one(FLERR,
                 "angle style {}: the Stencils row of atom {} (slot {}, outer atom o{}) names "
                 "atom id {}, but atom ids run from 1 to {}",
                 style, tag[i1], s + 1, k, t, atom->map_tag_max);
    const int j = atom->map(t);
    if (j < 0 || j >= atom->nlocal + atom->nghost)
      error->one(FLERR,
                 "angle style {}: the Stencils row of atom {} (slot {}, outer atom o{}) names "
                 "atom id {}, which is not on this rank: no atom has that id, or comm_modify "
                 "cutoff is shorter than a stencil",
                 style, tag[i1], s + 1, k, t);
    idx[3 + k] = domain->closest_image(i1, j);
  }
  for (int k = 0; k < 6; k++)
    for (int d = 0; d < 3; d++) {
      xl[3 * k + d] = x[idx[k]][d];
      rl[3 * k + d] = rest[idx[k]][d];
    }
  return weight[i1][s];
}

void AngleDsmStencil::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double **f = atom->f;
  int **anglelist = neighbor->anglelist;
  const int nanglelist = neighbor->nanglelist;
  int idx[6];
  double xl[18], rl[18], g[18];

  for (int n = 0; n < nanglelist; n++) {
    const int type = anglelist[n][3];
    const double w = gather(anglelist[n][0], anglelist[n][1], anglelist[n][2], idx, xl, rl);
    const double e = dsm_lammps::element(lmp, kind, rl, xl, &mat[3 * type], w, g);
    // newton_bond is on: every atom (owned or ghost) gets its force; reverse
    // communication sums ghost forces into their owners.
    for (int k = 0; k < 6; k++)
      for (int d = 0; d < 3; d++) f[idx[k]][d] -= g[3 * k + d];
    if (!evflag) continue;
    if (eflag_global) energy += e;
    if (eflag_atom)
      for (int k = 0; k < 6; k++) eatom[idx[k]] += e / 6.0;
    if (vflag_either) {
      // W = sum_k (x_k - x_c0) f_k (translation invariant since sum_k f_k = 0)
      double v[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
      for (int k = 1; k < 6; k++) {
        const double r[3] = {xl[3 * k] - xl[0], xl[3 * k + 1] - xl[1], xl[3 * k + 2] - xl[2]};
        const double fk[3] = {-g[3 * k], -g[3 * k + 1], -g[3 * k + 2]};
        v[0] += r[0] * fk[0];
        v[1] += r[1] * fk[1];
        v[2] += r[2] * fk[2];
        v[3] += r[0] * fk[1];
        v[4] += r[0] * fk[2];
        v[5] += r[1] * fk[2];
      }
      if (vflag_global)
        for (int m = 0; m < 6; m++) virial[m] += v[m];
      if (vflag_atom)
        for (int k = 0; k < 6; k++)
          for (int m = 0; m < 6; m++) vatom[idx[k]][m] += v[m] / 6.0;
    }
  }
}

double AngleDsmStencil::single(int type, int i1, int i2, int i3)
{
  int idx[6];
  double xl[18], rl[18], g[18];
  const double w = gather(i1, i2, i3, idx, xl, rl);
  return dsm_lammps::element(lmp, kind, rl, xl, &mat[3 * type], w, g);
}

void AngleDsmStencil::write_restart(FILE *fp)
{
  fwrite(&mat[3], sizeof(double), 3 * atom->nangletypes, fp);
}

void AngleDsmStencil::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->nangletypes;
  if (comm->me == 0) utils::sfread(FLERR, &mat[3], sizeof(double), 3 * n, fp, nullptr, error);
  MPI_Bcast(&mat[3], 3 * n, MPI_DOUBLE, 0, world);
  for (int i = 1; i <= n; i++) setflag[i] = 1;
}

void AngleDsmStencil::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nangletypes; i++)
    fprintf(fp, "%d %.17g %.17g %.17g\n", i, mat[3 * i], mat[3 * i + 1], mat[3 * i + 2]);
}
