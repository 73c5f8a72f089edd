"""timed_run.py - runs one benchmark process and records what it cost.

Runs COMMAND (in the current directory, its output to LOG), then writes to
RESULT the lines `process_s X` (wall time from the fork to the exit) and
`peak_rss_mb Y` (the process's maximum resident set, from the kernel's
rusage through os.wait4), as `metric value` pairs for run-hydro.sh.  The
same measurement for swiftsph and SWIFT: neither code's own clock.  Exits
with the command's exit status.

Usage: timed_run.py RESULT LOG COMMAND [ARG ...]
"""
import os
import subprocess
import sys
import time


def main():
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    result, log, command = sys.argv[1], sys.argv[2], sys.argv[3:]
    with open(log, "w") as out:
        start = time.perf_counter()
        child = subprocess.Popen(command, stdout=out, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(child.pid, 0)
        seconds = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    with open(result, "w") as f:
        f.write(f"process_s {seconds:.3f}\npeak_rss_mb {usage.ru_maxrss / 1024:.1f}\n")
    sys.exit(code if code >= 0 else 128 - code)


if __name__ == "__main__":
    main()
