#!/usr/bin/python3
"""test_bad_input.py - the swiftsph program refuses bad input cleanly.

Usage: test_bad_input.py PATH/TO/swiftsph

Each case runs the program in a fresh empty directory on one kind of bad
input: malformed YAML, an unknown parameter, a bad -P value, an unknown
scene, a missing IC file, and IC files (written here with h5py in the
SWIFT/Gadget layout) with a negative mass, a negative smoothing length and
a particle outside the periodic box, and bad gravity settings (a negative
opening angle, no softening, a PM mesh too coarse for the tree's cut-off or
odd, force checks without gravity).  Each must exit non-zero, print
exactly one line on stderr that names the file, key or value at fault, and
leave no snapshot (.hdf5 other than the IC file) behind.  Finally a good IC
file runs 3 steps with --hydro: exit 0, and its snapshot holds every
particle.  Prints one line per case; exits 1 if any case failed.
"""
import os
import subprocess
import sys
import tempfile

try:
    import h5py
    import numpy as np
except ImportError as missing:
    print("skipped: %s" % missing)
    sys.exit(77)  # ctest's SKIP_RETURN_CODE

N_SIDE = 12  # 1728 particles: the smallest periodic box of 3 top cells

GOOD_PARAMS = """\
TimeIntegration:
  time_end: 0.1
  dt_max: 0.01
Snapshots:
  basename: snap
  delta_time: 0.05
Statistics:
  delta_time: 0.01
InitialConditions:
  file_name: ics.hdf5
  periodic: 1
"""


def lattice(n_side):
    """Positions, masses, energies and h of a unit periodic lattice."""
    grid = (np.arange(n_side) + 0.5) / n_side
    x = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), -1).reshape(-1, 3)
    n = len(x)
    return {
        "Coordinates": x.astype(np.float64),
        "Velocities": np.zeros((n, 3), np.float32),
        "Masses": np.full(n, 1.0 / n, np.float32),
        "InternalEnergy": np.ones(n, np.float32),
        "SmoothingLength": np.full(n, 1.2348 / n_side, np.float32),
        "ParticleIDs": np.arange(1, n + 1, dtype=np.int64),
    }


def write_ics(path, fields, box=1.0):
    n = len(fields["ParticleIDs"])
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs["BoxSize"] = np.array([box] * 3)
        header.attrs["NumPart_Total"] = np.array([n, 0, 0, 0, 0, 0], np.uint32)
        header.attrs["NumPart_ThisFile"] = np.array([n, 0, 0, 0, 0, 0], np.int32)
        header.attrs["MassTable"] = np.zeros(6)
        header.attrs["NumFilesPerSnapshot"] = 1
        header.attrs["Flag_Entropy_ICs"] = 0
        gas = f.create_group("PartType0")
        for name, values in fields.items():
            gas.create_dataset(name, data=values)


def ics(*changes):
    """A writer of the good lattice as ics.hdf5, with each (dataset, index,
    value) of changes applied."""
    def write(directory):
        fields = lattice(N_SIDE)
        for dataset, index, value in changes:
            fields[dataset][index] = value
        write_ics(os.path.join(directory, "ics.hdf5"), fields)
    return write


def text_file(name, text):
    def write(directory):
        with open(os.path.join(directory, name), "w") as f:
            f.write(text)
    return write


PARAMS = text_file("params.yml", GOOD_PARAMS)
GOOD_RUN = [PARAMS, ics()]
IC_RUN = ["--hydro", "params.yml"]


def bad_ics(dataset, index, value):
    return [PARAMS, ics((dataset, index, value))]


# the gravity scenes, small
PLUMMER = ["--scene", "plummer", "-P", "Scene:resolution:8"]
CLUSTERED = ["--scene", "clustered-box", "-P", "Scene:resolution:16", "-P",
             "Scene:clumps:4"]

# name, files to write, arguments, substrings the one error line must hold
CASES = [
    ("malformed YAML", [text_file("params.yml", "SPH:\n  kernel: [cubic\n")],
     ["params.yml"], ["params.yml", "invalid YAML"]),
    ("unknown key",
     [text_file("params.yml", GOOD_PARAMS + "SPH:\n  resolution_etaa: 1.2\n")],
     ["params.yml"], ["params.yml", "SPH:resolution_etaa", "unknown parameter"]),
    ("bad -P value", GOOD_RUN, ["-P", "SPH:CFL_condition:fast", "params.yml"],
     ["SPH:CFL_condition", "fast"]),
    ("-P without a value", GOOD_RUN, ["-P", "SPH:CFL_condition", "params.yml"],
     ["SPH:CFL_condition", "Section:key:value"]),
    ("unknown scene", [], ["--scene", "blastwave"], ["blastwave", "unknown scene"]),
    ("missing IC file", [PARAMS], IC_RUN, ["ics.hdf5", "No such file"]),
    ("negative mass", bad_ics("Masses", 17, -1e-3), IC_RUN,
     ["ics.hdf5", "Masses", "-0.001", "ID 18"]),
    ("negative smoothing length", bad_ics("SmoothingLength", 5, -0.1), IC_RUN,
     ["ics.hdf5", "SmoothingLength", "-0.1", "ID 6"]),
    ("particle outside the box", bad_ics("Coordinates", (3, 1), 1.25), IC_RUN,
     ["ics.hdf5", "Coordinates[1]", "1.25", "ID 4"]),
    ("negative opening angle", [], PLUMMER + ["-P", "Gravity:theta_cr:-0.5"],
     ["Gravity:theta_cr", "-0.5"]),
    ("no softening", [], PLUMMER + ["-P", "Gravity:max_physical_DM_softening:0"],
     ["Gravity:max_physical_DM_softening", "must be > 0"]),
    ("mesh too small for the tree's reach", [],
     CLUSTERED + ["-P", "Gravity:mesh_side_length:8"],
     ["Gravity:mesh_side_length", "8", "too small"]),
    ("odd mesh", [], CLUSTERED + ["-P", "Gravity:mesh_side_length:33"],
     ["Gravity:mesh_side_length", "33", "even"]),
    ("force checks without gravity", [],
     ["--scene", "sedov", "--gravity-force-checks", "10"],
     ["--gravity-force-checks", "gravity is off"]),
]


def run(program, args, directory):
    return subprocess.run([program] + args, cwd=directory, capture_output=True,
                          text=True, timeout=120)


def snapshots(directory):
    return sorted(f for f in os.listdir(directory)
                  if f.endswith(".hdf5") and f != "ics.hdf5")


def check_bad(program, name, writers, args, wanted):
    with tempfile.TemporaryDirectory() as directory:
        for write in writers:
            write(directory)
        result = run(program, args, directory)
        lines = result.stderr.strip().splitlines()
        problems = []
        if result.returncode == 0:
            problems.append("exit status 0")
        if len(lines) != 1:
            problems.append("%d lines on stderr" % len(lines))
        missing = [w for w in wanted if w not in result.stderr]
        if missing:
            problems.append("message lacks %s" % missing)
        if snapshots(directory):
            problems.append("wrote %s" % snapshots(directory))
        report(name, problems, result.stderr.strip())
        return not problems


def check_good(program):
    with tempfile.TemporaryDirectory() as directory:
        for write in GOOD_RUN:
            write(directory)
        result = run(program, ["-t", "1", "-n", "3"] + IC_RUN, directory)
        problems = []
        if result.returncode != 0:
            problems.append("exit status %d: %s"
                            % (result.returncode, result.stderr.strip()))
        written = snapshots(directory)
        if not written:
            problems.append("no snapshot written")
        else:
            with h5py.File(os.path.join(directory, written[0]), "r") as f:
                count = len(f["PartType0/ParticleIDs"])
            if count != N_SIDE**3:
                problems.append("snapshot holds %d particles" % count)
        report("good IC file, 3 steps", problems, "snapshots %s" % written)
        return not problems


def report(name, problems, detail):
    status = "FAIL" if problems else "ok"
    print("%-4s %-26s %s" % (status, name, detail))
    for p in problems:
        print("     -> %s" % p)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: test_bad_input.py PATH/TO/swiftsph")
    program = os.path.abspath(sys.argv[1])
    results = [check_bad(program, *case) for case in CASES]
    results.append(check_good(program))
    sys.exit(0 if all(results) else 1)


if __name__ == "__main__":
    main()
