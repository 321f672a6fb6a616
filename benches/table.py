#!/usr/bin/env python3
"""Print the tables of docs/PERFORMANCE.md from criterion's results.

Reads the median time per call of every benchmark of the last runs of
`cargo bench --bench laws` (target/criterion) and
`cargo bench --manifest-path benches/casadi-c/Cargo.toml`
(benches/casadi-c/target/criterion) and prints two markdown tables: generated Rust
against CasADi's C (ratios within one casadi-c run) and against the numeric reference
(ratios within the laws run).

    python3 benches/table.py [CASADI_C_RUN ...]
    python3 benches/table.py --interleaved INTERLEAVED_RUN ...

Each CASADI_C_RUN is a copy of benches/casadi-c/target/criterion from an earlier run;
with them, the first table also shows the ratio generated / C of every run and their
median, since on a busy machine one run's ratios can be off by a factor of 2 where
another process happened to run during one of the two measurements.

With --interleaved, each INTERLEAVED_RUN is the output of one run of
`cargo bench --manifest-path benches/casadi-c/Cargo.toml --bench interleaved`, and the
table gives the last run's 10th-percentile times, the ratio generated / C of each run
(10th percentiles) and their median.
"""

import json
import pathlib
import statistics
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
PLANTS = ("PaperPlant", "WallArm", "PlanarArm3")
KERNELS = ("ns_vsc", "t_vsc", "ctc", "contact_force", "projector_pinv", "transformed_bias")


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


def ratio(a, b, digits=2):
    return None if a is None or b is None else round(a / b, digits)


def show(value, digits=2):
    return "–" if value is None else f"{value:.{digits}f}"


def interleaved(paths):
    """The table of several runs of benches/casadi-c/benches/interleaved.rs."""
    if not paths:
        sys.exit("--interleaved needs the output files of one or more runs of the interleaved bench")
    runs = []
    for path in paths:
        try:
            text = pathlib.Path(path).read_text()
        except OSError as e:
            sys.exit(f"cannot read {path}: {e.strerror}")
        rows = {}
        for line in text.splitlines():
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) == 8 and cells[1].startswith("`"):
                rows[(cells[0], cells[1])] = (float(cells[5]), float(cells[6]))
        if not rows:
            sys.exit(f"{path} holds no table rows of the interleaved bench "
                     "(cargo bench --bench interleaved writes them to standard output)")
        runs.append(rows)
    header = "".join(f" run {i + 1} |" for i in range(len(runs)))
    print(f"| plant | function | generated, p10 | CasADi C, p10 | generated / C |{header} median |")
    print("|---|---|---:|---:|---:|" + "---:|" * (len(runs) + 1))
    for key, (gen, c) in runs[-1].items():
        each = [r[key][0] / r[key][1] if key in r else None for r in runs]
        known = [x for x in each if x is not None]
        print(f"| {key[0]} | {key[1]} | {ns(gen)} | {ns(c)} | {show(gen / c)} |"
              + "".join(f" {show(x)} |" for x in each) + f" {show(statistics.median(known))} |")


def main():
    if sys.argv[1:2] == ["--interleaved"]:
        interleaved(sys.argv[2:])
        return
    c_run = medians(ROOT / "benches/casadi-c/target/criterion")
    laws_run = medians(ROOT / "target/criterion")
    earlier = [medians(d) for d in sys.argv[1:]]
    if not c_run and not laws_run:
        sys.exit("no criterion results; run the benchmarks first (docs/PERFORMANCE.md)")

    runs = earlier + [c_run]
    extra = "".join(f" run {i + 1} |" for i in range(len(runs))) + " median |" if earlier else ""
    print("| plant | function | generated f64 | generated f64, outlined | CasADi C | generated / C "
          f"| outlined / C |{extra}")
    print("|---|---|---:|---:|---:|---:|---:|" + "---:|" * (len(runs) + 1 if earlier else 0))
    for plant in PLANTS:
        for kernel in KERNELS:
            group = f"{plant}/{kernel}"
            gen, out, c = (c_run.get((group, f)) for f in ("generated_f64", "generated_f64_outlined", "casadi_c"))
            row = f"| {plant} | `{kernel}` | {ns(gen)} | {ns(out)} | {ns(c)} | {show(ratio(gen, c))} " \
                  f"| {show(ratio(out, c))} |"
            if earlier:
                each = [ratio(r.get((group, "generated_f64")), r.get((group, "casadi_c"))) for r in runs]
                known = [x for x in each if x is not None]
                row += "".join(f" {show(x)} |" for x in each)
                row += f" {show(statistics.median(known)) if known else '–'} |"
            print(row)
    print()
    print("| plant | function | generated f64 | generated f32 | reference f64 | reference / generated f64 |")
    print("|---|---|---:|---:|---:|---:|")
    for plant in PLANTS:
        for kernel in KERNELS:
            group = f"{plant}/{kernel}"
            g64, g32, ref = (laws_run.get((group, f)) for f in ("generated_f64", "generated_f32", "reference_f64"))
            print(f"| {plant} | `{kernel}` | {ns(g64)} | {ns(g32)} | {ns(ref)} | {show(ratio(ref, g64, 0), 0)} |")
    libm = [(f, laws_run.get(("libm", f))) for f in ("sin_cos_f64", "sin_cos_f32")]
    if any(v is not None for _, v in libm):
        print()
        print(", ".join(f"`{f}` {ns(v)} ns" for f, v in libm))


if __name__ == "__main__":
    main()
