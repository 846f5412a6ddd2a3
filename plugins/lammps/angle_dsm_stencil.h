/* angle_style dsm/averaged and dsm/quadfit: dsm's triangle-averaged and
 * quadratic-fit bending, one angle per 6-node stencil, atoms = its central
 * triangle (c0, c1, c2). The three outer atoms o0..o2 and the stencil's area
 * weight are per-atom data of c0 (fix property/atom i2_dsm_stencil 4*S and
 * d2_dsm_weight S, ghost yes; slot s: [tag c1, tag o0, tag o1, tag o2] and
 * its weight), so they migrate with the atoms; the outer atoms are reached as
 * ghosts, so comm_modify cutoff must cover a stencil (the data writer sets it).
 * angle_coeff N E nu t. Requires newton_bond on. */
#ifndef DSM_ANGLE_STENCIL_H
#define DSM_ANGLE_STENCIL_H

#include "angle.h"
#include "dsm_kernels.h"

namespace LAMMPS_NS {

class AngleDsmStencil : public Angle {
 public:
  AngleDsmStencil(class LAMMPS *, dsm_lammps::Kind);
  ~AngleDsmStencil() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_angle(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, int, int, int) override;

 protected:
  dsm_lammps::Kind kind;
  double *mat;    // E, nu, t per type
  void allocate();
  // gathers the 6 atoms of the stencil of angle (i1, i2, i3); returns its weight
  double gather(int i1, int i2, int i3, int *idx, double *xl, double *rl);
};

class AngleDsmAveraged : public AngleDsmStencil {
 public:
  AngleDsmAveraged(class LAMMPS *lmp) : AngleDsmStencil(lmp, dsm_lammps::AVERAGED) {}
};

class AngleDsmQuadfit : public AngleDsmStencil {
 public:
  AngleDsmQuadfit(class LAMMPS *lmp) : AngleDsmStencil(lmp, dsm_lammps::QUADFIT) {}
};

}    // namespace LAMMPS_NS

#endif
