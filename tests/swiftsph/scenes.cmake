# Tests of the built-in scenes against their reference solutions
# (swiftsph/analysis; docs/swiftsph/scenes.md).  Each scene runs once in its
# own directory under the build tree (the FIXTURES_SETUP test), then the
# analysis script reads the last snapshot there and the shell checks its
# name=value lines.  The runs are small (a few seconds on one core); the
# bounds are what these runs measured (docs/swiftsph/scenes.md) times a
# margin, explained at each test.  The analysis needs a Python with numpy
# and h5py (matplotlib only for the PNGs): swiftsph/tools/find_python's
# choice, else /usr/bin/python3 or python3; without one the test is skipped
# (exit 77).
get_filename_component(SCENES_ANALYSIS_DIR
                       ${CMAKE_CURRENT_LIST_DIR}/../../swiftsph/analysis ABSOLUTE)
get_filename_component(SCENES_TOOLS_DIR
                       ${CMAKE_CURRENT_LIST_DIR}/../../swiftsph/tools ABSOLUTE)

# sph_scene_run NAME SCENE ARGS: runs `swiftsph --scene SCENE ARGS` in
# scenes_NAME/ (emptied first); fixture scenes_NAME.
function(sph_scene_run name scene args)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/scenes_${name})
  add_test(NAME scenes_${name}_run
           COMMAND bash -c "set -euo pipefail
rm -rf '${dir}' && mkdir -p '${dir}' && cd '${dir}'
'$<TARGET_FILE:swiftsph>' --scene ${scene} ${args} --threads 1 >run.log")
  set_tests_properties(scenes_${name}_run PROPERTIES FIXTURES_SETUP scenes_${name}
                       TIMEOUT 300)
endfunction()

# sph_scene_check NAME SCRIPT_ARGS CHECK: in scenes_NAME/, runs the analysis
# (SCRIPT_ARGS after the interpreter) into check.txt, then the shell test
# CHECK, which can use `metric NAME` (the value of NAME= in check.txt),
# `below X B` (|X| < B) and `above X B` (X > B); both fail unless X is a
# number, so a missing or NaN metric fails the test.
function(sph_scene_check name script_args check)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/scenes_${name})
  add_test(NAME scenes_${name}_check
           COMMAND bash -c "set -euo pipefail
python=
for c in \"$(BUILD_DIR='${CMAKE_BINARY_DIR}' bash '${SCENES_TOOLS_DIR}/find_python' 2>/dev/null || true)\" /usr/bin/python3 python3; do
  if [[ -n \"$c\" ]] && \"$c\" -c 'import numpy, h5py' 2>/dev/null; then python=$c; break; fi
done
[[ -n \"$python\" ]] || { echo 'no Python with numpy and h5py: skipped'; exit 77; }
metric() { sed -n \"s/^$1=//p\" check.txt; }
number() { [[ \"$1\" =~ ^-?[0-9.]+([eE][-+]?[0-9]+)?$ ]] || { echo \"not a number: '$1'\"; return 1; }; }
below() { number \"$1\" && awk -v a=\"$1\" -v b=\"$2\" 'BEGIN { a = a < 0 ? -a : a; exit !(a < b) }'; }
above() { number \"$1\" && awk -v a=\"$1\" -v b=\"$2\" 'BEGIN { exit !(a > b) }'; }
cd '${dir}'
\"$python\" ${script_args} | tee check.txt
${check}")
  set_tests_properties(scenes_${name}_check PROPERTIES
                       FIXTURES_REQUIRED scenes_${name} SKIP_RETURN_CODE 77
                       ENVIRONMENT MPLCONFIGDIR=${dir}/matplotlib TIMEOUT 300)
endfunction()

# Sod at resolution 24 (31 104 particles) to t = 0.2: ~10 s on one core.
# Measured L1(rho) = 0.0134 around x = 1 (glass, density-bias correction,
# Wendland C2 at 1.2348; 0.0145 at 1.4, and the lattice gave 0.0148
# without the correction, docs/swiftsph/scenes.md); the bound 0.022 is
# 1.6x the measurement, room for the order of floating-point sums to
# change, while SWIFT's kernel and eta on a lattice (0.025) or a lost pair
# term would fail.  The energy error measured 2.2e-4 (7e-5 at 1.4); 1e-3
# catches a scheme that stops conserving energy (a missing pair term is
# > 1%).
sph_scene_run(sod sod "-P Scene:resolution:24")
sph_scene_check(sod "'${SCENES_ANALYSIS_DIR}/sod.py' sod_0002.hdf5"
  "below \"$(metric L1_rho)\" 0.022 && below \"$(metric energy_error)\" 1e-3")

# Sedov at 32^3 to t = 0.05: ~6 s.  The densest 0.01-wide bin measured at
# 0.335, 3.6% inside the exact shock radius 0.3475 (the bin width alone is
# 2.9% of it; the kernel smears the shock inward); the bound is 6%, 1.5x
# the measured offset rounded up.  (At 24^3 the densest bin is one bin
# further in, 0.325, with the velocity reconstruction of the viscosity;
# hence 32^3.)  The peak density measured 2.33 (2.20 with Wendland C2 at
# 1.4; the exact jump to 4 needs far more particles): above 1.5 says the
# shock formed.  Energy error measured -4.6e-4 (-1.0e-3 at 1.4); the
# bound 3e-3 is a gross-failure guard
# below the scene's 0.5% target, wider than Sod's because the blast's
# particles run on far shorter steps than their neighbours.
sph_scene_run(sedov sedov "-P Scene:resolution:32")
sph_scene_check(sedov "'${SCENES_ANALYSIS_DIR}/sedov.py' sedov_0005.hdf5"
  "below \"$(metric peak_radius_rel_error)\" 0.06 && above \"$(metric peak_density)\" 1.5 && below \"$(metric energy_error)\" 3e-3")

# Smoke tests: the run must end with exit status 0 and its last snapshot
# must be finite with positive h and non-negative u and rho
# (check_snapshot.py); then the analysis must run (its numbers at this
# resolution are far from converged and not checked).
# Noh at 16^3 (4096 particles) to t = 0.6: ~1.5 s.
sph_scene_run(noh noh "-P Scene:resolution:16")
sph_scene_check(noh "'${SCENES_ANALYSIS_DIR}/check_snapshot.py' noh_0006.hdf5"
  "\"$python\" '${SCENES_ANALYSIS_DIR}/noh.py' noh_0006.hdf5")
# The Mach-189 tube at resolution 12 (6912 particles) to t = 0.002.
sph_scene_run(high_mach_sod high-mach-sod
  "-P Scene:resolution:12 -P TimeIntegration:time_end:0.002 -P Snapshots:delta_time:0.001")
sph_scene_check(high_mach_sod
  "'${SCENES_ANALYSIS_DIR}/check_snapshot.py' high_mach_sod_0002.hdf5"
  "\"$python\" '${SCENES_ANALYSIS_DIR}/high_mach_sod.py' high_mach_sod_0002.hdf5")

# Slab thickness: gresho at n = 16 with its default eta 1.8 (Wendland C2)
# needs 3 x 1.1 x 1.936 x 1.8 x 1.1 = 12.7 spacings across the slab for the
# top grid's 3 cells (hard_scenes.c's slab_layers), so it gets 13 layers,
# 16 x 16 x 13 = 3328 particles; with the 10 layers of the other kernels
# the grid check refuses the run.  A few steps (~2 s), then the smoke check.
sph_scene_run(slab_layers gresho
  "-P Scene:resolution:16 -P TimeIntegration:time_end:0.01 -P Snapshots:delta_time:0.01")
sph_scene_check(slab_layers "'${SCENES_ANALYSIS_DIR}/check_snapshot.py' gresho_0001.hdf5"
  "grep -q '^\\[swiftsph\\] 3328 gas particles' run.log")

# Pairing: a uniform box at rest settling from a glass perturbed by +-0.2
# spacings, 16^3 particles to t = 3 (three sound crossings), with the
# default kernel and eta.  A kernel that pairs at that neighbour number
# ends with many particles much closer than a spacing to a neighbour: the
# cubic spline at eta 1.4 left 59% of this box closer than 0.5 spacings
# (44% of a 20^3 box from a perturbed lattice, min 0.01), while Wendland C2
# at 1.2348 (the default: min 0.85 here) and 1.4 and the cubic spline at
# 1.2348 left none (on the lattice, 1.4 and the cubic spline: min 0.83 and
# 0.66; docs/swiftsph/hydro.md).  The bound 1% fails the first and
# leaves a stable kernel the noise of a settling box.
sph_scene_run(pairing uniform
  "-P Scene:resolution:16 -P Scene:velocity_dispersion:0 -P Scene:perturbation:0.2 -P TimeIntegration:time_end:3 -P Snapshots:delta_time:3")
sph_scene_check(pairing "'${SCENES_ANALYSIS_DIR}/pairing.py' uniform_0001.hdf5"
  "below \"$(metric close_pair_fraction)\" 0.01")
