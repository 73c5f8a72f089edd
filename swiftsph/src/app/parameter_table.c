/* parameter_table.c - every run-time parameter swiftsph knows, in one table.
 *
 * Section and key names are SWIFT's where SWIFT has the parameter, so a
 * SWIFT parameter file's hydro sections read here unchanged.  A NULL
 * default means the parameter is required (a scene gives it, or the file,
 * or -P).  docs/swiftsph/parameters.md is generated from the same table by
 * `swiftsph --help`. */
#include "app/app.h"

#include <math.h>

#define ANY -HUGE_VAL, HUGE_VAL
#define POSITIVE 1e-300, HUGE_VAL
#define NON_NEGATIVE 0, HUGE_VAL

static const struct param_spec table[] = {
    {"InternalUnitSystem:UnitMass_in_cgs", PARAM_DOUBLE, "1", POSITIVE, NULL,
     "internal mass unit [g]"},
    {"InternalUnitSystem:UnitLength_in_cgs", PARAM_DOUBLE, "1", POSITIVE, NULL,
     "internal length unit [cm]"},
    {"InternalUnitSystem:UnitVelocity_in_cgs", PARAM_DOUBLE, "1", POSITIVE,
     NULL, "internal velocity unit [cm/s]"},
    {"InternalUnitSystem:UnitCurrent_in_cgs", PARAM_DOUBLE, "1", POSITIVE,
     NULL, "internal current unit [A]"},
    {"InternalUnitSystem:UnitTemp_in_cgs", PARAM_DOUBLE, "1", POSITIVE, NULL,
     "internal temperature unit [K]"},

    {"TimeIntegration:time_begin", PARAM_DOUBLE, "0", ANY, NULL,
     "start time [internal units]"},
    {"TimeIntegration:time_end", PARAM_DOUBLE, NULL, ANY, NULL,
     "end time [internal units]"},
    {"TimeIntegration:dt_min", PARAM_DOUBLE, "1e-10", POSITIVE, NULL,
     "smallest time step allowed; a smaller one stops the run"},
    {"TimeIntegration:dt_max", PARAM_DOUBLE, NULL, POSITIVE, NULL,
     "largest time step"},
    {"TimeIntegration:limiter", PARAM_BOOL, "1", 0, 1, NULL,
     "time-step limiter: wake up neighbours of much shorter steps"},
    {"TimeIntegration:max_bin_difference", PARAM_INT, "2", 1, 10, NULL,
     "limiter: largest time-bin difference between neighbours (2 = factor 4)"},

    {"Snapshots:basename", PARAM_STRING, "snapshot", ANY, NULL,
     "snapshots are <basename>_NNNN.hdf5"},
    {"Snapshots:subdir", PARAM_STRING, ".", ANY, NULL,
     "directory of the snapshots (created if missing)"},
    {"Snapshots:time_first", PARAM_DOUBLE, "0", ANY, NULL,
     "time of the first snapshot"},
    {"Snapshots:delta_time", PARAM_DOUBLE, NULL, NON_NEGATIVE, NULL,
     "time between snapshots (0: only the first and the last)"},
    {"Snapshots:accelerations", PARAM_BOOL, "0", 0, 1, NULL,
     "also write each particle's total acceleration (Accelerations)"},
    {"Statistics:delta_time", PARAM_DOUBLE, NULL, NON_NEGATIVE, NULL,
     "time between lines of statistics.txt (0: only the first)"},

    /* Wendland C2 at SWIFT's eta 1.2348 (57 neighbours), not SWIFT's
     * cubic spline (48) nor Wendland C2 at 1.4 (83): from glasses it has
     * the lowest sod error of the three at n = 32 (0.0108), a Sedov peak
     * at 64^3 above 2.8 (2.81; cubic 2.80, 1.4: 2.74), the highest Noh
     * post-shock density (50.8 at n = 64; 1.4: 48.9), and its runs take
     * 45-95% of their time at 1.4 (the sweep's); at 1.4 the Gresho
     * vortex's error is lower at a given resolution (about the same for a
     * given time) and Kelvin-Helmholtz grows faster at n = 64.  The cubic
     * spline pairs at 1.4 (swiftsph/analysis/pairing.py), Wendland kernels
     * do not (Dehnen & Aly 2012).  The shear-flow scenes set 1.8 and the
     * square pressure-energy SPH as their own defaults (scenes.c).
     * docs/swiftsph/hydro.md and docs/results/accuracy.md give the
     * figures. */
    {"SPH:kernel", PARAM_STRING, "wendland_c2", ANY,
     "cubic_spline|quartic_spline|quintic_spline|wendland_c2|wendland_c4|"
     "wendland_c6",
     "smoothing kernel (Dehnen & Aly 2012 convention)"},
    {"SPH:formulation", PARAM_STRING, "density_energy", ANY,
     "density_energy|pressure_energy",
     "pressure force: Price (2012) density-energy or Hopkins (2013) "
     "pressure-energy SPH"},
    {"SPH:resolution_eta", PARAM_DOUBLE, "1.2348", 0.5, 5, NULL,
     "h = eta (m / rho)^(1/3)"},
    {"SPH:h_tolerance", PARAM_DOUBLE, "1e-4", 1e-7, 0.1, NULL,
     "relative tolerance of the smoothing-length solve"},
    {"SPH:max_ghost_iterations", PARAM_INT, "30", 1, 1000, NULL,
     "Newton-Raphson steps of the smoothing-length solve"},
    {"SPH:h_max", PARAM_DOUBLE, "1e30", POSITIVE, NULL,
     "largest smoothing length [internal units]"},
    {"SPH:h_min", PARAM_DOUBLE, "0", NON_NEGATIVE, NULL,
     "smallest smoothing length [internal units]"},
    {"SPH:CFL_condition", PARAM_DOUBLE, "0.1", 1e-4, 1, NULL,
     "Courant factor: dt = 2 CFL H / v_sig"},
    {"SPH:adiabatic_index", PARAM_DOUBLE, "1.6666666666666667", 1.0001, 10,
     NULL, "gamma of the ideal-gas equation of state"},
    {"SPH:minimal_temperature", PARAM_DOUBLE, "0", NON_NEGATIVE, NULL,
     "floor of the gas temperature [K]"},
    {"SPH:H_mass_fraction", PARAM_DOUBLE, "0.756", 0, 1, NULL,
     "hydrogen mass fraction: mean molecular weight for the floor"},
    {"SPH:viscosity_switch", PARAM_STRING, "morris_monaghan", ANY,
     "constant|morris_monaghan",
     "artificial viscosity: fixed alpha, or Morris & Monaghan (1997)"},
    {"SPH:viscosity_alpha", PARAM_DOUBLE, "0.8", NON_NEGATIVE, NULL,
     "viscosity alpha (constant switch), or its initial value"},
    {"SPH:viscosity_alpha_min", PARAM_DOUBLE, "0.1", NON_NEGATIVE, NULL,
     "floor of the time-dependent alpha"},
    {"SPH:viscosity_alpha_max", PARAM_DOUBLE, "2.0", NON_NEGATIVE, NULL,
     "ceiling of the time-dependent alpha"},
    {"SPH:viscosity_length", PARAM_DOUBLE, "0.1", 1e-3, 10, NULL,
     "decay: tau = h / (viscosity_length c)"},
    {"SPH:viscosity_beta", PARAM_DOUBLE, "3.0", NON_NEGATIVE, NULL,
     "v_sig = c_i + c_j - beta mu_ij"},
    {"SPH:viscosity_reconstruction", PARAM_BOOL, "1", 0, 1, NULL,
     "viscosity sees velocities reconstructed to the pair's midpoint"},
    /* 0.1, not Price's 1: with individual time steps, alpha 1 let the
     * frozen fluxes of long-step neighbours of the Sedov blast gain 2.2%
     * of the energy at 16^3 (alpha 0.1: -0.10%, 0.3: -0.11%, 0: -0.18%). */
    {"SPH:diffusion_alpha", PARAM_DOUBLE, "0.1", NON_NEGATIVE, NULL,
     "artificial conduction (Price 2008); 0 switches it off"},

    /* Gravity: SWIFT's section and names.  Newton's constant comes from
     * the internal units unless PhysicalConstants:G sets it (the gravity
     * scenes use G = 1).  MAC, theta_cr and epsilon_fmm default to the
     * front's best for 1% error in docs/results/gravity.md; SWIFT's for the
     * mesh's a_smooth (1.25) and r_cut_min (0.1), not for r_cut_max
     * (below). */
    {"PhysicalConstants:G", PARAM_DOUBLE, "0", NON_NEGATIVE, NULL,
     "Newton's constant in internal units (0: from the unit system)"},
    {"Gravity:eta", PARAM_DOUBLE, "0.025", 1e-6, 10, NULL,
     "time step dt = sqrt(2 eta epsilon / |a|)"},
    /* The sweep's front at 1% (docs/results/gravity.md, Plummer 64,000
     * all active, one run on a loaded 2-vCPU machine, 2 threads): adaptive
     * at 1e-2 took 440 ms per step for a 99th-percentile error of 6.9e-3,
     * 3e-3 640 ms for 2.9e-3 (median 1.9e-4), geometric 0.7 766 ms for
     * 6.9e-3.  3e-3, not 1e-2: the Plummer sphere's energy drifts by
     * 1.3e-4 to t = 10 at 1e-2 (target 1e-4; docs/swiftsph/gravity.md).
     * theta_cr 0.5 is the first step's (geometric) criterion. */
    {"Gravity:MAC", PARAM_STRING, "adaptive", ANY, "adaptive|geometric",
     "multipole acceptance: adaptive (Dehnen 2014) or geometric (theta_cr); "
     "the first step is always geometric"},
    {"Gravity:theta_cr", PARAM_DOUBLE, "0.5", 1e-3, 0.999, NULL,
     "opening angle of the geometric criterion"},
    {"Gravity:epsilon_fmm", PARAM_DOUBLE, "0.003", 1e-12, 1, NULL,
     "relative force accuracy of the adaptive criterion"},
    {"Gravity:max_physical_DM_softening", PARAM_DOUBLE, "0", NON_NEGATIVE,
     NULL, "Plummer-equivalent softening of dark matter [internal units]"},
    {"Gravity:max_physical_baryon_softening", PARAM_DOUBLE, "0", NON_NEGATIVE,
     NULL, "Plummer-equivalent softening of gas [internal units]"},
    {"Gravity:mesh_side_length", PARAM_INT, "64", 8, 4096, NULL,
     "cells of the periodic box's PM mesh per side (even)"},
    {"Gravity:a_smooth", PARAM_DOUBLE, "1.25", 0.1, 10, NULL,
     "split scale r_s in mesh cells"},
    /* 6, not SWIFT's 4.5: SWIFT's split is a sigmoid; the Gaussian one's
     * force factor at 4.5 r_s is still 1.8% of Newton's (at 6 r_s 0.04%),
     * and the clustered box's 99th-percentile force error with the exact
     * cut is 3.6e-3 at 4.5 against 8.6e-4 at 6 (docs/swiftsph/gravity.md) */
    {"Gravity:r_cut_max", PARAM_DOUBLE, "6", 0.5, 20, NULL,
     "tree forces stop beyond r_cut_max r_s"},
    /* SWIFT skips the truncation below r_cut_min r_s, where its sigmoid
     * split is 1; the Gaussian split's erfc(r / 2 r_s) is 0.94 already at
     * 0.1 r_s, so swiftsph truncates at every distance. */
    {"Gravity:r_cut_min", PARAM_DOUBLE, "0.1", 0, 20, NULL,
     "read for SWIFT's parameter files; no effect (the truncation applies "
     "at every distance)"},

    {"InitialConditions:file_name", PARAM_STRING, "", ANY, NULL,
     "SWIFT/Gadget HDF5 initial conditions (not with --scene)"},
    {"InitialConditions:periodic", PARAM_BOOL, NULL, 0, 1, NULL,
     "periodic box (1) or open (0)"},

    {"Scheduler:cell_split_size", PARAM_INT, "400", 8, 1 << 24, NULL,
     "cells with more particles are split"},
    /* Gravity's leaves hold fewer particles than hydro's cells: the
     * leaves' P2P is most of a force loop, and smaller leaves let more of
     * it go through multipoles (docs/results/gravity.md measures it). */
    {"Scheduler:cell_split_size_gravity", PARAM_INT, "100", 8, 1 << 24, NULL,
     "with gravity, cells with more gravity particles are split"},
    {"Scheduler:max_top_level_cells", PARAM_INT, "12", 3, 1024, NULL,
     "most top-level cells per side"},

    /* SWIFT's domain decomposition keys, with SWIFT's defaults and
     * meanings (docs/swiftsph/mpi.md); read on one rank too. */
    {"DomainDecomposition:initial_type", PARAM_STRING, "edgememory", ANY,
     "grid|region|memory|edgememory",
     "first partition of the top cells over the MPI ranks: a block grid, or "
     "METIS on the cell graph unweighted (region), weighted by particle "
     "counts (memory), and with the pairs' counts on the edges too "
     "(edgememory)"},
    {"DomainDecomposition:initial_grid", PARAM_VEC3, "0, 0, 0", 0, 1 << 16,
     NULL, "initial_type grid: ranks per axis (product = ranks; 0 0 0: "
     "chosen)"},
    {"DomainDecomposition:repartition_type", PARAM_STRING, "fullcosts", ANY,
     "none|fullcosts|edgecosts|memory|timecosts",
     "repartitioning with METIS when the ranks' loads differ: from the "
     "measured task times on the cells and pairs (fullcosts), on the pairs "
     "only (edgecosts), from particle counts (memory), or the cells' times "
     "only (timecosts); none: keep the first partition"},
    {"DomainDecomposition:trigger", PARAM_DOUBLE, "0.05", POSITIVE, NULL,
     "below 1: repartition when (max - min) / mean of the ranks' task times "
     "since the last repartition exceeds it; 2 or more: every this many "
     "steps (either at a step that updates minfrac of the particles)"},
    {"DomainDecomposition:minfrac", PARAM_DOUBLE, "0.95", 0.5, 1, NULL,
     "fraction of the particles a step must update for its task times to "
     "decide and weigh a repartition (above 0.5)"},

    /* Restart files are not written yet: enable must be 0.  SWIFT's other
     * Restarts keys are accepted so that its parameter files read here, and
     * have no effect while enable is 0. */
    {"Restarts:enable", PARAM_BOOL, "0", 0, 1, NULL,
     "restart files (not implemented yet: must be 0)"},
    {"Restarts:subdir", PARAM_STRING, "restart", ANY, NULL,
     "SWIFT's restart directory (no effect yet)"},
    {"Restarts:basename", PARAM_STRING, "swift", ANY, NULL,
     "SWIFT's restart file prefix (no effect yet)"},
    {"Restarts:delta_hours", PARAM_DOUBLE, "5", NON_NEGATIVE, NULL,
     "SWIFT's wall hours between restart dumps (no effect yet)"},
    {"Restarts:stop_steps", PARAM_INT, "100", 0, 1 << 30, NULL,
     "SWIFT's steps between checks for a stop file (no effect yet)"},
    {"Restarts:max_run_time", PARAM_DOUBLE, "3.4e38", NON_NEGATIVE, NULL,
     "SWIFT's wall-hour limit of a run (no effect yet)"},
    {"Restarts:onexit", PARAM_BOOL, "0", 0, 1, NULL,
     "SWIFT's restart dump at the end (no effect yet)"},

    {"Scene:resolution", PARAM_INT, "32", 2, 4096, NULL,
     "particles per box side (per unit length for sod's dense side: 2n)"},
    {"Scene:seed", PARAM_INT, "1", 0, 1LL << 40, NULL,
     "seed of the scene's random numbers"},
    /* A glass, not a lattice: a lattice stretched by a flow biases the
     * kernel-gradient sums (the sod plateau's error stays at 0.015 at every
     * resolution) and reorders under shear (the Kelvin-Helmholtz mode grows
     * at 0.55 instead of 1.8 at n = 64); docs/swiftsph/scenes.md. */
    {"Scene:arrangement", PARAM_STRING, "glass", ANY, "lattice|glass",
     "how the scenes place particles: a cubic lattice, or a glass relaxed "
     "with SPH:kernel"},
    {"Scene:perturbation", PARAM_DOUBLE, "0", 0, 0.5, NULL,
     "random shift of each particle, up to +- this many spacings per axis"},
    {"Scene:velocity_dispersion", PARAM_DOUBLE, "0.1", NON_NEGATIVE, NULL,
     "uniform: rms velocity per axis [sound speeds]"},
    {"Scene:energy", PARAM_DOUBLE, "1", POSITIVE, NULL,
     "sedov: blast energy"},
    {"Scene:energy_particles", PARAM_INT, "15", 1, 1 << 20, NULL,
     "sedov: particles nearest the centre that share the energy"},
    {"Scene:bulk_velocity", PARAM_DOUBLE, "0", ANY, NULL,
     "square: x velocity of all the gas"},
    /* The clustered box (scenes/gravity_scenes.h): half the mass in 16
     * clumps as dense as Plummer spheres of radius 0.02 (a decade of
     * masses), ~1000 particles each at n = 32. */
    {"Scene:clumps", PARAM_INT, "16", 1, 1 << 20, NULL,
     "clustered-box: number of Plummer clumps"},
    {"Scene:clump_mass_fraction", PARAM_DOUBLE, "0.5", 0.01, 0.9, NULL,
     "clustered-box: fraction of the mass in the clumps"},
    {"Scene:clump_radius", PARAM_DOUBLE, "0.02", POSITIVE, NULL,
     "clustered-box: Plummer radius of a clump of the mean clump mass "
     "(others scale as mass^(1/3)) [box sides]"},
};

const struct param_spec *app_parameter_table(int *count) {
  *count = (int)(sizeof table / sizeof table[0]);
  return table;
}
