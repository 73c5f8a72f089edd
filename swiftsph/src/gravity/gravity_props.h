/* gravity_props.h - the constants of the gravity solver for one run.
 *
 * Filled once from the Gravity: parameters (SWIFT's names) and read by
 * every gravity task.  The solver (docs/swiftsph/gravity.md): a fast
 * multipole method on the cell octree to order GRAVITY_ORDER (Dehnen 2014,
 * SWIFT's form: Schaller et al. 2024), with particles softened by
 * gravity/softening.h; in a periodic box the tree's forces are truncated
 * beyond the split scale r_s (gravity/truncation.h) and a particle-mesh
 * solve (gravity/pm_mesh.h) adds the long range. */
#ifndef SWIFTSPH_GRAVITY_PROPS_H
#define SWIFTSPH_GRAVITY_PROPS_H

enum gravity_mac { GRAVITY_MAC_GEOMETRIC, GRAVITY_MAC_ADAPTIVE };

struct gravity_props {
  double G;                 /* Newton's constant in internal units */
  double eta;               /* time step dt = sqrt(2 eta epsilon / |a|) */
  enum gravity_mac mac;     /* opening criterion after the first step */
  double theta_cr;          /* geometric criterion's opening angle (< 1) */
  double epsilon_fmm;       /* adaptive criterion's relative accuracy */
  double epsilon_dm;        /* Plummer-equivalent softening of dark matter */
  double epsilon_baryon;    /* ... and of gas */
  /* periodic boxes only */
  int periodic;
  int mesh_side_length;     /* cells of the PM mesh per side (even) */
  double a_smooth;          /* r_s = a_smooth * box / mesh_side_length */
  double r_s;               /* split scale, internal length units */
  double r_cut_max;         /* no tree force beyond r_cut_max * r_s */
  double r_cut_min;         /* SWIFT's; no effect here (parameter_table.c) */
};

#endif
