"""snapshot_contract.py - checks that swiftsph's snapshots hold what the
readers of SWIFT snapshots read, and that their XDMF files describe them.

Usage: snapshot_contract.py PATH...       check each snapshot PATH, and each
                                           folder PATH's snapshots and .xmf
       snapshot_contract.py --markdown     print the contract as the table of
                                           docs/swiftsph/snapshots.md

CONTRACT below lists, per group, the attributes and datasets that
swiftsimio (12.4), yt (4.4), pynbody (2.8) and SWIFT's example scripts
(plotSolution.py) read, the form each must have and what each reader uses
it for (found in the readers' sources).  For every snapshot (in a folder:
its files <name>_NNNN.hdf5) the script checks each entry that applies (gas entries
when the file has gas, ...), then the consistency of the particle counts,
the aliases, the per-dataset unit attributes and the Cells index (counts,
offsets, every particle inside its cell's recorded bounds); for every .xmf
file, that it parses, lists exactly the snapshots of its series in order
with their times, and that every dataset it points at exists with the
stated shape and number type.

Needs only numpy and h5py.  Exit status: 0 when everything holds, 1 when
something does not (each problem printed), 77 without h5py.
"""
import glob
import os
import re
import sys
import xml.etree.ElementTree as ElementTree

try:
    import h5py
    import numpy as np
except ImportError as missing:
    print(f"SKIP: {missing}")
    sys.exit(77)

SWIFTSIMIO, YT, PYNBODY, SCRIPTS = "swiftsimio", "yt", "pynbody", "SWIFT's plotSolution.py"
TYPES = 7

# (group, name, form, {reader: use}).  Forms: "string", "number" (a 1-D
# array of one), "numbers:N", "dataset:N" (one value per particle),
# "dataset:Nx3", "group", "link".  "PartType<n>" entries apply to each type
# the file has, "PartType0" ones to the gas.
CONTRACT = [
    ("Header", "Code", "string", {YT: "picks its SWIFT frontend when it is \"SWIFT\""}),
    ("Header", "BoxSize", "numbers:3", {SWIFTSIMIO: "metadata.boxsize", YT: "domain edges",
                                        PYNBODY: "boxsize (cosmological runs)",
                                        SCRIPTS: "the box size"}),
    ("Header", "Time", "number", {SWIFTSIMIO: "metadata.time", YT: "current_time",
                                  PYNBODY: "properties['time']", SCRIPTS: "the plot's time"}),
    ("Header", "Dimension", "number", {SWIFTSIMIO: "metadata.dimension",
                                       YT: "dimensionality",
                                       PYNBODY: "must be 3"}),
    ("Header", "Redshift", "number", {SWIFTSIMIO: "metadata.redshift",
                                      YT: "current_redshift (cosmological runs)"}),
    ("Header", "Scale-factor", "number", {SWIFTSIMIO: "metadata.scale_factor"}),
    ("Header", "NumPart_ThisFile", "numbers:7", {SWIFTSIMIO: "n_gas, n_dark_matter, ...",
                                                 YT: "particle counts"}),
    ("Header", "NumPart_Total", "numbers:7", {PYNBODY: "particle counts (Cells checks)"}),
    ("Header", "NumPart_Total_HighWord", "numbers:7",
     {PYNBODY: "high 32 bits of the counts"}),
    ("Header", "TotalNumberOfParticles", "numbers:7", {}),
    ("Header", "CanHaveTypes", "numbers:7", {SWIFTSIMIO: "which particle groups exist"}),
    ("Header", "MassTable", "numbers:7", {SWIFTSIMIO: "metadata.mass_table",
                                          PYNBODY: "masses of a type without Masses"}),
    ("Header", "InitialMassTable", "numbers:7", {SWIFTSIMIO: "metadata.initial_mass_table"}),
    ("Header", "Flag_Entropy_ICs", "numbers:7", {}),
    ("Header", "NumFilesPerSnapshot", "number",
     {SWIFTSIMIO: "partial snapshots are refused by mask", PYNBODY: "number of files"}),
    ("Header", "ThisFile", "number", {}),
    ("Header", "Virtual", "number", {PYNBODY: "virtual (multi-file) snapshots"}),
    ("Header", "OutputType", "string", {SWIFTSIMIO: "which metadata class; masking allowed"}),
    ("Header", "RunName", "string", {SWIFTSIMIO: "metadata.run_name"}),
    ("Header", "SelectOutput", "string", {SWIFTSIMIO: "metadata.select_output"}),
    ("Header", "System", "string", {SWIFTSIMIO: "metadata.system_name"}),
    ("Header", "SnapshotDate", "string", {SWIFTSIMIO: "metadata.snapshot_date"}),
    ("Header", "Shift", "numbers:3", {}),
    ("Header", "TimeBase_dt", "number", {}),
    ("Header", "NumPartTypes", "number", {}),
    ("Header", "PartTypeNames", "dataset:7", {}),
    ("Units", "Unit mass in cgs (U_M)", "number", {SWIFTSIMIO: "unit system", YT: "mass_unit"}),
    ("Units", "Unit length in cgs (U_L)", "number", {SWIFTSIMIO: "unit system",
                                                     YT: "length_unit"}),
    ("Units", "Unit time in cgs (U_t)", "number", {SWIFTSIMIO: "unit system", YT: "time_unit"}),
    ("Units", "Unit current in cgs (U_I)", "number", {SWIFTSIMIO: "unit system"}),
    ("Units", "Unit temperature in cgs (U_T)", "number",
     {SWIFTSIMIO: "unit system", YT: "temperature_unit"}),
    ("InternalCodeUnits", "Unit mass in cgs (U_M)", "number", {PYNBODY: "unit system"}),
    ("InternalCodeUnits", "Unit length in cgs (U_L)", "number", {PYNBODY: "unit system"}),
    ("InternalCodeUnits", "Unit time in cgs (U_t)", "number", {PYNBODY: "unit system"}),
    ("InternalCodeUnits", "Unit temperature in cgs (U_T)", "number", {PYNBODY: "unit system"}),
    ("Code", "Code", "string", {SWIFTSIMIO: "validate_file wants \"SWIFT\"; code_info"}),
    ("Code", "Git Revision", "string", {SWIFTSIMIO: "code_info", SCRIPTS: "printed on the plot"}),
    ("Code", "Git Branch", "string", {SWIFTSIMIO: "code_info"}),
    ("Code", "Git Date", "string", {SWIFTSIMIO: "code_info"}),
    ("Code", "Compiler Name", "string", {SWIFTSIMIO: "compiler_info"}),
    ("Code", "Compiler Version", "string", {SWIFTSIMIO: "compiler_info"}),
    ("Code", "MPI library", "string", {SWIFTSIMIO: "compiler_info"}),
    ("Code", "HDF5 library version", "string", {SWIFTSIMIO: "library_info"}),
    ("Code", "FFTW library version", "string", {SWIFTSIMIO: "library_info"}),
    ("Code", "Code Version", "string", {}),
    ("Code", "Program", "string", {}),
    ("Cosmology", "Cosmological run", "number",
     {SWIFTSIMIO: "no astropy cosmology when 0", PYNBODY: "required; 0: not cosmological"}),
    ("Cosmology", "Scale-factor", "number", {PYNBODY: "a (cosmological runs)"}),
    ("Cosmology", "h", "number", {PYNBODY: "h (cosmological runs)"}),
    ("Cosmology", "Omega_m", "number", {PYNBODY: "omegaM0 (cosmological runs)"}),
    ("Cosmology", "Omega_lambda", "number", {PYNBODY: "omegaL0 (cosmological runs)"}),
    ("Cosmology", "Omega_b", "number", {PYNBODY: "omegaB0 (cosmological runs)"}),
    ("Cosmology", "Omega_cdm", "number", {PYNBODY: "omegaC0 (cosmological runs)"}),
    ("Cosmology", "Omega_nu_0", "number", {PYNBODY: "omegaNu0 (cosmological runs)"}),
    ("Policy", "cosmological integration", "number",
     {YT: "cosmological_simulation (required)", PYNBODY: "the group tells SWIFT from GADGET"}),
    ("Policy", "hydro", "number", {}),
    ("Policy", "self gravity", "number", {}),
    ("Parameters", "InitialConditions:periodic", "string",
     {YT: "periodicity, parsed with int()", PYNBODY: "Parameters: header attributes"}),
    ("UnusedParameters", "", "group", {SWIFTSIMIO: "metadata.unused_parameters"}),
    ("HydroScheme", "", "group", {YT: "read even without gas"}),
    ("SubgridScheme", "", "group", {YT: "read into parameters"}),
    ("PhysicalConstants", "", "group", {}),
    ("RecordingTriggers", "", "group", {}),
    ("Cells", "Centres", "dataset:Cx3", {SWIFTSIMIO: "mask: cells in a region",
                                         PYNBODY: "take_region: cells in a region"}),
    ("Cells/Meta-data", "size", "numbers:3", {SWIFTSIMIO: "mask: the cells' extent"}),
    ("Cells/Meta-data", "dimension", "numbers:3", {}),
    ("Cells/Meta-data", "nr_cells", "number", {}),
    ("PartType<n>", "NumberOfParticles", "number", {}),
    ("PartType<n>", "TotalNumberOfParticles", "number", {}),
    ("PartType<n>", "NumberOfFields", "number", {PYNBODY: "updated when it writes an array"}),
    ("PartType<n>", "Coordinates", "dataset:Nx3", {SWIFTSIMIO: "coordinates", YT: "positions",
                                                 PYNBODY: "pos", SCRIPTS: "radii, x"}),
    ("PartType<n>", "Masses", "dataset:N", {SWIFTSIMIO: "masses", YT: "Mass", PYNBODY: "mass"}),
    ("PartType<n>", "Velocities", "dataset:Nx3", {SWIFTSIMIO: "velocities", PYNBODY: "vel",
                                                SCRIPTS: "radial velocity"}),
    ("PartType<n>", "ParticleIDs", "dataset:N", {SWIFTSIMIO: "particle_ids",
                                               PYNBODY: "iord; counts the particles"}),
    ("Cells/Counts", "PartType<n>", "dataset:C", {SWIFTSIMIO: "mask: rows per cell",
                                                PYNBODY: "take_region: rows per cell"}),
    ("Cells/OffsetsInFile", "PartType<n>", "dataset:C", {SWIFTSIMIO: "mask: first row",
                                                       PYNBODY: "take_region: first row"}),
    ("Cells/Files", "PartType<n>", "dataset:C", {PYNBODY: "take_region: the file of a cell"}),
    ("Cells/MinPositions", "PartType<n>", "dataset:Cx3",
     {SWIFTSIMIO: "mask: particles drifted out of their cell"}),
    ("Cells/MaxPositions", "PartType<n>", "dataset:Cx3",
     {SWIFTSIMIO: "mask: particles drifted out of their cell"}),
    ("HydroScheme", "Adiabatic index", "number", {SWIFTSIMIO: "metadata.gas_gamma"}),
    ("HydroScheme", "Scheme", "string", {SWIFTSIMIO: "hydro_info", SCRIPTS: "plot title"}),
    ("HydroScheme", "Kernel function", "string", {SWIFTSIMIO: "hydro_info",
                                                  SCRIPTS: "plot title"}),
    ("HydroScheme", "Kernel target N_ngb", "number", {SWIFTSIMIO: "hydro_info",
                                                      SCRIPTS: "plot title"}),
    ("HydroScheme", "Kernel eta", "number", {SWIFTSIMIO: "hydro_info", SCRIPTS: "plot title"}),
    ("HydroScheme", "Kernel delta N_ngb", "number", {}),
    ("HydroScheme", "CFL parameter", "number", {SWIFTSIMIO: "hydro_info"}),
    ("HydroScheme", "Dimension", "number", {SWIFTSIMIO: "hydro_info"}),
    ("HydroScheme", "Viscosity Model", "string", {SWIFTSIMIO: "viscosity_info"}),
    ("HydroScheme", "Alpha viscosity", "number", {SWIFTSIMIO: "viscosity_info"}),
    ("HydroScheme", "Alpha viscosity (min)", "number", {SWIFTSIMIO: "viscosity_info"}),
    ("HydroScheme", "Alpha viscosity (max)", "number", {SWIFTSIMIO: "viscosity_info"}),
    ("HydroScheme", "Beta viscosity", "number", {SWIFTSIMIO: "viscosity_info"}),
    ("HydroScheme", "Viscosity decay length [internal units]", "number",
     {SWIFTSIMIO: "viscosity_info"}),
    ("HydroScheme", "Diffusion alpha", "number", {SWIFTSIMIO: "diffusion_info"}),
    ("HydroScheme", "Diffusion alpha (min)", "number", {SWIFTSIMIO: "diffusion_info"}),
    ("HydroScheme", "Diffusion alpha (max)", "number", {SWIFTSIMIO: "diffusion_info"}),
    ("HydroScheme", "Diffusion beta", "number", {SWIFTSIMIO: "diffusion_info"}),
    ("HydroScheme", "Equation of state", "string", {}),
    ("HydroScheme", "Max ghost iterations", "number", {}),
    ("HydroScheme", "Minimal temperature", "number", {}),
    ("PartType0", "SmoothingLengths", "dataset:N", {YT: "SPH smoothing (required)",
                                                    PYNBODY: "smooth"}),
    ("PartType0", "Densities", "dataset:N", {SWIFTSIMIO: "densities", YT: "density",
                                             PYNBODY: "rho", SCRIPTS: "density profile"}),
    ("PartType0", "InternalEnergies", "dataset:N", {YT: "thermal energy", PYNBODY: "u",
                                                    SCRIPTS: "internal energy profile"}),
    ("PartType0", "Pressures", "dataset:N", {PYNBODY: "p", SCRIPTS: "pressure profile"}),
    ("PartType0", "Entropies", "dataset:N", {SCRIPTS: "entropy profile"}),
    ("PartType0", "ViscosityParameters", "dataset:N", {SCRIPTS: "viscosity panel (if there)"}),
]

# Every dataset of a particle group carries these (swiftsimio and pynbody
# make the units from the exponents).
DATASET_ATTRIBUTES = [
    "U_M exponent", "U_L exponent", "U_t exponent", "U_I exponent", "U_T exponent",
    "a-scale exponent", "h-scale exponent", "Description",
    "Conversion factor to CGS (not including cosmological corrections)",
    "Conversion factor to physical CGS (including cosmological corrections)",
    "Expression for physical CGS units", "Value stored as physical",
    "Property can be converted to comoving",
]

ALIASES = ["GasParticles", "DMParticles", "DMBackgroundParticles", "SinkParticles",
           "StarsParticles", "BHParticles", "NeutrinoParticles"]


class Problems(list):
    def add(self, where, text):
        self.append(f"{where}: {text}")


# ---- One snapshot -----------------------------------------------------------------

def types_of(f):
    return [t for t in range(TYPES) if f"PartType{t}" in f]


def expand(group, name, types):
    """The (group, name) pairs an entry stands for in a file with these types."""
    if "PartType<n>" in group + name:
        return [(group.replace("PartType<n>", f"PartType{t}"),
                 name.replace("PartType<n>", f"PartType{t}")) for t in types]
    if group == "PartType0" and 0 not in types:
        return []
    if group == "HydroScheme" and name and 0 not in types:
        return []
    return [(group, name)]


def check_form(f, group, name, form, rows, cells):
    """None when f[group] holds name in the form, else the problem."""
    if group not in f:
        return f"no group {group}"
    g = f[group]
    if form == "group":
        return None if isinstance(g, h5py.Group) else "not a group"
    if form.startswith("dataset"):
        if name not in g or not isinstance(g[name], h5py.Dataset):
            return f"no dataset {group}/{name}"
        shape = {"dataset:N": (rows,), "dataset:Nx3": (rows, 3), "dataset:C": (cells,),
                 "dataset:Cx3": (cells, 3), "dataset:7": (TYPES,)}[form]
        return None if g[name].shape == shape else f"{group}/{name} has shape {g[name].shape}"
    if name not in g.attrs:
        return f"no attribute {group}/{name}"
    value = g.attrs[name]
    if form == "string":
        return None if isinstance(value, bytes) else f"{group}/{name} is not a fixed string"
    count = 1 if form == "number" else int(form.split(":")[1])
    if np.ndim(value) != 1 or len(value) != count:
        return f"{group}/{name} is not a 1-D array of {count}"
    return None


def check_contract(f, where, problems):
    types = types_of(f)
    cells = int(f["Cells/Meta-data"].attrs["nr_cells"][0]) if "Cells/Meta-data" in f else 0
    for group, name, form, _ in CONTRACT:
        for g, n in expand(group, name, types):
            rows = len(f[g]["Coordinates"]) if g.startswith("PartType") else 0
            problem = check_form(f, g, n, form, rows, cells)
            if problem:
                problems.add(where, problem)


def check_counts(f, where, problems):
    header = f["Header"].attrs
    this_file = header["NumPart_ThisFile"].astype(np.int64)
    total = header["NumPart_Total"].astype(np.int64) + (
        header["NumPart_Total_HighWord"].astype(np.int64) << 32)
    for name, values in [("NumPart_Total", total),
                         ("TotalNumberOfParticles", header["TotalNumberOfParticles"])]:
        if not np.array_equal(values, this_file):
            problems.add(where, f"Header/{name} {values} differs from NumPart_ThisFile")
    for t in range(TYPES):
        group = f.get(f"PartType{t}")
        if header["CanHaveTypes"][t] != (group is not None):
            problems.add(where, f"CanHaveTypes[{t}] disagrees with the groups")
        if group is None:
            if this_file[t]:
                problems.add(where, f"NumPart_ThisFile[{t}] = {this_file[t]} without a group")
            continue
        rows = {len(d) for d in group.values()}
        if rows != {this_file[t]} or group.attrs["NumberOfParticles"][0] != this_file[t]:
            problems.add(where, f"PartType{t} rows {rows} != {this_file[t]}")
        if group.attrs["NumberOfFields"][0] != len(group):
            problems.add(where, f"PartType{t}/NumberOfFields is not its {len(group)} datasets")
        link = f.get(ALIASES[t], getlink=True)
        if not isinstance(link, h5py.SoftLink) or link.path != f"/PartType{t}":
            problems.add(where, f"{ALIASES[t]} is not a soft link to /PartType{t}")
        for name, dataset in group.items():
            missing = [a for a in DATASET_ATTRIBUTES if a not in dataset.attrs]
            if missing:
                problems.add(where, f"PartType{t}/{name} lacks {missing}")


def check_values(f, where, problems):
    """The values readers branch on."""
    for group, name, want in [("Header", "Code", b"SWIFT"), ("Code", "Code", b"SWIFT")]:
        if f[group].attrs[name] != want:
            problems.add(where, f"{group}/{name} is {f[group].attrs[name]!r}")
    if f["Policy"].attrs["cosmological integration"][0] != 0 or \
            f["Cosmology"].attrs["Cosmological run"][0] != 0:
        problems.add(where, "the file says the run is cosmological")
    if int(f["Parameters"].attrs["InitialConditions:periodic"]) not in (0, 1):
        problems.add(where, "InitialConditions:periodic is not 0 or 1")
    if f["Header"].attrs["NumFilesPerSnapshot"][0] != 1:
        problems.add(where, "NumFilesPerSnapshot is not 1")


def check_cells(f, where, problems):
    """The index: counts add up, offsets follow, each particle in bounds."""
    meta = f["Cells/Meta-data"].attrs
    size, dimension = meta["size"], meta["dimension"]
    centres = f["Cells/Centres"][:]
    if len(centres) != np.prod(dimension):
        problems.add(where, f"{len(centres)} centres for a {dimension} grid")
        return
    index = np.stack(np.meshgrid(*[np.arange(n) for n in dimension], indexing="ij"),
                     -1).reshape(-1, 3)
    origin = centres[0] - 0.5 * size
    if not np.allclose(centres, origin + (index + 0.5) * size, rtol=1e-12, atol=0):
        problems.add(where, "Cells/Centres are not the grid's in (i, j, k) order")
    for t in types_of(f):
        name = f"PartType{t}"
        counts = f[f"Cells/Counts/{name}"][:]
        offsets = f[f"Cells/OffsetsInFile/{name}"][:]
        x = f[f"{name}/Coordinates"][:]
        if counts.sum() != len(x) or not np.array_equal(
                offsets, np.concatenate([[0], np.cumsum(counts)[:-1]])):
            problems.add(where, f"{name}: counts and offsets do not tile the rows")
            continue
        if np.any(f[f"Cells/Files/{name}"][:] != 0):
            problems.add(where, f"{name}: a cell in another file")
        cell = np.repeat(np.arange(len(counts)), counts)
        lo = np.minimum(f[f"Cells/MinPositions/{name}"][:], centres - 0.5 * size)[cell]
        hi = np.maximum(f[f"Cells/MaxPositions/{name}"][:], centres + 0.5 * size)[cell]
        outside = np.any((x < lo) | (x > hi), axis=1)
        if outside.any():
            problems.add(where, f"{name}: {outside.sum()} particles outside their cell's bounds")


def check_snapshot(path, problems):
    where = os.path.basename(path)
    with h5py.File(path, "r") as f:
        check_contract(f, where, problems)
        if problems:
            return  # the rest reads what the contract promised
        check_counts(f, where, problems)
        check_values(f, where, problems)
        check_cells(f, where, problems)


# ---- One XDMF file -------------------------------------------------------------------

NUMBER_TYPES = {("Float", 4): "f4", ("Float", 8): "f8", ("Int", 8): "i8", ("Int", 4): "i4",
                ("UInt", 8): "u8", ("UInt", 4): "u4"}


def check_data_item(item, directory, where, problems):
    """The dataset an XDMF DataItem points at, with its shape and type."""
    file_name, _, dataset = item.text.strip().partition(":")
    path = os.path.join(directory, file_name)
    dims = tuple(int(n) for n in item.get("Dimensions").split())
    kind = NUMBER_TYPES.get((item.get("NumberType"), int(item.get("Precision"))))
    if item.get("Format") != "HDF" or kind is None:
        problems.add(where, f"{item.text}: format or type not understood")
        return dims
    with h5py.File(path, "r") as f:
        if dataset not in f:
            problems.add(where, f"{file_name}:{dataset} does not exist")
        elif f[dataset].shape != dims or f[dataset].dtype != np.dtype(kind):
            problems.add(where, f"{file_name}:{dataset} is {f[dataset].shape} "
                                f"{f[dataset].dtype}, the XMF says {dims} {kind}")
    return dims


def step_file(step, where, problems):
    """The snapshot a time step's DataItems all point into."""
    files = {item.text.strip().partition(":")[0] for item in step.iter("DataItem")}
    if len(files) != 1:
        problems.add(where, f"a time step points into {sorted(files)}")
    return min(files) if files else ""


def check_step(step, directory, where, problems):
    name = step_file(step, where, problems)
    if not os.path.isfile(os.path.join(directory, name)):
        problems.add(where, f"points into {name!r}, which does not exist")
        return name
    with h5py.File(os.path.join(directory, name), "r") as f:
        time = f["Header"].attrs["Time"][0]
        types = [ALIASES[t][:-len("Particles")] for t in types_of(f)]
    if float(step.find("Time").get("Value")) != time:
        problems.add(where, f"{name}: time {step.find('Time').get('Value')} != {time}")
    if [g.get("Name") for g in step.findall("Grid")] != types:
        problems.add(where, f"{name}: point sets are not {types}")
    for grid in step.findall("Grid"):
        points = int(grid.find("Topology").get("Dimensions"))
        geometry = grid.find("Geometry/DataItem")
        if geometry is None or not geometry.text.strip().endswith("/Coordinates"):
            problems.add(where, f"{name}: a point set without Coordinates as its geometry")
        for attribute in grid.findall("Attribute"):
            if not attribute.find("DataItem").text.strip().endswith("/" + attribute.get("Name")):
                problems.add(where, f"{name}: attribute {attribute.get('Name')} points elsewhere")
        for item in grid.iter("DataItem"):
            dims = check_data_item(item, directory, where, problems)
            if dims[0] != points:
                problems.add(where, f"{item.text}: {dims[0]} rows for {points} points")
    return name


def check_xdmf(path, problems):
    """The series of <basename>.xmf: every <basename>_NNNN.hdf5 beside it, in
    order, each with its time, types and datasets."""
    where, directory = os.path.basename(path), os.path.dirname(path)
    series = ElementTree.parse(path).getroot().find("Domain/Grid")
    if series is None or series.get("CollectionType") != "Temporal":
        problems.add(where, "no temporal collection")
        return
    basename = where[:-len(".xmf")]
    pattern = os.path.join(directory, f"{basename}_[0-9][0-9][0-9][0-9].hdf5")
    names = sorted(os.path.basename(p) for p in glob.glob(pattern))
    described = [check_step(step, directory, where, problems) for step in series.findall("Grid")]
    if described != names:
        problems.add(where, f"describes {described}, the snapshots are {names}")


# ---- Main ----------------------------------------------------------------------------

def markdown():
    readers = [SWIFTSIMIO, YT, PYNBODY, SCRIPTS]
    print("| group | item | form | " + " | ".join(readers) + " |")
    print("|---|---|---|" + "---|" * len(readers))
    for group, name, form, uses in CONTRACT:
        print(f"| `{group}` | {'`' + name + '`' if name else '(the group)'} | {form} | "
              + " | ".join(uses.get(r, "–") for r in readers) + " |")


def folder_files(directory, problems):
    """A run's folder: its snapshots and its XMF files (at least one each)."""
    snapshots = sorted(p for p in glob.glob(os.path.join(directory, "*.hdf5"))
                       if re.search(r"_\d{4}\.hdf5$", p))
    xmfs = sorted(glob.glob(os.path.join(directory, "*.xmf")))
    if not snapshots or not xmfs:
        problems.add(directory, f"{len(snapshots)} snapshots, {len(xmfs)} XMF files")
    return snapshots, xmfs


def main():
    if sys.argv[1:] == ["--markdown"]:
        markdown()
        return 0
    if not sys.argv[1:]:
        sys.exit("usage: snapshot_contract.py PATH... | --markdown")
    problems = Problems()
    checked = 0
    for path in sys.argv[1:]:
        snapshots, xmfs = folder_files(path, problems) if os.path.isdir(path) else ([path], [])
        for snapshot in snapshots:
            check_snapshot(snapshot, problems)
        for xmf in xmfs:
            check_xdmf(xmf, problems)
        checked += len(snapshots) + len(xmfs)
    for problem in problems:
        print(f"FAIL {problem}")
    print(f"{checked} files checked, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
