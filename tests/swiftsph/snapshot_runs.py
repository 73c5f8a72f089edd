"""snapshot_runs.py - short swiftsph runs whose snapshots the snapshot tests
read (test_snapshot_contract, test_snapshot_readers).

Usage: snapshot_runs.py SWIFTSPH OUTDIR
Writes, each into its own folder of OUTDIR with its .xmf series:
  sedov/   the sedov scene at 16^3 to t = 0.01 (gas, periodic, 4^3 cells)
  mixed/   a periodic box of 12^3 gas and 6^3 dark-matter particles (an IC
           file written here) with hydro and self gravity, to t = 0.01
           (both types, 3^3 cells, gravity's PM mesh)
  evrard/  the evrard scene at resolution 12 to t = 0.01 (gas with
           gravity in an open box: the cell grid starts at the particles'
           lower corner, not at 0)
  SCENE/   every other built-in scene (OTHER_SCENES), at about the
           smallest resolution the scene accepts, to t = 0.01
  sedov-2ranks/, mixed-2ranks/
           sedov and mixed again, on 2 MPI ranks (mpiexec from PATH): one
           snapshot of every rank's particles, which rank 0 writes
Prints each folder's snapshots.  Exit status 1 when a run fails, 77
without numpy and h5py (needed for the IC file).
"""
import os
import shutil
import subprocess
import sys

try:
    import h5py
    import numpy as np
except ImportError as missing:
    print(f"SKIP: {missing}")
    sys.exit(77)

MIXED_PARAMETERS = """\
TimeIntegration:
  time_end: 0.01
  dt_max: 0.002
Snapshots:
  basename: mixed
  delta_time: 0.005
Statistics:
  delta_time: 0.005
InitialConditions:
  file_name: ics.hdf5
  periodic: 1
PhysicalConstants:
  G: 1
Gravity:
  max_physical_DM_softening: 0.01
  max_physical_baryon_softening: 0.01
"""


# The other scenes and the resolution each needs at least (sod: its box
# of 0.5 across needs 3 cells of the kernel's reach; kelvin-helmholtz: a
# glass region more than twice the kernel's reach; clustered-box: 32
# particles per clump).
OTHER_SCENES = {
    "uniform": ["Scene:resolution:12"],
    "sod": ["Scene:resolution:32"],
    "noh": ["Scene:resolution:12"],
    "gresho": ["Scene:resolution:12"],
    "kelvin-helmholtz": ["Scene:resolution:24"],
    "square": ["Scene:resolution:12"],
    "high-mach-sod": ["Scene:resolution:12"],
    "plummer": ["Scene:resolution:12"],
    "clustered-box": ["Scene:resolution:16", "Scene:clumps:4"],
    "cold-collapse": ["Scene:resolution:12"],
}


def lattice(n, offset):
    side = (np.arange(n) + offset) / n
    return np.stack(np.meshgrid(side, side, side, indexing="ij"), -1).reshape(-1, 3)


def write_mixed_ics(path):
    """12^3 gas and 6^3 dark matter, half the unit mass each, at rest."""
    gas, dm = lattice(12, 0.5), lattice(6, 0.25)
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs["BoxSize"] = np.ones(3)
        header.attrs["NumPart_Total"] = np.array([len(gas), len(dm), 0, 0, 0, 0], np.uint32)
        header.attrs["NumPart_ThisFile"] = header.attrs["NumPart_Total"]
        header.attrs["NumFilesPerSnapshot"] = 1
        g = f.create_group("PartType0")
        g["Coordinates"] = gas
        g["Velocities"] = np.zeros_like(gas, np.float32)
        g["Masses"] = np.full(len(gas), 0.5 / len(gas), np.float32)
        g["InternalEnergy"] = np.ones(len(gas), np.float32)
        g["SmoothingLength"] = np.full(len(gas), 1.2348 / 12, np.float32)
        g["ParticleIDs"] = np.arange(1, len(gas) + 1)
        d = f.create_group("PartType1")
        d["Coordinates"] = dm
        d["Velocities"] = np.zeros_like(dm, np.float32)
        d["Masses"] = np.full(len(dm), 0.5 / len(dm), np.float32)
        d["ParticleIDs"] = np.arange(len(gas) + 1, len(gas) + len(dm) + 1)


def run(program, directory, args, ranks=1):
    os.makedirs(directory, exist_ok=True)
    command = [program, "-t", "1"] + args
    env = os.environ
    if ranks > 1:
        mpiexec = shutil.which("mpiexec")
        if not mpiexec:
            print("FAIL mpiexec not found (Debian's openmpi-bin)")
            return False
        command = [mpiexec, "-np", str(ranks), "--oversubscribe"] + command
        env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    result = subprocess.run(command, cwd=directory, capture_output=True, text=True, env=env)
    if result.returncode != 0:
        print(f"FAIL swiftsph {' '.join(args)} in {directory}:\n{result.stderr}")
        return False
    print(f"{directory}: " + " ".join(sorted(n for n in os.listdir(directory)
                                             if n.endswith((".hdf5", ".xmf")))))
    return True


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: snapshot_runs.py SWIFTSPH OUTDIR")
    program, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    short = ["-P", "TimeIntegration:time_end:0.01"]
    ok = run(program, os.path.join(out, "sedov"),
             ["--scene", "sedov", "-P", "Scene:resolution:16"] + short)
    ok = run(program, os.path.join(out, "sedov-2ranks"),
             ["--scene", "sedov", "-P", "Scene:resolution:16"] + short, ranks=2) and ok
    for name, ranks in (("mixed", 1), ("mixed-2ranks", 2)):
        mixed = os.path.join(out, name)
        os.makedirs(mixed, exist_ok=True)
        write_mixed_ics(os.path.join(mixed, "ics.hdf5"))
        with open(os.path.join(mixed, "mixed.yml"), "w") as f:
            f.write(MIXED_PARAMETERS)
        ok = run(program, mixed, ["--hydro", "--self-gravity", "mixed.yml"], ranks) and ok
    ok = run(program, os.path.join(out, "evrard"),
             ["--scene", "evrard", "-P", "Scene:resolution:12"] + short) and ok
    for scene, values in OTHER_SCENES.items():
        args = ["--scene", scene, "-P", "Snapshots:delta_time:0.005"] + short
        for value in values:
            args += ["-P", value]
        ok = run(program, os.path.join(out, scene), args) and ok
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
