#!/usr/bin/env python3
"""Reproduces the tuned constants of the default shape method (robust-fit) from its tuning
heads, and writes the log that docs/EVALUATION.md cites.

The constants (core/fitting/landmark_fit.cpp dlib_point_scale, core/shape/shape_methods.cpp):
  * per-part noise factors: dlib's mean landmark error per facial part over its error on the
    eyes (jaw, brows, nose, mouth), measured with `method_eval --landmark-stats`; where the
    code's factors differ from these ratios, both are run on the tuning heads and the code's
    stand only if they give the lower shape error (then they are tuned, not measured);
  * the overall noise level sigma_iod (fraction of the outer inter-ocular distance), the
    best of a sweep by the sum of both sets' median shape error;
  * for the `fit` baseline (not the default): sigma_iod = dlib's mean landmark error (NME).
The tuning heads are the seeds 555 (in-model, ICT) and 3030 (out-of-model, Surrey), 14 + 14
heads; the reported table (docs/EVALUATION.md) and the CI gate use the default seeds 777
and 2016, so no constant is chosen on the heads it is reported on.

    cmake --build build --target method_eval && python3 tools/tune_robust_fit.py
    [--build DIR] [--heads N] [--log FILE] [--levels 0.08,0.10,...]

About 5-10 min on 2 cores (one method_eval run per level, plus the statistics run). Not
part of CI. Prints the log and exits non-zero if a constant in the code differs from what
the tuning heads give.
"""
import argparse
import datetime
import os
import platform
import re
import subprocess
import sys

PARTS = {"jaw": range(0, 17), "brows": range(17, 27), "nose": range(27, 36), "eyes": range(36, 48),
         "mouth": range(48, 68)}
# What the code uses today (core/fitting/landmark_fit.cpp, core/shape/shape_methods.cpp).
CODE_PART_SCALE = {"jaw": 1.3, "brows": 2.0, "nose": 1.25, "eyes": 1.0, "mouth": 1.4}
CODE_ROBUST_SIGMA_IOD = 0.10
CODE_FIT_SIGMA_IOD = 0.06
TUNING_SEEDS = ["--in-model-seed", "555", "--out-of-model-seed", "3030"]
REPORTED_SEEDS = (777, 2016)


def run(cmd, log):
    log.write("$ " + " ".join(cmd) + "\n")
    log.flush()
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True).stdout
    return out


def landmark_errors(text):
    """{set name: [(frontal, side) px per landmark]} from --landmark-stats output."""
    sets = {}
    for block in re.finditer(r"landmark error px \(([^)]*)\), point: frontal side\n(.*?)\n\n", text, re.S):
        pts = {}
        for m in re.finditer(r"(\d+): ([0-9.]+) ([0-9.]+)", block.group(2)):
            pts[int(m.group(1)) - 1] = (float(m.group(2)), float(m.group(3)))
        sets[block.group(1)] = [pts.get(i, (0.0, 0.0)) for i in range(68)]
    return sets


def medians(text):
    """{set name: robust-fit median mm} and {set name: landmark NME %}."""
    med, nme = {}, {}
    for block in re.finditer(r"\*\*([^*]+)\*\* — .*?landmark NME ([0-9.]+) %(.*?)(?=\*\*|\Z)", text, re.S):
        nme[block.group(1)] = float(block.group(2))
        m = re.search(r"\| robust-fit(?: \(default\))? \| ([0-9.]+) \| ([0-9.]+) \|", block.group(3))
        if m:
            med[block.group(1)] = (float(m.group(1)), float(m.group(2)))
    return med, nme


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap.add_argument("--build", default=os.path.join(root, "build"))
    ap.add_argument("--heads", type=int, default=14)
    ap.add_argument("--levels", default="0.08,0.10,0.12,0.15,0.20")
    ap.add_argument("--log", default=os.path.join(root, "docs", "tuning", "robust-fit.log"))
    a = ap.parse_args()
    exe = os.path.join(a.build, "method_eval")
    if not os.path.exists(exe):
        sys.exit(f"{exe} not found: cmake --build {a.build} --target method_eval")
    os.makedirs(os.path.dirname(a.log), exist_ok=True)
    base = [exe, "--in-model", str(a.heads), "--out-of-model", str(a.heads), "--videos", "0", "--no-texture",
            "--quiet"] + TUNING_SEEDS
    ok = True
    with open(a.log, "w") as log:
        log.write(f"# robust-fit tuning, {datetime.datetime.utcnow():%Y-%m-%d %H:%M} UTC, {platform.node()}, "
                  f"{os.cpu_count()} CPUs\n")
        log.write(f"# tuning heads: {a.heads} in-model (ICT seed 555) + {a.heads} out-of-model (Surrey seed 3030); "
                  f"reported heads use seeds {REPORTED_SEEDS[0]} / {REPORTED_SEEDS[1]}\n\n")

        # 1. dlib's error per part, at the code's level (the statistics do not depend on it).
        text = run(base + ["--methods", "robust-fit", "--landmark-stats"], log)
        errs = landmark_errors(text)
        _, nme = medians(text)
        log.write("## 1. per-part noise factors: mean dlib error of the part / of the eyes (frontal and side "
                  "stills; points a set does not define are left out)\n\n")
        part_err = {}
        for part, idx in PARTS.items():
            vals = []
            for name, pts in errs.items():
                for i in idx:
                    vals += [e for e in pts[i] if e > 0]
            part_err[part] = sum(vals) / len(vals) if vals else float("nan")
        factors_ok = True
        for part in PARTS:
            ratio = part_err[part] / part_err["eyes"]
            rounded = round(ratio * 20) / 20  # to 0.05
            same = abs(rounded - CODE_PART_SCALE[part]) < 0.051
            factors_ok &= same
            log.write(f"{part:6s} {part_err[part]:.2f} px  ratio {ratio:.3f} -> {rounded:.2f}   code {CODE_PART_SCALE[part]:.2f}"
                      f"  {'ok' if same else 'DIFFERS'}\n")

        # 1b. The code's factors against the measured ones, on the tuning heads: where they
        # differ, the log says which set of factors gives the lower shape error.
        measured = {p: round(part_err[p] / part_err["eyes"] * 20) / 20 for p in PARTS}
        if not factors_ok:
            totals = {}
            log.write("\nthe measured factors differ from the code's: both on the tuning heads (robust-fit, "
                      f"sigma_iod {CODE_ROBUST_SIGMA_IOD:.2f}), median (mean) mm:\n")
            for label, scales in (("code", CODE_PART_SCALE), ("measured", measured)):
                args = []
                for p in PARTS:
                    args += ["--part-scale", f"{p}={scales[p]}"]
                med, _ = medians(run(base + ["--methods", "robust-fit"] + args, log))
                totals[label] = sum(m for m, _ in med.values())
                log.write(f"{label:9s} " + " ".join(f"{p}={scales[p]:.2f}" for p in PARTS) + ": " +
                          ", ".join(f"{k} {m:.3f} ({mm:.3f})" for k, (m, mm) in med.items()) +
                          f"; sum of medians {totals[label]:.3f}\n")
                log.flush()
            # The code's factors stand as tuned values if they are at least as good here.
            factors_ok = totals["code"] <= totals["measured"]
            log.write(f"-> the code's factors are {'better' if factors_ok else 'WORSE'} on the tuning heads: "
                      f"{'kept as tuned values (not measured ratios)' if factors_ok else 'DIFFERS'}\n")
        ok &= factors_ok

        # 2. fit's uniform level: the detector's mean error on the tuning heads.
        log.write("\n## 2. fit (baseline): sigma_iod = dlib's landmark NME on the tuning heads\n\n")
        for name, v in nme.items():
            log.write(f"{name}: NME {v:.2f} %\n")
        mean_nme = sum(nme.values()) / len(nme) / 100
        same = abs(round(mean_nme, 2) - CODE_FIT_SIGMA_IOD) < 0.011
        ok &= same
        log.write(f"mean {mean_nme:.3f} -> {round(mean_nme, 2):.2f}   code {CODE_FIT_SIGMA_IOD:.2f}  "
                  f"{'ok' if same else 'DIFFERS'}\n")

        # 3. robust-fit's overall level: the sweep.
        log.write("\n## 3. robust-fit sigma_iod sweep: median (mean) shape error mm, robust-fit alone\n\n")
        results = {}
        for level in a.levels.split(","):
            med, _ = medians(run(base + ["--methods", "robust-fit", "--robust-sigma-iod", level], log))
            total = sum(m for m, _ in med.values())
            results[float(level)] = total
            log.write(f"sigma_iod {level}: " + ", ".join(f"{k} {m:.3f} ({mm:.3f})" for k, (m, mm) in med.items()) +
                      f"; sum of medians {total:.3f}\n")
            log.flush()
        best = min(results, key=results.get)
        same = abs(best - CODE_ROBUST_SIGMA_IOD) < 1e-9
        ok &= same
        log.write(f"best {best:.2f}   code {CODE_ROBUST_SIGMA_IOD:.2f}  {'ok' if same else 'DIFFERS'}\n")
        log.write(f"\nresult: {'every constant reproduced' if ok else 'some constant DIFFERS from the code'}\n")
    sys.stdout.write(open(a.log).read())
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
