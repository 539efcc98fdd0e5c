#!/usr/bin/env python3
"""Job specs of the paper's optimisation study (paper section 4.2-4.3,
Tables 1 and 2), written with the json module from the ready examples so that
no number is copied by hand. Used by scripts/paper-study.sh.

  paper_study_specs.py optimisation --out DIR [--population N] [--generations N]
      DIR/optimisation_tau0.json, DIR/optimisation_tau30.json: the examples
      paper_optimisation_tau{0,30}.json, population and generations replaced
      when given.
  paper_study_specs.py comparison --study DIR --out DIR
      DIR/<case>.json for the Table 2 comparison (linear_simulation jobs on the
      optimisation's case), the gains read from the runs' summary.json in
      STUDY/optimisation_tau0/ and STUDY/optimisation_tau30/.
Prints the paths written, one a line.

Units as in the API: delays in s, gains in the controller's scaled units.
"""
import argparse
import copy
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
DELAYS = {"tau0": 0.0, "tau30": 0.03}  # s, the two optimisation runs

# Table 2 rows: (case, gains from, delay in the run). "passive" has no
# controller, "table1" is the paper's Table 1 gains (examples/paper_table1_tau30.json).
COMPARISON = [
    ("passive", None, None),
    ("opt_tau0_run_tau0", "tau0", "tau0"),
    ("opt_tau0_run_tau30", "tau0", "tau30"),
    ("opt_tau30_run_tau30", "tau30", "tau30"),
    ("table1_run_tau30", "table1", "tau30"),
]


def load(path):
    with open(path) as f:
        return json.load(f)


def write(path, spec):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as f:
        json.dump(spec, f, indent=2)
        f.write("\n")


def optimisation_example(tau):
    return load(EXAMPLES / f"paper_optimisation_{tau}.json")


def optimisation_specs(out, population, generations):
    paths = []
    for tau in DELAYS:
        spec = optimisation_example(tau)
        if population is not None:
            spec["optimisation"]["population"] = population
        if generations is not None:
            spec["optimisation"]["generations"] = generations
        o = spec["optimisation"]
        spec["name"] += f" ({o['population']} x {o['generations']})"
        paths.append(out / f"optimisation_{tau}.json")
        write(paths[-1], spec)
    return paths


def without_gains(block):
    block = copy.deepcopy(block)
    for key in ("lateral", "yaw", "delay"):
        block.get("controller", {}).pop(key, None)
    return block


def comparison_base():
    """The Table 1 example's linear_simulation block, checked against the
    optimisation's case: the comparison must run the case that was optimised."""
    table1 = load(EXAMPLES / "paper_table1_tau30.json")
    base = table1["linear_simulation"]
    for tau in DELAYS:
        case = optimisation_example(tau)["optimisation"]["case"]
        if without_gains(base) != without_gains(case):
            sys.exit(f"paper_study_specs: examples/paper_table1_tau30.json and "
                     f"examples/paper_optimisation_{tau}.json describe different cases; "
                     f"make them equal apart from the gains and the delay")
        if case["controller"].get("delay") != DELAYS[tau]:
            sys.exit(f"paper_study_specs: examples/paper_optimisation_{tau}.json has delay "
                     f"{case['controller'].get('delay')}, expected {DELAYS[tau]}")
    return base


def selected_gains(study, tau):
    path = study / f"optimisation_{tau}" / "summary.json"
    selected = load(path).get("selected")
    if not selected:
        sys.exit(f"paper_study_specs: {path} has no selected gains (empty front)")
    return {k: selected[k] for k in ("kp", "ki", "kd")}


def comparison_specs(study, out):
    base = comparison_base()
    gains = {tau: selected_gains(study, tau) for tau in DELAYS}
    gains["table1"] = dict(base["controller"]["lateral"])
    paths = []
    for case, source, delay in COMPARISON:
        block = copy.deepcopy(base)
        if source is None:
            block.pop("controller")
            block.pop("actuator", None)
            name = "passive bogie"
        else:
            block["controller"]["lateral"] = gains[source]
            block["controller"]["delay"] = DELAYS[delay]
            name = f"gains {source}, run with delay {DELAYS[delay] * 1e3:g} ms"
        paths.append(out / f"{case}.json")
        write(paths[-1], {"name": f"paper study: {name}", "linear_simulation": block})
    return paths


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    opt = sub.add_parser("optimisation", help="the two optimisation specs")
    opt.add_argument("--out", type=pathlib.Path, required=True)
    opt.add_argument("--population", type=int)
    opt.add_argument("--generations", type=int)
    cmp_ = sub.add_parser("comparison", help="the Table 2 linear_simulation specs")
    cmp_.add_argument("--study", type=pathlib.Path, required=True)
    cmp_.add_argument("--out", type=pathlib.Path, required=True)
    args = parser.parse_args()
    if args.command == "optimisation":
        paths = optimisation_specs(args.out, args.population, args.generations)
    else:
        paths = comparison_specs(args.study, args.out)
    for path in paths:
        print(path)


if __name__ == "__main__":
    main()
