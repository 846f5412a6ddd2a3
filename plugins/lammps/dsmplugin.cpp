/* dsmplugin.so: registers the dsm Koiter shell styles with LAMMPS
 * (plugin load build/lammps/dsmplugin.so):
 *   angle_style    dsm/membrane  Koiter membrane, one angle per triangle
 *   dihedral_style dsm/hinge     hinge bending, one dihedral per interior edge
 *   angle_style    dsm/averaged  triangle-averaged bending, one angle per stencil
 *   angle_style    dsm/quadfit   quadratic-fit bending, one angle per stencil
 * Membrane and a stencil bending combine with angle_style hybrid. */
#include "lammpsplugin.h"

#include "angle_dsm_membrane.h"
#include "angle_dsm_stencil.h"
#include "dihedral_dsm_hinge.h"

#ifndef DSM_LAMMPS_VERSION
#define DSM_LAMMPS_VERSION "22 Jul 2025"
#endif

using namespace LAMMPS_NS;

static Angle *membrane_creator(LAMMPS *lmp) { return new AngleDsmMembrane(lmp); }
static Angle *averaged_creator(LAMMPS *lmp) { return new AngleDsmAveraged(lmp); }
static Angle *quadfit_creator(LAMMPS *lmp) { return new AngleDsmQuadfit(lmp); }
static Dihedral *hinge_creator(LAMMPS *lmp) { return new DihedralDsmHinge(lmp); }

static void reg(void *lmp, void *handle, lammpsplugin_regfunc f, const char *style,
                const char *name, const char *info, lammpsplugin_factory1 *creator)
{
  lammpsplugin_t plugin;
  plugin.version = DSM_LAMMPS_VERSION;
  plugin.style = style;
  plugin.name = name;
  plugin.info = info;
  plugin.author = "dsm (discrete thin-shell mechanics)";
  plugin.creator.v1 = creator;
  plugin.handle = handle;
  (*f)(&plugin, lmp);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto f = (lammpsplugin_regfunc) regfunc;
  reg(lmp, handle, f, "angle", "dsm/membrane", "dsm Koiter membrane angle style",
      (lammpsplugin_factory1 *) &membrane_creator);
  reg(lmp, handle, f, "dihedral", "dsm/hinge", "dsm hinge bending dihedral style",
      (lammpsplugin_factory1 *) &hinge_creator);
  reg(lmp, handle, f, "angle", "dsm/averaged", "dsm triangle-averaged bending angle style",
      (lammpsplugin_factory1 *) &averaged_creator);
  reg(lmp, handle, f, "angle", "dsm/quadfit", "dsm quadratic-fit bending angle style",
      (lammpsplugin_factory1 *) &quadfit_creator);
}
