"""The one-dimensional model of a packed bed's vertical mode under the partitioned
coupling (docs/validation/numerics.md, "A fluid step as large as the flow allows"): the
largest modulus of the roots of the exchange-to-exchange recurrence of the bed's velocity v,
above 1 an oscillation that grows.

Over an interval T each grain relaxes (time m/K) toward the fluid velocity the mixture's
continuity gives, -a v_k (a = eps_s/eps_f), pushed by model A's -Vp grad p from the last
exchange. That gradient holds the fluid's inertia, rho eps_f a (v_k - v_{k-1}) / T, and
the drag it balances: with the implicit drag the Darcy resistance of the whole slip,
Ksl (1 + a) v_k, with the explicit one Ksl (v_k + a v_{k-1}). Per grain, Vp Ksl / eps_f =
a K, so in units of K: b = (rho / rho_s) a m / (K T).

    python scripts/bed_mode_model.py [T/(m/K)] [eps_s] [rho_s/rho]     (defaults: case2a_laptop, 6 steps)
"""
import math
import sys

import numpy as np


def largest_root(x: float, eps_s: float, density_ratio: float, implicit: bool) -> float:
    a = eps_s / (1 - eps_s)
    b = a / (density_ratio * x)
    e = math.exp(-x)
    q = 1 - e
    # v_{k+1} = e v_k + q w, w the relaxation target; coefficients of v_k, v_{k-1}, v_{k-2}
    if implicit:
        coef = [e - q * a, -q * (a * (1 + a) + b), q * b]
    else:
        coef = [e - q * a, -q * (a + b), -q * (a * a - b)]
    return float(np.abs(np.roots([1.0, *(-c for c in coef)])).max())


if __name__ == "__main__":
    x, eps_s, ratio = (float(v) for v in (sys.argv[1:] + ["0.233", "0.6", "2.5"][len(sys.argv) - 1:])[:3])
    for name, implicit in (("explicit", False), ("implicit", True)):
        print(f"{name} drag: largest root modulus {largest_root(x, eps_s, ratio, implicit):.3f}")
