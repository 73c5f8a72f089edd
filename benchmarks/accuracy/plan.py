"""plan.py - what the accuracy sweep (sweep.py) runs: the schemes (sets of
SPH parameters), the scenes with their resolutions, analysis script and
metrics, and which schemes each scene is run with.

A metric is (name printed by the analysis script, how its error is taken
from the value, target or None).  Error kinds:
  "abs"          |value|            (L1 norms, relative errors)
  "rel:X"        |value / X - 1|    (a quantity against its exact value X)
  "deficit:X"    max(0, 1 - value / X)  (a peak that should reach X)
The first metric of a scene is its primary error: the y axis of its
Pareto plot and the quantity whose convergence order is fitted.
"""

# The schemes, named by what they set: kernels at two or three neighbour
# numbers (resolution_eta), and around one of them the viscosity and
# conduction settings, plus SWIFT's minimal-SPH configuration, all starting
# from glasses, and Wendland C2 at 1.4 started from lattices and without
# the viscosity's velocity reconstruction.  Every
# scheme sets all the keys below, so a result stays valid when the shipped
# defaults change; SHIPPED names the scheme that equals swiftsph's
# defaults (parameter_table.c), the one the targets are judged on unless
# a scene's own defaults change it (SCENES' "shipped", shipped() below).
BASE = {"SPH:kernel": "cubic_spline", "SPH:resolution_eta": 1.2348,
        "SPH:viscosity_switch": "morris_monaghan", "SPH:viscosity_alpha": 0.8,
        "SPH:viscosity_alpha_max": 2.0, "SPH:viscosity_reconstruction": 1,
        "SPH:diffusion_alpha": 0.1, "Scene:arrangement": "glass"}
KERNELS = {"cubic": "cubic_spline", "quintic": "quintic_spline",
           "wendland-c2": "wendland_c2", "wendland-c4": "wendland_c4"}


def scheme(name, **changes):
    params = dict(BASE)
    params.update({key.replace("__", ":"): value for key, value in changes.items()})
    return name, params


SCHEMES = dict(
    [scheme(f"{k}-{eta}", SPH__kernel=v, SPH__resolution_eta=eta)
     for k, v in KERNELS.items() for eta in (1.2348, 1.4)] +
    [scheme("cubic-1.6", SPH__resolution_eta=1.6),
     scheme("wendland-c2-1.6", SPH__kernel="wendland_c2", SPH__resolution_eta=1.6),
     scheme("wendland-c4-1.6", SPH__kernel="wendland_c4", SPH__resolution_eta=1.6),
     scheme("cubic-1.4-alpha-max-1", SPH__resolution_eta=1.4,
            SPH__viscosity_alpha_max=1.0),
     scheme("cubic-1.4-constant", SPH__resolution_eta=1.4,
            SPH__viscosity_switch="constant"),
     scheme("cubic-1.4-no-conduction", SPH__resolution_eta=1.4,
            SPH__diffusion_alpha=0.0),
     scheme("cubic-1.4-conduction-1", SPH__resolution_eta=1.4,
            SPH__diffusion_alpha=1.0),
     scheme("swift-minimal", SPH__viscosity_switch="constant",
            SPH__viscosity_reconstruction=0, SPH__diffusion_alpha=0.0),
     scheme("wendland-c2-1.4-lattice", SPH__kernel="wendland_c2",
            SPH__resolution_eta=1.4, Scene__arrangement="lattice"),
     scheme("wendland-c2-1.4-no-reconstruction", SPH__kernel="wendland_c2",
            SPH__resolution_eta=1.4, SPH__viscosity_reconstruction=0)])

SHIPPED = "wendland-c2-1.2348"
# Schemes whose kernel pairs at that neighbour number (a uniform box at
# rest settling from a perturbed lattice ends with particles in pairs:
# swiftsph/analysis/pairing.py, ctest scenes_pairing): measured for
# comparison, left out of the Pareto fronts.
PAIRING = {name for name, params in SCHEMES.items()
           if params["SPH:kernel"] == "cubic_spline"
           and params["SPH:resolution_eta"] >= 1.4}
ALL = list(SCHEMES)
# Not in ALL: more neighbours for the shear flows alone (the gresho and
# kelvin-helmholtz scenes' defaults; the shock scenes' targets rule them
# out already at 1.4, Sedov's peak density), and pressure-energy SPH for
# the square (its default).  The latter is the one scheme that sets
# SPH:formulation, which the others' runs predate: they use its global
# default, density_energy (the square sets it for them: SCENES).
SCHEMES.update([scheme("wendland-c2-1.8", SPH__kernel="wendland_c2",
                       SPH__resolution_eta=1.8),
                scheme("wendland-c2-1.2348-pressure-energy",
                       SPH__kernel="wendland_c2",
                       SPH__formulation="pressure_energy")])
FEW = ["wendland-c2-1.4", "cubic-1.2348", "swift-minimal",
       "wendland-c2-1.4-lattice", "wendland-c2-1.4-no-reconstruction",
       "wendland-c2-1.2348"]
# The schemes that also run at the scenes' convergence resolutions: the
# shipped one and its closest rivals (the same kernel at 1.4, the default
# until 2026-12-13, and SWIFT's kernel and neighbour number).
CONVERGE = ["wendland-c2-1.2348", "wendland-c2-1.4", "cubic-1.2348"]

# Per scene: resolutions (every scheme), convergence (more resolutions, the
# CONVERGE schemes and the scene's shipped scheme), shipped_only (higher
# still, SHIPPED only: where the issue fixes no resolution, how far the
# global defaults are from the target at the highest the machine affords),
# quick (--quick), schemes, metrics, the energy bound (|relative change of
# the total energy| at the end), extra -P parameters (for the keys a scheme
# leaves unset), and shipped: the
# scheme equal to the scene's own defaults where they change SHIPPED's
# (scenes.c), on which the scene's targets are judged, and
# front_min_resolution: the runs below it are left off the Pareto front.
SCENES = {
    "sod": {
        "resolutions": [16, 24, 32], "convergence": [48], "quick": [24],
        "schemes": ALL,
        "metrics": [("L1_rho", "abs", 0.015), ("L1_vx", "abs", None),
                    ("L1_P", "abs", None)],
        "energy_bound": 2e-3},
    "sedov": {
        "resolutions": [32, 64], "convergence": [48], "quick": [16],
        "schemes": ALL,
        "metrics": [("L1_rho_binned", "abs", None),
                    ("peak_radius_rel_error", "abs", 0.025),
                    ("peak_density", "deficit:4", 1 - 2.8 / 4)],
        "energy_bound": 5e-3},
    "noh": {
        "resolutions": [32, 48], "convergence": [64], "shipped_only": [96, 128, 160],
        "quick": [16], "schemes": FEW,
        "metrics": [("post_shock_density", "rel:64", 0.10),
                    ("shock_radius", "rel:0.2", 0.05),
                    ("wall_heating_dip", "deficit:1", None)],
        "energy_bound": 5e-3},
    "gresho": {
        "resolutions": [24, 32, 48], "convergence": [64], "quick": [16],
        "schemes": FEW + ["wendland-c2-1.6", "wendland-c2-1.8"],
        "shipped": "wendland-c2-1.8",
        "metrics": [("L1_vphi", "abs", None)],
        "energy_bound": 2e-3},
    "kelvin-helmholtz": {
        "resolutions": [16, 24, 32], "convergence": [64], "shipped_only": [96],
        "quick": [16], "schemes": FEW + ["wendland-c2-1.6", "wendland-c2-1.8"],
        "shipped": "wendland-c2-1.8",
        "params": {"TimeIntegration:time_end": 1.5},
        # Below n = 32 a particle spacing is over twice the ramps' width
        # (0.025) and the layer a few particles thick: M is mostly noise,
        # whose "growth rate" scatters from -166% to -21% of theory.
        "front_min_resolution": 32,
        "metrics": [("growth_rate_rel_error", "abs", 0.20)],
        "energy_bound": 2e-3},
    "square": {
        "resolutions": [16, 24, 32], "quick": [16],
        "schemes": FEW + ["wendland-c2-1.2348-pressure-energy"],
        "shipped": "wendland-c2-1.2348-pressure-energy",
        # Corners preserved: rounding all four with radius r changes
        # (4 - pi) r^2 of the area, 0.05 of the square's at r = 0.12, a
        # quarter of its side (the inscribed circle: 0.215).
        "metrics": [("dense_area_change", "abs", 0.05)],
        # The scene defaults to pressure-energy; the other schemes are
        # density-energy SPH.
        "params": {"SPH:formulation": "density_energy"},
        "energy_bound": 2e-3},
    "high-mach-sod": {
        "resolutions": [16, 24, 32], "quick": [12],
        "schemes": FEW,
        "metrics": [("L1_rho", "abs", None), ("L1_P", "abs", None)],
        "energy_bound": 5e-3},
}

# --quick: one short run per scene, of its shipped scheme (a smoke test of
# the whole chain).
QUICK_PARAMS = {"kelvin-helmholtz": {"TimeIntegration:time_end": 0.3},
                "square": {"TimeIntegration:time_end": 0.3},
                "gresho": {"TimeIntegration:time_end": 0.3},
                "high-mach-sod": {"TimeIntegration:time_end": 0.002}}


def shipped(scene):
    """The scheme equal to swiftsph's defaults for this scene."""
    return SCENES[scene].get("shipped", SHIPPED)


def error_of(kind, value):
    """The error of a metric's value according to its kind (see above)."""
    if kind == "abs":
        return abs(value)
    name, _, exact = kind.partition(":")
    exact = float(exact)
    if name == "rel":
        return abs(value / exact - 1)
    if name == "deficit":
        return max(0.0, 1 - value / exact)
    raise ValueError(f"unknown error kind {kind}")
