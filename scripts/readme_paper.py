#!/usr/bin/env python3
"""The README's paper tables and figures, written from the committed study JSON.

`make paper` runs every study of `cargo run --release --example paper -- <study>` into
`paper/results/<study>.json` and then this script, which rewrites each block of README.md
between a pair of markers

    <!-- paper:STUDY:PART -->
    ...
    <!-- /paper:STUDY:PART -->

from `paper/results/STUDY.json` (a marker pair may also sit inside a line: the block is then
the text between them). Every number is printed with the precision the README has always
used for it. Standard library only.

    python3 scripts/readme_paper.py              # rewrite README.md from paper/results/
    python3 scripts/readme_paper.py --check      # exit 1, naming the first differing line, when
                                                 # the README and the JSON disagree (make lint)
    python3 scripts/readme_paper.py --self-test  # the check against README copies with a
                                                 # changed figure and broken markers
    --readme PATH, --results DIR                 # other files (default README.md, paper/results)
"""
import json
import math
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MARKER = re.compile(r"<!-- (/?)paper:([a-z0-9-]+):([a-z0-9-]+) -->")
MINUS = "\u2212"


def show(path):
    """A path as the messages print it: relative to the repository when inside it."""
    rel = os.path.relpath(os.path.abspath(path), ROOT)
    return path if rel.startswith("..") else rel


class PaperError(Exception):
    """A README or result file the script cannot work with (exit status 2)."""


# --------------------------------------------------------------------------------------------
# Number formats


def signed(x, digits):
    """+1.23 / −1.23 with the typographic minus."""
    s = f"{abs(x):.{digits}f}"
    return ("+" if x >= 0 else MINUS) + s


def sig(x, digits=2):
    """`digits` significant digits, never in exponent form (0.013, 0.13, 18, 160)."""
    if x == 0:
        return "0"
    return f"{float(f'{x:.{digits}g}'):g}"


def sci(x, digits=1):
    """1.3e-5 (no zero-padded exponent)."""
    mantissa, exponent = f"{x:.{digits}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def thousands(x):
    """3 212 (a space every three digits, as the README writes large integers)."""
    return f"{x:,.0f}".replace(",", " ")


def span(values, fmt):
    """`a–b` over the values, or `a` when both ends print alike."""
    lo, hi = fmt(min(values)), fmt(max(values))
    return lo if lo == hi else f"{lo}–{hi}"


TERM = {"u": "u", "u/v": "u/v", "1": "1", "v": "v", "v2": "v²", "alpha": "α", "alpha2": "α²"}


def terms(names):
    return ", ".join(TERM.get(n, n) for n in names)


def need(cond, what):
    """The prose of a block states `what`; stop if the JSON no longer says so."""
    if not cond:
        raise PaperError(f"the README's text claims {what}, which the results no longer show: "
                         "update the text in scripts/readme_paper.py")


# --------------------------------------------------------------------------------------------
# fit


def fit_case(d, name):
    for c in d["cases"]:
        if c["case"] == name:
            if "error" in c:
                raise PaperError(f"fit case {name!r} failed: {c['error']}")
            return c
    raise PaperError(f"fit.json has no case {name!r}")


def max_error(c):
    """(|relative error|, term) of the coefficient furthest from its truth."""
    known = [(abs(p["relError"]), p["term"]) for p in c["parameters"] if p["relError"] is not None]
    return max(known)


def fit_table(d):
    # (label, the study's case, digits of its fit %, whether the terms were given)
    rows = [
        ("truck T_m = 0, automatic selection", "truck Tm=0 us06, automatic selection", 2, False),
        ("truck T_m = 1 s, with input-lag estimate (T̂ = {lag:.3f} ± {se:.3f} s)",
         "truck Tm=1 us06, automatic selection, with input lag", 2, False),
        ("truck T_m = 1 s, paper's terms, no lag term", "truck Tm=1 us06, paper terms, no lag term",
         1, True),
        ("truck T_m = 10 s, paper's terms, no lag term",
         "truck Tm=10 us06, paper terms, no lag term", 1, True),
        ("truck T_m = 10 s, with lag (T̂ = {lag:.3f} s)",
         "truck Tm=10 us06, automatic selection, with input lag", 1, False),
        ("BMW i3, power form, {excluded} samples < 1 m/s excluded",
         "car (BMW i3) udds flat, automatic selection", 1, False),
    ]
    out = ["| case | selected terms | max \\|θ error\\| | fit % |", "| --- | --- | --- | --- |"]
    for label, name, fit_digits, given in rows:
        c = fit_case(d, name)
        lag = c.get("inputLag") or {}
        label = label.format(lag=lag.get("estimate", math.nan), se=lag.get("stderr", math.nan),
                             excluded=c["samplesExcluded"])
        err, term = max_error(c)
        if given:
            selected, err = "(given)", f"{sig(100 * err)} % (θ_{TERM.get(term, term)})"
        else:
            need(c["selectionMatchesTruth"], f"that `{name}` selects the true structure")
            selected, err = terms(c["selectedTerms"]), f"{sig(100 * err)} %"
        out.append(f"| {label} | {selected} | {err} | {c['fitPercent']:.{fit_digits}f} |")
    return "\n".join(out)


def fit_lag(d):
    c = fit_case(d, "truck Tm=1 us06, paper terms, no lag term")
    bias = [p["biasInStderr"] for p in c["parameters"]]
    need(max_error(c)[0] > 0.005, "that without the lag the paper's 0.5 % is missed")
    return ("Without modelling the lag we could not reproduce the paper's 0.5 % at T_m = 1 s: the lag error\n"
            f"correlates with speed and biases θ by {span(bias, lambda x: f'{x:.0f}')} standard errors. "
            "Estimating the lag (which the\n"
            "paper's conclusion asks for) removes the bias.")


# --------------------------------------------------------------------------------------------
# fit-family


def fit_family_table(d):
    s, t = d["summary"], d["summary"]["targets"]

    def target(x):
        return "all" if x >= 100 else f"≥ {x:.0f} %"

    return "\n".join([
        f"| criterion (default options, {s['logs']} logs) | target | measured |",
        "|---|---|---|",
        f"| true structure selected | {target(t['trueStructurePercent'])} | {s['trueStructurePercent']:.1f} % |",
        f"| every θ within 1 % | {target(t['allThetaWithin1PercentPercent'])} | {s['allThetaWithin1PercentPercent']:.1f} % |",
        f"| 95 % intervals cover the truth ({s['coefficients']} coefficients) | {target(t['intervalCoveragePercent'])} | {s['intervalCoveragePercent']:.1f} % |",
        f"| lag within 5 % where T_m ≥ 0.5 s ({s['logsWithLagAtLeast0_5s']} logs) | {target(t['lagWithin5PercentPercent'])} | {s['lagWithin5PercentPercent']:.1f} % |",
    ])


# --------------------------------------------------------------------------------------------
# real-truck


def real_truck_prose(d):
    t = d["truck"]
    if "error" in t:
        raise PaperError(f"real-truck failed: {t['error']}")
    imp, held, plain = t["implied"], t["heldOutThird"], t["plainLeastSquares"]
    ok = {p["term"]: p["ok"] for p in t["physics"]}
    need(ok == {"u/v": True, "1": True, "alpha": False, "alpha2": False},
         "that the input and rolling terms have their physical signs and θ_α, θ_α² do not")
    need("v2" not in t["terms"] and imp["roadLoadC"] == 0, "that no drag term is kept")
    v2 = next(p["value"] for p in plain["physics"] if p["term"] == "v2")
    need(v2 > 0, "a positive v² coefficient of the plain fit")
    err = held["testEnergyErrorPercent"]
    return (
        "**Isuzu truck** (`cargo run --release --example paper -- real-truck`; the real log read as shaft\n"
        f"power P = T·ω, `presets::truck_log_options`): terms {', '.join(t['terms'])}, lag\n"
        f"{t['inputLag']['value']:.2f} s, fit {t['fitPercent']:.1f} %; m_eq/η = {imp['equivalentMass']:.0f} kg,\n"
        f"road load A = {imp['roadLoadA']:.0f} N (c_r {imp['rollingCoefficient']:.3f}), no drag term kept (C = 0: at\n"
        f"≤ 54 km/h the log does not separate it), grade share θ_α/(−g) = {imp['gradeShare']:.2f}. The input\n"
        "coefficient and the rolling term have their physical signs; θ_α and θ_α² do not, and the fit\n"
        "warns about both, naming the GPS altitude as the likely cause. Fitted on the first two thirds\n"
        f"and validated on the last third: fit {held['trainFitPercent']:.1f} % / {held['testFitPercent']:.1f} %, shaft energy\n"
        f"predicted from speed and slope {held['testPredictedKwh']:.3f} kWh against {held['testMeasuredKwh']:.3f} kWh logged\n"
        f"({signed(err, 1)} %). A plain equation-error least-squares fit of u/v, 1, v², α gives a\n"
        f"positive v² coefficient ({v2:.2e}) and a grade share of {plain['implied']['gradeShare']:.2f}; the\n"
        "default fit drops the term the data cannot support and says which coefficients remain doubtful.\n"
        "What the data cannot support: the torque is indicated torque (engine friction not logged), the\n"
        "wheel speed is integer km/h held between updates (2.3 Hz fresh), braking is not logged at all,\n"
        "and the altitude is coarse GPS, so the drag, the grade force and the braking decelerations are\n"
        "not separable from this one trip.")


# --------------------------------------------------------------------------------------------
# plan


def plan_rows(d):
    a = d["caseA"]
    for m in ("spatial", "temporal"):
        if "error" in a[m]:
            raise PaperError(f"plan ({m}) failed: {a[m]['error']}")
    return a["spatial"], a["temporal"]


def plan_table(d):
    sp, tp = plan_rows(d)
    out = ["| slowdown | T_f [s] | energy [kWh] | Ê (paper) | peak power reduction | gap to Clarabel "
           "| IPM iterations | temporal SQP: T_f [s], energy [kWh], gap to its reference, iterations |",
           "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    paper_tf = sp.get("paperFinalTimes", [])
    for i, (a, b) in enumerate(zip(sp["rows"], tp["rows"])):
        tf = f"{a['finalTime']:.1f}" + (f" (paper {paper_tf[i]:.0f})" if i == 0 and paper_tf else "")
        gap = a["gapToReference"]
        gap = "–" if gap is None else f"{100 * gap:.1e} %"
        out.append(f"| {100 * a['slowdown']:.3g} % | {tf} | {a['energyKwh']:.2f} | {a['relativeEnergy']:.3f} "
                   f"({a['paperRelativeEnergy']}) | {100 * a['peakPowerReduction']:.1f} % | {gap} "
                   f"| {a['iterations']} | {b['finalTime']:.1f}, {b['energyKwh']:.2f}, "
                   f"{100 * b['gapToReference']:.2f} %, {b['iterations']} |")
    return "\n".join(out)


def plan_prose(d):
    sp, tp = plan_rows(d)
    rows = sp["rows"] + tp["rows"]
    need(all(r["status"] == "optimal" for r in rows), "that every row is `optimal`")
    need(sp["rows"][0]["slowdown"] == 0 and sp["rows"][0]["iterations"] == 0,
         "that the plan at T_min is the greatest profile (no iterations)")
    return ("Every row is `optimal`. The spatial T_min is "
            f"{sp['minTime'] - tp['minTime']:.1f} s above the temporal one: the paper's segment\n"
            "speeds let a start from rest be quicker than a constant acceleration allows (see **track**).\n"
            "At T_min (slowdown 0) the feasible set is a single profile, the greatest feasible one, which the\n"
            f"spatial planner returns exactly; Clarabel only approaches it ({sci(sp['rows'][0]['gapToReference'])}). "
            "`tests/plan.rs` checks\n"
            "every spatial plan by an independent recomputation from its node speeds (every limit, time\n"
            "windows, stops), against Clarabel (1e-6 on every convex case, 64 seeded random routes) and\n"
            "against a dynamic programme over node speeds written in the test.")


# --------------------------------------------------------------------------------------------
# track


def track_variant(d, name):
    for v in d["variants"]:
        if v["variant"] == name:
            if "error" in v:
                raise PaperError(f"track variant {name!r} failed: {v['error']}")
            return v
    raise PaperError(f"track.json has no variant {name!r}")


def track_runs(v, mass=1.0, slowdowns=None):
    out = []
    for r in v["rows"]:
        if slowdowns is not None and not any(abs(r["slowdown"] - s) < 1e-9 for s in slowdowns):
            continue
        for c in r["closedLoop"]:
            if c.get("massFactor") == mass:
                if "error" in c:
                    raise PaperError(f"track {v['variant']!r} at {r['slowdown']}: {c['error']}")
                out.append((r["slowdown"], c))
    return out


SLOPE, NO_SLOPE = "model with slope (optTra)", "model without slope (optTra_noSlope)"
SLOW, SPATIAL = "motor lag 10 s, fitted with the lag", "model with slope, default spatial planner"


def track_table(d):
    def rms(x):
        return f"{x:.3f}" if x < 1 else f"{x:.3g}"

    out = ["| model | slowdown | planned / realised energy [kWh] | planned / realised time [s] "
           "| tracking RMS [m/s] | max limit excess [km/h] | feedback share ‖Δu‖/‖u‖ |",
           "| --- | --- | --- | --- | --- | --- | --- |"]
    for label, name, slowdowns in [("with slope", SLOPE, None),
                                   ("without slope", NO_SLOPE, [0.0256, 0.128]),
                                   ("with slope, T_m = 10 s", SLOW, [0.0256])]:
        v = track_variant(d, name)
        need(v["method"] == "temporal", f"that the track table's {label!r} plans are temporal")
        for s, c in track_runs(v, 1.0, slowdowns):
            out.append(f"| {label} | {'0' if s == 0 else f'{100 * s:.3g} %'} "
                       f"| {c['plannedEnergyKwh']:.2f} / {c['realisedEnergyKwh']:.2f} "
                       f"| {c['plannedTime']:.1f} / {c['realisedTime']:.1f} | {rms(c['rmsError'])} "
                       f"| {c['maxLimitExcessKmh']:.2f} | {100 * c['feedbackShare']:.1f} % |")
    return "\n".join(out)


def track_prose(d):
    runs = [c for _, c in track_runs(track_variant(d, SLOPE))]
    masses = [c for m in (0.9, 1.1) for _, c in track_runs(track_variant(d, SLOPE), m)]
    spatial = [c for _, c in track_runs(track_variant(d, SPATIAL))]
    need(all(c["status"] == "completed" for c in runs + masses + spatial), "completed runs")
    late = [c["realisedTime"] - c["plannedTime"] for c in runs]
    late_sp = [c["realisedTime"] - c["plannedTime"] for c in spatial]
    no_slope = [c for _, c in track_runs(track_variant(d, NO_SLOPE))]
    need(all(c["feedbackShare"] > 0.5 for c in no_slope), "that feedback dominates without the slope")
    return (
        "With the slope in the model the realised energy is within "
        f"{max(abs(c['energyErrorPercent']) for c in runs):.2f} % of the plan, RMS at most\n"
        f"{max(c['rmsError'] for c in runs):.3f} m/s, limit excess at most "
        f"{max(c['maxLimitExcessKmh'] for c in runs):.2f} km/h and feedback "
        f"{span([100 * c['feedbackShare'] for c in runs], lambda x: f'{x:.1f}')} % (`cargo test --release --test\n"
        "tracking`, `the_planners_reference_is_tracked_within_the_papers_targets`, asserts the paper's\n"
        "< 0.2 m/s, < 1 km/h, < 10 % at T_min and at +12.8 %). Without the slope term the feedback\n"
        "dominates, as in the paper, and the model misjudges the energy by half. Mass ±10 % keeps the\n"
        f"loop stable (RMS {span([c['rmsError'] for c in masses], lambda x: f'{x:.2f}')} m/s, excess ≤ "
        f"{max(c['maxLimitExcessKmh'] for c in masses):.2f} km/h). The realised time is "
        f"{'about ' if len(set(f'{x:.1f}' for x in late)) == 1 else ''}"
        f"{span(late, lambda x: f'{x:.1f}')} s above T_f:\n"
        "the paper's segment-mean speed of the first and last segment cannot be driven from and to rest,\n"
        "so the reference spends h_0/2 + h_{N−1}/2 more there (2.5 s each on a 20 m grid). The default\n"
        "spatial plan (the study's last variant) has constant acceleration from node to node, which the\n"
        f"reference drives exactly: realised within {max(late_sp):.1f} s of T_f, RMS "
        f"{span([c['rmsError'] for c in spatial], lambda x: f'{x:.3f}')} m/s, feedback "
        f"{span([100 * c['feedbackShare'] for c in spatial], lambda x: f'{x:.1f}')} %.")


# --------------------------------------------------------------------------------------------
# robust


def robust_rows(d):
    if "error" in d:
        raise PaperError(f"robust failed: {d['error']}")
    return d["rows"]


def robust_table(d):
    rows = robust_rows(d)
    # Ours to three significant digits, the paper's as the paper prints them.
    return "\n".join([
        "| τ | " + " | ".join(f"{r['tau']:g}" for r in rows) + " |",
        "| --- |" + " --- |" * len(rows),
        "| t_r model-free, ours (paper) | " + " | ".join(
            f"{r['riseTimeModelFree']:#.3g} ({r['paperModelFree']!r})" for r in rows) + " |",
        "| t_r model-based, ours (paper) | " + " | ".join(
            f"{r['riseTimeModelBased']:#.3g} ({r['paperModelBased']!r})" for r in rows) + " |",
    ])


def robust_prose(d):
    rows = robust_rows(d)
    ratio = min(r["riseTimeModelFree"] / r["riseTimeModelBased"] for r in rows if r["tau"] >= 0.05)
    zero = next(r for r in rows if r["tau"] == 0)
    need(zero["statusModelFree"] == "converged", "that LQ-RL converges at τ = 0")
    need(abs(zero["riseTimeModelFree"] / zero["riseTimeModelBased"] - 1) < 1e-6, "agreement at τ = 0")
    need(abs(zero["mtModelBased"] - 1.3) < 1e-3, "that M_T ≤ 1.3 binds at τ = 0")
    return (
        f"Model-free needs ≥ {math.floor(ratio)}× the rise time of model-based for τ ≥ 0.05 and degrades as τ grows; at\n"
        "τ = 0 both agree and LQ-RL converges to the Riccati gain (‖ΔK‖/‖K‖ < 1e-6). At τ = 0 the stated\n"
        f"M_T ≤ 1.3 binds at t_r = {zero['riseTimeModelBased']:#.3g} s, so the paper's "
        f"{zero['paperModelBased']:g} s cannot be reached under the stated\n"
        "definitions (it needs M_S = 2.09, M_T = 1.63). `python3 bench/robust/definitions.py` (numpy/scipy, no\n"
        "ecodrive) recomputes the study independently: 0.396 s at τ = 0 under the stated margins; with\n"
        "the 1.3 bound put on |G_ry| instead of T, M_S binds at 0.286 s, still not 0.22. Its\n"
        "model-based row from closed-loop identification data (gain [1, 1], exploration σ = 1, 5000\n"
        "transitions) is 4.16 / 1.87 / 0.94 / 0.48 / 0.42 / 0.40 s against our defaults' "
        f"{rows[0]['riseTimeModelBased']:#.3g} … {rows[-1]['riseTimeModelBased']:#.3g}:\n"
        "for τ > 0 the row depends on the unstated data as much as the model-free one.")


# --------------------------------------------------------------------------------------------
# case-b


def case_b_rows(d):
    if "error" in d:
        raise PaperError(f"case-b failed: {d['error']}")
    return sorted(d["comparison"], key=lambda r: (r["algo"], r["zetaEnergy"], r["seed"]))


def compared(d):
    return [r for r in case_b_rows(d) if "oursRealisedKwh" in r]


def case_b_table(d):
    out = ["| policy (50 k steps) | DRL energy [kWh] / time [s] / max excess [km/h] "
           "| ecodrive realised [kWh] / time [s] / max excess [km/h] | saving |",
           "| --- | --- | --- | --- |"]
    for r in case_b_rows(d):
        name = f"{r['algo'].upper()}, ζ_energy = {r['zetaEnergy']:g}, seed {r['seed']}"
        if r.get("completed") is False:
            out.append(f"| {name} | does not finish the track (stands still) | – | – |")
            continue
        drl = f"{r['drlEnergyKwh']:.4f} / {r['drlTime']:.1f} / {r['drlMaxExcessKmh']:.1f}"
        if "oursRealisedKwh" not in r:
            need(r.get("oursMinTime") is not None and r["oursMinTime"] > r["drlTime"],
                 f"that {name} is faster than the least time within the limits")
            out.append(f"| {name} | {drl} | none: faster than the least time within the limits "
                       f"({r['oursMinTime']:.1f} s) | – |")
            continue
        out.append(f"| {name} | {drl} | {r['oursRealisedKwh']:.4f} / {r['oursTime']:.1f} / "
                   f"{r['oursMaxExcessKmh']:.2f} | {r['savingPercent']:.1f} % |")
    return "\n".join(out)


def case_b_prose(d):
    rows = compared(d)
    td3 = [r for r in rows if r["algo"] == "td3"]
    best = min(td3, key=lambda r: r["drlEnergyKwh"])
    lower = [r["drlTime"] - r["oursPlanFinalTime"] for r in rows]
    fast = [r for r in case_b_rows(d) if "error" in r and r.get("completed") is not False]
    stuck = [r for r in case_b_rows(d) if r.get("completed") is False]
    need(len(fast) == 1 and len(stuck) == 2, "one policy faster than the limits allow, two standing still")
    need([(r["algo"], r["seed"], r["zetaEnergy"]) for r in stuck] == [("td3", 2, 0.5), ("td3", 0, 2.0)],
         "TD3 seed 2 at ζ = 0.5 and seed 0 at ζ = 2 standing still")
    need((best["zetaEnergy"], best["seed"]) == (0.5, 0), "the best TD3 policy at ζ = 0.5, seed 0")
    need(d["method"] == "temporal", "the paper's temporal SQP")
    p = d["paper"]
    saving = 100 * (1 - p["oursKwh"] / p["td3Kwh"])
    return (
        "ecodrive is fitted from a 1000-sample generated log (10 Hz, UDDS), plans with the final time\n"
        "lowered until the closed loop's *realised* time equals the policy's (the plan's T_f is "
        f"{span(lower, lambda x: f'{x:.1f}')} s\n"
        "lower, `plan::resample`), and is tracked on the same truth plant. At the final time of the best\n"
        f"TD3 policy (ζ = {best['zetaEnergy']:g}, seed {best['seed']}) it uses {best['oursRealisedKwh']:.4f} "
        f"against {best['drlEnergyKwh']:.4f} kWh,\n"
        f"{best['savingPercent']:.1f} % less (the paper: {p['oursKwh']} against {p['td3Kwh']} kWh, {saving:.0f} %); "
        "over every policy compared the saving is\n"
        f"{span([r['savingPercent'] for r in rows], lambda x: f'{x:.1f}')} %, with at most "
        f"{max(r['oursMaxExcessKmh'] for r in rows):.2f} km/h above a limit where the DRL policies exceed "
        f"them by up to {max(r['drlMaxExcessKmh'] for r in rows):.0f} km/h. Our\n"
        f"DRL policies are slower than the paper's ({span([r['drlTime'] for r in rows], lambda x: f'{x:.0f}')} s "
        f"against {p['time']} s), so the energies are not\n"
        "the paper's; the comparison is on one simulator (`tests/case_b.rs` asserts the ≥ 8 % margin\n"
        "against the best committed TD3 run). TD3 seed 2 at ζ = 0.5 and TD3 seed 0 at ζ = 2 end training\n"
        "standing still (the episode ends after 1800 steps without reaching the end of the track); "
        f"TD3 at ζ = {fast[0]['zetaEnergy']:g} finishes in {fast[0]['drlTime']:.1f} s by exceeding the limits "
        f"by up to {fast[0]['drlMaxExcessKmh']:.0f} km/h, faster than any plan within them.")


def case_b_efficiency(d):
    eff = d["dataEfficiency"]
    rows = {r["samples"]: r for r in eff["rows"]}
    n = eff["oursSamplesTo1Percent"]
    need(n is not None, "a sample count from which the energy is within 1 %")
    first = min(rows)
    need(not rows[first]["realisedEnergyKwh"] and all(t > eff["finalTime"] for t in rows[first]["minTimes"]),
         f"that the {first}-sample fits cannot reach T_f")
    steps = [r["drlStepsTo1Percent"] for r in compared(d)]
    return (
        f"Data efficiency: fitted from {n} samples ({n / 10:.0f} s, 3 seeds), ecodrive's realised energy at\n"
        f"T_f = {eff['finalTime']} s is within 1 % of its {max(rows)}-sample value; with {first} samples the fitted model's\n"
        f"minimum time ({span(rows[first]['minTimes'], lambda x: f'{x:.1f}')} s) is above {eff['finalTime']} s. "
        "The DRL runs' evaluations are within 1 % of their final\n"
        f"energy only from {span(steps, lambda x: f'{x:,.0f}')} steps on, {min(steps) / n:.0f}× or more the samples.")


# --------------------------------------------------------------------------------------------
# real


REAL_NAMES = {"udds": "UDDS", "hwfet": "HWFET", "urban001": "urban 001", "express027": "expressway 027"}


def real_cell(d, train, test):
    for c in d["crossValidation"]["cells"]:
        if c["train"] == train and c["test"] == test:
            if c.get("error"):
                raise PaperError(f"real: {train} → {test}: {c['error']}")
            return c
    raise PaperError(f"real.json has no cell {train} → {test}")


def real_table(d):
    names = d["crossValidation"]["names"]

    def energy(x):
        return signed(x, 2 if abs(x) < 1 else 1)

    out = ["| train \\ test | " + " | ".join(REAL_NAMES[n] for n in names) + " |",
           "| --- |" + " --- |" * len(names)]
    for a in names:
        cells = [real_cell(d, a, b) for b in names]
        out.append(f"| {REAL_NAMES[a]} | " + " | ".join(
            f"{c['fitPercent']:.1f} / {energy(c['energyErrorPercent'])}" for c in cells) + " |")
    return "\n".join(out)


def real_prose(d):
    ps = d["physicsSpread"]
    a = {f["name"]: f["physics"]["roadLoadA"] for f in d["crossValidation"]["fits"]}
    grade = {g["log"]: g["gradeShare"] for g in d["gradeCheck"]}
    flat = {r["train"]: r["flatPercent"] for r in d["urbanFlat"]["rows"]}
    need(all(abs(f) < abs(real_cell(d, t, "urban001")["energyErrorPercent"]) for t, f in flat.items()),
         "that the dyno models predict the urban trip better taken flat")
    need(a["urban001"] > max(a["udds"], a["hwfet"]), "a higher rolling resistance on the urban trip")
    road = [-real_cell(d, t, "express027")["energyErrorPercent"] for t in ("udds", "hwfet")]
    need(min(road) > 0, "that the dyno models underpredict the expressway")
    return (
        "The energy model has two drive-train losses fitted with the road load on the training log:\n"
        f"regeneration blended out below v_r ({span([ps['regenFadeSpeed']['min'], ps['regenFadeSpeed']['max']], lambda x: f'{x:.1f}')} m/s) "
        f"and an ohmic loss κR² (κ {span([ps['ohmicLoss']['min'] / 1e3, ps['ohmicLoss']['max'] / 1e3], lambda x: f'{x:.1f}')} kW at\n"
        "1 m/s²); the speed fit % simulates the same power model, inverted for the acceleration.\n"
        "The urban trip is the outlier: its coarse elevation falls 33 m, which the grade term credits as\n"
        "about 0.17 kWh of 0.83 kWh. Taken flat, the UDDS and HWFET models predict it within "
        f"{signed(flat['udds'], 1)} % and\n"
        f"{signed(flat['hwfet'], 1)} %; a model trained on it raises its rolling resistance "
        f"(A {a['urban001']:.0f} N against {span([a['udds'], a['hwfet']], lambda x: f'{x:.0f}')} N on the\n"
        "dyno) to absorb the credit, and overestimates UDDS by "
        f"{real_cell(d, 'urban001', 'udds')['energyErrorPercent']:.0f} %. The grade check (`fitGrade: true`,\n"
        "`gradeCheck` in the same output) fits θ_α within [−g, 0] instead of fixing it: on the urban\n"
        f"trip the speed data want the whole grade (share {grade['urban001']:.1f}, the bound), on the expressway "
        f"{grade['express027']:.2f}, and\n"
        "the urban slope played backwards in time gets 0 (`tests/real.rs`). So the urban elevation is\n"
        "consistent with the car's motion, and what the dyno models miss on the road is most likely road\n"
        f"load: the expressway also needs about {sum(road) / len(road):.0f} % more than they predict, and the tyres were changed\n"
        "during the road campaign (`data/SOURCES.md`). A model fitted on the dyno cannot know the road's\n"
        "load, which is why issue 9's UDDS → urban and urban → UDDS targets are not met.")


# --------------------------------------------------------------------------------------------
# bus


def bus_prose(d):
    rec, at, tmin = d["recorded"], d["planAtRecordedTime"], d["minimumTime"]
    for p in (at, tmin["plan"]):
        need(p["status"] == "optimal", "optimal bus plans")
    search = at["signalSearch"]
    need(search["complete"], "a complete signal search")
    return (
        f"the recorded run costs {rec['energyKwh']:.1f} kWh on the model (the planner's own energy\n"
        "  function on its 1 Hz speeds: without regeneration every speed wiggle's acceleration is traction,\n"
        f"  which inflates it), the plan at the recorded {thousands(rec['timeS'])} s {at['energyKwh']:.1f} kWh "
        f"(all {at['signalsOnGreen']} signals on green, {at['stopsAtRed']} stops at\n"
        f"  a signal, search complete after {search['plans']} plans) against "
        f"{at['lowerBoundNoSignalsKwh']:.1f} kWh for the route without signals; at the\n"
        f"  least time the signals and stops allow, {thousands(tmin['timeS'])} s, "
        f"{tmin['plan']['energyKwh']:.1f} kWh.")


def bus_route(d):
    r = d["route"]
    return (f"{r['lengthM'] / 1e3:.1f} km, {r['signals']} signals, {r['stopsWithDwell']}\n"
            f"  stops with {r['totalDwellS']:.0f} s of dwell")


# --------------------------------------------------------------------------------------------

BLOCKS = {
    ("fit", "table"): fit_table,
    ("fit", "lag"): fit_lag,
    ("fit-family", "table"): fit_family_table,
    ("real-truck", "prose"): real_truck_prose,
    ("plan", "table"): plan_table,
    ("plan", "prose"): plan_prose,
    ("track", "table"): track_table,
    ("track", "prose"): track_prose,
    ("robust", "table"): robust_table,
    ("robust", "prose"): robust_prose,
    ("case-b", "table"): case_b_table,
    ("case-b", "prose"): case_b_prose,
    ("case-b", "efficiency"): case_b_efficiency,
    ("real", "table"): real_table,
    ("real", "prose"): real_prose,
    ("bus", "route"): bus_route,
    ("bus", "prose"): bus_prose,
}


def load(results, study, cache):
    if study not in cache:
        path = os.path.join(results, f"{study}.json")
        try:
            with open(path, encoding="utf-8") as f:
                cache[study] = json.load(f)
        except OSError as e:
            raise PaperError(f"{path}: {e.strerror} (`make paper` writes it)") from e
        except json.JSONDecodeError as e:
            raise PaperError(f"{path}: not JSON: {e}") from e
    return cache[study]


def render(text, results):
    """The README text with every block rewritten from the JSON under `results`."""
    out, pos, seen, cache = [], 0, set(), {}
    marks = list(MARKER.finditer(text))
    i = 0
    while i < len(marks):
        m = marks[i]
        line = text.count("\n", 0, m.start()) + 1
        key = (m.group(2), m.group(3))
        name = f"paper:{key[0]}:{key[1]}"
        if m.group(1):
            raise PaperError(f"line {line}: closing marker of {name} without its opening one")
        if key not in BLOCKS:
            raise PaperError(f"line {line}: unknown block {name}")
        if key in seen:
            raise PaperError(f"line {line}: block {name} appears twice")
        if i + 1 >= len(marks) or marks[i + 1].group(1) != "/" or \
                (marks[i + 1].group(2), marks[i + 1].group(3)) != key:
            raise PaperError(f"line {line}: block {name} is not closed by <!-- /{name} --> before "
                             "the next marker")
        end = marks[i + 1]
        body = BLOCKS[key](load(results, key[0], cache))
        own_line = text[m.end():m.end() + 1] == "\n"
        out.append(text[pos:m.end()])
        out.append(f"\n{body}\n" if own_line else body)
        pos = end.start()
        seen.add(key)
        i += 2
    out.append(text[pos:])
    missing = sorted(set(BLOCKS) - seen)
    if missing:
        raise PaperError("blocks missing from the README: " +
                         ", ".join(f"paper:{a}:{b}" for a, b in missing))
    return "".join(out)


def first_difference(old, new):
    """(line number, old line, new line) of the first line where the texts differ, or None."""
    a, b = old.split("\n"), new.split("\n")
    for no, (x, y) in enumerate(zip(a, b), 1):
        if x != y:
            return no, x, y
    if len(a) != len(b):
        no = min(len(a), len(b)) + 1
        return no, a[no - 1] if no <= len(a) else "", b[no - 1] if no <= len(b) else ""
    return None


def check(readme, results):
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    diff = first_difference(text, render(text, results))
    if diff is None:
        print(f"{show(readme)}: every paper block agrees with {show(results)}/")
        return 0
    no, old, new = diff
    print(f"{show(readme)}:{no}: the README and {show(results)}/ disagree (run `make paper`, or "
          f"`python3 scripts/readme_paper.py` to rewrite the README from the committed JSON)\n"
          f"  README: {old}\n  JSON:   {new}")
    return 1


def write(readme, results):
    with open(readme, encoding="utf-8") as f:
        text = f.read()
    new = render(text, results)
    if new != text:
        with open(readme, "w", encoding="utf-8") as f:
            f.write(new)
        print(f"{show(readme)}: rewritten from {show(results)}/ "
              f"(first change at line {first_difference(text, new)[0]})")
    else:
        print(f"{show(readme)}: unchanged")
    return 0


def self_test(readme, results):
    """The check run as `make lint` runs it, on README copies in a temporary directory."""
    with open(readme, encoding="utf-8") as f:
        good = render(f.read(), results)
    assert render(good, results) == good, "rendering is not idempotent"

    def run(text, res=None):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "README.md")
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
            p = subprocess.run([sys.executable, os.path.abspath(__file__), "--check", "--readme", path,
                                "--results", res or results], capture_output=True, text=True)
            return p.returncode, p.stdout + p.stderr

    rc, out = run(good)
    assert rc == 0, f"the rendered README must pass the check:\n{out}"

    # One figure changed: the plan table's first energy.
    lines = good.split("\n")
    start = lines.index("<!-- paper:plan:table -->")
    row = start + 3
    changed = re.sub(r"\| (\d+\.\d\d) \|", lambda m: f"| {float(m.group(1)) + 0.01:.2f} |", lines[row], count=1)
    assert changed != lines[row], lines[row]
    rc, out = run("\n".join(lines[:row] + [changed] + lines[row + 1:]))
    assert rc == 1, f"a changed figure must fail the check (exit {rc}):\n{out}"
    assert f":{row + 1}:" in out and changed in out and lines[row] in out, \
        f"the check must name line {row + 1} with both versions:\n{out}"

    # A changed figure in a prose block inside a line (the bus paragraph).
    bus = good.index("<!-- paper:bus:prose -->")
    kwh = re.search(r"costs (\d+\.\d) kWh", good[bus:])
    text = good[:bus + kwh.start(1)] + "99.9" + good[bus + kwh.end(1):]
    rc, out = run(text)
    assert rc == 1 and "99.9" in out, f"a changed inline figure must fail the check:\n{out}"

    # A figure changed in the JSON instead: the plan's first energy in a copy of the results.
    with tempfile.TemporaryDirectory() as res:
        for name in os.listdir(results):
            with open(os.path.join(results, name), encoding="utf-8") as f:
                d = json.load(f)
            if name == "plan.json":
                d["caseA"]["spatial"]["rows"][0]["energyKwh"] += 0.01
            with open(os.path.join(res, name), "w", encoding="utf-8") as f:
                json.dump(d, f)
        rc, out = run(good, res)
        assert rc == 1 and f":{row + 1}:" in out and changed in out, \
            f"a changed JSON figure must fail the check on line {row + 1}:\n{out}"

    # Broken markers are errors, not silent passes.
    for what, text in [
        ("an unclosed block", good.replace("<!-- /paper:robust:table -->", "", 1)),
        ("an unknown block", good.replace("paper:robust:table -->", "paper:robust:tabel -->", 1)),
        ("a missing block", re.sub(r"<!-- paper:real:table -->.*?<!-- /paper:real:table -->\n", "",
                                   good, count=1, flags=re.S)),
    ]:
        rc, out = run(text)
        assert rc == 2, f"{what} must be an error (exit {rc}):\n{out}"
    print("readme_paper self-test: ok")
    return 0


def main(argv):
    readme, results, mode = os.path.join(ROOT, "README.md"), os.path.join(ROOT, "paper", "results"), "write"
    args = list(argv)
    while args:
        a = args.pop(0)
        if a in ("--check", "--self-test"):
            mode = a[2:]
        elif a in ("--readme", "--results") and args:
            if a == "--readme":
                readme = args.pop(0)
            else:
                results = args.pop(0)
        else:
            print(__doc__, file=sys.stderr)
            return 2
    try:
        return {"write": write, "check": check, "self-test": self_test}[mode](readme, results)
    except PaperError as e:
        print(f"{show(readme)}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
