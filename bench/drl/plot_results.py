#!/usr/bin/env python3
"""Draws bench/drl/figure.svg from the committed JSON (standard library only).

Left: energy [kWh] of the deterministic evaluation against training steps for every DRL run in
bench/drl/results/*.json (TD3/SAC, only completed evaluations), and ecodrive's realised
closed-loop energy against the number of log samples it was fitted from
(paper/results/case-b.json, written by `make paper`: `cargo run --release --example paper -- case-b`).
Right: energy at the DRL policy's final time, DRL against ecodrive (the comparison table).

Usage: python3 bench/drl/plot_results.py
"""
import glob
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
RES = os.path.join(HERE, "results")
OURS = os.path.join(HERE, "..", "..", "paper", "results", "case-b.json")
W, H, M = 960, 380, 60  # the plots; the legend and labels go below, in LEGEND_H
LEGEND_H = 110


def load():
    runs, ours = [], None
    for p in sorted(glob.glob(os.path.join(RES, "*.json"))):
        with open(p) as f:
            d = json.load(f)
        if "learningCurve" in d:
            runs.append(d)
    if os.path.exists(OURS):
        with open(OURS) as f:
            ours = json.load(f)
    return runs, ours


def panel(x0, w, xs_log, ymin, ymax, title, xlabel):
    out = [f'<g><text x="{x0 + w / 2}" y="24" text-anchor="middle" font-size="14">{title}</text>',
           f'<rect x="{x0}" y="{M}" width="{w}" height="{H - 2 * M}" fill="none" stroke="#999"/>',
           f'<text x="{x0 + w / 2}" y="{H - 15}" text-anchor="middle" font-size="12">{xlabel}</text>']
    for i in range(5):
        y = ymin + (ymax - ymin) * i / 4
        py = H - M - (H - 2 * M) * i / 4
        out.append(f'<text x="{x0 - 6}" y="{py + 4}" text-anchor="end" font-size="11">{y:.3f}</text>')
    out.append("</g>")
    return out


def main():
    runs, ours = load()
    svg = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H + LEGEND_H}" font-family="sans-serif">',
           '<rect width="100%" height="100%" fill="white"/>']
    pts = []
    for r in runs:
        c = [(p["timesteps"], p["energyKwh"]) for p in r["learningCurve"] if p.get("completed")]
        pts.append((f'{r["algo"].upper()} ζ={r["zetaEnergy"]} seed {r["seed"]}', c))
    eff = []
    if ours:
        for row in ours["dataEfficiency"]["rows"]:
            if row.get("meanEnergyKwh") is not None:
                eff.append((row["samples"], row["meanEnergyKwh"]))
    allx = [x for _, c in pts for x, _ in c] + [x for x, _ in eff]
    ally = [y for _, c in pts for _, y in c] + [y for _, y in eff]
    if not allx:
        raise SystemExit("no results to plot")
    lx0, lx1 = math.log10(min(allx)) - 0.1, math.log10(max(allx)) + 0.1
    # Early evaluations can be far off (a policy that speeds uses several times the energy):
    # the axis stops at 2.5× the least energy and such points are drawn on its top edge.
    y0, y1 = min(ally) * 0.95, min(max(ally) * 1.05, 2.5 * min(ally))
    x0, w = M + 10, W / 2 - M - 20
    svg += panel(x0, w, True, y0, y1, "Energy [kWh] against experience", "time steps (DRL) / log samples (ecodrive), log scale")
    colors = ["#c0392b", "#8e44ad", "#d35400", "#7f8c8d", "#2c3e50", "#16a085"]

    def dash(i):
        return ' stroke-dasharray="5,3"' if (i // len(colors)) % 2 else ""

    def xy(x, y):
        y = min(y, y1)
        return (x0 + w * (math.log10(x) - lx0) / (lx1 - lx0), H - M - (H - 2 * M) * (y - y0) / (y1 - y0))

    for i, (label, c) in enumerate(pts):
        col = colors[i % len(colors)]
        path = " ".join(f"{'M' if j == 0 else 'L'}{xy(x, y)[0]:.1f},{xy(x, y)[1]:.1f}" for j, (x, y) in enumerate(c))
        svg.append(f'<path d="{path}" fill="none" stroke="{col}" stroke-width="1.5"{dash(i)}/>')
        lx, ly = x0 + (i // 6) * w / 2, H + 14 * (i % 6) + 4
        svg.append(f'<line x1="{lx}" y1="{ly - 4}" x2="{lx + 16}" y2="{ly - 4}" stroke="{col}" stroke-width="1.5"{dash(i)}/>')
        svg.append(f'<text x="{lx + 20}" y="{ly}" font-size="11" fill="{col}">{label}</text>')
    if eff:
        path = " ".join(f"{'M' if j == 0 else 'L'}{xy(x, y)[0]:.1f},{xy(x, y)[1]:.1f}" for j, (x, y) in enumerate(eff))
        svg.append(f'<path d="{path}" fill="none" stroke="#0b6e4f" stroke-width="2.5"/>')
        svg.append(f'<text x="{x0 + 8}" y="{M + 16}" font-size="11" fill="#0b6e4f">ecodrive, realised, mean of 3 seeds (T_f = 75.2 s)</text>')
    for e in range(math.ceil(lx0), math.floor(lx1) + 1):
        px = x0 + w * (e - lx0) / (lx1 - lx0)
        svg.append(f'<text x="{px:.1f}" y="{H - M + 16}" text-anchor="middle" font-size="11">1e{e}</text>')
    # Right panel: bars of the comparison table.
    # Policies that never finish the track, or finish faster than the least time within the
    # limits (by speeding), have nothing to compare at: listed below, no bars.
    allrows = ours["comparison"] if ours else []
    rows = [r for r in allrows if r.get("oursRealisedKwh") is not None]
    dnf = [r for r in allrows if r.get("oursRealisedKwh") is None]
    bx0, bw = W / 2 + M, W / 2 - M - 20
    ymax = max([r.get("drlEnergyKwh", 0) for r in rows] + [0.01]) * 1.15
    svg += panel(bx0, bw, False, 0, ymax, "At the DRL policy's final time", "")
    n = max(len(rows), 1)
    for i, r in enumerate(rows):
        cx = bx0 + bw * (i + 0.5) / n
        bwid = min(28.0, 0.42 * bw / n)
        fs = 11 if bwid >= 24 else 9
        for j, (key, col) in enumerate([("drlEnergyKwh", "#c0392b"), ("oursRealisedKwh", "#0b6e4f")]):
            v = r.get(key) or 0
            hgt = (H - 2 * M) * v / ymax
            bx = cx - bwid - 1 + (bwid + 2) * j
            svg.append(f'<rect x="{bx:.1f}" y="{H - M - hgt:.1f}" width="{bwid:.1f}" height="{hgt:.1f}" fill="{col}"/>')
            svg.append(f'<text x="{bx + bwid / 2:.1f}" y="{H - M - hgt - 4 - 10 * j:.1f}" text-anchor="middle" font-size="{fs}">{v:.3f}</text>')
        lab = f'{r["algo"].upper()} ζ={r["zetaEnergy"]} s{r["seed"]}, {r.get("drlTime", 0):.1f} s'
        svg.append(f'<text transform="translate({cx:.1f},{H - M + 12}) rotate(-35)" text-anchor="end" font-size="11">{lab}</text>')
    if dnf:
        names = ", ".join(f'{r["algo"].upper()} ζ={r["zetaEnergy"]} s{r["seed"]}' for r in dnf)
        svg.append(f'<text x="{bx0}" y="{H + LEGEND_H - 22}" font-size="11">no comparison (does not finish, or faster than the limits allow):</text>')
        svg.append(f'<text x="{bx0}" y="{H + LEGEND_H - 8}" font-size="11">{names}</text>')
    svg.append(f'<text x="{bx0 + 8}" y="{M + 16}" font-size="11" fill="#c0392b">DRL</text>')
    svg.append(f'<text x="{bx0 + 8}" y="{M + 30}" font-size="11" fill="#0b6e4f">ecodrive, closed loop</text>')
    svg.append("</svg>")
    with open(os.path.join(HERE, "figure.svg"), "w") as f:
        f.write("\n".join(svg) + "\n")
    print("wrote bench/drl/figure.svg")


if __name__ == "__main__":
    main()
