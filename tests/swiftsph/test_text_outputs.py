"""test_text_outputs.py - the ctest test_text_outputs: statistics.txt,
timesteps.txt and used/unused_parameters.yml of three short swiftsph
runs, read the way SWIFT's tools read SWIFT's files.

Runs (each in a scratch directory):
  sedov    hydro, cgs units: 12^3 gas particles to t = 0.01, snapshots every
           0.005, statistics every 0.0025, with -P Gravity:theta_cr (a
           parameter the hydro-only run never reads);
  plummer  gravity, internal units kpc, 1e10 Msun and km/s (G = 1, the
           scene's): 10^3 dark-matter particles to t = 0.5, snapshots every
           0.25, statistics every 0.125, with -P Scene:energy (sedov's);
  evrard   gas with gravity (cgs, G = 1): the sphere cut from 12^3 to
           t = 0.1, snapshots every 0.05, statistics every 0.025, with -P
           Scene:energy.
With gravity, statistics lines come at step times; the snapshots' times
are powers-of-two fractions of time_end, where every particle's step ends,
so a line falls on each.
Checks:
  - statistics.txt has SWIFT's 40 columns in SWIFT's order: a "# (N) ..."
    line and its "Unit = ..." lines per column, SWIFT's labels last;
  - every snapshot's time has a statistics line, and its totals are those
    of the snapshot (h5py): mass by type, kinetic energy sum m v^2 / 2,
    internal energy sum m u, potential energy sum m phi / 2, entropy
    sum m A, momentum and centre of mass;
  - swiftsimio.load_statistics reads the file with SWIFT's attribute names,
    and each column converts to cgs as the run's unit system says (the
    snapshot's Units group), energies included;
  - timesteps.txt has SWIFT's columns, Time-step is the time since the
    previous step, Props has the statistics bit (8) on exactly the steps
    after which statistics.txt has a line and the snapshot bit (16) on as
    many steps as there are snapshots;
  - unused_parameters.yml holds the parameter given but not read, and
    used_parameters.yml holds it not.

Usage: test_text_outputs.py SWIFTSPH_PROGRAM
Exit status: 0 when every check passed, 1 when one failed, 77 (ctest's
SKIP_RETURN_CODE) without numpy and h5py, or when every other check passed
but swiftsimio is not installed (scripts/python-env installs it when PyPI
can be reached; readers_check.py's convention).
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

try:
    import h5py
    import numpy as np
except ImportError as missing:
    print("skipped: %s" % missing)
    sys.exit(77)

# SWIFT's statistics.txt labels (src/statistics.c of SWIFT 2026.04), in its
# order: swiftsimio turns them into its attribute names.
STATISTICS_LABELS = [
    "Step", "Time", "a", "z", "Total mass", "Gas mass", "DM mass", "Sink mass",
    "Star mass", "BH mass", "Gas Z mass", "Star Z mass", "BH Z mass",
    "Kin. Energy", "Int. Energy", "Pot. energy", "Rad. energy", "Gas Entropy",
    "CoM x", "CoM y", "CoM z", "Mom. x", "Mom. y", "Mom. z", "Ang. mom. x",
    "Ang. mom. y", "Ang. mom. z", "BH acc. rate", "BH acc. mass",
    "BH sub. mass", "Gas H mass", "Gas H2 mass", "Gas HI mass", "Gas He mass",
    "Mag. Energy", "DivB err", "Cr. Helicity", "Mag. Helicity",
    "BH bol. lum.", "BH jet power"]
# SWIFT's timesteps.txt columns (Time-bins heads two).
TIMESTEPS_LABELS = [
    "Step", "Time", "Scale-factor", "Redshift", "Time-step", "Time-bins",
    "Updates", "g-Updates", "s-Updates", "Sink-Updates", "b-Updates",
    "Wall-clock time [ms]", "Props", "Dead time [ms]"]
PROP_STATISTICS, PROP_SNAPSHOT = 8, 16

# Statistics against the snapshot of the same time: both come from the same
# particles at the same state, the snapshot in float32 (relative rounding
# 6e-8 per value, summed here in double), statistics.txt with 8 significant
# digits (5e-8); entropy A = P / rho^gamma is float32 in the snapshot
# against double in statistics.txt.  Measured: at most 7e-8 (sedov's
# internal energy).  A wrong formula (a missing 1/2, the wrong field, a
# stale or missing particle type) is off by far more than 1e-6.
TOTALS_RTOL = 1e-6
# Momentum and centre of mass can be ~0: compared within that tolerance of
# their scale sum m |v| and sum m |x| / M.
# Units through swiftsimio: the astronomers' units it ends on (Msun, Myr,
# Mpc; the last of a column's Unit lines) are unyt's, whose solar mass is
# 2.95e-6 above the IAU value 1.98841e33 g that the header uses (as SWIFT's):
# measured, masses are 2.95e-6 off in grams, every other column within
# 2e-10; a wrong unit is off by powers of ten or in its dimension.
UNITS_RTOL = 1e-5

KPC_CM, MASS_1E10_MSUN_G, KM_S_CM = 3.0856775814913673e21, 1.98841e43, 1e5

RUNS = {
    "sedov": ["--scene", "sedov", "-P", "Scene:resolution:12",
              "-P", "TimeIntegration:time_end:0.01",
              "-P", "Snapshots:delta_time:0.005",
              "-P", "Statistics:delta_time:0.0025",
              "-P", "Gravity:theta_cr:0.6"],
    "plummer": ["--scene", "plummer", "-P", "Scene:resolution:10",
                "-P", "TimeIntegration:time_end:0.5",
                "-P", "Snapshots:delta_time:0.25",
                "-P", "Statistics:delta_time:0.125",
                "-P", "InternalUnitSystem:UnitMass_in_cgs:%r" % MASS_1E10_MSUN_G,
                "-P", "InternalUnitSystem:UnitLength_in_cgs:%r" % KPC_CM,
                "-P", "InternalUnitSystem:UnitVelocity_in_cgs:%r" % KM_S_CM,
                "-P", "Scene:energy:2"],
    "evrard": ["--scene", "evrard", "-P", "Scene:resolution:12",
               "-P", "TimeIntegration:time_end:0.1",
               "-P", "Snapshots:delta_time:0.05",
               "-P", "Statistics:delta_time:0.025",
               "-P", "Scene:energy:3"],
}
# The parameter each run is given but never reads (section, key).
UNREAD = {"sedov": ("Gravity", "theta_cr"), "plummer": ("Scene", "energy"),
          "evrard": ("Scene", "energy")}


class Checks:
    """Collects failures; each check says what it compared."""

    def __init__(self, run):
        self.run, self.failed, self.passed = run, [], 0

    def true(self, ok, what):
        if ok:
            self.passed += 1
        else:
            self.failed.append("%s: %s" % (self.run, what))

    def close(self, ours, theirs, rtol, what, scale=None):
        scale = abs(theirs) if scale is None else scale
        ok = abs(ours - theirs) <= rtol * scale or (scale == 0 and ours == 0)
        self.true(ok, "%s: %.9g against %.9g (rtol %g of %.3g)"
                  % (what, ours, theirs, rtol, scale))


def header_lines(path):
    with open(path) as f:
        return [line.rstrip("\n") for line in f if line.startswith("#")]


def read_table(path):
    return np.atleast_2d(np.loadtxt(path, comments="#"))


def check_statistics_header(c, path):
    lines = header_lines(path)
    labels = [x for x in re.split(r"\s{2,}", lines[-1][1:].strip()) if x]
    c.true(labels == STATISTICS_LABELS, "labels %s" % labels)
    numbers = [int(m.group(1)) for m in
               (re.match(r"# \((\d+)\) +\S", line) for line in lines) if m]
    c.true(numbers == list(range(len(STATISTICS_LABELS))),
           "column lines numbered %s" % numbers)
    # each "# (N)" line is followed by at least one unit line
    for i, line in enumerate(lines[:-3]):
        if re.match(r"# \(\d+\) ", line):
            c.true(re.match(r"# +Unit = (dimensionless|\S+ \S)", lines[i + 1])
                   is not None, "no unit after %r" % line)
    rows = read_table(path)
    c.true(rows.shape[1] == len(STATISTICS_LABELS),
           "%d values per line" % rows.shape[1])


def snapshot_totals(path):
    """The totals of a snapshot, in its (the run's internal) units."""
    with h5py.File(path, "r") as f:
        time = float(np.ravel(f["Header"].attrs["Time"])[0])
        # "Unit mass in cgs (U_M)" -> "U_M"
        units = {key.split("(")[1][:-1]: float(np.ravel(value)[0])
                 for key, value in f["Units"].attrs.items()}
        t = {"time": time, "units": units, "Gas mass": 0.0, "DM mass": 0.0,
             "Kin. Energy": 0.0, "Int. Energy": 0.0, "Pot. energy": 0.0,
             "Gas Entropy": 0.0, "momentum": np.zeros(3), "mx": np.zeros(3),
             "momentum scale": 0.0, "position scale": 0.0}
        for group, mass_key in (("PartType0", "Gas mass"), ("PartType1", "DM mass")):
            if group not in f:
                continue
            g = f[group]
            m = g["Masses"][:].astype(float)
            v = g["Velocities"][:].astype(float)
            x = g["Coordinates"][:].astype(float)
            t[mass_key] += m.sum()
            t["Kin. Energy"] += 0.5 * np.sum(m * np.sum(v * v, axis=1))
            t["momentum"] += np.sum(m[:, None] * v, axis=0)
            t["mx"] += np.sum(m[:, None] * x, axis=0)
            t["momentum scale"] += np.sum(m * np.linalg.norm(v, axis=1))
            t["position scale"] += np.sum(m * np.linalg.norm(x, axis=1))
            if "Potentials" in g:
                t["Pot. energy"] += 0.5 * np.sum(m * g["Potentials"][:].astype(float))
            if group == "PartType0":
                t["Int. Energy"] += np.sum(m * g["InternalEnergies"][:].astype(float))
                t["Gas Entropy"] += np.sum(m * g["Entropies"][:].astype(float))
    t["Total mass"] = t["Gas mass"] + t["DM mass"]
    return t


def check_against_snapshots(c, directory, stats, snapshots):
    times = stats[:, 1]
    for snap in snapshots:
        t = snapshot_totals(os.path.join(directory, snap))
        row = np.flatnonzero(np.abs(times - t["time"]) <= 1e-12 * max(1, t["time"]))
        c.true(len(row) == 1, "%s: no statistics line at t = %g" % (snap, t["time"]))
        if len(row) != 1:
            continue
        line = dict(zip(STATISTICS_LABELS, stats[row[0]]))
        for key in ("Total mass", "Gas mass", "DM mass", "Kin. Energy",
                    "Int. Energy", "Pot. energy", "Gas Entropy"):
            c.close(line[key], t[key], TOTALS_RTOL, "%s %s" % (snap, key))
        for k, axis in enumerate("xyz"):
            c.close(line["Mom. " + axis], t["momentum"][k], TOTALS_RTOL,
                    "%s Mom. %s" % (snap, axis), t["momentum scale"])
            c.close(line["CoM " + axis], t["mx"][k] / t["Total mass"], TOTALS_RTOL,
                    "%s CoM %s" % (snap, axis), t["position scale"] / t["Total mass"])
    return t["units"]


def check_swiftsimio(c, path, stats, units):
    """swiftsimio's columns in cgs against ours times the cgs factor of the
    run's units (U_M, U_L, U_t from the snapshot)."""
    import swiftsimio
    s = swiftsimio.load_statistics(path)
    names = [x.replace(".", "").replace(" ", "_").lower() for x in STATISTICS_LABELS]
    c.true(s.header_snake_case_names == names,
           "swiftsimio's names %s" % s.header_snake_case_names)
    m, l, t = units["U_M"], units["U_L"], units["U_t"]
    expected = {"time": ("s", t), "total_mass": ("g", m), "gas_mass": ("g", m),
                "dm_mass": ("g", m), "kin_energy": ("erg", m * l**2 / t**2),
                "int_energy": ("erg", m * l**2 / t**2),
                "pot_energy": ("erg", m * l**2 / t**2),
                "com_x": ("cm", l), "mom_y": ("g*cm/s", m * l / t),
                "ang_mom_z": ("g*cm**2/s", m * l**2 / t),
                "gas_entropy": ("g**(1/3)*cm**4/s**2", m**(1 / 3) * l**4 / t**2)}
    for name, (unit, factor) in expected.items():
        column = names.index(name)
        got = getattr(s, name).to(unit).value
        want = stats[:, column] * factor
        worst = int(np.argmax(np.abs(got - want)))
        c.close(got[worst], want[worst], UNITS_RTOL, "swiftsimio %s in %s" % (name, unit),
                np.max(np.abs(want)))
    c.true(str(s.a.units) == "dimensionless", "a in %s" % s.a.units)


def check_timesteps(c, directory, stats, snapshot_count):
    path = os.path.join(directory, "timesteps.txt")
    header = header_lines(path)[-1]
    c.true(header.lstrip("# ").startswith("Step"), "header %r" % header)
    for label in TIMESTEPS_LABELS:
        c.true(label in header, "no column %r in %r" % (label, header))
    order = [header.index(label) for label in TIMESTEPS_LABELS if label in header]
    c.true(order == sorted(order), "columns out of SWIFT's order: %r" % header)
    rows = read_table(path)
    c.true(rows.shape[1] == 15, "%d values per step line" % rows.shape[1])
    c.true(np.array_equal(rows[:, 0], np.arange(len(rows))), "steps not 0, 1, ...")
    dt = np.diff(rows[:, 1], prepend=rows[0, 1])
    c.true(np.allclose(rows[:, 4], dt, rtol=1e-5, atol=0), "Time-step is not the "
           "time since the previous step")
    props = rows[:, 13].astype(int)
    with_stats = set(rows[props & PROP_STATISTICS != 0, 0].astype(int))
    c.true(with_stats == set(stats[:, 0].astype(int)),
           "steps with the statistics bit %s, statistics lines of steps %s"
           % (sorted(with_stats), sorted(set(stats[:, 0].astype(int)))))
    c.true(np.count_nonzero(props & PROP_SNAPSHOT) == snapshot_count,
           "%d steps with the snapshot bit, %d snapshots"
           % (np.count_nonzero(props & PROP_SNAPSHOT), snapshot_count))
    c.true(np.all(rows[:, 14] >= 0) and np.all(rows[:, 14] <= rows[:, 12]),
           "dead time outside [0, wall-clock time]")


def check_parameter_files(c, directory, snapshots, section, key):
    """The unread parameter in unused_parameters.yml and in every
    snapshot's UnusedParameters group, and in neither of the used ones."""
    def text(name):
        with open(os.path.join(directory, name)) as f:
            return f.read()
    unused, used = text("unused_parameters.yml"), text("used_parameters.yml")
    pattern = r"(?m)^%s:\n(  .*\n)*  %s:" % (section, key)
    c.true(re.search(pattern, unused) is not None,
           "%s:%s not in unused_parameters.yml" % (section, key))
    c.true(re.search(pattern, used) is None,
           "%s:%s in used_parameters.yml" % (section, key))
    c.true("TimeIntegration:\n" in used, "used_parameters.yml lacks TimeIntegration")
    for snapshot in snapshots:
        with h5py.File(os.path.join(directory, snapshot), "r") as f:
            name = "%s:%s" % (section, key)
            c.true(name in f["UnusedParameters"].attrs,
                   "%s: %s not in UnusedParameters" % (snapshot, name))
            c.true("TimeIntegration:time_end" not in f["UnusedParameters"].attrs,
                   "%s: TimeIntegration:time_end in UnusedParameters" % snapshot)


def check_run(program, name, args, directory, have_swiftsimio):
    c = Checks(name)
    result = subprocess.run([program, "-t", "2"] + args, cwd=directory,
                            capture_output=True, text=True, timeout=600)
    if result.returncode != 0:
        c.true(False, "swiftsph exit %d: %s" % (result.returncode, result.stderr.strip()))
        return c
    stats_path = os.path.join(directory, "statistics.txt")
    check_statistics_header(c, stats_path)
    stats = read_table(stats_path)
    snapshots = sorted(f for f in os.listdir(directory) if f.endswith(".hdf5"))
    c.true(len(snapshots) == 3, "snapshots %s" % snapshots)
    units = check_against_snapshots(c, directory, stats, snapshots)
    if have_swiftsimio:
        check_swiftsimio(c, stats_path, stats, units)
    check_timesteps(c, directory, stats, len(snapshots))
    check_parameter_files(c, directory, snapshots, *UNREAD[name])
    return c


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    program = os.path.abspath(sys.argv[1])
    try:
        import swiftsimio  # noqa: F401
        have_swiftsimio = True
    except ImportError as missing:
        print("swiftsimio: not installed (%s): its checks skipped" % missing)
        have_swiftsimio = False
    failed = 0
    for name, args in RUNS.items():
        directory = tempfile.mkdtemp(prefix="test_text_outputs_%s." % name)
        c = check_run(program, name, args, directory, have_swiftsimio)
        for line in c.failed:
            print("FAIL " + line)
        print("%s: %d checks passed, %d failed" % (name, c.passed, len(c.failed)))
        failed += len(c.failed)
        if c.failed:
            print("%s: outputs kept in %s" % (name, directory))
        else:
            shutil.rmtree(directory)
    if failed:
        return 1
    return 0 if have_swiftsimio else 77


if __name__ == "__main__":
    sys.exit(main())
