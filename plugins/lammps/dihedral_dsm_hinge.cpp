#include "dihedral_dsm_hinge.h"

#include "atom.h"
#include "comm.h"
#include "dsm_kernels.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neighbor.h"

#include <mpi.h>

using namespace LAMMPS_NS;

DihedralDsmHinge::DihedralDsmHinge(LAMMPS *lmp) : Dihedral(lmp), mat(nullptr)
{
  writedata = 1;
}

DihedralDsmHinge::~DihedralDsmHinge()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(mat);
  }
}

void DihedralDsmHinge::allocate()
{
  allocated = 1;
  const int n = atom->ndihedraltypes;
  memory->create(mat, 3 * (n + 1), "dihedral:dsm_mat");
  memory->create(setflag, n + 1, "dihedral:setflag");
  for (int i = 1; i <= n; i++) setflag[i] = 0;
}

void DihedralDsmHinge::coeff(int narg, char **arg)
{
  if (!allocated) allocate();
  dsm_lammps::parse_material(lmp, narg, arg, atom->ndihedraltypes, mat, setflag);
}

void DihedralDsmHinge::init_style()
{
  dsm_lammps::rest_coordinates(lmp);
}

void DihedralDsmHinge::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);
  double **x = atom->x;
  double **f = atom->f;
  double **rest = dsm_lammps::rest_coordinates(lmp);
  int **dihedrallist = neighbor->dihedrallist;
  const int ndihedrallist = neighbor->ndihedrallist;
  const int nlocal = atom->nlocal;
  const int newton_bond = force->newton_bond;
  double xl[12], rl[12], g[12];

  for (int n = 0; n < ndihedrallist; n++) {
    const int idx[4] = {dihedrallist[n][0], dihedrallist[n][1], dihedrallist[n][2],
                        dihedrallist[n][3]};
    const int type = dihedrallist[n][4];
    for (int k = 0; k < 4; k++)
      for (int d = 0; d < 3; d++) {
        xl[3 * k + d] = x[idx[k]][d];
        rl[3 * k + d] = rest[idx[k]][d];
      }
    const double e = dsm_lammps::element(lmp, dsm_lammps::HINGE, rl, xl, &mat[3 * type], 1.0, g);
    double fk[4][3];
    for (int k = 0; k < 4; k++)
      for (int d = 0; d < 3; d++) fk[k][d] = -g[3 * k + d];
    for (int k = 0; k < 4; k++)
      if (newton_bond || idx[k] < nlocal)
        for (int d = 0; d < 3; d++) f[idx[k]][d] += fk[k][d];
    if (evflag)
      ev_tally(idx[0], idx[1], idx[2], idx[3], nlocal, newton_bond, e, fk[0], fk[2], fk[3],
               xl[0] - xl[3], xl[1] - xl[4], xl[2] - xl[5], xl[6] - xl[3], xl[7] - xl[4],
               xl[8] - xl[5], xl[9] - xl[6], xl[10] - xl[7], xl[11] - xl[8]);
  }
}

void DihedralDsmHinge::write_restart(FILE *fp)
{
  fwrite(&mat[3], sizeof(double), 3 * atom->ndihedraltypes, fp);
}

void DihedralDsmHinge::read_restart(FILE *fp)
{
  allocate();
  const int n = atom->ndihedraltypes;
  if (comm->me == 0) utils::sfread(FLERR, &mat[3], sizeof(double), 3 * n, fp, nullptr, error);
  MPI_Bcast(&mat[3], 3 * n, MPI_DOUBLE, 0, world);
  for (int i = 1; i <= n; i++) setflag[i] = 1;
}

void DihedralDsmHinge::write_data(FILE *fp)
{
  for (int i = 1; i <= atom->ndihedraltypes; i++)
    fprintf(fp, "%d %.17g %.17g %.17g\n", i, mat[3 * i], mat[3 * i + 1], mat[3 * i + 2]);
}
