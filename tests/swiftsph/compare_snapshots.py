"""compare_snapshots.py - two swiftsph snapshots of the same run, particle by
particle (matched by ParticleIDs), field by field.

    compare_snapshots.py A.hdf5 B.hdf5 [--tolerance T] [--h-tolerance H]

Exits 0 when both hold the same particle IDs (each once) and every field
agrees: each element within T of the other relative to the field's
largest magnitude over all particles (the rounding of sums taken in
another order, see test_mpi_runs.py), smoothing lengths within H relative
to each particle's own.  Prints the largest difference of every field.
Exit 1 with the offending field, 2 on unusable input.
"""
import argparse
import sys

import h5py
import numpy as np

# Per-particle fields of the gas (PartType0) compared; what the run itself
# writes about its set-up (Header, Parameters, Cells) is not physics.
FIELDS = ("Coordinates", "Velocities", "InternalEnergies", "Densities",
          "Pressures", "Entropies", "Masses")


def load(path):
    with h5py.File(path, "r") as f:
        gas = f["PartType0"]
        ids = gas["ParticleIDs"][...]
        order = np.argsort(ids, kind="stable")
        data = {name: gas[name][...][order] for name in FIELDS + ("SmoothingLengths",)
                if name in gas}
        return ids[order], data


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--tolerance", type=float, default=1e-5)
    p.add_argument("--h-tolerance", type=float, default=2e-6)
    args = p.parse_args(argv)
    ids_a, a = load(args.a)
    ids_b, b = load(args.b)
    if len(np.unique(ids_a)) != len(ids_a) or len(np.unique(ids_b)) != len(ids_b):
        print("FAIL: a particle ID occurs twice")
        return 1
    if not np.array_equal(ids_a, ids_b):
        print(f"FAIL: the particle IDs differ ({len(ids_a)} against {len(ids_b)}; "
              f"{len(np.setxor1d(ids_a, ids_b))} in one only)")
        return 1
    worst_ok = True
    for name in FIELDS:
        if name not in a:
            continue
        if name not in b:
            print(f"FAIL: {name} is missing in {args.b}")
            return 1
        scale = max(np.abs(a[name]).max(), 1e-300)
        diff = np.abs(a[name].astype(np.float64) - b[name]).max() / scale
        ok = diff <= args.tolerance
        worst_ok &= ok
        print(f"  {name:18s} largest difference {diff:.2e} of its scale"
              f"{'' if ok else '  > ' + str(args.tolerance)}")
    h_a, h_b = a["SmoothingLengths"], b["SmoothingLengths"]
    h_diff = (np.abs(h_a.astype(np.float64) - h_b) / h_a).max()
    h_ok = h_diff <= args.h_tolerance
    print(f"  {'SmoothingLengths':18s} largest difference {h_diff:.2e} of its own"
          f"{'' if h_ok else '  > ' + str(args.h_tolerance)}")
    if not (worst_ok and h_ok):
        print("FAIL: the snapshots differ beyond rounding")
        return 1
    print(f"OK: {len(ids_a)} particles agree")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
