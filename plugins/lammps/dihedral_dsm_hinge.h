/* dihedral_style dsm/hinge: dsm's hinge bending, one dihedral per interior
 * edge, atoms [wing1, i, j, wing2] (triangles (wing1, i, j) and (wing2, j, i)).
 * dihedral_coeff N E nu t. Needs the per-atom rest coordinates. */
#ifndef DSM_DIHEDRAL_HINGE_H
#define DSM_DIHEDRAL_HINGE_H

#include "dihedral.h"

namespace LAMMPS_NS {

class DihedralDsmHinge : public Dihedral {
 public:
  DihedralDsmHinge(class LAMMPS *);
  ~DihedralDsmHinge() override;
  void compute(int, int) override;
  void coeff(int, char **) override;
  void init_style() override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_data(FILE *) override;

 protected:
  double *mat;    // E, nu, t per type
  void allocate();
};

}    // namespace LAMMPS_NS

#endif
