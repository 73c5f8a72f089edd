"""xdmf_paraview.py - opens swiftsph's XDMF series with ParaView's XDMF
reader (run it with pvpython or pvbatch) and checks what ParaView sees:
one time step per snapshot at the snapshot's time, and at each the
snapshot's particles as points carrying its datasets as point arrays.

Usage: pvpython xdmf_paraview.py SERIES.xmf...
Exit status 0 when ParaView sees every series as its snapshots, 1 if not.
"""
import os
import sys
import xml.etree.ElementTree as ElementTree

import h5py
from paraview.simple import Delete, XDMFReader


def snapshot_files(xmf):
    """The snapshot each time step points into, in the file's order."""
    steps = ElementTree.parse(xmf).getroot().find("Domain/Grid").findall("Grid")
    return [step.find(".//DataItem").text.strip().partition(":")[0] for step in steps]


def expected(path):
    """Time, particle count and dataset names of a snapshot."""
    with h5py.File(path, "r") as f:
        groups = [f[k] for k in f if k.startswith("PartType")]
        names = {n for g in groups for n in g}
        return f["Header"].attrs["Time"][0], sum(len(g["Coordinates"]) for g in groups), names


def point_arrays(info):
    arrays = info.GetPointDataInformation()
    return {arrays.GetArrayInformation(i).GetName() for i in range(arrays.GetNumberOfArrays())}


def check_series(xmf):
    problems = []
    directory = os.path.dirname(xmf)
    reader = XDMFReader(FileNames=[xmf])
    reader.UpdatePipelineInformation()
    files = snapshot_files(xmf)
    wanted = [expected(os.path.join(directory, name)) for name in files]
    times = list(reader.TimestepValues) if len(files) > 1 else [wanted[0][0]]
    if times != [w[0] for w in wanted]:
        problems.append(f"time steps {times}, snapshots at {[w[0] for w in wanted]}")
    for name, (time, count, names) in zip(files, wanted):
        reader.UpdatePipeline(time)
        info = reader.GetDataInformation().DataInformation
        if info.GetNumberOfPoints() != count:
            problems.append(f"{name}: {info.GetNumberOfPoints()} points, {count} particles")
        if point_arrays(info) != names:
            problems.append(f"{name}: arrays {sorted(point_arrays(info))}, datasets {sorted(names)}")
    Delete(reader)
    return problems, len(files)


def main():
    failed = False
    for xmf in sys.argv[1:]:
        problems, steps = check_series(xmf)
        for problem in problems:
            print(f"FAIL {os.path.basename(xmf)}: {problem}")
        if not problems:
            print(f"PASS ParaView reads {os.path.basename(xmf)}: {steps} time steps")
        failed = failed or bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
