#!/usr/bin/env python3
"""The numpy/scipy peer of pivot's large-N local plan (docs/performance.md, planner section).

Reads a formation written by pivot (`PIVOT_PEER_FORMATION=FILE cargo test --release --test
optimiser -- peer_formation`), evaluates the same J as pivot (JGCD eq. 2 with the squares kept,
fuel from eq. 16 corrected, the pulse fraction from eq. 10; docs/model.md, src/sim/cost/),
vectorised with numpy, and minimises it with scipy.optimize.minimize(method="Nelder-Mead") from
the same start (the centre of inverse fuel mass, eq. 17) and the same first simplex. Prints the
time, the evaluations and J, and J at pivot's own optimum (to show it is the same function).

    python3 benches/peer/nelder_mead_peer.py FILE [--objective shifted|paper] [--xatol-rel X]
        [--fatol F] [--repeat R]
"""

import argparse
import math
import time

import numpy as np
from scipy.optimize import minimize


def read_formation(path):
    """The header ("# key = numbers" lines) and the columns x, y, z, mass, max_thrust, fuel, gamma."""
    header = {}
    with open(path) as f:
        for line in f:
            if not line.startswith("#"):
                break
            key, equals, value = line[1:].partition("=")
            if equals:
                header[key.strip()] = [float(v) for v in value.split()]
    return header, np.loadtxt(path, delimiter=",", comments="#", ndmin=2)


class PulseEquation:
    """g(c) = phi^2 / (c^2 (1-c)^2) + phi^4 / (1-c)^4 = K (eq. 10), its minimum c* and the smallest
    root, by the same safeguarded Newton on h = g^(-1/2) as src/sim/profile.rs."""

    def __init__(self, angle):
        self.angle = angle
        p2 = angle * angle
        lo, hi, c = 0.0, 0.5, 0.25
        for _ in range(200):
            f = ((2.0 * (1.0 + p2) * c - 5.0) * c + 4.0) * c - 1.0
            if f < 0.0:
                lo = c
            else:
                hi = c
            newton = c - f / ((6.0 * (1.0 + p2) * c - 10.0) * c + 4.0)
            nxt = newton if lo < newton < hi else 0.5 * (lo + hi)
            done = abs(nxt - c) <= 1e-17 + 1e-16 * c
            c = nxt
            if done:
                break
        self.c_star = c
        m = 1.0 - c
        self.g_star = p2 / (c * c * m * m) + p2 * p2 / (m ** 4)

    def pulse_fraction(self, k):
        """The smallest root of eq. 10 in (0, c*], or None below t_f,min (case 1)."""
        if k < self.g_star * (1.0 - 1e-12):
            return None
        if k <= self.g_star * (1.0 + 1e-12):
            return self.c_star
        p2 = self.angle * self.angle
        target = 1.0 / math.sqrt(k)
        lo, hi = 0.0, self.c_star
        c = min(self.angle * target, self.c_star)
        for _ in range(100):
            m = 1.0 - c
            q = p2 * m * m + p2 * p2 * c * c
            sq = math.sqrt(q)
            num = c * m * m
            h = num / sq
            dh = (m * m - 2.0 * c * m) / sq - num * (-2.0 * p2 * m + 2.0 * p2 * p2 * c) / (2.0 * q * sq)
            f = h - target
            if f == 0.0:
                break
            if f < 0.0:
                lo = c
            else:
                hi = c
            newton = c - f / dh if dh > 0.0 else math.nan
            nxt = newton if lo < newton < hi else 0.5 * (lo + hi)
            done = abs(nxt - c) <= 4.0 * np.finfo(float).eps * c
            c = nxt
            if done:
                break
        return c


class Cost:
    """J at a point of the plane perpendicular to the axis (JGCD eq. 2), numpy over spacecraft."""

    def __init__(self, header, data):
        self.angle = header["angle"][0]
        self.duration = header["duration"][0]
        self.mu = header["mu"][0]
        z = np.array(header["axis"])
        z = z / np.linalg.norm(z)
        pos, mass, thrust = data[:, 0:3], data[:, 3], data[:, 4]
        self.fuel, gamma = data[:, 5], data[:, 6]
        # Any orthonormal basis of the plane gives the same ||d_l|| (eq. 4).
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = helper - z * (z @ helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(z, e1)
        rel = pos - pos.mean(axis=0)
        self.a, self.b = rel @ e1, rel @ e2
        self.weight = mass / thrust  # M_l / tau_l (eq. 5)
        self.burn = gamma * mass
        self.pulse = PulseEquation(self.angle)
        self.evaluations = 0
        # For J - mu H0 (docs/model.md, item 6): S0, g_l = ln f0_l - C0/S0, and H0 itself.
        self.total = self.fuel.sum()
        c0 = self.fuel @ np.log(self.fuel)
        self.slope = np.log(self.fuel) - c0 / self.total
        self.h0 = c0 / self.total - math.log(self.total)

    def start(self):
        """The centre of inverse fuel mass (eq. 17) in plane coordinates."""
        w = 1.0 / self.fuel
        return np.array([w @ self.a / w.sum(), w @ self.b / w.sum()])

    def scale(self):
        return max(np.ptp(self.a), np.ptp(self.b))

    def used(self, x):
        """The fuel each spacecraft burns at x (eq. 16 corrected), or None where infeasible."""
        d = np.hypot(self.a - x[0], self.b - x[1])
        rho = np.max(self.weight * d)  # eq. 5
        r = self.duration * self.duration / rho
        c = self.pulse.pulse_fraction(r * r)  # K of eq. 12
        if c is None:
            return None
        p, m = self.angle, 1.0 - c
        k = (2.0 * p * m + p * p * (1.0 - 4.0 * c / 3.0)) / (self.duration * m * m)
        used = k * self.burn * d
        return None if np.any(self.fuel - used < 0.0) else used

    def paper(self, x):
        """J of eq. 2: sum of squared usages + mu sum p ln p, p = f / sum f."""
        used = self.used(x)
        if used is None:
            return math.inf
        share = (self.fuel - used) / (self.fuel - used).sum()
        with np.errstate(divide="ignore", invalid="ignore"):
            entropy = np.sum(np.where(share > 0.0, share * np.log(share), 0.0))
        return float(used @ used + self.mu * entropy)

    def counted_paper(self, x):
        self.evaluations += 1
        return self.paper(x)

    def __call__(self, x):
        """J - mu H0, the same minimiser, as pivot minimises it: H - H0 = -(1/S) sum u g +
        (1/S0) sum f0 phi(t), t = (U f0 - u S0) / (f0 S), phi(t) = (1 + t) ln(1 + t) - t."""
        self.evaluations += 1
        used = self.used(x)
        if used is None:
            return math.inf
        spent = used.sum()
        left = self.total - spent
        t = (spent * self.fuel - used * self.total) / (self.fuel * left)
        relative = self.fuel @ ((1.0 + t) * np.log1p(t) - t)
        change = relative / self.total - (used @ self.slope) / left
        return float(used @ used + self.mu * change)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("formation")
    parser.add_argument("--xatol-rel", type=float, default=None,
                        help="xatol as a fraction of the formation's size (default: scipy's 1e-4 m)")
    parser.add_argument("--fatol", type=float, default=1e-4, help="scipy's fatol (default 1e-4)")
    parser.add_argument("--repeat", type=int, default=5, help="runs; the median time is printed")
    parser.add_argument("--objective", choices=["shifted", "paper"], default="shifted",
                        help="minimise J - mu H0 as pivot does (default), or eq. 2 as printed "
                             "(cheaper per evaluation, but it resolves J only to ~1e-13 of ln N)")
    args = parser.parse_args()
    header, data = read_formation(args.formation)
    cost = Cost(header, data)
    x0 = cost.start()
    step = 0.1 * cost.scale()  # pivot's first simplex: x0 and a step along each axis
    simplex = np.array([x0, x0 + [step, 0.0], x0 + [0.0, step]])
    options = {"initial_simplex": simplex, "fatol": args.fatol, "maxfev": 100_000}
    options["xatol"] = 1e-4 if args.xatol_rel is None else args.xatol_rel * cost.scale()
    objective = cost if args.objective == "shifted" else cost.counted_paper
    times = []
    for _ in range(args.repeat):
        cost.evaluations = 0
        begin = time.perf_counter()
        result = minimize(objective, x0, method="Nelder-Mead", options=options)
        times.append(time.perf_counter() - begin)
    evaluations = cost.evaluations
    begin = time.perf_counter()
    for _ in range(20):
        objective(result.x)
    per_eval = (time.perf_counter() - begin) / 20
    shifted = cost(result.x)
    print(f"N = {len(data)}, minimising {args.objective}, xatol = {options['xatol']:.3g} m, "
          f"fatol = {args.fatol:.3g}")
    print(f"peer: median {1e3 * float(np.median(times)):.2f} ms over {args.repeat} runs "
          f"(min {1e3 * min(times):.2f}), {evaluations} evaluations ({1e6 * per_eval:.1f} us "
          f"each), J = {cost.paper(result.x):.17g}, J - mu H0 = {shifted:.17g} "
          f"at {result.x[0]:.12f}, {result.x[1]:.12f}")
    if "pivot_point" in header:
        at_pivot = np.array(header["pivot_point"])
        j_pivot, j_here = header["pivot_cost"][0], cost.paper(at_pivot)
        print(f"pivot: J = {j_pivot:.17g} at {at_pivot[0]:.12f}, {at_pivot[1]:.12f}, "
              f"{int(header['pivot_evaluations'][0])} evaluations")
        print(f"at pivot's point: J = {j_here:.17g} here (relative difference from pivot's "
              f"{abs(j_here - j_pivot) / abs(j_pivot):.1e}), J - mu H0 = {cost(at_pivot):.17g}; "
              f"the peer's J - mu H0 minus pivot's: {shifted - cost(at_pivot):.3e}, "
              f"{np.hypot(*(result.x - at_pivot)):.3e} m apart")


if __name__ == "__main__":
    main()
