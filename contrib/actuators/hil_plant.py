"""`hil plant` as a master's child process: started, waited for until it
serves, its output kept and shown when it ends; and `hil plan`'s joint
references (walk.py, node402.py and the project's tests share it)."""

import csv
import os
import subprocess
import sys
import tempfile
import threading


def plan(hil, args, who):
    """`hil plan ARGS...`'s rows (every leg's theta_d and theta_d_dot at
    every tick, after the tick column), as floats; `who` names the caller
    in the error that ends it if hil refuses."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "plan.csv")
        made = subprocess.run([hil, "plan", *args, "--out", path], capture_output=True, text=True)
        if made.returncode != 0:
            sys.exit(f"{who}: hil plan: {made.stderr.strip()}")
        with open(path) as f:
            return [[float(x) for x in row] for row in list(csv.reader(f))[1:]]


class Plant:
    """A running `hil plant ARGS...`, serving once the constructor returns."""

    def __init__(self, command):
        self.proc = subprocess.Popen(command, stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        self.said = []
        for line in self.proc.stderr:
            self.said.append(line)
            if line.startswith("hil plant: serving"):
                break
        else:
            sys.exit("hil plant ended before it served:\n" + "".join(self.said))
        # The rest of its stderr, kept as it comes (a full pipe would stall it).
        self.drain = threading.Thread(target=lambda: self.said.extend(self.proc.stderr),
                                      daemon=True)
        self.drain.start()

    def kill(self):
        """Ends it (a master that failed leaves no plant waiting for it)."""
        self.proc.kill()

    def finish(self, timeout, summary_to=None):
        """Waits for its end; shows what it said (its stderr on ours, its
        summary on `summary_to`, default our stderr); its exit status."""
        code = self.proc.wait(timeout=timeout)
        self.drain.join(timeout=5)
        sys.stderr.write("".join(self.said))
        (summary_to or sys.stderr).write(self.proc.stdout.read())
        return code
