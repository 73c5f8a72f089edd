"""params.py - the parameter files of one run, for swiftsph and for SWIFT.

Both are written from one table: the scene's own values, read from the
Parameters group of the IC file that `swiftsph --write-ics` wrote (the
scene's used parameters), plus the run's settings (time step, MAC,
theta_cr, epsilon_fmm).  The keys are the same in both codes (SWIFT's
names, which swiftsph follows); only the sections that a code needs, and
the values that switch its outputs off, differ:

- both: InternalUnitSystem, PhysicalConstants:G, TimeIntegration
  (time_begin, time_end, dt_min, the run's dt_max), Gravity (eta, MAC,
  theta_cr, epsilon_fmm, the softenings and, periodic, the mesh:
  mesh_side_length, a_smooth, r_cut_max, r_cut_min), InitialConditions
  (file_name, periodic);
- swiftsph: also the scene's other Gravity keys, if any;
- Snapshots and Statistics at times past the end (SWIFT still writes its
  snapshot of t = 0 before the first step; no step's time includes it);
- swiftsph: the scene's Scheduler values, which a run from an IC file
  would not get from the scene; SWIFT keeps its own defaults for its tree
  (cell_split_size 400 and max_top_level_cells 12 in both codes);
- SWIFT: Restarts:enable 0.
"""
import h5py

COMMON = {
    "InternalUnitSystem": ["UnitMass_in_cgs", "UnitLength_in_cgs",
                           "UnitVelocity_in_cgs", "UnitCurrent_in_cgs",
                           "UnitTemp_in_cgs"],
    "PhysicalConstants": ["G"],
    "TimeIntegration": ["time_begin", "time_end", "dt_min"],
}
# The Gravity keys SWIFT is given (the same names in both codes); swiftsph
# gets every Gravity key of the scene.
SWIFT_GRAVITY = ["eta", "MAC", "theta_cr", "epsilon_fmm", "max_physical_DM_softening",
                 "max_physical_baryon_softening"]
MESH = ["mesh_side_length", "a_smooth", "r_cut_max", "r_cut_min"]


def scene_parameters(ics_path):
    """{"Section:key": "value"} of the Parameters group of an IC file."""
    with h5py.File(ics_path, "r") as f:
        if "Parameters" not in f:
            raise SystemExit(f"{ics_path}: no Parameters group (not written "
                             "by swiftsph --write-ics?)")
        return {k: (v.decode() if isinstance(v, bytes) else str(v))
                for k, v in f["Parameters"].attrs.items()}


def periodic(scene_params):
    return scene_params["InitialConditions:periodic"].strip().lower() in ("1", "true", "yes")


def table(scene_params, ics_file, dt_max, mac, theta, eps):
    """The run's parameters as {section: {key: value}}, in file order."""
    out = {}
    for section, keys in COMMON.items():
        out[section] = {k: scene_params[f"{section}:{k}"] for k in keys}
    out["TimeIntegration"]["dt_max"] = repr(dt_max)
    section = lambda name: {k.split(":", 1)[1]: v for k, v in scene_params.items()
                            if k.startswith(name + ":")}
    grav = out["Gravity"] = section("Gravity")
    grav["MAC"] = mac
    grav["theta_cr"] = repr(theta)
    grav["epsilon_fmm"] = repr(eps)
    is_periodic = periodic(scene_params)
    out["Scheduler"] = section("Scheduler")
    out["InitialConditions"] = {"file_name": ics_file,
                                "periodic": "1" if is_periodic else "0"}
    out["Snapshots"] = {"basename": "snapshot", "time_first": "1e30",
                        "delta_time": "1e30"}
    out["Statistics"] = {"time_first": "1e30", "delta_time": "1e30"}
    return out


def write(path, tab, code):
    """Writes tab as YAML for code ("swiftsph" or "swift")."""
    tab = {s: dict(kv) for s, kv in tab.items()}
    if code == "swift":
        keys = SWIFT_GRAVITY + (MESH if tab["InitialConditions"]["periodic"] == "1" else [])
        tab["Gravity"] = {k: tab["Gravity"][k] for k in keys}
        tab["Restarts"] = {"enable": "0"}
        del tab["Scheduler"]
    else:
        del tab["Statistics"]["time_first"]  # swiftsph has no such key
    lines = [f"# {code} parameters written by benchmarks/gravity/params.py"]
    for section, kv in tab.items():
        lines.append(f"{section}:")
        lines += [f"  {k}: {v}" for k, v in kv.items()]
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")
