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

# Per-particle fields compared, of the gas (PartType0) and the dark matter
# (PartType1); what the run itself writes about its set-up (Header,
# Parameters, Cells) is not physics, and the gravitational accelerations
# and potentials are those of each particle's last force step on several
# ranks (docs/swiftsph/mpi.md), so they are left out.
FIELDS = {"PartType0": ("Coordinates", "Velocities", "InternalEnergies", "Densities",
                        "Pressures", "Entropies", "Masses", "SmoothingLengths"),
          "PartType1": ("Coordinates", "Velocities", "Masses")}


def load(path):
    """Every particle's IDs and fields (named "PartTypeN/Field"), by ID."""
    ids, data = [], {}
    with h5py.File(path, "r") as f:
        for group, names in FIELDS.items():
            if group not in f:
                continue
            g = f[group]
            order = np.argsort(g["ParticleIDs"][...], kind="stable")
            ids.append(g["ParticleIDs"][...][order])
            for name in names:
                if name in g:
                    data[f"{group}/{name}"] = g[name][...][order]
    return ids, data


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("a")
    p.add_argument("b")
    p.add_argument("--tolerance", type=float, default=1e-5)
    p.add_argument("--h-tolerance", type=float, default=2e-6)
    args = p.parse_args(argv)
    ids_a, a = load(args.a)
    ids_b, b = load(args.b)
    if len(ids_a) != len(ids_b):
        print("FAIL: the snapshots hold different particle types")
        return 1
    for ia, ib in zip(ids_a, ids_b):
        if len(np.unique(ia)) != len(ia) or len(np.unique(ib)) != len(ib):
            print("FAIL: a particle ID occurs twice")
            return 1
        if not np.array_equal(ia, ib):
            print(f"FAIL: the particle IDs differ ({len(ia)} against {len(ib)}; "
                  f"{len(np.setxor1d(ia, ib))} in one only)")
            return 1
    worst_ok = True
    for name in a:
        if name.endswith("SmoothingLengths"):
            continue
        if name not in b:
            print(f"FAIL: {name} is missing in {args.b}")
            return 1
        scale = max(np.abs(a[name]).max(), 1e-300)
        diff = np.abs(a[name].astype(np.float64) - b[name]).max() / scale
        ok = diff <= args.tolerance
        worst_ok &= ok
        print(f"  {name:28s} largest difference {diff:.2e} of its scale"
              f"{'' if ok else '  > ' + str(args.tolerance)}")
    h_ok = True
    if "PartType0/SmoothingLengths" in a:
        h_a, h_b = a["PartType0/SmoothingLengths"], b["PartType0/SmoothingLengths"]
        h_diff = (np.abs(h_a.astype(np.float64) - h_b) / h_a).max()
        h_ok = h_diff <= args.h_tolerance
        print(f"  {'PartType0/SmoothingLengths':28s} largest difference {h_diff:.2e} "
              f"of its own{'' if h_ok else '  > ' + str(args.h_tolerance)}")
    if not (worst_ok and h_ok):
        print("FAIL: the snapshots differ beyond rounding")
        return 1
    print(f"OK: {sum(len(i) for i in ids_a)} particles agree")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
