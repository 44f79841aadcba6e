//! Which green each signal is crossed in: a depth-first branch and bound with the spatial
//! planner inside.
//!
//! A node of the search fixes a green window for some of the signals; its plan (the spatial
//! planner with those windows, the other signals free) is a relaxation of every plan below
//! it, so its energy bounds theirs from below. The root fixes none: its energy is the
//! energy of the route without signals. At a node whose plan crosses some signal on red, the
//! first such signal (in x) branches into the two greens around the crossing, the green that
//! ended before it and the one that starts after it, the nearer in time explored first; the
//! nearer branch also fixes every other signal crossed on red to its nearest green (a dive:
//! a candidate in a few plans; the branches it skips are not searched). A
//! plan that crosses every signal on green is a candidate; the best candidate is kept and
//! every node whose bound is not below it is closed. A green no plan can reach or leave in
//! time closes its node without an interior-point solve (the windows' feasibility check of
//! [`crate::plan::spatial`]).
//!
//! **Bound on the work**: at most `maxSignalPlans` interior-point solves
//! ([`crate::plan::PlanOptions::max_signal_plans`], default 64); with S signals the first
//! candidate is found after at most S + 1 solves when no branch is closed on the way. When the
//! budget ends first, the best candidate so far is returned and the search reports
//! `complete: false`; with no candidate the plan is `infeasible`, naming the last signal
//! branched on. Each branch adds a window, so a branch is at most S deep.

use super::choose;
use super::earliest::Least;
use super::{crossing_times, solve, Motion, SignalSearch};
use crate::data::{Route, Stop};
use crate::plan::grid::Grid;
use crate::plan::options::PlanOptions;
use crate::plan::planner::{Plan, PlanStatus};
use crate::plan::spatial::Setup;
use crate::Result;
use web_time::Instant;

/// The phase index of the green nearer in time to a red crossing at `t` (the one that ended
/// before it or the one that starts after it).
fn nearest(g: &crate::data::Signal, t: f64) -> i64 {
    let k = g.phase_index(t);
    if t - g.green(k).1 <= g.green(k + 1).0 - t {
        k
    } else {
        k + 1
    }
}

/// A node of the search: the windows fixed so far and the bound inherited from its parent.
struct Branch {
    greens: Vec<Option<(f64, f64)>>,
    bound: f64,
}

/// The children of a plan whose crossings `times` include reds (see the module doc), pushed
/// so that the nearer green is explored first; `None` when every red signal already has a
/// window (the plan did not converge to its windows).
fn push_children(
    motion: &Motion,
    stack: &mut Vec<Branch>,
    greens: &[Option<(f64, f64)>],
    times: &[f64],
    bound: f64,
) -> Option<usize> {
    let n = motion.signals().len();
    let red: Vec<usize> = (0..n)
        .filter(|&i| !motion.signals()[i].is_green(times[i]))
        .collect();
    let i = red.iter().copied().find(|&i| greens[i].is_none())?;
    let g = &motion.signals()[i];
    let k = g.phase_index(times[i]);
    let near = nearest(g, times[i]);
    let far = if near == k { k + 1 } else { k };
    // the far green fixes signal i alone; the near one (explored first) also fixes every
    // other red crossing to its nearest green, so that a dive reaches a candidate in few
    // plans
    let mut far_greens = greens.to_vec();
    far_greens[i] = Some(motion.green_window(i, far));
    stack.push(Branch {
        greens: far_greens,
        bound,
    });
    let mut near_greens = greens.to_vec();
    near_greens[i] = Some(motion.green_window(i, near));
    for &j in red.iter().filter(|&&j| j != i && greens[j].is_none()) {
        near_greens[j] = Some(motion.green_window(j, nearest(&motion.signals()[j], times[j])));
    }
    stack.push(Branch {
        greens: near_greens,
        bound,
    });
    Some(i)
}

/// Whether a plan crosses every signal on green.
fn all_green(motion: &Motion, times: &[f64]) -> bool {
    motion
        .signals()
        .iter()
        .zip(times)
        .all(|(g, &t)| g.is_green(t))
}

/// The search of the module doc at motion time `tf`.
pub(crate) fn search(
    motion: &Motion,
    grid: &Grid,
    setup: &Setup,
    opts: &PlanOptions,
    least: &Least,
    tf: f64,
) -> Result<(Plan, SignalSearch, Option<Motion>)> {
    let mut s = Search {
        motion,
        grid,
        setup,
        opts,
        tf,
        started: Instant::now(),
        budget: opts.max_signal_plans.max(1),
        plans: 0,
        pruned: 0,
        best: None,
        lower_bound: 0.0,
        last_branched: None,
        complete: true,
        stack: Vec::new(),
    };
    let n = motion.signals().len();
    if tf <= least.time * (1.0 + 1e-6) {
        // at the least final time only the earliest-arrival greens can be met
        let greens: Vec<_> = (0..n)
            .map(|i| Some(motion.green_window(i, least.greens[i])))
            .collect();
        s.stack.push(Branch {
            greens,
            bound: f64::NEG_INFINITY,
        });
    } else if let Some(done) = s.root()? {
        return Ok((done, s.report(), None));
    }
    s.explore()?;
    Ok(s.finish(least))
}

/// The state of one search.
struct Search<'a> {
    motion: &'a Motion,
    grid: &'a Grid,
    setup: &'a Setup,
    opts: &'a PlanOptions,
    tf: f64,
    started: Instant,
    budget: usize,
    plans: usize,
    pruned: usize,
    best: Option<(Plan, Option<Motion>)>,
    lower_bound: f64,
    last_branched: Option<usize>,
    complete: bool,
    stack: Vec<Branch>,
}

impl Search<'_> {
    fn report(&self) -> SignalSearch {
        SignalSearch {
            plans: self.plans,
            pruned: self.pruned,
            complete: self.complete,
            lower_bound: self.lower_bound,
        }
    }

    /// The root (no signal windows: the lower bound), the greens of the dynamic program
    /// ([`choose`]) as the first candidate, then the branches of the root; `Some` when the
    /// root is the answer (infeasible, or every signal already on green).
    fn root(&mut self) -> Result<Option<Plan>> {
        let (motion, grid) = (self.motion, self.grid);
        let none = vec![None; motion.signals().len()];
        let root = solve(motion, grid, self.setup, self.opts, &none, self.tf)?;
        if root.status == PlanStatus::Infeasible {
            self.pruned = 1;
            return Ok(Some(root));
        }
        self.plans += 1;
        let optimal = root.status == PlanStatus::Optimal;
        if optimal {
            self.lower_bound = root.energy;
        }
        let times = crossing_times(motion, grid, &root);
        if optimal && all_green(motion, &times) {
            return Ok(Some(root));
        }
        self.program_candidate(&times)?;
        let bound = if optimal {
            root.energy
        } else {
            f64::NEG_INFINITY
        };
        self.last_branched = push_children(motion, &mut self.stack, &none, &times, bound);
        Ok(None)
    }

    /// The candidate of the dynamic program over the root's crossings `times`, with its holds
    /// at the stops and the start.
    fn program_candidate(&mut self, times: &[f64]) -> Result<()> {
        let (motion, grid) = (self.motion, self.grid);
        let Some(c) = choose::choose(motion, grid, self.setup, times, self.tf) else {
            return Ok(());
        };
        let route = Route {
            stops: (motion.source.stops.iter().zip(&c.stop_holds))
                .map(|(s, h)| Stop {
                    dwell: s.dwell + h,
                    ..*s
                })
                .collect(),
            ..motion.source.clone()
        };
        let held = Motion::held(&route, c.start_hold);
        let greens: Vec<_> = (0..c.greens.len())
            .map(|i| Some(held.green_window(i, c.greens[i])))
            .collect();
        let tf_held = self.tf - (held.total_dwell - motion.total_dwell);
        let p = solve(&held, grid, self.setup, self.opts, &greens, tf_held)?;
        if p.status != PlanStatus::Infeasible {
            self.plans += 1;
            let t = crossing_times(&held, grid, &p);
            if p.status == PlanStatus::Optimal && all_green(&held, &t) {
                self.best = Some((p, Some(held)));
            }
        }
        Ok(())
    }

    /// Depth-first over the stack until it is empty or the budget is spent.
    fn explore(&mut self) -> Result<()> {
        let motion = self.motion;
        while let Some(b) = self.stack.pop() {
            if let Some((best, _)) = &self.best {
                if b.bound >= best.energy - 1e-9 * best.energy.abs() {
                    self.pruned += 1;
                    continue;
                }
            }
            if self.plans >= self.budget {
                self.complete = false;
                break;
            }
            let p = solve(motion, self.grid, self.setup, self.opts, &b.greens, self.tf)?;
            if p.status == PlanStatus::Infeasible {
                self.pruned += 1;
                continue;
            }
            self.plans += 1;
            let optimal = p.status == PlanStatus::Optimal;
            let times = crossing_times(motion, self.grid, &p);
            if all_green(motion, &times) {
                if optimal && self.best.as_ref().is_none_or(|q| p.energy < q.0.energy) {
                    self.best = Some((p, None));
                }
                continue;
            }
            let bound = if optimal { p.energy } else { b.bound };
            match push_children(motion, &mut self.stack, &b.greens, &times, bound) {
                Some(i) => self.last_branched = Some(i),
                None => self.pruned += 1,
            }
        }
        Ok(())
    }

    /// The best candidate, or the `infeasible` plan naming why there is none.
    fn finish(self, least: &Least) -> (Plan, SignalSearch, Option<Motion>) {
        let search = self.report();
        if let Some((plan, used)) = self.best {
            return (plan, search, used);
        }
        let motion = self.motion;
        let which = self.last_branched.map_or_else(String::new, |i| {
            format!(
                " (signal {i} at x = {} m was the last crossed on red)",
                motion.signals()[i].x
            )
        });
        let reason = if self.complete {
            format!(
                "no plan at this final time crosses every signal on green{which}: every \
                 choice of greens is too early or too late; try another final time"
            )
        } else {
            format!(
                "no plan crossing every signal on green was found within maxSignalPlans = \
                 {} plans{which}; raise maxSignalPlans or change the final time",
                self.budget
            )
        };
        let p = Plan::infeasible(
            self.tf + motion.total_dwell,
            least.time + motion.total_dwell,
            Some(reason),
            self.opts.method,
            self.started,
        );
        (p, search, None)
    }
}
