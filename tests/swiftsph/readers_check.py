"""readers_check.py - opens a swiftsph snapshot with swiftsimio, yt and
pynbody and checks that each gives back the right values in the right units.

Usage: readers_check.py [--dm-only] SNAPSHOT
       readers_check.py --runs SNAPSHOT...
  SNAPSHOT is what `test_snapshot --write SNAPSHOT` writes: 343 gas
  particles (PartType0) on a 7 x 7 x 7 lattice and 125 dark-matter ones
  (PartType1) on a 5 x 5 x 5 lattice in a 2 x 3 x 4 box of 2 x 3 x 4
  cells, internal units kpc, 1e10 solar masses (1.98841e43 g) and Gyr;
  with --dm-only, what `test_snapshot --write-dm-only` writes: the dark
  matter alone.  The formulas below are test_snapshot.c's.  With --runs,
  snapshots of swiftsph runs, whose values are not known here: each reader
  must open each one with the Header's particle counts.

In both modes each reader also loads regions, which must give exactly the
particles h5py finds there: swiftsimio.mask + load(mask=...) on a block of
whole cells (the lower half of the cell grid, or its one cell) gives the
particles inside it, and on a region that cuts through cells all of those
inside it and none of the cells it misses; pynbody's take_region the same
on the block of cells (pynbody reads only cubic grids of cubic cells).

Each reader is checked independently: one that is not installed is reported
and skipped, one that is installed and fails (including failing to import)
fails the run.  Exit status: 0 when every installed reader passed, 1 when
one failed, 77 (ctest's SKIP_RETURN_CODE) when none is installed.  The last
line reads "N passed, N failed, N skipped".
"""
import importlib
import importlib.util
import sys
import traceback
import warnings

import h5py
import numpy as np

LATTICE = 7
PARTICLES = LATTICE**3
DM_LATTICE = 5
DM_PARTICLES = DM_LATTICE**3
BOX = np.array([2.0, 3.0, 4.0])
TIME = 0.5
GAMMA = 5.0 / 3.0
LENGTH_CM = 3.0856775814913673e21
MASS_G = 1.98841e43
TIME_S = 3.15576e16
MSUN_G = 1.98841e33
# swiftsimio rounds each base unit to 5 significant figures of the nearest
# unyt unit (1.98841e43 g becomes 1e10 Msun, 3e-6 off).
TOLERANCE = 1e-5


def expected():
    """Positions (internal units), densities (internal units) and IDs."""
    i = np.arange(PARTICLES)
    index = np.stack([i % LATTICE, i // LATTICE % LATTICE, i // LATTICE**2], axis=1)
    positions = (index + 0.5) * BOX / LATTICE
    densities = np.float32(10.0) + np.float32(0.5) * i.astype(np.float32)
    return positions, densities.astype(np.float64), 1000 + 3 * i


def expected_dark_matter():
    """Positions, masses and potentials (internal units) and IDs."""
    i = np.arange(DM_PARTICLES)
    index = np.stack([i % DM_LATTICE, i // DM_LATTICE % DM_LATTICE, i // DM_LATTICE**2],
                     axis=1)
    positions = (index + 0.25) * BOX / DM_LATTICE
    f = i.astype(np.float32)
    masses = np.float32(5.0) + np.float32(0.02) * f
    potentials = np.float32(-3.0) - np.float32(0.01) * f
    return positions, masses.astype(np.float64), potentials.astype(np.float64), 50000 + 7 * i


def check_close(what, got, want):
    got = np.asarray(got, dtype=np.float64)
    if got.shape != np.shape(want) or not np.allclose(got, want, rtol=TOLERANCE, atol=0):
        raise AssertionError(f"{what}: got {got.ravel()[:4]}..., want {np.ravel(want)[:4]}...")


def check_equal(what, got, want):
    if not np.array_equal(np.asarray(got), np.asarray(want)):
        raise AssertionError(f"{what}: got {got!r}, want {want!r}")


def in_file_order(values, ids):
    """values sorted by particle ID (= the order the file was written in)."""
    return np.asarray(values)[np.argsort(np.asarray(ids))]


def check_swiftsimio_dark_matter(data):
    positions, masses, potentials, ids = expected_dark_matter()
    dm = data.dark_matter
    check_equal("n_dark_matter", data.metadata.n_dark_matter, DM_PARTICLES)
    check_equal("PartType1 ParticleIDs", np.sort(dm.particle_ids.value), ids)
    order_ids = dm.particle_ids.value
    check_close("PartType1 Coordinates [cm]",
                in_file_order(dm.coordinates.to("cm").value, order_ids), positions * LENGTH_CM)
    # In solar masses: the float32 values would overflow in grams.
    check_close("PartType1 Masses [Msun]", in_file_order(dm.masses.to("Msun").value, order_ids),
                masses * MASS_G / MSUN_G)
    check_close("PartType1 Potentials [cm^2/s^2]",
                in_file_order(dm.potentials.to("cm**2/s**2").value, order_ids),
                potentials * (LENGTH_CM / TIME_S)**2)
    return f"PartType1 Potentials in {dm.potentials.units}"


def check_swiftsimio(path, with_gas):
    import swiftsimio

    data = swiftsimio.load(path)
    dark_matter = check_swiftsimio_dark_matter(data)
    if not with_gas:
        check_equal("n_gas", data.metadata.n_gas, 0)
        return f"swiftsimio {swiftsimio.__version__}: {dark_matter}"
    positions, densities, ids = expected()
    gas = data.gas
    check_equal("Coordinates' units = the snapshot's length unit", gas.coordinates.units,
                data.metadata.units.length.units)
    check_equal("ParticleIDs", np.sort(gas.particle_ids.value), ids)
    order_ids = gas.particle_ids.value
    check_close("Coordinates [cm]", in_file_order(gas.coordinates.to("cm").value, order_ids),
                positions * LENGTH_CM)
    check_close("Densities [g/cm^3]", in_file_order(gas.densities.to("g/cm**3").value, order_ids),
                densities * MASS_G / LENGTH_CM**3)
    check_close("BoxSize [cm]", data.metadata.boxsize.to("cm").value, BOX * LENGTH_CM)
    check_close("Time [s]", data.metadata.time.to("s").value, TIME * TIME_S)
    check_close("Adiabatic index", data.metadata.gas_gamma, [GAMMA])
    check_equal("n_gas", data.metadata.n_gas, PARTICLES)
    check_equal("cosmology", data.metadata.cosmology, None)
    if "Minimal SPH" not in data.metadata.hydro_info:
        raise AssertionError(f"hydro_info: {data.metadata.hydro_info!r}")
    return (f"swiftsimio {swiftsimio.__version__}: Coordinates in {gas.coordinates.units}, "
            f"Densities in {gas.densities.units}, {dark_matter}")


def check_yt_dark_matter(ad):
    """yt calls Masses "Mass" and does not know the Potentials' units (it
    gives them in internal units, dimensionless)."""
    positions, masses, potentials, ids = expected_dark_matter()
    order_ids = ad["PartType1", "ParticleIDs"].value
    check_equal("PartType1 ParticleIDs", np.sort(order_ids), ids)
    check_close("PartType1 Coordinates [cm]",
                in_file_order(ad["PartType1", "Coordinates"].to("cm").value, order_ids),
                positions * LENGTH_CM)
    check_close("PartType1 Mass [g]",
                in_file_order(ad["PartType1", "Mass"].to("g").value, order_ids),
                masses * MASS_G)
    check_close("PartType1 Potentials [internal units]",
                in_file_order(ad["PartType1", "Potentials"].value, order_ids), potentials)


def check_yt(path, with_gas):
    import yt

    yt.set_log_level(40)
    ds = yt.load(path)
    check_equal("yt's frontend", type(ds).__name__, "SwiftDataset")
    ad = ds.all_data()
    check_yt_dark_matter(ad)
    if not with_gas:
        check_equal("particle types", tuple(ds.particle_types_raw), ("PartType1",))
        return f"yt {yt.__version__}: PartType1 read"
    positions, densities, ids = expected()
    order_ids = ad["PartType0", "ParticleIDs"].value
    check_equal("ParticleIDs", np.sort(order_ids), ids)
    coordinates = ad["PartType0", "Coordinates"]
    check_close("Coordinates [cm]", in_file_order(coordinates.to("cm").value, order_ids),
                positions * LENGTH_CM)
    check_close("Densities [g/cm^3]",
                in_file_order(ad["PartType0", "Densities"].to("g/cm**3").value, order_ids),
                densities * MASS_G / LENGTH_CM**3)
    check_close("domain_right_edge [cm]", ds.domain_right_edge.to("cm").value, BOX * LENGTH_CM)
    check_close("current_time [s]", ds.current_time.to("s").value, TIME * TIME_S)
    check_equal("periodicity", tuple(ds.periodicity), (True, True, True))
    check_equal("cosmological_simulation", ds.cosmological_simulation, 0)
    return f"yt {yt.__version__}: length_unit {ds.length_unit}, Coordinates in {coordinates.units}"


def check_pynbody_dark_matter(snap):
    """pynbody's dm family: Potentials are "phi", Softenings "eps"."""
    positions, masses, potentials, ids = expected_dark_matter()
    dm = snap.dm
    check_equal("dark-matter particles", len(dm), DM_PARTICLES)
    order_ids = dm["iord"]
    check_equal("dm iord", np.sort(order_ids), ids)
    check_close("dm pos [cm]", in_file_order(dm["pos"].in_units("cm"), order_ids),
                positions * LENGTH_CM)
    check_close("dm mass [g]", in_file_order(dm["mass"].in_units("g"), order_ids),
                masses * MASS_G)
    check_close("dm phi [cm^2/s^2]", in_file_order(dm["phi"].in_units("cm**2 s**-2"), order_ids),
                potentials * (LENGTH_CM / TIME_S)**2)
    return f"dm phi in {dm['phi'].units}"


def check_pynbody(path, with_gas):
    import pynbody

    snap = pynbody.load(path)
    check_equal("pynbody's loader", type(snap).__name__, "SwiftSnap")
    dark_matter = check_pynbody_dark_matter(snap)
    if not with_gas:
        check_equal("families", [f.name for f in snap.families()], ["dm"])
        return f"pynbody {pynbody.__version__}: {dark_matter}"
    positions, densities, ids = expected()
    check_equal("gas particles", len(snap.gas), PARTICLES)
    order_ids = snap.gas["iord"]
    check_equal("iord", np.sort(order_ids), ids)
    check_close("pos [cm]", in_file_order(snap.gas["pos"].in_units("cm"), order_ids),
                positions * LENGTH_CM)
    check_close("rho [g/cm^3]", in_file_order(snap.gas["rho"].in_units("g cm**-3"), order_ids),
                densities * MASS_G / LENGTH_CM**3)
    check_close("time [s]", snap.properties["time"].in_units("s"), TIME * TIME_S)
    return f"pynbody {pynbody.__version__}: pos in {snap.gas['pos'].units}, {dark_matter}"


# ---- Regions ---------------------------------------------------------------------

TYPE_NAMES = {0: "gas", 1: "dark_matter"}


class Grid:
    """A snapshot's cell grid and its particles, read with h5py."""

    def __init__(self, path):
        with h5py.File(path, "r") as f:
            meta = f["Cells/Meta-data"].attrs
            self.size, self.cdim = meta["size"], meta["dimension"]
            self.origin = f["Cells/Centres"][0] - 0.5 * self.size
            self.types = [t for t in TYPE_NAMES if f"PartType{t}" in f]
            self.x = {t: f[f"PartType{t}/Coordinates"][:] for t in self.types}
            self.ids = {t: f[f"PartType{t}/ParticleIDs"][:] for t in self.types}

    def ids_in(self, lo, hi):
        """Per type, the sorted IDs of the particles in [lo, hi)."""
        return {t: np.sort(self.ids[t][np.all((self.x[t] >= lo) & (self.x[t] < hi), axis=1)])
                for t in self.types}

    def cell_block(self):
        """The lower half of the grid along each axis (at least one cell)."""
        return self.origin, self.origin + np.maximum(self.cdim // 2, 1) * self.size

    def inside_grid(self):
        top = self.origin + self.cdim * self.size
        return all(np.all((x >= self.origin) & (x < top)) for x in self.x.values())

    def cubic(self):
        return len(set(self.cdim)) == 1 and np.allclose(self.size, self.size[0])


def check_same_ids(what, got, want):
    """got and want: per type, sorted IDs."""
    for t in want:
        if t not in got or not np.array_equal(got[t], want[t]):
            raise AssertionError(f"{what}: {len(got.get(t, []))} {TYPE_NAMES[t]} particles, "
                                 f"h5py finds {len(want[t])} in it")


def region_of(lo, hi, like):
    """A swiftsimio region [lo, hi] with the units of `like` (the box)."""
    import swiftsimio

    return [swiftsimio.cosmo_array([lo[d], hi[d]], like.units, comoving=True,
                                   scale_factor=1.0, scale_exponent=1) for d in range(3)]


def swiftsimio_ids(path, lo, hi):
    import swiftsimio

    mask = swiftsimio.mask(path)
    mask.constrain_spatial(region_of(lo, hi, mask.metadata.boxsize))
    data = swiftsimio.load(path, mask=mask)
    return {t: np.sort(getattr(data, name).particle_ids.value) for t, name in TYPE_NAMES.items()
            if hasattr(data, name) and getattr(data.metadata, f"n_{name}") > 0}


def check_swiftsimio_regions(path):
    """A block of whole cells: exactly its particles (the block shrunk by a
    millionth of a cell, so that its faces do not touch the cells around).
    A region through cells: everything inside it, less than the whole box
    when the grid has more than one cell."""
    grid = Grid(path)
    lo, hi = grid.cell_block()
    shrink = 1e-6 * grid.size
    got = swiftsimio_ids(path, lo + shrink, hi - shrink)
    if grid.inside_grid():
        check_same_ids("swiftsimio.mask of a block of cells", got, grid.ids_in(lo, hi))
    extent = grid.cdim * grid.size
    lo, hi = grid.origin + 0.3 * extent, grid.origin + 0.55 * extent
    got = swiftsimio_ids(path, lo, hi)
    for t, ids in grid.ids_in(lo, hi).items():
        if not np.all(np.isin(ids, got[t])) or (np.prod(grid.cdim) > 1 and
                                                len(got[t]) == len(grid.ids[t])):
            raise AssertionError(f"swiftsimio.mask of a region: {len(got[t])} of the "
                                 f"{len(ids)} {TYPE_NAMES[t]} particles inside it")
    return "mask exact"


def check_pynbody_regions(path):
    import pynbody

    grid = Grid(path)
    if not grid.cubic() or not grid.inside_grid():
        return "take_region skipped (not a cubic grid)"
    lo, hi = grid.cell_block()
    shrink = 1e-6 * grid.size[0]
    snap = pynbody.load(path, take_region=pynbody.filt.Cuboid(*(lo + shrink), *(hi - shrink)))
    families = {0: "gas", 1: "dm"}
    got = {t: np.sort(np.asarray(getattr(snap, families[t])["iord"])) for t in grid.types}
    check_same_ids("pynbody take_region of a block of cells", got, grid.ids_in(lo, hi))
    return "take_region exact"


# ---- swiftsph's runs --------------------------------------------------------------

def header_counts(path):
    with h5py.File(path, "r") as f:
        return f["Header"].attrs["NumPart_ThisFile"][:2].astype(int)


def check_swiftsimio_run(path):
    import swiftsimio

    data = swiftsimio.load(path)
    counts = header_counts(path)
    check_equal("n_gas, n_dark_matter", [data.metadata.n_gas, data.metadata.n_dark_matter],
                list(counts))
    if counts[0]:
        check_equal("gas rows", len(data.gas.coordinates), counts[0])
        for info in ["hydro_info", "viscosity_info", "diffusion_info"]:
            getattr(data.metadata, info)
    for info in ["code_info", "compiler_info"]:
        getattr(data.metadata, info)
    return check_swiftsimio_regions(path)


def check_yt_run(path):
    import yt

    yt.set_log_level(40)
    ad = yt.load(path).all_data()
    counts = header_counts(path)
    for t in (0, 1):
        if counts[t]:
            check_equal(f"PartType{t} rows", len(ad[f"PartType{t}", "ParticleIDs"]), counts[t])
    return "loaded"


def check_pynbody_run(path):
    import pynbody

    snap = pynbody.load(path)
    check_equal("gas, dm", [len(snap.gas), len(snap.dm)], list(header_counts(path)))
    return check_pynbody_regions(path)


def check_runs(check, paths):
    return "; ".join(f"{path.rsplit('/', 1)[-1]} {check(path)}" for path in paths)


READERS = {"swiftsimio": check_swiftsimio, "yt": check_yt, "pynbody": check_pynbody}
RUN_READERS = {"swiftsimio": check_swiftsimio_run, "yt": check_yt_run,
               "pynbody": check_pynbody_run}


def checks(args):
    """Each reader's check of the snapshots named by the arguments."""
    if args[:1] == ["--runs"] and len(args) > 1:
        return {name: lambda c=check: check_runs(c, args[1:])
                for name, check in RUN_READERS.items()}
    with_gas = args[:1] != ["--dm-only"]
    paths = args if with_gas else args[1:]
    if len(paths) != 1:
        sys.exit("usage: readers_check.py [--dm-only] SNAPSHOT | --runs SNAPSHOT...")
    regions = {"swiftsimio": check_swiftsimio_regions, "pynbody": check_pynbody_regions}
    return {name: lambda c=check, r=regions.get(name): c(paths[0], with_gas) +
            (f", {r(paths[0])}" if r else "") for name, check in READERS.items()}


def main():
    reader_checks = checks(sys.argv[1:])
    # Debian's matplotlib toolkits next to the venv's matplotlib: harmless.
    warnings.filterwarnings("ignore", message="Unable to import Axes3D")
    passed = failed = skipped = 0
    for name, check in reader_checks.items():
        if importlib.util.find_spec(name) is None:
            print(f"SKIP {name}: not installed (scripts/python-env installs it)")
            skipped += 1
            continue
        try:
            print(f"PASS {name}: {check()}")
            passed += 1
        except Exception:  # any failure of an installed reader fails the test
            print(f"FAIL {name}:\n{traceback.format_exc()}")
            failed += 1
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    if failed:
        return 1
    return 0 if passed else 77


if __name__ == "__main__":
    sys.exit(main())
