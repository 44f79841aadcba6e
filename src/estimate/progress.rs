//! Progress of a fit, reported as `(done, total)` steps to an optional callback.
//!
//! A step is a unit of the fit's work whose count is known before it starts: in the held-out
//! selection one candidate fit or one fold's held-out simulation, then the refit of the chosen
//! structure; in a fit without held-out selection one structure fitted. A path of candidates
//! that stops early (the descent ends before every term was removed) skips its remaining steps,
//! so `done` may jump; it never decreases, never exceeds `total`, and the last report is
//! `(total, total)`, made once, when the fit has its result. An error ends the fit without it.

/// The fit's progress counter: `done` of `total` steps, told to `report` on each change.
pub struct Progress<'a> {
    done: usize,
    total: usize,
    report: Option<&'a mut dyn FnMut(usize, usize)>,
}

impl<'a> Progress<'a> {
    /// A counter that tells `report` (none: nobody is told).
    pub fn new(report: Option<&'a mut dyn FnMut(usize, usize)>) -> Self {
        Progress {
            done: 0,
            total: 1,
            report,
        }
    }

    /// Sets the number of steps (at least 1); reports `(0, total)` when nothing is done yet.
    pub fn plan(&mut self, total: usize) {
        self.total = total.max(1).max(self.done + 1);
        if self.done == 0 {
            self.tell();
        }
    }

    /// Steps done so far.
    pub fn done(&self) -> usize {
        self.done
    }

    /// One step done (never beyond `total − 1`: the last step is [`Progress::finish`]'s).
    pub fn step(&mut self) {
        self.advance_to(self.done + 1);
    }

    /// Steps up to `done` are done (skipped work counts as done); never moves back, never
    /// reaches `total`.
    pub fn advance_to(&mut self, done: usize) {
        let done = done.min(self.total - 1);
        if done > self.done {
            self.done = done;
            self.tell();
        }
    }

    /// The fit has its result: `(total, total)`.
    pub fn finish(&mut self) {
        if self.done < self.total {
            self.done = self.total;
            self.tell();
        }
    }

    fn tell(&mut self) {
        if let Some(f) = self.report.as_mut() {
            f(self.done, self.total);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_monotone_capped_and_end_at_total_once() {
        let mut seen = Vec::new();
        let mut f = |d: usize, t: usize| seen.push((d, t));
        let mut p = Progress::new(Some(&mut f));
        p.plan(5);
        p.step();
        p.advance_to(3);
        p.advance_to(2); // never back
        p.step();
        p.step(); // capped below total
        p.finish();
        p.finish(); // once
        assert_eq!(seen, vec![(0, 5), (1, 5), (3, 5), (4, 5), (5, 5)]);
    }
}
