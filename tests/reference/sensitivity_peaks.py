"""Independent M_S / M_T check values for tests/robust.rs (numpy + scipy only).

Regenerate:  pip install numpy scipy && python3 tests/reference/sensitivity_peaks.py
It prints the values quoted in tests/robust.rs (and saved in sensitivity_peaks.txt).

Plant G(s) = 1/(s(1+s)(1+tau s)), realisation x1' = x2, x2' = -x2 + x3, tau x3' = -x3 + u,
ZOH at h = 0.1 via scipy.linalg.expm of [[A, B], [0, 0]] h. Loop L(z) = K (zI - A)^-1 B with
K = [k1, k2, 0]; S = 1/(1+L), T = L/(1+L); peaks over 0 < w <= pi/h on 200 000 log-spaced
points, refined by bounded scalar minimisation around the grid maximum.
"""
import numpy as np
import scipy.linalg as sl
from scipy.optimize import minimize_scalar

H = 0.1


def plant(tau):
    a = np.array([[0, 1, 0], [0, -1, 1], [0, 0, -1 / tau]], float)
    b = np.array([[0], [0], [1 / tau]], float)
    m = np.zeros((4, 4))
    m[:3, :3] = a
    m[:3, 3:] = b
    e = sl.expm(m * H)
    return e[:3, :3], e[:3, 3:]


def peaks(tau, k1, k2):
    a, b = plant(tau)
    k = np.array([[k1, k2, 0.0]])

    def loop(w):
        z = np.exp(1j * w * H)
        return (k @ np.linalg.solve(z * np.eye(3) - a, b))[0, 0]

    s = lambda w: abs(1 / (1 + loop(w)))
    t = lambda w: abs(loop(w) / (1 + loop(w)))
    wmax = np.pi / H
    grid = np.logspace(-4, np.log10(wmax), 200_000)
    out = []
    for f in (s, t):
        vals = np.array([f(w) for w in grid])
        i = int(vals.argmax())
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
        r = minimize_scalar(lambda w: -f(w), bounds=(lo, hi), method="bounded",
                            options={"xatol": 1e-12})
        out.append(max(vals[i], -r.fun))
    return out


for tau, k1, k2 in [(0.1, 2.0, 1.5), (0.05, 10.0, 3.0)]:
    ms, mt = peaks(tau, k1, k2)
    print(f"tau={tau} K=[{k1}, {k2}, 0]: Ms={ms:.9f} Mt={mt:.9f}")
