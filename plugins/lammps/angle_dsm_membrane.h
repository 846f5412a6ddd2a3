/* angle_style dsm/membrane: the Koiter membrane of dsm, one angle per triangle
 * (atoms = the triangle's nodes). angle_coeff N E nu t. Needs the per-atom
 * rest coordinates (fix property/atom d2_dsm_rest 3 ghost yes). */
#ifndef DSM_ANGLE_MEMBRANE_H
#define DSM_ANGLE_MEMBRANE_H

#include "angle.h"

namespace LAMMPS_NS {

class AngleDsmMembrane : public Angle {
 public:
  AngleDsmMembrane(class LAMMPS *);
  ~AngleDsmMembrane() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  void init_style() override;
  double equilibrium_angle(int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;
  double single(int, int, int, int) override;

 protected:
  double *mat;    // E, nu, t per type: mat[3 * type + k]
  void allocate();
};

}    // namespace LAMMPS_NS

#endif
