#!/usr/bin/env python3
"""Print the tables of docs/PERFORMANCE.md, "Against Pinocchio", from criterion's results.

Reads the median time per call of every benchmark of the last run of
`cargo bench --manifest-path benches/pinocchio/Cargo.toml`
(benches/pinocchio/target/criterion) and prints two markdown tables: the generated
M, F, λ and laws beside Pinocchio's crba, nonLinearEffects, λ routes and ABA for each
plant, and λ of the planar n-link chains (the crossover in n). Ratios are Pinocchio /
generated, within one run.

    python3 benches/pinocchio/table.py [EARLIER_RUN ...]

Each EARLIER_RUN is a copy of benches/pinocchio/target/criterion from an earlier run;
with them, every ratio is the median of the runs' ratios (the last run's included),
and the per-run ratios follow in brackets: on a busy machine one run's ratio can be
off where another process ran during one of the two measurements.
"""

import json
import pathlib
import re
import statistics
import sys

HERE = pathlib.Path(__file__).resolve().parent
PLANTS = ("PlanarArm3", "Planar3", "Spatial3", "Arm6")
SIZE = {"PlanarArm3": 3, "Planar3": 3, "Spatial3": 3, "Arm6": 6}
# (group, generated function id, what it is, [(Pinocchio function id, what it is)])
ROWS = (
    ("M", "generated", "M: `inertia`", [("pinocchio_crba", "`crba`")]),
    ("F", "generated", "F: `bias`", [("pinocchio_nle", "`nonLinearEffects`")]),
    ("lambda", "generated", "λ: `contact_force`", [
        ("pinocchio_llt", "crba + nLE + J, γ + LLT"),
        ("pinocchio_sparse", "crba + nLE + J, γ + `forwardDynamics(τ, J, γ)`"),
        ("pinocchio_fd", "J, γ + `forwardDynamics(q, v, τ, J, γ)`"),
    ]),
    ("dynamics", "ns_vsc", "law: `ns_vsc`", [("pinocchio_aba", "`aba`")]),
    ("dynamics", "t_vsc", "law: `t_vsc`", [("pinocchio_aba", "`aba`")]),
    ("dynamics", "ctc", "law: `ctc`", [("pinocchio_aba", "`aba`")]),
)
ROUTES = ("pinocchio_llt", "pinocchio_sparse", "pinocchio_fd")


def medians(criterion_dir):
    """{(group, function): median ns} of every benchmark under a criterion directory."""
    found = {}
    for bench in pathlib.Path(criterion_dir).glob("*/*/new/benchmark.json"):
        meta = json.loads(bench.read_text())
        estimates = json.loads(bench.with_name("estimates.json").read_text())
        found[(meta["group_id"], meta["function_id"])] = estimates["median"]["point_estimate"]
    return found


def ns(value):
    return "–" if value is None else (f"{value:.1f}" if value < 100 else f"{value:.0f}")


def ratios(runs, group, pinocchio, generated):
    """The ratio Pinocchio / generated in each run that has both."""
    out = []
    for run in runs:
        a, b = run.get((group, pinocchio)), run.get((group, generated))
        if a is not None and b is not None:
            out.append(a / b)
    return out


def show(values):
    if not values:
        return "–"
    text = f"**{statistics.median(values):.1f}**"
    if len(values) > 1:
        text += " (" + ", ".join(f"{v:.1f}" for v in values) + ")"
    return text


def main():
    last = medians(HERE / "target/criterion")
    if not last:
        sys.exit("no criterion results; run the benchmark first (docs/PERFORMANCE.md)")
    runs = [medians(d) for d in sys.argv[1:]] + [last]
    each = " (each run)" if len(runs) > 1 else ""

    print(f"| plant | n | generated | ns | Pinocchio | ns | Pinocchio / generated{each} |")
    print("|---|---:|---|---:|---|---:|---:|")
    for plant in PLANTS:
        for group, generated, what, pinocchio in ROWS:
            key = f"{plant}/{group}"
            for function, route in pinocchio:
                print(f"| {plant} | {SIZE[plant]} | {what} | {ns(last.get((key, generated)))} | {route} "
                      f"| {ns(last.get((key, function)))} | {show(ratios(runs, key, function, generated))} |")

    chains = sorted({int(m.group(1)) for (g, _) in last for m in [re.match(r"PlanarChain(\d+)/lambda$", g)] if m})
    if not chains:
        return
    print()
    print(f"| n | generated λ (ns) | LLT (ns) | sparse forwardDynamics (ns) | forwardDynamics (ns) "
          f"| fastest Pinocchio / generated{each} |")
    print("|---:|---:|---:|---:|---:|---:|")
    for n in chains:
        key = f"PlanarChain{n}/lambda"
        best = [min(run[(key, r)] for r in ROUTES) / run[(key, "generated")]
                for run in runs if all((key, r) in run for r in ROUTES + ("generated",))]
        cells = " | ".join(ns(last.get((key, f))) for f in ("generated",) + ROUTES)
        print(f"| {n} | {cells} | {show(best)} |")


if __name__ == "__main__":
    main()
