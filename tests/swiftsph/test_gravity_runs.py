#!/usr/bin/python3
"""test_gravity_runs.py - the swiftsph program's self-gravity, end to end.

Usage: test_gravity_runs.py PATH/TO/swiftsph

Each case runs the program in a fresh directory:

1. A two-body orbit (equal masses 1/2, G = 1, semi-major axis 1,
   eccentricity 0.5, period 2 pi) for five periods from an IC file with
   PartType1 only: after every period the separation vector is back near
   its start (the phase error of the integrator) at the pericentre
   distance, and the total energy of statistics.txt stays at its start.
2. A uniform periodic lattice of dark matter (16^3 in a unit box, 32^3
   mesh) feels no force: every particle's Accelerations (tree + mesh) in
   the first snapshot is zero to the accuracy of the method.
3. The force checks (--gravity-force-checks, exact forces by direct and
   Ewald summation) of the first two steps (the geometric and the
   adaptive criterion) of each gravity scene at a low resolution, against
   bounds from their measured errors.
4. 1 and 2 threads give the same gravitational accelerations to rounding
   (the clustered box: tree and mesh, first snapshot).
5. A snapshot between two steps holds the accelerations of its own
   positions: a Plummer sphere's at t = 0.13, against a direct softened
   sum over the snapshot's particles computed here.

Prints one line per case; exits 1 if any failed, 77 (skipped) without
numpy and h5py.
"""
import math
import os
import re
import subprocess
import sys
import tempfile

try:
    import h5py
    import numpy as np
except ImportError as missing:
    print("skipped: %s" % missing)
    sys.exit(77)  # ctest's SKIP_RETURN_CODE

# statistics.txt's reader of the analysis scripts
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "..", "..", "swiftsph", "analysis"))
import common  # noqa: E402

PERIOD = 2 * math.pi
ORBITS = 5

# Two-body orbit.  The KDK leapfrog's steps sqrt(2 eta eps / |a|) - here
# 3.8e-3 at pericentre to ~1.5e-2 at apocentre, ~1/600 of the period -
# keep the energy to O((dt/P)^2): measured within 4.9e-5 of its start over
# the five orbits (bound 2e-4).  Steps that follow |a| on power-of-two bins
# are not time-symmetric, so the orbit's phase drifts: measured, the
# pericentre comes 6.3e-5 of a period late per orbit, 7.2e-4 a of
# separation at the pericentre speed, growing linearly (3.6e-3 a after
# five); the bound allows 3.5e-3 a per orbit.  The distance at pericentre
# (the orbit's shape) stays 0.5 to 9e-6 (bound 1e-4).  A wrong force law, a
# missed kick or a doubled one moves the orbit by O(1e-2) within a period.
ORBIT_PHASE_BOUND_PER_ORBIT = 3.5e-3
ORBIT_PERICENTRE_BOUND = 1e-4
ORBIT_ENERGY_BOUND = 2e-4

# Lattice: by symmetry every particle's exact force is zero; what is left
# is rounding: the tree's and the mesh's float sums over the neighbours'
# cancelling forces.  Measured: the largest |a| is 6.4e-7 of the force
# scale G m / spacing^2 of one neighbour; the bound allows 1e-4, while one
# missing or doubled neighbour cell gives O(1) of the scale (and an
# expansion error of the tree's 1e-3 level, 1e-3).
LATTICE_BOUND = 1e-4

# Force checks at low resolution, on the first two steps with every
# particle active (a short TimeIntegration:dt_max): step 0 uses the
# geometric criterion at the default theta_cr 0.5, step 1 the default
# adaptive one at epsilon_fmm 3e-3.  (scene, extra -P values, bounds on
# the median and the 99th percentile of |a - a_exact| / |a_exact| at step 0,
# then at step 1).  Measured (median, 99th): plummer 5.3e-6, 6.0e-4 and
# 5.4e-5, 1.8e-3 (before the leaf walk of gravity_tasks.c: 7.8e-4 and
# 3.8e-3 for the 99th percentiles); evrard 2.1e-5, 1.6e-4 and 7.9e-5, 4.4e-4; cold-collapse
# 4.3e-5, 4.7e-4 and 1.0e-4, 7.3e-4; clustered-box 4.4e-5, 1.6e-4 and
# 4.4e-5, 1.5e-4 (a 64^3 mesh for 16^3 particles: the tree's share is
# small).  The bounds are about twice those, so that a real loss of
# accuracy (a factor of several, as from a wrong expansion term, a missing
# interaction or an opening criterion that underestimates) fails.
SCENE_CHECKS = [
    ("plummer", ["Scene:resolution:16"], (1.1e-5, 1.6e-3), (1.3e-4, 8e-3)),
    ("evrard", ["Scene:resolution:16"], (4.2e-5, 3.2e-4), (1.6e-4, 9e-4)),
    ("cold-collapse", ["Scene:resolution:16"], (9e-5, 1e-3), (2.1e-4, 1.5e-3)),
    ("clustered-box", ["Scene:resolution:16", "Scene:clumps:4"], (9e-5, 3.3e-4),
     (9e-5, 3.1e-4)),
]


def run(program, args, directory, timeout=600):
    result = subprocess.run([program] + args, cwd=directory,
                            capture_output=True, text=True, timeout=timeout)
    if result.returncode != 0:
        raise RuntimeError("swiftsph %s: exit %d: %s" % (
            " ".join(args), result.returncode, result.stderr.strip()))
    return result.stdout


def write_dark_matter_ics(path, x, v, m, box):
    """A SWIFT/Gadget IC file with PartType1 only."""
    n = len(m)
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs["BoxSize"] = np.full(3, box, dtype=np.float64)
        h.attrs["NumPart_ThisFile"] = np.array([0, n, 0, 0, 0, 0, 0], np.int64)
        h.attrs["NumPart_Total"] = np.array([0, n, 0, 0, 0, 0, 0], np.uint32)
        h.attrs["NumPart_Total_HighWord"] = np.zeros(7, np.uint32)
        h.attrs["MassTable"] = np.zeros(7, np.float64)
        h.attrs["Flag_Entropy_ICs"] = np.zeros(7, np.uint32)
        h.attrs["NumFilesPerSnapshot"] = np.array([1], np.int32)
        h.attrs["Dimension"] = np.array([3], np.int32)
        g = f.create_group("PartType1")
        g["Coordinates"] = np.asarray(x, np.float64)
        g["Velocities"] = np.asarray(v, np.float32)
        g["Masses"] = np.asarray(m, np.float32)
        g["ParticleIDs"] = np.arange(1, n + 1, dtype=np.int64)


def write_params(path, text):
    with open(path, "w") as f:
        f.write(text)


def two_body(program, directory):
    e, a = 0.5, 1.0
    r_p = a * (1 - e)
    v_p = math.sqrt((1 + e) / (a * (1 - e)))  # relative speed, G M = 1
    centre = 5.0  # the open box is the particles' extent: any place works
    x = [[centre - r_p / 2, centre, centre], [centre + r_p / 2, centre, centre]]
    v = [[0, -v_p / 2, 0], [0, v_p / 2, 0]]
    write_dark_matter_ics(os.path.join(directory, "ics.hdf5"), x, v,
                          [0.5, 0.5], 10.0)
    write_params(os.path.join(directory, "params.yml"), """\
PhysicalConstants:
  G: 1
Gravity:
  max_physical_DM_softening: 1e-3
TimeIntegration:
  time_end: %r
  dt_max: 0.05
Snapshots:
  basename: orbit
  delta_time: %r
Statistics:
  delta_time: %r
InitialConditions:
  file_name: ics.hdf5
  periodic: 0
""" % (ORBITS * PERIOD, PERIOD, PERIOD / 8))
    run(program, ["--self-gravity", "-t", "1", "params.yml"], directory)
    phase, pericentre = 0.0, 0.0
    for k in range(1, ORBITS + 1):
        with h5py.File(os.path.join(directory, "orbit_%04d.hdf5" % k), "r") as f:
            ids = f["PartType1/ParticleIDs"][:]
            pos = f["PartType1/Coordinates"][:][np.argsort(ids)]
        separation = pos[1] - pos[0]
        phase = max(phase, np.linalg.norm(separation - [r_p, 0, 0]) / (a * k))
        pericentre = max(pericentre, abs(np.linalg.norm(separation) - r_p) / a)
    stats = common.read_statistics(os.path.join(directory, "statistics.txt"))
    energy = common.total_energy(stats)
    energy_drift = np.max(np.abs(energy / energy[0] - 1))
    problems = []
    if not phase <= ORBIT_PHASE_BOUND_PER_ORBIT:
        problems.append("separation off by %.3g a per orbit (bound %g)"
                        % (phase, ORBIT_PHASE_BOUND_PER_ORBIT))
    if not pericentre <= ORBIT_PERICENTRE_BOUND:
        problems.append("pericentre distance off by %.3g a (bound %g)"
                        % (pericentre, ORBIT_PERICENTRE_BOUND))
    if not energy_drift <= ORBIT_ENERGY_BOUND:
        problems.append("energy off by %.3g (bound %g)"
                        % (energy_drift, ORBIT_ENERGY_BOUND))
    return problems, ("separation %.3g a per orbit, pericentre %.3g a, energy %.3g"
                      % (phase, pericentre, energy_drift))


def lattice(program, directory):
    n = 16
    grid = (np.arange(n) + 0.5) / n
    x = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), -1).reshape(-1, 3)
    m = np.full(len(x), 1.0 / len(x))
    write_dark_matter_ics(os.path.join(directory, "ics.hdf5"), x,
                          np.zeros_like(x), m, 1.0)
    write_params(os.path.join(directory, "params.yml"), """\
PhysicalConstants:
  G: 1
Gravity:
  max_physical_DM_softening: 0.01
  mesh_side_length: 32
TimeIntegration:
  time_end: 1
  dt_max: 0.01
Snapshots:
  basename: lattice
  delta_time: 1
  accelerations: 1
Statistics:
  delta_time: 1
InitialConditions:
  file_name: ics.hdf5
  periodic: 1
""")
    run(program, ["--self-gravity", "-t", "2", "-n", "1", "params.yml"], directory)
    with h5py.File(os.path.join(directory, "lattice_0000.hdf5"), "r") as f:
        acc = f["PartType1/Accelerations"][:]
    scale = m[0] / (1.0 / n) ** 2  # G m / spacing^2, G = 1
    worst = np.max(np.linalg.norm(acc, axis=1)) / scale
    problems = [] if worst <= LATTICE_BOUND else [
        "largest |a| %.3g of G m / spacing^2 (bound %g)" % (worst, LATTICE_BOUND)]
    return problems, "largest |a| %.3g of G m / spacing^2" % worst


# Threads: each particle's acceleration is a float sum over its tasks'
# contributions, added in another order on 2 threads, so the last bits
# differ: ~1e-7 of each term, and the terms of a particle add up to ~10
# times its |a| at most where they cancel.  Measured: 2.4e-7 of |a| at
# most (1 against 2 threads); bound 1e-5 - a race, or a lost or doubled
# interaction, changes a by 1e-3 and more.
THREADS_BOUND = 1e-5


def accelerations(program, directory, threads):
    run(program, ["--scene", "clustered-box", "-t", str(threads), "-n", "1",
                  "-P", "Scene:resolution:16", "-P", "Scene:clumps:4",
                  "-P", "Snapshots:accelerations:1",
                  "-P", "Snapshots:basename:t%d" % threads], directory)
    with h5py.File(os.path.join(directory, "t%d_0000.hdf5" % threads), "r") as f:
        ids = f["PartType1/ParticleIDs"][:]
        return f["PartType1/Accelerations"][:][np.argsort(ids)]


def threads(program, directory):
    a1 = accelerations(program, directory, 1)
    a2 = accelerations(program, directory, 2)
    worst = np.max(np.linalg.norm(a2 - a1, axis=1) / np.linalg.norm(a1, axis=1))
    problems = [] if worst <= THREADS_BOUND else [
        "|a_2 - a_1| / |a_1| up to %.3g (bound %g)" % (worst, THREADS_BOUND)]
    return problems, "|a_2 - a_1| / |a_1| <= %.3g" % worst


# Snapshot accelerations: at t = 0.13 no time bin ends, so without a force
# evaluation at the snapshot's positions every particle would show the
# acceleration of its last step (measured: median 2.2e-2, 99th percentile
# 0.98 against the direct sum).  Measured with it: median 1.2e-5, 99th
# 1.8e-3 (the tree's error at the defaults); bounds 2.5e-5 and 4e-3.
SNAPSHOT_MEDIAN_BOUND = 2.5e-5
SNAPSHOT_P99_BOUND = 4e-3


def softened_direct(x, m, H):
    """Accelerations by direct summation with softening.h's kernel, G = 1."""
    d = x[:, None, :] - x[None, :, :]
    r2 = (d ** 2).sum(-1)
    np.fill_diagonal(r2, 1.0)
    r = np.sqrt(r2)
    u = r / H
    f = np.where(u < 1, (14 - 84 * u**2 + 140 * u**3 - 90 * u**4 + 21 * u**5) / H**3,
                 1 / r**3)
    np.fill_diagonal(f, 0.0)
    return -(m[None, :, None] * f[:, :, None] * d).sum(1)


def snapshot_forces(program, directory):
    run(program, ["--scene", "plummer", "-t", "2", "-P", "Scene:resolution:12",
                  "-P", "TimeIntegration:time_end:0.3", "-P", "Snapshots:delta_time:0.13",
                  "-P", "Snapshots:accelerations:1"], directory)
    with h5py.File(os.path.join(directory, "plummer_0001.hdf5"), "r") as f:
        x = f["PartType1/Coordinates"][:]
        m = f["PartType1/Masses"][:].astype(np.float64)
        a = f["PartType1/Accelerations"][:]
        H = 3.0 * float(f["PartType1/Softenings"][0])
    exact = softened_direct(x, m, H)
    err = np.linalg.norm(a - exact, axis=1) / np.linalg.norm(exact, axis=1)
    median, p99 = np.median(err), np.percentile(err, 99)
    problems = []
    if not median <= SNAPSHOT_MEDIAN_BOUND:
        problems.append("median %.3g > %g" % (median, SNAPSHOT_MEDIAN_BOUND))
    if not p99 <= SNAPSHOT_P99_BOUND:
        problems.append("99th percentile %.3g > %g" % (p99, SNAPSHOT_P99_BOUND))
    return problems, "median %.3g, 99%% %.3g" % (median, p99)


SUMMARY = re.compile(r"median ([0-9.e+-]+), 90% ([0-9.e+-]+), 99% ([0-9.e+-]+);")


def scene_checks(program, directory, scene, overrides, bounds0, bounds1):
    args = ["--scene", scene, "-t", "2", "-n", "2", "--gravity-force-checks", "2",
            "-P", "TimeIntegration:dt_max:1e-6"]
    for o in overrides:
        args += ["-P", o]
    out = run(program, args, directory)
    problems, detail = [], []
    for step, (median_bound, p99_bound) in enumerate((bounds0, bounds1)):
        line = next((l for l in out.splitlines()
                     if "force checks step %d:" % step in l), "")
        found = SUMMARY.search(line)
        if not found:
            problems.append("no force-check summary of step %d" % step)
            continue
        median, p99 = float(found.group(1)), float(found.group(3))
        if not median <= median_bound:
            problems.append("step %d: median %.3g > %g" % (step, median, median_bound))
        if not p99 <= p99_bound:
            problems.append("step %d: 99th percentile %.3g > %g" % (step, p99, p99_bound))
        if not os.path.exists(os.path.join(directory, "gravity_checks_step%04d.txt" % step)):
            problems.append("no gravity_checks_step%04d.txt" % step)
        detail.append("step %d median %.3g, 99%% %.3g" % (step, median, p99))
    return problems, "; ".join(detail)


def report(name, problems, detail):
    print("%-4s %-24s %s" % ("FAIL" if problems else "ok", name, detail))
    for p in problems:
        print("     -> %s" % p)
    return not problems


def in_fresh_directory(fn, *args):
    with tempfile.TemporaryDirectory() as directory:
        try:
            return fn(*args[:1], directory, *args[1:])
        except (RuntimeError, OSError, subprocess.TimeoutExpired) as e:
            return [str(e)], ""


def main():
    program = os.path.abspath(sys.argv[1])
    ok = report("two-body orbit", *in_fresh_directory(two_body, program))
    ok &= report("periodic lattice", *in_fresh_directory(lattice, program))
    for scene, overrides, bounds0, bounds1 in SCENE_CHECKS:
        ok &= report("force checks " + scene,
                     *in_fresh_directory(scene_checks, program, scene,
                                         overrides, bounds0, bounds1))
    ok &= report("1 and 2 threads", *in_fresh_directory(threads, program))
    ok &= report("snapshot accelerations", *in_fresh_directory(snapshot_forces, program))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
