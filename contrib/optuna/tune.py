#!/usr/bin/env python3
"""Tune controller gains with Optuna through `hil run --objective`.

Each trial is one short lockstep walk, `hil run --objective KEY
--objective-penalty P --set KEY=VALUE ...`, whose stdout is one number (the
summary value KEY; P for a run that did not complete, so a faulted walk never
looks good). The study minimises it (--maximize to maximise) with a seeded
TPE sampler, so a study is reproducible: the walks are deterministic.
By default it tunes the force-feedback gain K_c2 and the hip's K_p1 for the
steadiest body (the least body_height_std_m) over 1 s walks.

    contrib/optuna/tune.py --trials 30 --duration 1
    contrib/optuna/tune.py --param 'controller.kp[0]=500:5000' \
        --param 'controller.k_alpha[0]=50:500' --objective tracking.foot_rms_m
    contrib/optuna/tune.py --grid 4      # the baseline: a 4 x 4 grid, same walks

Prints the best point, and with --json one JSON object on stdout:
{"best_value", "best_params", "values"} (values: every trial's, in order).
Needs optuna (pinned in tests/requirements.txt; `./dev setup` installs it
into .venv/) except with --grid. See docs/TUNING.md.
"""

import argparse
import itertools
import json
import os
import subprocess
import sys
import tempfile
import warnings

DEFAULT_PARAMS = ["controller.k_c2=0:1", "controller.kp[0]=1000:5000"]


def parse_param(text):
    """KEY=LO:HI, a float range."""
    try:
        key, rng = text.split("=", 1)
        lo, hi = (float(x) for x in rng.split(":"))
    except ValueError:
        sys.exit(f"tune.py: --param {text!r}: expected KEY=LO:HI, e.g. controller.kp[0]=500:5000")
    if not lo < hi:
        sys.exit(f"tune.py: --param {text!r}: LO must be below HI")
    return key, lo, hi


class Walks:
    """Runs one walk per point and reads its objective."""

    def __init__(self, args):
        self.args = args
        self.values = []

    def __call__(self, point):
        a = self.args
        with tempfile.TemporaryDirectory(prefix="hil-tune-") as tmp:
            cmd = [a.hil, "run", "--quiet", "--out", os.path.join(tmp, "run"),
                   "--duration", str(a.duration), "--objective", a.objective,
                   "--objective-penalty", str(a.penalty)]
            for s in a.set:
                cmd += ["--set", s]
            for key, value in point.items():
                cmd += ["--set", f"{key}={value!r}"]
            r = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if r.returncode != 0:
            # Not a bad point but a broken command (a bad key or value): stop.
            sys.exit(f"tune.py: {' '.join(cmd)} exited {r.returncode}:\n{r.stderr}")
        value = float(r.stdout.strip())
        self.values.append(value)
        return value


def grid(args, params, walks):
    """Every point of an N-per-axis grid, ends included."""
    n = args.grid
    axes = [[lo + (hi - lo) * i / (n - 1) for i in range(n)] if n > 1 else [(lo + hi) / 2]
            for _, lo, hi in params]
    best = None
    for values in itertools.product(*axes):
        point = {k: v for (k, _, _), v in zip(params, values)}
        v = walks(point)
        better = best is None or (v > best[0] if args.maximize else v < best[0])
        if better:
            best = (v, point)
    return best


def study(args, params, walks):
    import optuna  # pylint: disable=import-outside-toplevel

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    # multivariate TPE (the two gains act together) is marked experimental.
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    sampler = optuna.samplers.TPESampler(
        seed=args.seed, n_startup_trials=args.startup, multivariate=True)
    s = optuna.create_study(direction="maximize" if args.maximize else "minimize",
                            sampler=sampler)
    s.optimize(lambda t: walks({k: t.suggest_float(k, lo, hi) for k, lo, hi in params}),
               n_trials=args.trials)
    return s.best_value, s.best_params


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hil", default=os.environ.get("HIL", "hil"), help="the hil binary (default: $HIL or hil)")
    ap.add_argument("--objective", default="body_height_std_m", help="summary value to minimise (default: body_height_std_m)")
    ap.add_argument("--maximize", action="store_true", help="maximise instead")
    ap.add_argument("--penalty", type=float, default=None,
                    help="value of a walk that did not complete (default: 1e3, or -1e3 with --maximize)")
    ap.add_argument("--duration", type=float, default=1.0, help="simulated seconds per walk")
    ap.add_argument("--param", action="append", metavar="KEY=LO:HI",
                    help=f"a gain to tune, repeatable (default: {' '.join(DEFAULT_PARAMS)})")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="a fixed key, repeatable")
    ap.add_argument("--trials", type=int, default=20, help="Optuna trials")
    ap.add_argument("--startup", type=int, default=4, help="random trials before TPE models the results")
    ap.add_argument("--seed", type=int, default=1, help="the sampler's seed")
    ap.add_argument("--grid", type=int, metavar="N", help="no Optuna: an N-per-axis grid instead (the baseline)")
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    args = ap.parse_args()
    if args.penalty is None:
        args.penalty = -1e3 if args.maximize else 1e3
    params = [parse_param(p) for p in (args.param or DEFAULT_PARAMS)]
    walks = Walks(args)
    if args.grid is not None:
        if args.grid < 1:
            sys.exit("tune.py: --grid N needs N >= 1")
        best_value, best_params = grid(args, params, walks)
    else:
        best_value, best_params = study(args, params, walks)
    if args.json:
        print(json.dumps({"best_value": best_value, "best_params": best_params, "values": walks.values}))
    else:
        at = " ".join(f"{k}={v:.6g}" for k, v in best_params.items())
        print(f"best {args.objective} = {best_value} after {len(walks.values)} walks at {at}")


if __name__ == "__main__":
    main()
