//! The quadratic model of one SQP iteration: the objective's gradient and the Hessian B of the
//! Lagrangian, tridiagonal and positive semidefinite.

use super::relations::{Jet, KINDS};
use super::sqp::Sqp;

/// The SQP's linearisation at the iterate v.
pub(super) struct Linearisation {
    /// Values and derivatives of every transition at v.
    pub jets: Vec<Jet>,
    /// ∇f / fscale.
    pub grad: Vec<f64>,
    /// Diagonal of B.
    pub hd: Vec<f64>,
    /// B(k, k + 1).
    pub ho: Vec<f64>,
    /// Regularisation added to B's diagonal in the QP.
    pub reg: f64,
    /// Gradient of the time row Σ Δx_k/(v_k T_f) − 1 (empty without a final time).
    pub tgrad: Vec<f64>,
    /// Value of the time row at v (0 without a final time).
    pub tval: f64,
    /// Normalised constraint values g[j·KINDS + c] at v.
    pub gv: Vec<f64>,
}

impl Sqp<'_, '_> {
    /// Linearises at the current iterate: B = ∇²f/fscale + Σ λ_i ∇²g_i (each transition's 2×2
    /// block projected onto the PSD cone) plus λ_t ∇² of the time row.
    pub(super) fn linearise(&self) -> Linearisation {
        let p = self.problem;
        let n = p.n();
        let jets: Vec<Jet> = (0..p.transitions())
            .map(|j| p.jet(j, &self.v, &self.bounds))
            .collect();
        let mut grad = vec![0.0; n];
        let mut hd = vec![0.0; n];
        let mut ho = vec![0.0; n];
        for (j, jet) in jets.iter().enumerate() {
            let (_, ip, iq) = p.transition(j);
            let h = self.lagrangian_block(jet, &self.lambda[j * KINDS..(j + 1) * KINDS]);
            if let Some(i) = ip {
                grad[i] += jet.grad[0][0] / self.fscale;
            }
            if let Some(i) = iq {
                grad[i] += jet.grad[0][1] / self.fscale;
            }
            match (ip, iq) {
                (Some(i), Some(k)) => {
                    let [a, bq, c] = psd2(h[0], h[1], h[2]);
                    hd[i] += a;
                    ho[i] += bq;
                    hd[k] += c;
                }
                (Some(i), None) => hd[i] += h[0].max(0.0),
                (None, Some(k)) => hd[k] += h[2].max(0.0),
                (None, None) => {}
            }
        }
        let (tgrad, tval) = self.time_row(&mut hd);
        let mean_diag = hd.iter().sum::<f64>() / n as f64;
        let s = &self.settings;
        let reg = s.regularisation * mean_diag.abs() + s.regularisation_floor;
        let gv = jets
            .iter()
            .flat_map(|jet| (0..KINDS).map(move |c| jet.val[1 + c]))
            .collect();
        Linearisation {
            jets,
            grad,
            hd,
            ho,
            reg,
            tgrad,
            tval,
            gv,
        }
    }

    /// The (pp, pq, qq) Hessian block of the Lagrangian on one transition: the objective's
    /// over fscale plus the multipliers `lambda` (one per constraint kind) times the rows'.
    fn lagrangian_block(&self, jet: &Jet, lambda: &[f64]) -> [f64; 3] {
        let mut h = [
            jet.hess[0][0] / self.fscale,
            jet.hess[0][1] / self.fscale,
            jet.hess[0][2] / self.fscale,
        ];
        for (c, &l) in lambda.iter().enumerate() {
            for (ht, jt) in h.iter_mut().zip(&jet.hess[1 + c]) {
                *ht += l * jt;
            }
        }
        h
    }

    /// The time row Σ Δx_k/(v_k T_f) − 1 ≤ 0: its gradient and value, with λ_t times its
    /// (diagonal) Hessian 2Δx_k/(v_k³ T_f) added to `hd`. Without a final time: no row.
    fn time_row(&self, hd: &mut [f64]) -> (Vec<f64>, f64) {
        let p = self.problem;
        let Some(tf) = p.final_time else {
            return (Vec::new(), 0.0);
        };
        let (v, dx) = (&self.v, &p.grid.dx);
        let tgrad = (0..v.len()).map(|k| -dx[k] / (v[k] * v[k] * tf)).collect();
        let tval = p.time(v) / tf - 1.0;
        for k in 0..v.len() {
            hd[k] += self.lambda_t * 2.0 * dx[k] / (v[k].powi(3) * tf);
        }
        (tgrad, tval)
    }
}

/// Projects the symmetric 2×2 matrix [[a, b], [b, c]] onto the PSD cone (eigenvalues clipped
/// at 0); returns (a, b, c) of the projection.
fn psd2(a: f64, b: f64, c: f64) -> [f64; 3] {
    let tr = 0.5 * (a + c);
    let r = (0.25 * (a - c) * (a - c) + b * b).sqrt();
    let (l1, l2) = (tr + r, tr - r);
    if l2 >= 0.0 {
        return [a, b, c];
    }
    if l1 <= 0.0 {
        return [0.0, 0.0, 0.0];
    }
    // eigenvector of l1: (b, l1 − a) or (l1 − c, b)
    let (mut x, mut y) = (b, l1 - a);
    if x.abs() + y.abs() < 1e-300 {
        (x, y) = (l1 - c, b);
    }
    let nrm = (x * x + y * y).sqrt();
    if nrm == 0.0 || !nrm.is_finite() {
        return [a.max(0.0), 0.0, c.max(0.0)];
    }
    let (x, y) = (x / nrm, y / nrm);
    [l1 * x * x, l1 * x * y, l1 * y * y]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psd_projection_clips_negative_eigenvalues() {
        let [a, b, c] = psd2(1.0, 2.0, 1.0); // eigenvalues 3, −1
        assert!((a - 1.5).abs() < 1e-12 && (b - 1.5).abs() < 1e-12 && (c - 1.5).abs() < 1e-12);
        assert_eq!(psd2(2.0, 0.0, 3.0), [2.0, 0.0, 3.0]);
        assert_eq!(psd2(-1.0, 0.0, -3.0), [0.0, 0.0, 0.0]);
    }
}
