/* lammpsplugin.h — the plugin registration interface of LAMMPS (PLUGIN package).
 *
 * Written for dsm from the LAMMPS manual's "Writing plugins" section
 * (https://docs.lammps.org/Developer_plugins.html), because the PyPI wheel
 * ships the style headers but not this one. LAMMPS's plugin loader
 * (src/PLUGIN/plugin.cpp) dlopen()s the shared object, looks up the C symbol
 * lammpsplugin_init and calls it with (LAMMPS *, dso handle, register
 * function); the plugin fills one lammpsplugin_t per style and passes it to
 * the register function, which copies it. The layout below (five strings, a
 * union of two creator pointers, the dso handle) is the one the loader of
 * LAMMPS 22 Jul 2025 reads; `version` is compared with the host's version
 * string only to print a note when they differ.
 */
#ifndef DSM_LAMMPSPLUGIN_H
#define DSM_LAMMPSPLUGIN_H

#ifdef __cplusplus
extern "C" {
#endif

/* creator of pair, bond, angle, dihedral, improper, kspace, command styles: (LAMMPS *) */
typedef void *(lammpsplugin_factory1)(void *);
/* creator of compute, fix, region styles: (LAMMPS *, argc, argv) */
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
    const char *version; /* LAMMPS version string the plugin was compiled for */
    const char *style;   /* "angle", "dihedral", ... */
    const char *name;    /* style name used in the input script */
    const char *info;
    const char *author;
    union {
        lammpsplugin_factory1 *v1;
        lammpsplugin_factory2 *v2;
    } creator;
    void *handle; /* dso handle passed to lammpsplugin_init */
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);
typedef void (*lammpsplugin_initfunc)(void *, void *, void *);

/* the one symbol LAMMPS looks up in a plugin */
void lammpsplugin_init(void *lmp, void *handle, void *regfunc);

#ifdef __cplusplus
}
#endif

#endif
