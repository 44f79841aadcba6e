#!/usr/bin/env python3
"""Peer benchmark: the spatial NLP of case A at N = 1 000 in CasADi, solved by IPOPT, timed in
the same run as ecodrive.

1. Runs `nice -n 10 cargo run --release --example peer_case_a`, which prints the grid, the
   model, the limits, T_min, T_f and, per ecodrive plan method, energy, status, iterations and
   the median wall time of `plan_speed` (see examples/peer_case_a.rs).
2. Builds the identical NLP from that printed data (the formulation of src/plan/reference.rs,
   written in the node kinetic energies alone):

       nodes j = 0 … N, segments k = 0 … N−1
       E_j = w_j²/2, E_0 = v_start²/2, E_N = v_end²/2, E_j = 0 at stops (constants)
       a_k = (E_{k+1} − E_k)/Δx_k,  τ_k = 2Δx_k/(√(2E_k) + √(2E_{k+1}))
       u_k = (a_k − θ_1 − θ_v (w_k + w_{k+1})/2 − θ_v2 (E_k + E_{k+1}) − θ_α α_k − θ_α2 α_k²)/θ_u
       W_k = c Δx_k u_k   (c = 1/R for a torque input, 1 for a force)
       min Σ s_k  s.t.  s_k ≥ θ7 W_k,  s_k ≥ θ8 W_k,  Σ τ_k ≤ T_f,
                        0 ≤ E_j ≤ ½ min(limit_{j−1}, limit_j)²  (interior nodes),
                        |a_k| ≤ a_max,  u_min ≤ u_k ≤ u_max

   and the minimum-time NLP (min Σ τ_k under the same constraints, no s). T_f = 1.05 T_min of
   this minimum-time NLP (the same rule `method: "reference"` applies to its own T_min).
3. Solves both with IPOPT (default options, print_level 0): one untimed warm-up solve, then
   RUNS timed solves from the same start; reports the median wall time around the solver call,
   CasADi's t_wall_total, iterations and status.
4. Recomputes the energy of IPOPT's solution as Σ max(θ7 W_k, θ8 W_k) and compares it with
   each ecodrive method's energy (agreement required: 0.05 %).

Prints one JSON object on stdout; progress goes to stderr.
Usage: python3 bench/peer/run.py [--runs N] [--ecodrive-json FILE]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import casadi as ca
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
AGREEMENT = 5e-4  # |E_ecodrive − E_ipopt| / E_ipopt allowed
RUNS = 9
# IPOPT at its defaults, silent; record_time is CasADi's (it fills stats()["t_wall_total"]).
OPTIONS = {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, "record_time": True}
# Unit of the epigraph variables s_k [J]: kJ (IPOPT takes 26 iterations; in J, 104: see README).
S_UNITS = {"kJ": 1e3, "J": 1.0}


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def run_ecodrive(runs):
    # both sides at niceness 10: raise cargo's only by what this process lacks
    bump = max(0, 10 - os.nice(0))
    cmd = ["nice", "-n", str(bump), "cargo", "run", "--quiet", "--release",
           "--example", "peer_case_a", "--", str(runs)]
    log("running:", " ".join(cmd))
    out = subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.PIPE)
    return json.loads(out.stdout)


class Spatial:
    """The spatial NLP of one grid, model and limits (numpy data + CasADi expressions)."""

    def __init__(self, data):
        g, m, lim = data["grid"], data["model"], data["limits"]
        self.dx = np.array(g["dx"], dtype=float)
        self.n = len(self.dx)
        self.limit = np.array(g["limit"], dtype=float)
        self.slope = np.array(g["slope"], dtype=float)
        th = dict(zip(m["terms"], m["theta"]))
        known = {"u", "1", "v", "v2", "alpha", "alpha2"}
        if "u" not in th or set(th) - known:
            raise SystemExit(f"model terms {m['terms']} are not a force/torque model")
        inp = m["input"]
        if inp["kind"] == "torque":
            self.cp = 1.0 / inp["radius"]
        elif inp["kind"] == "force":
            self.cp = 1.0
        else:
            raise SystemExit(f"input kind {inp['kind']} is not covered")
        self.th = {k: th.get(k, 0.0) for k in known}
        self.eta = (m["efficiency"]["drive"], m["efficiency"]["regen"])
        self.amax = lim["accelMax"]
        self.umin, self.umax = lim.get("inputMin"), lim.get("inputMax")

        n = self.n
        fixed = {0: 0.5 * g["startSpeed"] ** 2, n: 0.5 * g["endSpeed"] ** 2}
        for j in g["stops"]:
            fixed[j] = 0.0
        self.fixed = fixed
        self.free = [j for j in range(n + 1) if j not in fixed]
        # node energy bounds: ½ min(adjacent limits)²
        nodelim = np.minimum(self.limit[:-1], self.limit[1:])
        self.e_hi = np.array([0.5 * nodelim[j - 1] ** 2 for j in self.free])

        # symbolic node energies: variables at free nodes, constants elsewhere
        self.E = ca.SX.sym("E", len(self.free))
        pos = {j: i for i, j in enumerate(self.free)}
        ef = [self.E[pos[j]] if j in pos else ca.SX(fixed[j]) for j in range(n + 1)]
        E = ca.vertcat(*ef)
        dx = ca.DM(self.dx)
        e0, e1 = E[:-1], E[1:]
        w = ca.sqrt(2.0 * E)
        self.a = (e1 - e0) / dx
        self.tau = 2.0 * dx / (w[:-1] + w[1:])
        t = self.th
        al = ca.DM(self.slope)
        rest = (t["1"] + t["v"] * 0.5 * (w[:-1] + w[1:]) + t["v2"] * (e0 + e1)
                + t["alpha"] * al + t["alpha2"] * al ** 2)
        self.u = (self.a - rest) / t["u"]
        self.W = self.cp * dx * self.u

    def _common_g(self):
        g = [self.a]
        lb = [-self.amax * np.ones(self.n)]
        ub = [self.amax * np.ones(self.n)]
        if self.umin is not None or self.umax is not None:
            g.append(self.u)
            lb.append(np.full(self.n, -np.inf if self.umin is None else self.umin))
            ub.append(np.full(self.n, np.inf if self.umax is None else self.umax))
        return g, lb, ub

    def start(self):
        """A start a modeller would write: the node limits clipped forward and backward by
        |a| ≤ a_max (constant-acceleration passes in E), at 90 % of that speed."""
        n = self.n
        e = np.empty(n + 1)
        nodelim = np.minimum(self.limit[:-1], self.limit[1:])
        e[1:n] = 0.5 * nodelim ** 2
        for j, v in self.fixed.items():
            e[j] = v
        for k in range(n):
            if k + 1 not in self.fixed:
                e[k + 1] = min(e[k + 1], e[k] + self.amax * self.dx[k])
        for k in range(n - 1, -1, -1):
            if k not in self.fixed:
                e[k] = min(e[k], e[k + 1] + self.amax * self.dx[k])
        return 0.81 * e[self.free]

    def min_time_solver(self):
        g, lb, ub = self._common_g()
        nlp = {"x": self.E, "f": ca.sum1(self.tau), "g": ca.vertcat(*g)}
        s = ca.nlpsol("min_time", "ipopt", nlp,
                      OPTIONS)
        return s, dict(lbx=np.zeros(len(self.free)), ubx=self.e_hi,
                       lbg=np.concatenate(lb), ubg=np.concatenate(ub))

    def energy_solver(self, tf, unit):
        """min Σ s_k with s_k ≥ θ7 W_k / unit, s_k ≥ θ8 W_k / unit (s in `unit` joules)."""
        s = ca.SX.sym("s", self.n)
        g, lb, ub = self._common_g()
        W = self.W / unit
        g += [s - self.eta[0] * W, s - self.eta[1] * W, ca.sum1(self.tau)]
        lb += [np.zeros(self.n), np.zeros(self.n), [-np.inf]]
        ub += [np.full(self.n, np.inf), np.full(self.n, np.inf), [tf]]
        nlp = {"x": ca.vertcat(self.E, s), "f": ca.sum1(s), "g": ca.vertcat(*g)}
        sol = ca.nlpsol("energy", "ipopt", nlp,
                        OPTIONS)
        nf = len(self.free)
        return sol, dict(lbx=np.concatenate([np.zeros(nf), np.full(self.n, -np.inf)]),
                         ubx=np.concatenate([self.e_hi, np.full(self.n, np.inf)]),
                         lbg=np.concatenate(lb), ubg=np.concatenate(ub))

    def full_e(self, e_free):
        e = np.empty(self.n + 1)
        for j, v in self.fixed.items():
            e[j] = v
        e[self.free] = e_free
        return e

    def exact(self, e_free):
        """(energy Σ max(θ7 W, θ8 W) [J], Σ τ [s], worst |a| excess, worst u excess) in numpy."""
        e = self.full_e(e_free)
        e = np.maximum(e, 0.0)
        w = np.sqrt(2.0 * e)
        a = np.diff(e) / self.dx
        t = self.th
        rest = (t["1"] + t["v"] * 0.5 * (w[:-1] + w[1:]) + t["v2"] * (e[:-1] + e[1:])
                + t["alpha"] * self.slope + t["alpha2"] * self.slope ** 2)
        u = (a - rest) / t["u"]
        W = self.cp * self.dx * u
        energy = float(np.sum(np.maximum(self.eta[0] * W, self.eta[1] * W)))
        time_ = float(np.sum(2.0 * self.dx / (w[:-1] + w[1:])))
        a_exc = float(np.max(np.abs(a)) - self.amax)
        u_exc = float(max(np.max(u) - (self.umax if self.umax is not None else np.inf),
                          (self.umin if self.umin is not None else -np.inf) - np.min(u)))
        return energy, time_, a_exc, u_exc

    def initial_s(self, e_free, unit):
        f = ca.Function("W", [self.E], [self.W])
        W = np.array(f(e_free)).ravel() / unit
        return np.maximum(self.eta[0] * W, self.eta[1] * W)


def timed_solves(solver, args, x0, runs):
    """One untimed warm-up solve, then `runs` timed ones from the same start."""
    sol = solver(x0=x0, **args)
    wall, casadi_wall = [], []
    for _ in range(runs):
        t0 = time.perf_counter()
        sol = solver(x0=x0, **args)
        wall.append((time.perf_counter() - t0) * 1e3)
        st = solver.stats()
        if "t_wall_total" in st:
            casadi_wall.append(st["t_wall_total"] * 1e3)
    st = solver.stats()
    return sol, {
        "status": st.get("return_status"),
        "success": bool(st.get("success")),
        "iterations": st.get("iter_count"),
        "solveMsMedian": statistics.median(wall),
        "solveMsMin": min(wall),
        "solveMs": wall,
        "tWallTotalMsMedian": statistics.median(casadi_wall) if casadi_wall else None,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=RUNS, help="timed solves per figure (≥ 9)")
    ap.add_argument("--ecodrive-json", help="use this saved output of the example instead of running it")
    args = ap.parse_args()
    runs = max(args.runs, RUNS)

    load_before = os.getloadavg()
    if args.ecodrive_json:
        with open(args.ecodrive_json) as f:
            eco = json.load(f)
    else:
        eco = run_ecodrive(runs)
    prob = Spatial(eco)
    log(f"N = {prob.n} segments, {len(prob.free)} free nodes")

    # minimum time
    t0 = time.perf_counter()
    mt_solver, mt_args = prob.min_time_solver()
    mt_build_ms = (time.perf_counter() - t0) * 1e3
    e_start = prob.start()
    mt_sol, mt_stats = timed_solves(mt_solver, mt_args, e_start, runs)
    e_mt = np.array(mt_sol["x"]).ravel()
    tmin = float(mt_sol["f"])
    _, tmin_exact, a_exc_mt, u_exc_mt = prob.exact(e_mt)
    tf = eco["slowdown"] * tmin
    log(f"IPOPT T_min = {tmin:.6f} s ({mt_stats['status']}, {mt_stats['iterations']} it, "
        f"{mt_stats['solveMsMedian']:.1f} ms); T_f = {tf:.6f} s")

    # energy at T_f, with s in each unit (the first is the headline figure)
    energy_runs, solvers = {}, {}
    for name, unit in S_UNITS.items():
        t0 = time.perf_counter()
        en_solver, en_args = prob.energy_solver(tf, unit)
        build_ms = (time.perf_counter() - t0) * 1e3
        x0 = np.concatenate([e_start, prob.initial_s(e_start, unit)])
        en_sol, en_stats = timed_solves(en_solver, en_args, x0, runs)
        solvers[name] = (en_solver, en_args, x0)
        e_en = np.array(en_sol["x"]).ravel()[: len(prob.free)]
        energy, time_used, a_exc, u_exc = prob.exact(e_en)
        log(f"IPOPT energy (s in {name}) = {energy:.6f} J ({en_stats['status']}, "
            f"{en_stats['iterations']} it, {en_stats['solveMsMedian']:.1f} ms)")
        energy_runs[name] = {
            "epigraphUnit": name,
            "buildMs": build_ms,
            "energyJ": energy,
            "objectiveJ": float(en_sol["f"]) * unit,
            "timeUsed": time_used,
            "accelExcess": a_exc,
            "inputExcess": u_exc,
            **en_stats,
        }
    head = energy_runs[next(iter(S_UNITS))]
    energy = head["energyJ"]
    ipopt_ms = head["solveMsMedian"]
    ipopt_total_ms = ipopt_ms + mt_stats["solveMsMedian"]

    ipopt = {
        "casadi": ca.__version__,
        "options": "IPOPT defaults (MUMPS), print_level 0; exact Hessian by CasADi SX",
        "start": "node limits clipped by |a| <= a_max forward and backward, at 90 % of that speed",
        "minTime": {
            "time": tmin,
            "timeRecomputed": tmin_exact,
            "accelExcess": a_exc_mt,
            "inputExcess": u_exc_mt,
            "buildMs": mt_build_ms,
            **mt_stats,
        },
        "finalTime": tf,
        "energy": head,
        "energyOtherUnits": [r for k, r in energy_runs.items() if r is not head],
    }

    def energy_at(final_time):
        """IPOPT's energy (headline unit) at another final time: one untimed solve."""
        solver, args, x0 = solvers[next(iter(S_UNITS))]
        ubg = np.array(args["ubg"], dtype=float)
        ubg[-1] = final_time
        sol = solver(x0=x0, **{**args, "ubg": ubg})
        e = np.array(sol["x"]).ravel()[: len(prob.free)]
        return prob.exact(e)[0], solver.stats().get("return_status")

    methods = []
    for m in eco["methods"]:
        rel = (m["energyJ"] - energy) / abs(energy)
        own = None
        if abs(m["finalTime"] - tf) > 1e-7 * tf:
            e_own, st_own = energy_at(m["finalTime"])
            own = {"finalTime": m["finalTime"], "ipoptEnergyJ": e_own, "ipoptStatus": st_own,
                   "energyRelDiff": (m["energyJ"] - e_own) / abs(e_own)}
        methods.append({
            "method": m["method"],
            "energyJ": m["energyJ"],
            "status": m["status"],
            "iterations": m["iterations"],
            "finalTime": m["finalTime"],
            "constraintViolation": m["constraintViolation"],
            "solveMsMedian": m["solveMsMedian"],
            "solveMsMin": m["solveMsMin"],
            "solveMs": m["solveMs"],
            "energyRelDiffToIpopt": rel,
            "finalTimeRelDiffToIpopt": (m["finalTime"] - tf) / tf,
            "energyAgrees": abs(rel) <= AGREEMENT,
            # the method solved at another T_f: IPOPT's spatial NLP at that T_f too
            "atOwnFinalTime": own,
            # IPOPT's energy solve alone, and its minimum-time + energy solves (plan_speed
            # computes T_min too), over the method's plan_speed
            "speedupOverIpopt": ipopt_ms / m["solveMsMedian"],
            "speedupOverIpoptWithMinTime": ipopt_total_ms / m["solveMsMedian"],
        })
    default = methods[0]
    ref = next((m for m in methods if m["method"] == "reference"), None)
    out = {
        "case": eco["case"],
        "segments": prob.n,
        "spacing": eco["spacing"],
        "runs": runs,
        "slowdown": eco["slowdown"],
        "summary": {
            "ipoptEnergyJ": energy,
            "ipoptSolveMsMedian": ipopt_ms,
            "ipoptMinTimePlusEnergyMsMedian": ipopt_total_ms,
            "ipoptIterations": head["iterations"],
            "defaultMethod": default["method"],
            "defaultEnergyJ": default["energyJ"],
            "defaultSolveMsMedian": default["solveMsMedian"],
            "defaultEnergyRelDiff": default["energyRelDiffToIpopt"],
            "defaultEnergyAgrees": default["energyAgrees"],
            "defaultSpeedup": default["speedupOverIpopt"],
            "defaultAtLeast50x": default["speedupOverIpopt"] >= 50.0,
            # the NLP here is the reference's problem if Clarabel and IPOPT agree to ~1e-6
            "referenceEnergyRelDiff": ref and ref["energyRelDiffToIpopt"],
            "nlpMatchesReference": bool(ref) and abs(ref["energyRelDiffToIpopt"]) <= 1e-6,
        },
        "minTime": {
            "ecodriveMinimumTime": eco["minTime"],
            "ecodriveMinimumTimeMsMedian": eco["minTimeMsMedian"],
            "ipopt": tmin,
            "relDiff": (eco["minTime"] - tmin) / tmin,
            "note": "ecodrive's minimum_time is the temporal formulation's (segment speeds); "
                    "IPOPT's is the spatial NLP's (node energies); method reference solves at "
                    "1.05 x its own spatial T_min (its finalTime)",
        },
        "ecodriveFinalTime": eco["finalTime"],
        "ipopt": ipopt,
        "ecodrive": methods,
        "agreementRequired": AGREEMENT,
        "host": {"python": sys.version.split()[0], "numpy": np.__version__,
                 "cpus": os.cpu_count(),
                 # 1/5/15-minute load averages: the machine is shared, timings move with load
                 "loadAverageBefore": load_before, "loadAverageAfter": os.getloadavg()},
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
