"""sweep.py - runs the gravity benchmark of plan.py and writes gravity.csv.

swiftsph runs as a copy made at the start (RUNS/bin/, with the
libquicksched it loads), so that a rebuild of build/ during the sweep
cannot change it half-way.  Per scene, in RUNS/SCENE/ (RUNS =
OUT/gravity-runs):

1. ics.hdf5: `swiftsph --scene SCENE -P Scene:resolution:N --write-ics`.
   Every run of both codes reads this file.
2. Direct summation, swiftsph: the same run of one step (step 0) twice,
   with `--gravity-force-checks 1` (exact forces of every particle) and
   with `--gravity-force-checks 1000000000000` (no particle, but the same
   set-up: the periodic box's Ewald table), at the largest thread count;
   the difference of their process wall times is the time of the direct
   sum over all particles (metric direct_s).
3. The timed runs: for each repetition, thread count and setting, one
   swiftsph run (`swiftsph --self-gravity -t T -n STEPS+1
   --gravity-force-checks plan.CHECK_EVERY swiftsph.yml`) and, with
   --swift, one SWIFT run (`swift --self-gravity --threads=T -n STEPS-1
   swift.yml`; SWIFT runs nsteps + 1 steps after its step 0), in the order
   A B B A A B ... (the pair's order swaps from one setting to the next and
   from one repetition to the next), each its own process, in its own
   directory.  Metrics: ms_per_step (median of the "Wall-clock time [ms]"
   of steps 1..STEPS), steps (how many there were), all_active (1 when every
   one of them updated every particle), rebuild_flags (how many of them
   have bit 0 of the Props column set: the step rebuilt SWIFT's tree or
   swiftsph's cells before its work), process_s.  swiftsph's wall time
   of a step does not include its force check (engine.c times the step
   before the modules' after_run); its step 1 check gives a_median, a_p90,
   a_p99 (|a - a_exact| / |a_exact| of every CHECK_EVERY-th particle by ID;
   percentiles as numpy's default, linear between order statistics) and
   printed_a_p99 (the program's own summary line, a cross-check).
4. With --swift-checks: per setting one run of SWIFT built with
   --enable-gravity-force-checks=N (`-n 1`: steps 0-2, at the largest thread
   count, not timed: SWIFT's step time includes its checks), whose step 1
   files gravity_checks_swift_step0001_order4.dat and
   gravity_checks_exact[_periodic]_step0001.dat give the same percentiles,
   computed by the same function, and whose log's "Computed exact gravity
   for n gparts (took t ms)" gives direct_s_estimate = t N / n (SWIFT's
   direct sum scaled to all particles), and exact_agreement_p99: the 99th
   percentile of |a_exact_SWIFT - a_exact_swiftsph| / |a_exact_swiftsph|
   over the particles both checked (a swiftsph run of the same setting):
   how far apart the two codes' references are.  SWIFT's Ewald table
   (Ewald.hdf5, periodic) is computed once and kept in RUNS/SCENE/.

gravity.csv: scene,particles,code,mac,theta_cr,epsilon_fmm,threads,rep,
metric,value (a failed run: metric failed, value its exit status; its log
stays in its directory).  gravity-meta.json: the programs, versions and
commands, for report.py.
"""
import argparse
import csv
import glob
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import time

import h5py
import numpy as np

import params
import plan

HERE = os.path.dirname(os.path.abspath(__file__))
NO_PARTICLE = 10**12
COLUMNS = ["scene", "particles", "code", "mac", "theta_cr", "epsilon_fmm",
           "threads", "rep", "metric", "value"]


def say(msg):
    print(f"run-gravity: {msg}", file=sys.stderr, flush=True)


def run(cmd, cwd, log):
    """Runs cmd in cwd with stdout and stderr to log; (exit status, s)."""
    with open(log, "w") as f:
        f.write("# " + " ".join(cmd) + "\n")
        f.flush()
        start = time.monotonic()
        rc = subprocess.run(cmd, cwd=cwd, stdout=f, stderr=subprocess.STDOUT).returncode
        return rc, time.monotonic() - start


def fresh_dir(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


# ---- timesteps.txt ------------------------------------------------------------

def column_of(header, name):
    """Data column of the header's column that starts with the word `name`
    ("Wall-clock time [ms]" and SWIFT's "Dead time [ms]" are one column
    each; "Time-bins" heads two)."""
    names = []
    for word in header.lstrip("#").split():
        if word in ("time", "[ms]") and names and names[-1].split()[0] in ("Wall-clock", "Dead"):
            names[-1] += " " + word
        else:
            names.append(word)
    words = [n.split()[0] for n in names]
    i = words.index(name)
    return i + 1 if i > words.index("Time-bins") else i


def step_times(path, particles, steps):
    """{metric: value} of steps 1..steps of a timesteps.txt."""
    header, rows = None, []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                if "Wall-clock" in line:
                    header = line
            elif line.strip():
                rows.append(line.split())
    if header is None:
        raise ValueError(f"{path}: no header line")
    step_col, g_col = column_of(header, "Step"), column_of(header, "g-Updates")
    wall_col = column_of(header, "Wall-clock")
    props_col = column_of(header, "Props")
    chosen = [r for r in rows if 1 <= int(r[step_col]) <= steps]
    if not chosen:
        raise ValueError(f"{path}: no step in 1..{steps}")
    walls = [float(r[wall_col]) for r in chosen]
    active = all(int(r[g_col]) == particles for r in chosen)
    # Bit 0 of Props (SWIFT's rebuild bit, also swiftsph's): the step
    # rebuilt SWIFT's tree or swiftsph's cells before its work.
    rebuilds = sum(int(r[props_col]) & 1 for r in chosen)
    return {"ms_per_step": statistics.median(walls), "steps": len(chosen),
            "all_active": int(active), "rebuild_flags": rebuilds}


# ---- force errors -------------------------------------------------------------

def percentiles(a_code, a_exact):
    """median, 90% and 99% of |a - a_exact| / |a_exact| (numpy's linear)."""
    rel = (np.linalg.norm(a_code - a_exact, axis=1) /
           np.linalg.norm(a_exact, axis=1))
    p = np.percentile(rel, [50, 90, 99])
    return {"a_median": p[0], "a_p90": p[1], "a_p99": p[2], "checked": len(rel)}


def swiftsph_errors(run_dir, step=1):
    path = os.path.join(run_dir, f"gravity_checks_step{step:04d}.txt")
    d = np.loadtxt(path, comments="#", ndmin=2)
    out = percentiles(d[:, 7:10], d[:, 4:7])
    log = open(os.path.join(run_dir, "run.log")).read()
    m = re.search(rf"gravity force checks step {step}:.*?median ([0-9.eE+-]+), "
                  r"90% ([0-9.eE+-]+), 99% ([0-9.eE+-]+)", log)
    if m:
        out["printed_a_p99"] = float(m.group(3))
    return out


def exact_agreement(swift_dir, swiftsph_dir, step=1):
    """99th percentile of |a_exact_SWIFT - a_exact_swiftsph| / |a_exact_swiftsph|
    over the particles both checked on `step` (both codes' references; the
    positions differ by one step's drift of each code), or None."""
    ours = os.path.join(swiftsph_dir, f"gravity_checks_step{step:04d}.txt")
    theirs = (glob.glob(os.path.join(swift_dir, f"gravity_checks_exact_step{step:04d}.dat")) +
              glob.glob(os.path.join(swift_dir, f"gravity_checks_exact_periodic_step{step:04d}.dat")))
    if not os.path.exists(ours) or len(theirs) != 1:
        return None
    o = np.loadtxt(ours, comments="#", ndmin=2)
    e = np.loadtxt(theirs[0], comments="#", ndmin=2)
    common, io, ie = np.intersect1d(o[:, 0], e[:, 0], return_indices=True)
    if len(common) == 0:
        return None
    return percentiles(e[ie, 4:7], o[io, 4:7])["a_p99"]


def swift_errors(run_dir, step=1):
    """SWIFT's own check files of `step`: its a_swift (a_grav + a_grav_mesh)
    against its a_exact, matched by ID."""
    code = glob.glob(os.path.join(run_dir, f"gravity_checks_swift_step{step:04d}_order*.dat"))
    exact = (glob.glob(os.path.join(run_dir, f"gravity_checks_exact_step{step:04d}.dat")) +
             glob.glob(os.path.join(run_dir, f"gravity_checks_exact_periodic_step{step:04d}.dat")))
    if len(code) != 1 or len(exact) != 1:
        raise ValueError(f"{run_dir}: SWIFT's check files of step {step} are missing")
    every = None
    for line in open(code[0]):
        m = re.match(r"#\s*N=\s*(\d+)", line)
        if m:
            every = int(m.group(1))
            break
    c = np.loadtxt(code[0], comments="#", ndmin=2)
    e = np.loadtxt(exact[0], comments="#", ndmin=2)
    c = c[np.argsort(c[:, 0])]
    e = e[np.argsort(e[:, 0])]
    if len(c) != len(e) or np.any(c[:, 0] != e[:, 0]):
        raise ValueError(f"{run_dir}: SWIFT's code and exact files list different IDs")
    out = percentiles(c[:, 4:7], e[:, 4:7])
    out["every"] = every
    return out


# ---- the scene's IC file ------------------------------------------------------

def has_write_ics(swiftsph):
    text = subprocess.run([swiftsph, "--help"], capture_output=True, text=True).stdout
    return "--write-ics" in text


def make_ics(swiftsph, scene, n, scene_dir):
    ics = os.path.join(scene_dir, "ics.hdf5")
    if not has_write_ics(swiftsph):
        raise SystemExit(f"run-gravity: error: {swiftsph} has no --write-ics "
                         "(the benchmark needs it to give both codes the same particles)")
    rc, _ = run([swiftsph, "--scene", scene, "-P", f"Scene:resolution:{n}",
                 "--write-ics", "ics.hdf5"], scene_dir, os.path.join(scene_dir, "ics.log"))
    if rc != 0 or not os.path.exists(ics):
        raise SystemExit(f"run-gravity: error: no IC file for {scene}: see {scene_dir}/ics.log")
    with h5py.File(ics, "r") as f:
        particles = int(f["Header"].attrs["NumPart_Total"][1])
    return ics, particles


# ---- the sweep ----------------------------------------------------------------

class Sweep:
    def __init__(self, a):
        self.a = a
        self.rows = []
        self.meta = {"swift": a.swift,
                     "swift_checks": a.swift_checks, "threads": a.threads,
                     "quick": a.quick, "scenes": {}, "commands": {},
                     "failures": []}

    def row(self, scene, n, code, setting, threads, rep, metric, value):
        mac, theta, eps = setting if setting else ("-", "", "")
        self.rows.append([scene, n, code, mac, theta, eps, threads, rep, metric, value])

    def fail(self, what, rc, run_dir):
        msg = f"{what} failed (exit status {rc}): see {run_dir}/run.log"
        say(msg)
        self.meta["failures"].append(msg)

    def swiftsph_cmd(self, threads, steps, extra=()):
        return [self.a.swiftsph, "--self-gravity", "-t", str(threads), "-n", str(steps),
                *extra, "swiftsph.yml"]

    def prepare(self, run_dir, code, tab):
        fresh_dir(run_dir)
        params.write(os.path.join(run_dir, f"{code}.yml"), tab, code)

    def direct_sum(self, scene, n, tab, scene_dir):
        """swiftsph's direct summation over all particles (see the header)."""
        t = max(self.a.threads)
        times = {}
        # The baseline checks no particle (no ID is a multiple of 10^12) but
        # makes the same set-up (the periodic box's Ewald table).
        for name, extra in (("plain", ("--gravity-force-checks", str(NO_PARTICLE))),
                            ("direct", ("--gravity-force-checks", "1"))):
            d = os.path.join(scene_dir, f"direct-{name}")
            self.prepare(d, "swiftsph", tab)
            cmd = self.swiftsph_cmd(t, 1, extra)
            rc, secs = run(cmd, d, os.path.join(d, "run.log"))
            if rc != 0:
                self.fail(f"swiftsph {scene} direct sum ({name})", rc, d)
                self.row(scene, n, "swiftsph", None, t, 1, "failed", rc)
                return
            times[name] = secs
            for f in glob.glob(os.path.join(d, "*.hdf5")):
                os.remove(f)
        self.meta["commands"].setdefault("direct", " ".join(cmd[1:]))
        self.row(scene, n, "swiftsph", None, t, 1, "direct_s", times["direct"] - times["plain"])
        self.row(scene, n, "swiftsph", None, t, 1, "direct_run_s", times["direct"])
        self.row(scene, n, "swiftsph", None, t, 1, "plain_run_s", times["plain"])
        say(f"{scene}: swiftsph's direct sum over all {n} particles: "
            f"{times['direct'] - times['plain']:.2f} s at {t} thread(s)")

    def timed(self, code, scene, n, setting, tab, threads, rep, scene_dir, steps):
        mac, theta, eps = setting
        name = f"{code}-{mac}-{theta:g}-{eps:g}-t{threads}-r{rep}"
        d = os.path.join(scene_dir, name)
        self.prepare(d, code, tab)
        if code == "swiftsph":
            cmd = self.swiftsph_cmd(threads, steps + 1,
                                    ("--gravity-force-checks", str(plan.CHECK_EVERY)))
        else:
            cmd = [self.a.swift, "--self-gravity", f"--threads={threads}",
                   "-n", str(steps - 1), "swift.yml"]
        self.meta["commands"].setdefault(code, " ".join(cmd[1:]))
        rc, secs = run(cmd, d, os.path.join(d, "run.log"))
        for f in glob.glob(os.path.join(d, "snapshot_*.hdf5")):
            os.remove(f)
        if rc != 0:
            self.fail(f"{code} {name} ({scene})", rc, d)
            self.row(scene, n, code, setting, threads, rep, "failed", rc)
            return
        self.row(scene, n, code, setting, threads, rep, "process_s", round(secs, 3))
        try:
            metrics = step_times(os.path.join(d, "timesteps.txt"), n, steps)
            if code == "swiftsph":
                metrics.update(swiftsph_errors(d))
        except (OSError, ValueError) as err:
            say(f"{code} {name}: {err}")
            self.meta["failures"].append(f"{code} {name} ({scene}): {err}")
            metrics = {}
        for k, v in metrics.items():
            self.row(scene, n, code, setting, threads, rep, k, v)
        if code == "swift" and "swift_version" not in self.meta:
            self.meta["swift_version"] = swift_version(os.path.join(d, "run.log"))
        err = f", a_p99 {metrics['a_p99']:.3g}" if "a_p99" in metrics else ""
        ms = f"{metrics['ms_per_step']:.1f} ms/step" if "ms_per_step" in metrics else "no times"
        say(f"  {code:8s} {plan.label(*setting):22s} {threads} thread(s) rep {rep}: {ms}{err}")

    def swift_checks(self, scene, n, setting, tab, scene_dir):
        mac, theta, eps = setting
        t = max(self.a.threads)
        d = os.path.join(scene_dir, f"swiftchecks-{mac}-{theta:g}-{eps:g}")
        self.prepare(d, "swift", tab)
        ewald = os.path.join(scene_dir, "Ewald.hdf5")
        if os.path.exists(ewald):
            shutil.copy(ewald, d)
        cmd = [self.a.swift_checks, "--self-gravity", f"--threads={t}", "-n", "1", "swift.yml"]
        self.meta["commands"].setdefault("swift_checks", " ".join(cmd[1:]))
        rc, _ = run(cmd, d, os.path.join(d, "run.log"))
        for f in glob.glob(os.path.join(d, "snapshot_*.hdf5")):
            os.remove(f)
        if not os.path.exists(ewald) and os.path.exists(os.path.join(d, "Ewald.hdf5")):
            shutil.copy(os.path.join(d, "Ewald.hdf5"), ewald)
        if rc != 0:
            self.fail(f"swift_checks {plan.label(*setting)} ({scene})", rc, d)
            self.row(scene, n, "swift", setting, t, 1, "failed", rc)
            return
        try:
            m = swift_errors(d)
        except (OSError, ValueError) as err:
            say(str(err))
            self.meta["failures"].append(str(err))
            return
        if m["every"] != plan.CHECK_EVERY:
            raise SystemExit(f"run-gravity: error: {self.a.swift_checks} checks every "
                             f"{m['every']}-th particle, plan.py's CHECK_EVERY is "
                             f"{plan.CHECK_EVERY}: rebuild SWIFT with "
                             f"--enable-gravity-force-checks={plan.CHECK_EVERY}")
        for k in ("a_median", "a_p90", "a_p99", "checked"):
            self.row(scene, n, "swift", setting, t, 1, k, m[k])
        ours = sorted(glob.glob(os.path.join(scene_dir, f"swiftsph-{mac}-{theta:g}-{eps:g}-t*-r*")))
        agree = exact_agreement(d, ours[0]) if ours else None
        if agree is not None:
            self.row(scene, n, "swift", setting, t, 1, "exact_agreement_p99", agree)
        took = [(int(c), float(ms)) for c, ms in re.findall(
            r"Computed exact gravity for (\d+) gparts \(took ([0-9.]+) ms\)",
            open(os.path.join(d, "run.log")).read())]
        if took:
            est = statistics.median(ms / 1e3 * n / c for c, ms in took if c > 0)
            self.row(scene, n, "swift", setting, t, 1, "direct_s_estimate", est)
        say(f"  swift    {plan.label(*setting):22s} force checks: a_p99 {m['a_p99']:.3g}")

    def scene(self, scene):
        quick = self.a.quick
        n_side = plan.resolution(scene, quick)
        steps = plan.QUICK_MEASURED_STEPS if quick else plan.MEASURED_STEPS
        reps = self.a.reps or (plan.QUICK_REPS if quick else plan.REPS)
        scene_dir = fresh_dir(os.path.join(self.a.out, "gravity-runs", scene))
        ics, n = make_ics(self.a.swiftsph, scene, n_side, scene_dir)
        scene_params = params.scene_parameters(ics)
        dt_max = plan.SCENES[scene]["dt_max"]
        settings = plan.configs(quick)
        tabs = {s: params.table(scene_params, os.path.abspath(ics), dt_max, *s)
                for s in settings}
        self.meta["scenes"][scene] = {
            "resolution": n_side, "particles": n, "steps": steps, "reps": reps,
            "dt_max": dt_max, "periodic": params.periodic(scene_params),
            "softening": scene_params.get("Gravity:max_physical_DM_softening"),
            "ics": f"swiftsph --scene {scene} -P Scene:resolution:{n_side} --write-ics ics.hdf5"}
        say(f"{scene}: {n} particles, {len(settings)} settings, threads "
            f"{' '.join(map(str, self.a.threads))}, {reps} repetition(s), steps 1..{steps}")
        self.direct_sum(scene, n, tabs[settings[0]], scene_dir)
        codes = ["swiftsph"] + (["swift"] if self.a.swift else [])
        turn = 0
        for rep in range(1, reps + 1):
            for threads in self.a.threads:
                for s in settings:
                    order = codes if turn % 2 == 0 else codes[::-1]
                    turn += 1
                    for code in order:
                        self.timed(code, scene, n, s, tabs[s], threads, rep, scene_dir, steps)
            turn += 1  # the next repetition starts the other way round
        if self.a.swift_checks:
            for s in settings:
                self.swift_checks(scene, n, s, tabs[s], scene_dir)

    def write(self):
        path = os.path.join(self.a.out, "gravity.csv")
        with open(path + ".tmp", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            w.writerows(self.rows)
        os.replace(path + ".tmp", path)
        with open(os.path.join(self.a.out, "gravity-meta.json"), "w") as f:
            json.dump(self.meta, f, indent=1)
        return path


def stage_swiftsph(program, bin_dir):
    """A copy of program, and of the shared libraries it loads from outside
    the system's directories (build/'s libquicksched), in bin_dir, so that a
    rebuild of build/ during the sweep does not change the program half-way;
    LD_LIBRARY_PATH (which precedes its RUNPATH) points at the copies."""
    os.makedirs(bin_dir, exist_ok=True)
    copy = os.path.join(bin_dir, "swiftsph")
    shutil.copy2(program, copy)
    ldd = subprocess.run(["ldd", program], capture_output=True, text=True).stdout
    for lib in re.findall(r"=>\s*(/\S+)", ldd):
        if not lib.startswith(("/lib", "/usr/lib")):
            shutil.copy2(lib, os.path.join(bin_dir, os.path.basename(lib)))
    old = os.environ.get("LD_LIBRARY_PATH")
    os.environ["LD_LIBRARY_PATH"] = bin_dir + (":" + old if old else "")
    return copy


def load_average():
    """The 1-minute load average (/proc/loadavg), or None."""
    try:
        return float(open("/proc/loadavg").read().split()[0])
    except (OSError, ValueError, IndexError):
        return None


def source_revision():
    """git describe of the tree this script is in (read only), or ''."""
    r = subprocess.run(["git", "-C", HERE, "describe", "--always", "--dirty"],
                       capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else ""


def swift_version(log):
    """SWIFT's banner: its version, revision and configure options."""
    out = {}
    for line in open(log):
        for key in ("Version", "Revision", "Config. options"):
            m = re.match(rf"\s*{re.escape(key)}\s*:\s*(.*)", line)
            if m and key not in out:
                out[key] = m.group(1).strip()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--swiftsph", required=True)
    ap.add_argument("--swift")
    ap.add_argument("--swift-checks")
    ap.add_argument("--threads", default="1 2")
    ap.add_argument("--scenes", default=",".join(plan.SCENES))
    ap.add_argument("--reps", type=int)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    a.threads = [int(t) for t in a.threads.split()]
    if not a.threads or min(a.threads) < 1:
        raise SystemExit("run-gravity: error: --threads needs positive numbers")
    scenes = [s for s in a.scenes.split(",") if s]
    for s in scenes:
        if s not in plan.SCENES:
            raise SystemExit(f"run-gravity: error: unknown scene '{s}' "
                             f"(one of {', '.join(plan.SCENES)})")
    sweep = Sweep(a)
    sweep.meta["swiftsph"] = a.swiftsph
    sweep.meta["revision"] = source_revision()
    a.swiftsph = stage_swiftsph(a.swiftsph, os.path.join(a.out, "gravity-runs", "bin"))
    sweep.meta["load_start"] = load_average()
    try:
        version = subprocess.run([a.swiftsph, "--version"], capture_output=True,
                                 text=True).stdout.strip()
        sweep.meta["swiftsph_version"] = version
        for s in scenes:
            sweep.scene(s)
    finally:
        sweep.meta["load_end"] = load_average()
        path = sweep.write()
    say(f"wrote {path}")


if __name__ == "__main__":
    main()
