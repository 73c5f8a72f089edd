"""sweep.py - runs the accuracy sweep of plan.py and writes accuracy.csv.

Each run is one swiftsph process in RUNS/SCENE/SCHEME-nN/ (RUNS =
OUT/accuracy-runs): `swiftsph --scene SCENE -t THREADS -P ...`, timed by
the wall clock around the process, then the scene's analysis script
(swiftsph/analysis/) on the last snapshot and check_snapshot.py on every
snapshot.  The run's results go to result.json beside it, with the
source tree's git revision when it ran (`revision`); a later sweep reuses a
result whose swiftsph arguments are the same, whatever the program's path
(so a sweep can be resumed or extended with a rebuilt program: accuracy.md
lists the revisions; --fresh runs the chosen runs again), and deletes the
snapshots but the last.  --scenes and --schemes choose what runs; accuracy.csv gets
one row per metric of every run of the plan that has a result (of this
sweep or an earlier one with the same options):

  scene,scheme,kernel,eta,viscosity,reconstruction,diffusion,arrangement,
  resolution,particles,threads,wall_s,steps,metric,value,error,target,
  revision

with `error` from the value as plan.py defines it.  Besides the scene's
metrics every run has energy_error (target: the scene's bound) and
snapshots_ok (1 when every snapshot passed check_snapshot.py; error 0/1).
A run that swiftsph refused before its first step (a kernel too wide for a
thin box at a low resolution) has one row, metric `refused`, with the
error message as its value.
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import subprocess
import sys
import time

import plan

HERE = os.path.dirname(os.path.abspath(__file__))
ANALYSIS = os.path.join(HERE, "..", "..", "swiftsph", "analysis")
COLUMNS = ["scene", "scheme", "kernel", "eta", "viscosity", "reconstruction",
           "diffusion",
           "arrangement", "resolution", "particles", "threads", "wall_s", "steps", "metric",
           "value", "error", "target", "revision"]


def runs_of(quick, scenes, schemes, key_only=False):
    """(scene, scheme, resolution, extra params) of every run, in order:
    cheap resolutions first, so that a stopped sweep has covered most
    (without the params when key_only)."""
    out = []
    for scene in scenes:
        spec = plan.SCENES[scene]
        if quick:
            chosen = [(plan.shipped(scene), n) for n in spec["quick"]]
            extra = plan.QUICK_PARAMS.get(scene, spec.get("params", {}))
        else:
            names = [s for s in spec["schemes"] if not schemes or s in schemes]
            chosen = [(s, n) for n in spec["resolutions"] for s in names]
            converge = plan.CONVERGE + [plan.shipped(scene)] * (
                plan.shipped(scene) not in plan.CONVERGE)
            chosen += [(s, n) for n in spec.get("convergence", [])
                       for s in converge if s in names]
            chosen += [(plan.SHIPPED, n) for n in spec.get("shipped_only", [])
                       if plan.SHIPPED in names]
            extra = spec.get("params", {})
        out += [(scene, s, n) if key_only else (scene, s, n, extra) for s, n in chosen]
    return out


def command(swiftsph, scene, scheme, n, threads, extra):
    params = dict(plan.SCHEMES[scheme])
    params["Scene:resolution"] = n
    for key, value in extra.items():
        params.setdefault(key, value)  # the scheme's own value wins
    cmd = [swiftsph, "--scene", scene, "-t", str(threads)]
    for key, value in params.items():
        cmd += ["-P", f"{key}:{value}"]
    return cmd


def metrics_of(output):
    found = {}
    for line in output.splitlines():
        name, eq, value = line.partition("=")
        if eq:
            try:
                found[name.strip()] = float(value)
            except ValueError:
                pass
    return found


def snapshots(directory):
    return sorted(glob.glob(os.path.join(directory, "*_[0-9][0-9][0-9][0-9].hdf5")))


def analyse(python, scene, directory):
    """The scene's metrics from its last snapshot, and whether every
    snapshot passed the smoke check."""
    snaps = snapshots(directory)
    if not snaps:
        return {}, False
    ok = all(subprocess.run([python, os.path.join(ANALYSIS, "check_snapshot.py"), s],
                            capture_output=True).returncode == 0 for s in snaps)
    script = os.path.join(ANALYSIS, scene.replace("-", "_") + ".py")
    res = subprocess.run([python, script, snaps[-1], "--out",
                          os.path.join(directory, scene + ".png")],
                         capture_output=True, text=True, cwd=directory)
    if res.returncode != 0:
        sys.stderr.write(res.stderr)
    return metrics_of(res.stdout), ok


def read_log(directory):
    """(particles, steps, last line) of the run's run.log; a run that stopped
    before its first step has 0 steps and its error as the last line."""
    with open(os.path.join(directory, "run.log")) as f:
        text = f.read()
    particles = re.search(r"\[swiftsph\] (\d+) (?:gas )?particles", text)
    steps = re.findall(r"\[swiftsph\] (\d+) steps, ", text)
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return (int(particles.group(1)) if particles else 0,
            int(steps[-1]) if steps else 0, lines[-1] if lines else "no output")


def mark_refused(result, directory):
    """Adds "refused" (the error message) to the result of a run that
    swiftsph refused before its first step (e.g. a kernel too wide for the
    box at that resolution), also to results stored without it."""
    if result["returncode"] != 0 and result["steps"] == 0 and not result["metrics"]:
        result.setdefault("refused", read_log(directory)[2])
    return result


def prune(directory):
    """Keeps the last snapshot only (the analysis has used the others)."""
    for s in snapshots(directory)[:-1]:
        os.remove(s)


def run_one(args, python, scene, scheme, n, extra, execute):
    """The run's result: the stored one when its command is the same (and
    not --fresh), else from running it when `execute`, else None."""
    directory = os.path.join(args.out, "accuracy-runs", scene, f"{scheme}-n{n}")
    cmd = command(args.swiftsph, scene, scheme, n, args.threads, extra)
    result_path = os.path.join(directory, "result.json")
    if os.path.exists(result_path) and not (execute and args.fresh):
        with open(result_path) as f:
            result = json.load(f)
        if result.get("command", [None])[1:] == cmd[1:]:
            return mark_refused(result, directory)
    if not execute:
        return None
    os.makedirs(directory, exist_ok=True)
    for old in glob.glob(os.path.join(directory, "*.hdf5")):
        os.remove(old)
    print(f"sweep: {scene} {scheme} n={n} ...", end="", flush=True, file=sys.stderr)
    start = time.perf_counter()
    with open(os.path.join(directory, "run.log"), "w") as log:
        rc = subprocess.run(cmd, stdout=log, stderr=subprocess.STDOUT,
                            cwd=directory).returncode
    wall = time.perf_counter() - start
    metrics, ok = analyse(python, scene, directory)
    particles, steps, _ = read_log(directory)
    result = mark_refused({"command": cmd, "revision": args.revision,
                           "returncode": rc, "wall_s": wall,
                           "particles": particles, "steps": steps, "metrics": metrics,
                           "snapshots_ok": bool(ok and rc == 0)}, directory)
    print(f" {wall:.1f} s, rc {rc}", file=sys.stderr)
    with open(result_path + ".tmp", "w") as f:
        json.dump(result, f, indent=1)
    os.replace(result_path + ".tmp", result_path)
    prune(directory)
    return result


def rows_of(scene, scheme, n, threads, result):
    spec, params = plan.SCENES[scene], plan.SCHEMES[scheme]
    base = {"scene": scene, "scheme": scheme, "kernel": params["SPH:kernel"],
            "eta": params["SPH:resolution_eta"],
            "viscosity": params["SPH:viscosity_switch"],
            "reconstruction": params["SPH:viscosity_reconstruction"],
            "diffusion": params["SPH:diffusion_alpha"],
            "arrangement": params["Scene:arrangement"], "resolution": n,
            "particles": result["particles"], "threads": threads,
            "wall_s": f"{result['wall_s']:.3f}", "steps": result["steps"],
            "revision": result.get("revision", "")}
    if "refused" in result:
        return [dict(base, metric="refused", value=result["refused"], error="",
                     target="")]
    measured = result["metrics"]
    metrics = list(spec["metrics"]) + [("energy_error", "abs", spec["energy_bound"])]
    rows = []
    for name, kind, target in metrics:
        value = measured.get(name, math.nan)
        error = plan.error_of(kind, value) if math.isfinite(value) else math.nan
        rows.append(dict(base, metric=name, value=f"{value:.6g}",
                         error=f"{error:.6g}",
                         target="" if target is None else f"{target:g}"))
    ok = 1 if result["snapshots_ok"] else 0
    rows.append(dict(base, metric="snapshots_ok", value=ok, error=1 - ok, target=0))
    return rows


def source_revision():
    """`git describe` of the source tree (with -dirty for uncommitted
    changes), or "unknown" outside a git checkout."""
    res = subprocess.run(["git", "-C", HERE, "describe", "--always", "--dirty"],
                         capture_output=True, text=True)
    return res.stdout.strip() if res.returncode == 0 else "unknown"


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--swiftsph", required=True, help="the swiftsph program")
    p.add_argument("--out", required=True, help="directory of accuracy.csv")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--quick", action="store_true", help="one small run per scene")
    p.add_argument("--scenes", default=",".join(plan.SCENES),
                   help="comma-separated scenes (default: all)")
    p.add_argument("--schemes", default="", help="comma-separated schemes (default: the plan's)")
    p.add_argument("--fresh", action="store_true", help="rerun runs that have results")
    args = p.parse_args()
    scenes = [s for s in args.scenes.split(",") if s]
    schemes = [s for s in args.schemes.split(",") if s]
    for name in scenes:
        if name not in plan.SCENES:
            p.error(f"unknown scene '{name}' (known: {', '.join(plan.SCENES)})")
    for name in schemes:
        if name not in plan.SCHEMES:
            p.error(f"unknown scheme '{name}' (known: {', '.join(plan.SCHEMES)})")
    args.out = os.path.abspath(args.out)
    args.swiftsph = os.path.abspath(args.swiftsph)
    args.revision = source_revision()
    chosen = set(runs_of(args.quick, scenes, schemes, key_only=True))
    rows = []
    for scene, scheme, n, extra in runs_of(args.quick, list(plan.SCENES), []):
        execute = (scene, scheme, n) in chosen
        result = run_one(args, sys.executable, scene, scheme, n, extra, execute)
        if result is not None:
            rows += rows_of(scene, scheme, n, args.threads, result)
    path = os.path.join(args.out, "accuracy.csv")
    with open(path + ".tmp", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    os.replace(path + ".tmp", path)
    print(f"sweep: wrote {path} ({len(rows)} rows)", file=sys.stderr)


if __name__ == "__main__":
    main()
