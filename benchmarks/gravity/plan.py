"""plan.py - what benchmarks/run-gravity.sh measures.

Two scenes, each written once as a SWIFT/Gadget HDF5 IC file
(`swiftsph --scene SCENE -P Scene:resolution:N --write-ics ics.hdf5`) that
both codes then read, so that swiftsph and SWIFT integrate the same
particles with the same parameters (the scene's own, which the IC file
carries in its Parameters group, and the sweep's below):

- plummer: an isolated Plummer sphere, 40^3 = 64,000 particles, open box;
- clustered-box: the periodic box of Plummer clumps, with the PM mesh.

Every run is forced to one short time step (TimeIntegration:dt_max below
the shortest step any particle asks for), so that every particle is active
on every step: each step is a full force calculation, its wall time the
"Wall-clock time [ms]" of timesteps.txt.  Step 0 is left out of the times
(both codes build the tree and use the geometric criterion there); the
steps 1 .. MEASURED_STEPS are measured, and the run's time per step is
their median.  The force errors are those of step 1 (the first step on
which the adaptive criterion has the previous accelerations), of every
CHECK_EVERY-th particle by ID, against direct summation.

The sweep: the geometric criterion at each THETA, the adaptive one
(Dehnen 2014, as SWIFT has it) at each EPSILON with theta_cr = ADAPTIVE_THETA
(used on step 0 only).  --quick takes QUICK (two settings) on smaller
scenes.
"""

# Particles of a check: every CHECK_EVERY-th by ID.  SWIFT's is fixed when
# it is built (--enable-gravity-force-checks=64); the sweep reads SWIFT's
# from its output ("# N= 64") and stops when they differ.
CHECK_EVERY = 64

# Full-step times measured per run (steps 1..MEASURED_STEPS).
MEASURED_STEPS = 4
QUICK_MEASURED_STEPS = 2

# Repetitions of every timed run (swiftsph and SWIFT in turns).
REPS = 2
QUICK_REPS = 1

SCENES = {
    "plummer": {
        "resolution": 40,        # 64,000 particles
        "quick_resolution": 24,  # 13,824
        # The scene's shortest natural step is ~1e-3 (eta 0.025, softening
        # 0.01): 1e-4 (7.6e-5 on the time line of t_end = 10) keeps all
        # particles on it.
        "dt_max": 1e-4,
    },
    "clustered-box": {
        "resolution": 32,        # the scene's default: 32,768 particles
        "quick_resolution": 20,  # 8,000
        "dt_max": 1e-5,
    },
}

THETA = [0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
EPSILON = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4]
ADAPTIVE_THETA = 0.5
QUICK = [("geometric", 0.5, 1e-3), ("adaptive", ADAPTIVE_THETA, 1e-3)]


def configs(quick):
    """(MAC, theta_cr, epsilon_fmm) of every setting, in run order."""
    if quick:
        return list(QUICK)
    return ([("geometric", t, 1e-3) for t in THETA] +
            [("adaptive", ADAPTIVE_THETA, e) for e in EPSILON])


def label(mac, theta, eps):
    """How a setting is named in tables and plots."""
    return f"geometric θ={theta:g}" if mac == "geometric" else f"adaptive ε={eps:g}"


def resolution(scene, quick):
    spec = SCENES[scene]
    return spec["quick_resolution"] if quick else spec["resolution"]
