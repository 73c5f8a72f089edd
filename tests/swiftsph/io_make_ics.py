#!/usr/bin/python3
"""io_make_ics.py - writes the IC files that test_ic_read reads.

Usage: io_make_ics.py DIR   (run with Debian's /usr/bin/python3: numpy, h5py)

gadget.hdf5 is in Gadget's layout (a scalar BoxSize, NumPart_Total with its
HighWord, MassTable and no Masses, float32 Coordinates, int32 ParticleIDs,
no SmoothingLength); swift.hdf5 in SWIFT's (a Units group in units other
than test_ic_read's internal ones, only NumPart_ThisFile, a 3-value BoxSize,
double Coordinates, uint64 ParticleIDs).  dm_only.hdf5 holds only dark
matter (PartType1) in Gadget's way (MassTable[1], no Masses, int32 IDs, and
Softenings, which the reader ignores); gas_and_dm.hdf5 both types in SWIFT's
way (a Units group, dark matter without ParticleIDs).  Each bad_*.hdf5 is a
small valid file with one defect, named after it (bad_dm_* spoil the
PartType1 of a file with both types); test_ic_read knows the values and the
defects.  ValueErrors from numpy/h5py mean the script itself is wrong.
"""
import os
import sys

import h5py
import numpy as np

KPC_CM = 3.0856775814913673e21


def gadget_ic(path):
    n = 64
    i = np.arange(n)
    pos = np.stack([(i % 4 + 0.5) / 4, (i // 4 % 4 + 0.5) / 4, (i // 16 + 0.5) / 4], axis=1)
    vel = np.stack([0.01 * i, -0.02 * i, np.full(n, 0.5)], axis=1)
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs["BoxSize"] = 1.0
        h.attrs["NumPart_ThisFile"] = np.array([n, 0, 0, 0, 0, 0], dtype=np.int32)
        h.attrs["NumPart_Total"] = np.array([n, 0, 0, 0, 0, 0], dtype=np.uint32)
        h.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
        h.attrs["MassTable"] = np.array([0.25, 0, 0, 0, 0, 0])
        h.attrs["Flag_Entropy_ICs"] = np.int32(0)
        h.attrs["NumFilesPerSnapshot"] = np.int32(1)
        g = f.create_group("PartType0")
        g["Coordinates"] = pos.astype(np.float32)
        g["Velocities"] = vel.astype(np.float32)
        g["InternalEnergy"] = (1.5 + 0.1 * i).astype(np.float32)
        g["ParticleIDs"] = (1000 + i).astype(np.int32)


def swift_ic(path):
    """In kpc, 2e33 g and 1e15 s; test_ic_read reads it in Mpc, 2e43 g and
    1e16 s, so lengths scale by 1e-3, masses by 1e-10, velocities by 1e-2
    and specific energies by 1e-4."""
    n = 27
    i = np.arange(n)
    pos = np.stack([(i % 3 + 0.5) * 1000.0, (i // 3 % 3 + 0.5) * 2000.0 / 3,
                    (i // 9 + 0.5) * 1000.0 / 3], axis=1)
    vel = np.stack([100.0 * i, np.full(n, -50.0), np.full(n, 10.0)], axis=1)
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs["BoxSize"] = np.array([3000.0, 2000.0, 1000.0])
        h.attrs["NumPart_ThisFile"] = np.array([n, 0, 0, 0, 0, 0, 0], dtype=np.int64)
        h.attrs["Dimension"] = np.array([3], dtype=np.int32)
        u = f.create_group("Units")
        u.attrs["Unit mass in cgs (U_M)"] = np.array([2e33])
        u.attrs["Unit length in cgs (U_L)"] = np.array([KPC_CM])
        u.attrs["Unit time in cgs (U_t)"] = np.array([1e15])
        u.attrs["Unit current in cgs (U_I)"] = np.array([1.0])
        u.attrs["Unit temperature in cgs (U_T)"] = np.array([1.0])
        g = f.create_group("PartType0")
        g["Coordinates"] = pos
        g["Velocities"] = vel.astype(np.float32)
        g["Masses"] = 1e10 * (1.0 + i)
        g["InternalEnergy"] = (1e4 * (i + 1.0)).astype(np.float32)
        g["SmoothingLength"] = (500.0 + i).astype(np.float32)
        g["ParticleIDs"] = (2**40 + i).astype(np.uint64)


def dm_lattice(n_side, box):
    """Positions of an n_side^3 lattice in a box of side(s) box."""
    i = np.arange(n_side**3)
    index = np.stack([i % n_side, i // n_side % n_side, i // n_side**2], axis=1)
    return (index + 0.5) * np.asarray(box) / n_side


def dm_only_ic(path):
    n = 27
    i = np.arange(n)
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs["BoxSize"] = 2.0
        h.attrs["NumPart_Total"] = np.array([0, n, 0, 0, 0, 0], dtype=np.uint32)
        h.attrs["NumPart_Total_HighWord"] = np.zeros(6, dtype=np.uint32)
        h.attrs["MassTable"] = np.array([0, 0.5, 0, 0, 0, 0])
        g = f.create_group("PartType1")
        g["Coordinates"] = dm_lattice(3, 2.0).astype(np.float32)
        g["Velocities"] = np.stack([np.full(n, 0.1), -0.01 * i, np.zeros(n)],
                                   axis=1).astype(np.float32)
        g["ParticleIDs"] = (7000 + i).astype(np.int32)
        g["Softenings"] = np.full(n, 0.01, dtype=np.float32)


def gas_and_dm_ic(path):
    """8 gas and 64 dark-matter particles in kpc, 2e33 g and 1e15 s (the
    units of swift_ic); the dark matter has no ParticleIDs."""
    n_gas, n_dm = 8, 64
    i = np.arange(n_dm)
    with h5py.File(path, "w") as f:
        h = f.create_group("Header")
        h.attrs["BoxSize"] = np.array([4000.0, 4000.0, 4000.0])
        h.attrs["NumPart_ThisFile"] = np.array([n_gas, n_dm, 0, 0, 0, 0, 0], dtype=np.int64)
        u = f.create_group("Units")
        u.attrs["Unit mass in cgs (U_M)"] = np.array([2e33])
        u.attrs["Unit length in cgs (U_L)"] = np.array([KPC_CM])
        u.attrs["Unit time in cgs (U_t)"] = np.array([1e15])
        u.attrs["Unit current in cgs (U_I)"] = np.array([1.0])
        u.attrs["Unit temperature in cgs (U_T)"] = np.array([1.0])
        g = f.create_group("PartType0")
        g["Coordinates"] = dm_lattice(2, 4000.0)
        g["Velocities"] = np.zeros((n_gas, 3), dtype=np.float32)
        g["Masses"] = np.full(n_gas, 1e10)
        g["InternalEnergy"] = np.full(n_gas, 1e4, dtype=np.float32)
        g["ParticleIDs"] = np.arange(1, n_gas + 1, dtype=np.int64)
        d = f.create_group("PartType1")
        d["Coordinates"] = dm_lattice(4, 4000.0) + 100.0
        d["Velocities"] = np.stack([100.0 * i, np.full(n_dm, 50.0), np.zeros(n_dm)],
                                   axis=1).astype(np.float32)
        d["Masses"] = (5e10 * (1.0 + i)).astype(np.float32)


def base_ic(path, n=8, n_dm=0):
    """A valid periodic file of n gas and n_dm dark-matter particles in a
    unit box, left open (with its PartType0 group; and PartType1 when n_dm >
    0) for the caller to spoil."""
    i = np.arange(n)
    f = h5py.File(path, "w")
    h = f.create_group("Header")
    h.attrs["BoxSize"] = np.array([1.0, 1.0, 1.0])
    h.attrs["NumPart_Total"] = np.array([n, n_dm, 0, 0, 0, 0, 0], dtype=np.uint32)
    if n_dm > 0:
        d = f.create_group("PartType1")
        d["Coordinates"] = np.stack([(np.arange(n_dm) + 0.25) / n_dm] * 3, axis=1)
        d["Velocities"] = np.zeros((n_dm, 3), dtype=np.float32)
        d["Masses"] = np.full(n_dm, 3.0, dtype=np.float32)
        d["ParticleIDs"] = (100 + np.arange(n_dm)).astype(np.int64)
    g = f.create_group("PartType0")
    g["Coordinates"] = np.stack([(i + 0.5) / n] * 3, axis=1)
    g["Velocities"] = np.zeros((n, 3), dtype=np.float32)
    g["Masses"] = np.ones(n, dtype=np.float32)
    g["InternalEnergy"] = np.ones(n, dtype=np.float32)
    g["SmoothingLength"] = np.full(n, 0.2, dtype=np.float32)
    g["ParticleIDs"] = (i + 1).astype(np.int64)
    return f, g


def replace(group, name, values):
    del group[name]
    group[name] = values


def spoil_value(group, name, index, value):
    data = group[name][...]
    data[index] = value
    replace(group, name, data)


def units_without_time(f, g):
    u = f.create_group("Units")
    for name in ("Unit mass in cgs (U_M)", "Unit length in cgs (U_L)",
                 "Unit current in cgs (U_I)", "Unit temperature in cgs (U_T)"):
        u.attrs[name] = np.array([1.0])


def write_bad_files(d):
    """Each spoiler: the file's name and what spoils the base file."""
    spoilers = {
        "bad_negative_mass": lambda f, g: spoil_value(g, "Masses", 3, -1.0),
        "bad_outside_box": lambda f, g: spoil_value(g, "Coordinates", (5, 1), 1.5),
        "bad_missing_velocities": lambda f, g: g.__delitem__("Velocities"),
        "bad_length_mismatch": lambda f, g: replace(g, "InternalEnergy",
                                                    np.ones(7, dtype=np.float32)),
        "bad_shape": lambda f, g: replace(g, "Coordinates", np.full((8, 2), 0.5)),
        "bad_zero_particles": lambda f, g: f["Header"].attrs.modify(
            "NumPart_Total", np.zeros(7, dtype=np.uint32)),
        "bad_no_header": lambda f, g: f.__delitem__("Header"),
        "bad_no_boxsize": lambda f, g: f["Header"].attrs.__delitem__("BoxSize"),
        "bad_no_parttype0": lambda f, g: f.__delitem__("PartType0"),
        "bad_negative_smoothing": lambda f, g: spoil_value(g, "SmoothingLength", 4, -0.1),
        "bad_negative_energy": lambda f, g: spoil_value(g, "InternalEnergy", 6, -2.0),
        "bad_nan_velocity": lambda f, g: spoil_value(g, "Velocities", (1, 2), np.nan),
        "bad_float_ids": lambda f, g: replace(g, "ParticleIDs", np.arange(8.0)),
        "bad_no_masses": lambda f, g: g.__delitem__("Masses"),
        "bad_entropy_flag": lambda f, g: f["Header"].attrs.create(
            "Flag_Entropy_ICs", np.array([1, 0, 0, 0, 0, 0], dtype=np.int32)),
        "bad_units_without_time": units_without_time,
    }
    for name, spoil in spoilers.items():
        f, g = base_ic(os.path.join(d, name + ".hdf5"))
        spoil(f, g)
        f.close()
    write_bad_dm_files(d)
    with open(os.path.join(d, "bad_not_hdf5.hdf5"), "w") as text:
        text.write("this is a text file, not HDF5\n")


def write_bad_dm_files(d):
    """Spoilers of the PartType1 group p of a file with 8 gas and 5
    dark-matter particles, and of its Header h."""
    spoilers = {
        "bad_dm_no_masses": lambda h, p: p.__delitem__("Masses"),
        "bad_dm_shape": lambda h, p: replace(p, "Coordinates", np.full((5, 4), 0.5)),
        "bad_dm_velocities_rows": lambda h, p: replace(p, "Velocities",
                                                       np.zeros((6, 3), dtype=np.float32)),
        "bad_dm_negative_mass": lambda h, p: spoil_value(p, "Masses", 2, -1.0),
        "bad_dm_outside_box": lambda h, p: spoil_value(p, "Coordinates", (4, 2), -0.5),
        "bad_dm_float_ids": lambda h, p: replace(p, "ParticleIDs", np.arange(5.0)),
        "bad_dm_no_group": lambda h, p: p.file.__delitem__("PartType1"),
        "bad_other_type": lambda h, p: h.attrs.modify(
            "NumPart_Total", np.array([8, 5, 0, 0, 3, 0, 0], dtype=np.uint32)),
    }
    for name, spoil in spoilers.items():
        f, _ = base_ic(os.path.join(d, name + ".hdf5"), n_dm=5)
        spoil(f["Header"], f["PartType1"])
        f.close()


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: io_make_ics.py DIR")
    d = sys.argv[1]
    os.makedirs(d, exist_ok=True)
    gadget_ic(os.path.join(d, "gadget.hdf5"))
    swift_ic(os.path.join(d, "swift.hdf5"))
    dm_only_ic(os.path.join(d, "dm_only.hdf5"))
    gas_and_dm_ic(os.path.join(d, "gas_and_dm.hdf5"))
    write_bad_files(d)
    print(f"io_make_ics: wrote the IC files into {d}")


if __name__ == "__main__":
    main()
