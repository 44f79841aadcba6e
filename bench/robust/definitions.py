"""Independent check (numpy/scipy) of the paper's section 4 study definitions (issue 5).

Recomputes, without ecodrive, the least 10-90 % rise time of the LQ state feedback
u = -K x + K_r r on G(s) = 1/(s(1+s)(1+tau s)) sampled at h = 0.1 (ZOH), with stage cost
x1^2 + Q_u u^2, searching Q_u from 1e3 down until a margin is first violated, for:

* ``input-T``: M_S = max|1/(1+L)| <= 1.7 and M_T = max|L/(1+L)| <= 1.3 with the loop
  L = K (zI - A)^-1 B broken at the plant input (the paper's and ecodrive's definition);
* ``Gry-T``: the same M_S, but the 1.3 bound on max|G_ry| (the servo response) instead.

The design model is either the exact 2-state plant (tau = 0) or a least-squares ARX fit
(n = 1 per state) from closed-loop data with gain [1, 1] and white exploration noise of the
given standard deviation, as in the paper's model-based design. Frequencies: 4000 points up to
the Nyquist frequency pi/h.

Usage: python3 bench/robust/definitions.py [sigma] [transitions] [seed]
(defaults 1.0, 5000, 1). Needs numpy and scipy (not part of `make test`).
"""
import sys

import numpy as np
import scipy.linalg as sl

H = 0.1
W = np.linspace(1e-4, np.pi / H, 4000)
Z = np.exp(1j * W * H)


def plant(tau):
    if tau == 0:
        ac, bc = np.array([[0, 1], [0, -1.0]]), np.array([[0], [1.0]])
    else:
        ac = np.array([[0, 1, 0], [0, -1, 1], [0, 0, -1 / tau]])
        bc = np.array([[0], [0], [1 / tau]])
    n = ac.shape[0]
    m = np.zeros((n + 1, n + 1))
    m[:n, :n], m[:n, n:] = ac, bc
    e = sl.expm(m * H)
    return e[:n, :n], e[:n, n:]


def freq(a, b, c):
    lam, v = np.linalg.eig(a)
    cb, bb = (c @ v)[0], (np.linalg.inv(v) @ b)[:, 0]
    return (cb * bb / (Z[:, None] - lam[None, :])).sum(1)


def dlqr(a, b, qu):
    x = sl.solve_discrete_are(a, b, np.diag([1.0, 0.0]), np.array([[qu]]))
    return np.linalg.solve(qu + b.T @ x @ b, b.T @ x @ a)


def evaluate(a, b, k2):
    n = a.shape[0]
    k = np.zeros((1, n))
    k[0, :2] = k2
    c = np.zeros((1, n))
    c[0, 0] = 1
    acl = a - b @ k
    if max(abs(np.linalg.eigvals(acl))) >= 1:
        return None
    kr = 1 / (c @ np.linalg.solve(np.eye(n) - acl, b))[0, 0]
    x, y = np.zeros((n, 1)), []
    for _ in range(3000):
        y.append((c @ x)[0, 0])
        x = acl @ x + b * kr
    y = np.array(y)

    def cross(level):
        i = np.argmax(y >= level * y[-1])
        return (i - 1) + (level * y[-1] - y[i - 1]) / (y[i] - y[i - 1])

    loop = freq(a, b, k)
    return {
        "tr": (cross(0.9) - cross(0.1)) * H,
        "MS": abs(1 / (1 + loop)).max(),
        "MT": abs(loop / (1 + loop)).max(),
        "Gry": abs(freq(acl, b, c) * kr).max(),
    }


def fit(a, b, sigma, n_data, seed):
    rng = np.random.default_rng(seed)
    n = a.shape[0]
    k0 = np.zeros((1, n))
    k0[0, :2] = [1.0, 1.0]
    x, rows, targets = np.zeros((n, 1)), [], []
    for _ in range(n_data):
        u = (-k0 @ x)[0, 0] + rng.normal() * sigma
        xn = a @ x + b * u
        rows.append([x[0, 0], x[1, 0], u])
        targets.append(xn[:2, 0])
        x = xn
    th = np.linalg.lstsq(np.array(rows), np.array(targets), rcond=None)[0].T
    return th[:, :2], th[:, 2:]


def least_rise_time(a, b, am, bm, bound):
    best = None
    for qu in np.logspace(3, -7, 300):
        r = evaluate(a, b, dlqr(am, bm, qu))
        if r is None or r["MS"] > 1.7 or r[bound] > 1.3:
            break
        best = dict(r, Qu=qu)
    return best


def main():
    sigma = float(sys.argv[1]) if len(sys.argv) > 1 else 1.0
    n_data = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    paper = {0.2: 2.15, 0.1: 1.11, 0.05: 0.64, 0.02: 0.46, 0.01: 0.31, 0.0: 0.22}
    for tau, tr_paper in paper.items():
        a, b = plant(tau)
        am, bm = fit(a, b, sigma, n_data, seed)
        cells = []
        for bound, label in (("MT", "input-T"), ("Gry", "Gry-T")):
            r = least_rise_time(a, b, am, bm, bound)
            cells.append(
                f"{label}: t_r {r['tr']:.3f} (Q_u {r['Qu']:.2g}, M_S {r['MS']:.2f}, "
                f"M_T {r['MT']:.2f})"
                if r
                else f"{label}: none"
            )
        print(f"tau {tau:<5} paper {tr_paper:<5} " + " | ".join(cells), flush=True)


if __name__ == "__main__":
    main()
