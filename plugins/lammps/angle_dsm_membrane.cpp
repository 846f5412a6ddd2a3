#include "angle_dsm_membrane.h"

#include "atom.h"
#include "comm.h"
#include "dsm_kernels.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"

#include <cmath>
#include <mpi.h>

using namespace LAMMPS_NS;

AngleDsmMembrane::AngleDsmMembrane(LAMMPS *lmp) : Angle(lmp), mat(nullptr)
{
  writedata = 1;
}

AngleDsmMembrane::~AngleDsmMembrane()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(mat);
  }
}

void AngleDsmMembrane::allocate()
{
  allocated = 1;
  const int n = atom->nangletypes;
  memory->create(mat, 3 * (n + 1), "angle:dsm_mat");
  memory->create(setflag, n + 1, "angle:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
}

void AngleDsmMembrane::coeff(int narg, char **arg)
{
  if (!allocated) allocate();
  dsm_lammps::parse_material(lmp, narg, arg, atom->nangletypes, mat, setflag);
}

void AngleDsmMembrane::init_style()
{
  dsm_lammps::rest_coordinates(lmp);
}

double AngleDsmMembrane::equilibrium_angle(int /*type*/)
{
  return M_PI / 3.0;    // not used by dsm; triangles carry their own rest shape
}

void AngleDsmMembrane::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double **x = atom->x;
  double **f = atom->f;
  double **rest = dsm_lammps::rest_coordinates(lmp);
  int **anglelist = neighbor->anglelist;
  const int nanglelist = neighbor->nanglelist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  double xl[9], rl[9], g[9];

  for (int n = 0; n < nanglelist; n++) {
    const int idx[3] = {anglelist[n][0], anglelist[n][1], anglelist[n][2]};
    const int type = anglelist[n][3];
    for (int k = 0; k < 3; k++)
      for (int d = 0; d < 3; d++) {
        xl[3 * k + d] = x[idx[k]][d];
        rl[3 * k + d] = rest[idx[k]][d];
      }
    const double e =
        dsm_lammps::element(lmp, dsm_lammps::MEMBRANE, rl, xl, &mat[3 * type], 1.0, g);
    double f1[3], f2[3], f3[3];
    for (int d = 0; d < 3; d++) {
      f1[d] = -g[d];
      f2[d] = -g[3 + d];
      f3[d] = -g[6 + d];
    }
    if (newton_bond || idx[0] < nlocal)
      for (int d = 0; d < 3; d++) f[idx[0]][d] += f1[d];
    if (newton_bond || idx[1] < nlocal)
      for (int d = 0; d < 3; d++) f[idx[1]][d] += f2[d];
    if (newton_bond || idx[2] < nlocal)
      for (int d = 0; d < 3; d++) f[idx[2]][d] += f3[d];
    if (evflag)
      ev_tally(idx[0], idx[1], idx[2], nlocal, newton_bond, e, f1, f3, xl[0] - xl[3],
               xl[1] - xl[4], xl[2] - xl[5], xl[6] - xl[3], xl[7] - xl[4], xl[8] - xl[5]);
  }
}

double AngleDsmMembrane::single(int type, int i1, int i2, int i3)
{
  double **x = atom->x;
  double **rest = dsm_lammps::rest_coordinates(lmp);
  const int idx[3] = {i1, i2, i3};
  double xl[9], rl[9], g[9];
  for (int k = 0; k < 3; k++)
    for (int d = 0; d < 3; d++) {
      xl[3 * k + d] = x[idx[k]][d];
      rl[3 * k + d] = rest[idx[k]][d];
    }
  return dsm_lammps::element(lmp, dsm_lammps::MEMBRANE, rl, xl, &mat[3 * type], 1.0, g);
}

void AngleDsmMembrane::write_restart(FILE *fp)
{
  fwrite(&mat[3], sizeof(double), 3 * atom->nangletypes, fp);
}

void AngleDsmMembrane::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->nangletypes;
  if (comm->me == 0) utils::sfread(FLERR, &mat[3], sizeof(double), 3 * n, fp, nullptr, error);
  MPI_Bcast(&mat[3], 3 * n, MPI_DOUBLE, 0, world);
  for (int i = 1; i <= n; i++) setflag[i] = 1;
}

void AngleDsmMembrane::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->nangletypes; i++)
    fprintf(fp, "%d %.17g %.17g %.17g\n", i, mat[3 * i], mat[3 * i + 1], mat[3 * i + 2]);
}
