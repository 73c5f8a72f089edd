"""test_mpi_runs.py - swiftsph on 1, 2, 3 and 4 MPI ranks gives the physics of
one process, and a rank's failure ends the whole run.

    test_mpi_runs.py SWIFTSPH MPIEXEC

Each scene (sod, sedov: hydrodynamics; plummer: gravity; evrard: both)
runs once as a plain process and then under
`MPIEXEC -np N --oversubscribe` for N = 1..4, one thread per rank; the final
snapshots are compared particle by particle (matched by ID:
compare_snapshots.py), and the runs' timesteps.txt must list the same steps
with the same time bins and updates.

Why not bitwise: the ranks sum a particle's neighbours in another order than
one process does (pairs across ranks are computed on both sides, and the
tasks run in another order), so sums differ in their last bits, as between
1 and 2 threads (test_threads.c); the bounds are test_threads.c's - 1e-5 of
each field's largest magnitude, h within twice SPH:h_tolerance, which the
runs set to 1e-6 - and measured here <= 1e-6 for every field (gravity's
fields too: the ranks keep one process's particle order and build its
trees, so every multipole and every opening decision is one process's).  A particle
missing from a proxy, a lost or doubled message, a stale density or a
particle on two ranks gives 1e-2 and more (one neighbour is ~1/50 of a sum),
a different time bin a factor 2 in a step.

Why repartitioning is off in the comparison: a repartition brings the next
rebuild forward, and a rebuild at another step changes the sums' order as
well; in a blast that can move a particle's h to another root of its
density equation (seen on one process too, by rebuilding at another step:
velocities then differ by 1e-2), so one process is only a reference for
runs that rebuild when it does.  The repartitioning runs are compared with
each other instead: with DomainDecomposition:trigger 3 they repartition at
the same steps on 2, 3 and 4 ranks.

Also checked: METIS's partition of a clustered scene is balanced within
SWIFT's minfrac 0.95, the IDs are conserved (each once), particles do change rank
at the rebuilds, the start-up line names the ranks, statistics.txt's totals
match, task dumps are written per rank, bad DomainDecomposition values are
refused, a broken IC file ends all ranks with its name, and kill -9 of one
rank ends the run (within a time limit: a hang fails).
"""
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare_snapshots  # noqa: E402

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_rmaps_base_oversubscribe="1")
# Each scene's short run: tens of steps, several rebuilds, particles
# crossing cells (sod's flow), h solved tightly (see the docstring).
SCENES = {
    "sod": ["-P", "Scene:resolution:16", "-P", "TimeIntegration:time_end:0.1",
            "-P", "Snapshots:delta_time:0.1"],
    "sedov": ["-P", "Scene:resolution:16", "-P", "TimeIntegration:time_end:0.01",
              "-P", "Snapshots:delta_time:0.01"],
    # gravity alone (open box, 13,824 gparts: 2 x 2 x 2 top cells, so that
    # one process's grid has a cell per rank and the ranks build its trees)
    "plummer": ["-P", "Scene:resolution:24", "-P", "TimeIntegration:time_end:0.1",
                "-P", "Snapshots:delta_time:0.1"],
    # gas and gravity (33,504 particles, 3 x 3 x 3 top cells)
    "evrard": ["-P", "Scene:resolution:32", "-P", "TimeIntegration:time_end:0.05",
               "-P", "Snapshots:delta_time:0.05"],
}
COMMON = ["-t", "1", "-P", "SPH:h_tolerance:1e-6"]
NO_REPARTITION = ["-P", "DomainDecomposition:repartition_type:none"]
TIME_LIMIT = 600  # seconds for one run; a hang fails the test

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(cmd, cwd):
    os.makedirs(cwd, exist_ok=True)
    try:
        p = subprocess.run(cmd, cwd=cwd, env=ENV, capture_output=True, text=True,
                           timeout=TIME_LIMIT)
    except subprocess.TimeoutExpired:
        return None
    with open(os.path.join(cwd, "run.log"), "w") as f:
        f.write(p.stdout + p.stderr)
    return p


def mpi(mpiexec, n, swiftsph, args):
    return [mpiexec, "-np", str(n), "--oversubscribe", swiftsph] + args


def steps_of(path):
    """(step, time, bin min, bin max, updates, g-updates) of every line."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            c = line.split()
            rows.append((int(c[0]), float(c[1]), int(c[5]), int(c[6]), int(c[7]),
                         int(c[8])))
    return rows


def last_statistics(path):
    return np.loadtxt(path, ndmin=2)[-1]


def same_physics(ref_dir, other_dir, snapshot, what):
    a = os.path.join(ref_dir, snapshot)
    b = os.path.join(other_dir, snapshot)
    rc = compare_snapshots.main([a, b])
    check(rc == 0, f"{what}: final snapshot matches particle by particle")
    check(steps_of(os.path.join(ref_dir, "timesteps.txt")) ==
          steps_of(os.path.join(other_dir, "timesteps.txt")),
          f"{what}: same steps, time bins and updates")
    s_a = last_statistics(os.path.join(ref_dir, "statistics.txt"))
    s_b = last_statistics(os.path.join(other_dir, "statistics.txt"))
    # columns: 4 total mass, 13 kinetic, 14 internal energy (0-based);
    # the mass is a sum of equal masses in another order (1e-12), the
    # energies follow the fields (1e-5 as above)
    check(abs(s_a[4] - s_b[4]) <= 1e-12 * abs(s_a[4]) and
          np.allclose(s_a[13:15], s_b[13:15], rtol=1e-5, atol=0),
          f"{what}: statistics.txt's mass and energies agree")


def scene_runs(swiftsph, mpiexec, top):
    for scene, args in SCENES.items():
        snapshot = f"{scene}_0001.hdf5"
        ref = os.path.join(top, f"{scene}-plain")
        p = run([swiftsph, "--scene", scene] + COMMON + args + NO_REPARTITION, ref)
        check(p is not None and p.returncode == 0, f"{scene}: one process runs")
        if p is None or p.returncode:
            continue
        for n in (1, 2, 3, 4):
            d = os.path.join(top, f"{scene}-np{n}")
            p = run(mpi(mpiexec, n, swiftsph, ["--scene", scene] + COMMON + args +
                        NO_REPARTITION), d)
            ok = p is not None and p.returncode == 0
            check(ok, f"{scene} on {n} ranks runs" +
                  ("" if p is not None else " (hung)"))
            if not ok:
                print(p.stdout[-2000:] + p.stderr[-2000:] if p else "")
                continue
            if n > 1:
                check(f"{n} ranks, 1 thread each" in p.stdout,
                      f"{scene} on {n} ranks: the start-up line names the ranks")
                moved = [l for l in p.stdout.splitlines() if "changed rank" in l]
                if scene == "sod":
                    check(moved and int(moved[0].split()[1]) > 0,
                          f"sod on {n} ranks: particles changed rank at rebuilds "
                          f"({moved[0] if moved else 'no line'})")
            same_physics(ref, d, snapshot, f"{scene} on {n} ranks")


def repartition_runs(swiftsph, mpiexec, top):
    args = ["--scene", "sod"] + COMMON + SCENES["sod"] + [
        "-P", "DomainDecomposition:trigger:3"]
    dirs = {}
    for n in (2, 3, 4):
        d = os.path.join(top, f"repartition-np{n}")
        p = run(mpi(mpiexec, n, swiftsph, args), d)
        ok = p is not None and p.returncode == 0
        check(ok and "repartitioning" in p.stdout,
              f"sod on {n} ranks with DomainDecomposition:trigger 3 repartitions")
        if ok:
            dirs[n] = d
    for n in (3, 4):
        if 2 in dirs and n in dirs:
            same_physics(dirs[2], dirs[n], "sod_0001.hdf5",
                         f"repartitioning sod: {n} ranks against 2")


def balance(swiftsph, mpiexec, top):
    """METIS's first partition of a clustered scene (the square: gas four
    times denser inside than out) holds the gas evenly: the lightest rank
    within SWIFT's default DomainDecomposition:minfrac 0.95 of the
    heaviest.  Why that bound holds: METIS is asked for 2% imbalance over
    432 top cells weighted by their particles, about 40 particles a cell,
    so the granularity leaves a few per cent at most (measured: 0.984)."""
    d = os.path.join(top, "balance")
    p = run(mpi(mpiexec, 4, swiftsph, ["--scene", "square", "-t", "1", "-n", "1",
                                        "-P", "Scene:resolution:32"]), d)
    line = [l for l in (p.stdout if p else "").splitlines() if "domains:" in l]
    ratio = float(line[0].split()[-1].rstrip(")")) if line else 0.0
    check(p is not None and p.returncode == 0 and ratio >= 0.95,
          f"square on 4 ranks: lightest / heaviest rank {ratio:.3f} >= 0.95")


def task_dumps(swiftsph, mpiexec, top):
    d = os.path.join(top, "dumps")
    p = run(mpi(mpiexec, 2, swiftsph, ["--scene", "sedov", "-n", "2", "-y", "1"] +
                COMMON + SCENES["sedov"]), d)
    names = sorted(os.listdir(d)) if os.path.isdir(d) else []
    check(p is not None and p.returncode == 0 and
          {"task_dump_MPI-step1.rank0.dat", "task_dump_MPI-step1.rank1.dat"} <= set(names),
          "task dumps: one file per rank and step")


def bad_input(swiftsph, mpiexec, top):
    d = os.path.join(top, "bad-trigger")
    p = run(mpi(mpiexec, 2, swiftsph, ["--scene", "sod", "-P",
                                        "DomainDecomposition:trigger:1.5"]), d)
    check(p is not None and p.returncode != 0 and
          "DomainDecomposition:trigger" in p.stderr and
          not any(n.endswith(".hdf5") for n in os.listdir(d)),
          "DomainDecomposition:trigger 1.5 is refused before any work")
    d = os.path.join(top, "broken-ic")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "broken.hdf5"), "wb") as f:
        f.write(b"\x89HDF\r\n\x1a\n" + b"\0" * 64)  # a signature, then nothing
    with open(os.path.join(d, "params.yml"), "w") as f:
        f.write("InitialConditions:\n  file_name: broken.hdf5\n  periodic: 1\n"
                "TimeIntegration:\n  time_end: 0.1\n  dt_max: 0.01\n"
                "Snapshots:\n  delta_time: 0.1\nStatistics:\n  delta_time: 0.1\n")
    p = run(mpi(mpiexec, 2, swiftsph, ["--hydro", "-t", "1", "params.yml"]), d)
    check(p is not None and p.returncode != 0 and "broken.hdf5" in p.stderr,
          "a broken IC file ends every rank with its name, no hang" +
          ("" if p is not None else f" (still running after {TIME_LIMIT} s)"))


def processes_with(text):
    """The processes whose command line contains text (from /proc)."""
    pids = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmdline = f.read().decode(errors="replace")
        except OSError:
            continue
        if text in cmdline and "swiftsph" in cmdline:
            pids.append(int(entry))
    return pids


def killed_rank(swiftsph, mpiexec, top):
    """kill -9 of one rank in the middle of a run ends the whole run, with
    mpiexec's message naming the signal, not a hang of the other rank."""
    import signal
    import time
    d = os.path.join(top, "killed")
    os.makedirs(d, exist_ok=True)
    marker = f"Snapshots:basename:killed{os.getpid()}"
    p = subprocess.Popen(mpi(mpiexec, 2, swiftsph, ["--scene", "sedov", "-t", "1", "-P",
                                                     "Scene:resolution:32", "-P", marker]),
                         cwd=d, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    ranks = []
    for _ in range(100):  # until both ranks run, at most 10 s
        ranks = [pid for pid in processes_with(marker) if pid != p.pid]
        if len(ranks) >= 2:
            break
        time.sleep(0.1)
    ok = len(ranks) >= 2
    if ok:
        time.sleep(2)  # well into the steps
        os.kill(max(ranks), signal.SIGKILL)
    try:
        _, err = p.communicate(timeout=60)
        ended = p.returncode != 0
    except subprocess.TimeoutExpired:
        p.kill()
        err, ended = "", False
    check(ok and ended and "signal 9" in err,
          "kill -9 of one rank ends the whole run with the signal named, no hang")


def main(argv):
    if len(argv) != 2:
        print(__doc__)
        return 2
    swiftsph, mpiexec = argv
    with tempfile.TemporaryDirectory(prefix="swiftsph-mpi-") as top:
        scene_runs(swiftsph, mpiexec, top)
        repartition_runs(swiftsph, mpiexec, top)
        balance(swiftsph, mpiexec, top)
        task_dumps(swiftsph, mpiexec, top)
        bad_input(swiftsph, mpiexec, top)
        killed_rank(swiftsph, mpiexec, top)
    if failures:
        print(f"{len(failures)} check(s) failed")
        return 1
    print("all MPI checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
