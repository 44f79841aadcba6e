#!/usr/bin/env python3
"""Prints the README's **plan** table from `cargo run --release --example paper -- plan` JSON.

Usage: cargo run --release --example paper -- plan > paper/plan.json
       python3 scripts/readme_plan_table.py paper/plan.json
"""
import json
import sys

d = json.load(open(sys.argv[1]))
sp, tp = d["caseA"]["spatial"], d["caseA"]["temporal"]
print("| slowdown | T_f [s] | energy [kWh] | Ê (paper) | peak power reduction | gap to Clarabel "
      "| IPM iterations | temporal SQP: T_f [s], energy [kWh], gap to its reference, iterations |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
paper_tf = d["caseA"]["spatial"].get("paperFinalTimes", [])
for i, (a, b) in enumerate(zip(sp["rows"], tp["rows"])):
    s = a["slowdown"]
    tf = f"{a['finalTime']:.1f}" + (f" (paper {paper_tf[i]:.0f})" if i == 0 and paper_tf else "")
    gap = a["gapToReference"]
    gap = "–" if gap is None else f"{100 * gap:.1e} %"
    print(f"| {100 * s:.3g} % | {tf} | {a['energyKwh']:.2f} | {a['relativeEnergy']:.3f} "
          f"({a['paperRelativeEnergy']}) | {100 * a['peakPowerReduction']:.1f} % | {gap} "
          f"| {a['iterations']} | {b['finalTime']:.1f}, {b['energyKwh']:.2f}, "
          f"{100 * b['gapToReference']:.2f} %, {b['iterations']} |")
