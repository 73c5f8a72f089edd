/* part.h - what swiftsph stores per gas particle.
 *
 * struct part holds what the interaction loops read and write: the state at
 * the current time (drifted position, predicted velocity and internal
 * energy), the density-loop sums and the force-loop results.  struct xpart
 * holds what only the integrator touches: the velocity and energy integrated
 * by the kicks (to the "kick time", half a step ahead), and the time line of
 * the particle.  Keeping them apart keeps the interaction loops' working set
 * small.  Both arrays are ordered by cell after every rebuild. */
#ifndef SWIFTSPH_PART_H
#define SWIFTSPH_PART_H

#include <stdint.h>

typedef int64_t integertime_t;

struct part {
  double x[3];      /* position at the current time */
  float v[3];       /* velocity predicted to the current time */
  float a_hydro[3]; /* acceleration from the force loop */
  float mass;
  float h;          /* smoothing length; the kernel's support is gamma_K h */
  float u;          /* specific internal energy predicted to the current time */
  float u_dt;       /* du/dt from the force loop */
  float rho;        /* density */
  float pressure;   /* from the equation of state, set in the ghost */
  float pressure_ratio; /* P / ((gamma - 1) rho u): 1, or with the
                           pressure-energy formulation the smoothed
                           pressure's ratio to the particle's own, kept
                           while drifts and kicks change rho and u */
  float pressure_gradh; /* pressure-energy grad-h term: pair factor
                           f_ij = 1 - pressure_gradh / (m_j u_j) */
  float soundspeed;
  float f_gradh;    /* 1 / Omega, Price (2012) eq. 103 */
  float balsara;    /* Balsara (1995) switch, in [0,1] */
  float alpha_visc; /* time-dependent viscosity coefficient */
  float div_v;      /* velocity divergence (trace of grad_v); the drift
                       predicts h with d ln h / dt = div_v / 3 */
  float v_sig_max;  /* largest signal velocity seen in the force loop */
  /* Velocity gradient d v^l / d x^k in grad_v[l][k]: summed by the density
   * loop, normalised at its end; the force loop's viscosity reconstructs
   * velocities with it. */
  float grad_v[3][3];

  /* Density-loop sums, valid between the density loop and the ghost. */
  float wcount;     /* sum_j W(r_ij, h_i): number density */
  float wcount_dh;  /* its derivative with respect to h_i */
  float rho_dh;     /* d rho / d h_i */
  float rho_u;      /* sum_j m_j u_j W(r_ij, h_i) = P-bar / (gamma - 1) */
  float rho_u_dh;   /* its derivative with respect to h_i */

  long long id;
  integertime_t ti_begin; /* start of the current step */
  integertime_t ti_end;   /* end of the current step: active when now */
  signed char time_bin;   /* step length is 2^time_bin ticks */
  signed char wakeup_bin; /* limiter: smallest neighbour bin + delta, or
                             127 when no neighbour asked for a wake-up */
};

struct xpart {
  float v_full[3];        /* velocity integrated by the kicks */
  float u_full;           /* internal energy integrated by the kicks */
  integertime_t ti_kick;  /* time the kicks integrated v_full/u_full to */
  float x_diff_rebuild[3];/* displacement since the last rebuild */
  float x_diff_sort[3];   /* displacement since its top cell's last sort */
  long long gpart;        /* index of its gpart in the space's array (-1
                             without gravity); gpart.part links back, and
                             every rebuild repairs both */
};

#endif
