#!/usr/bin/env python3
"""The numpy peer of one closed-loop run of `pivot montecarlo` (docs/montecarlo.md).

Reads the plan pivot makes for a scene (`PIVOT plan SCENE --json`: rotation point, axis, the
bang-off-bang profile) and the scene itself (spacecraft with their [defaults], [simulation] steps
and gains, [dispersions], [environment]), and flies the plan in closed loop in plain Python +
numpy, vectorised over the spacecraft only: the model and the work of src/sim/engine/
(RotationRun with tracking, as src/sim/closed_loop.rs and src/sim/montecarlo fly it). Fixed-step
classical RK4 on the steps of `phase_grid` (each phase of the profile in whole steps, phi'' held
at the phase's value); the state is the template point p (integrated, p' = w x (p - r_R)), the
true position r, velocity v and fuel f of each spacecraft, about the fixed rotation point. Per
stage: the reference v_ref = w x (p - r_R), a_ref = dw x (p - r_R) + w x (v_ref - v_R); the PD
law u = M_planned (a_ref + k_p (p - r_meas) + k_d (v_ref - v_meas)) with k_p = (20/t_f)^2,
k_d = 2 (20/t_f) (`PdGains::tracking`), saturated at tau; no thrust once the tank is empty; the
delivered thrust (scale, then the misalignment rotation) on the true mass; the fuel rate
-gamma burn_rate (1 + burn error) |T| with JGCD's axial + radial + transverse norm (ACC: 2-norm).
After each step a tank that went below zero is emptied and its time interpolated, and the largest
distance |r - p| is kept. The navigation noise is drawn once per RK4 step and spacecraft and held
over the step's four stages (here drawn for the whole run at its start, numpy's way).

The errors of a run come from np.random.default_rng(seed + run), normal truncated at 4 sigma (or
uniform with the same sigma): they do not reproduce pivot's draws, only their distribution.

First, and alone with --nominal, it flies the run with every dispersion zero and compares the
fuel used per spacecraft with pivot's nominal closed loops: `PIVOT simulate SCENE --json FILE`
(free space, the scalar engine) and the `nominal` record of `PIVOT montecarlo SCENE --runs 1
--json` (the scene's dynamics); with the same RK4 steps and model they agree to the bit.
Then it times --repeat dispersed runs, and in the same minutes `pivot montecarlo SCENE --runs N
--json` at RAYON_NUM_THREADS=1 and 2, alternating Python and pivot --rounds
times, and prints the seconds per run and the ratios. Per core: Python's CPU seconds per run over
pivot's at 1 thread; whole machine: Python's wall seconds per run (one process: numpy does not
thread arrays of a few spacecraft) over pivot's wall per run at 2 threads. pivot's times include
its start, the plan and its two nominal runs (together about 0.04 s, under 1 % of 2000 runs).

A Python with numpy (3.11+ for tomllib), e.g. `python3 -m venv .venv-peer &&
.venv-peer/bin/pip install numpy`, then:

    .venv-peer/bin/python benches/peer/closed_loop_peer.py [SCENE] [--pivot PATH] [--repeat R] [--nominal]
        [--pivot-runs N] [--rounds K] [--seed S]
"""

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
import tomllib

import numpy as np

TRUNCATION = 4.0  # a normal draw beyond 4 sigma is drawn again (src/sim/dispersion.rs)
MU_EARTH = 3.986004418e14  # m^3/s^2, for [environment] orbit_radius
DEFAULT_STEPS = 20_000  # engine::Integration::default


# ----------------------------------------------------------------------------------------------
# Inputs: the plan pivot makes and the scene's own tables.

def read_plan(pivot, scene):
    out = subprocess.run([pivot, "plan", scene, "--json"], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def read_scene(scene):
    with open(scene, "rb") as f:
        return tomllib.load(f)


class Setup:
    """What one run needs: the spacecraft as planned, the rotation, the profile, the gains."""

    def __init__(self, plan, raw):
        if plan["model"] == "acc-dynamic":
            sys.exit("the peer flies a fixed rotation point only (jgcd, acc-fixed)")
        if len(plan["rotations"]) != 1:
            sys.exit("the peer flies scenes of one rotation only")
        if "random_spacecraft" in raw:
            sys.exit("the peer reads listed [[spacecraft]] only")
        rot = plan["rotations"][0]
        defaults = raw.get("defaults", {})

        def field(sc, key, default=None):
            value = sc.get(key, defaults.get(key, default))
            if value is None:
                sys.exit(f"spacecraft {sc.get('name')}: no {key}")
            return float(value)

        listed = raw["spacecraft"]
        self.names = [sc["name"] for sc in listed]
        assert self.names == [s["name"] for s in plan["spacecraft"]], "plan and scene disagree"
        self.position = np.array([[float(c) for c in sc["position"]] for sc in listed])
        self.mass = np.array([field(sc, "mass") for sc in listed])
        self.max_thrust = np.array([field(sc, "max_thrust") for sc in listed])
        self.gamma = np.array([field(sc, "gamma") for sc in listed])
        self.fuel = np.array([field(sc, "fuel") for sc in listed])
        self.burn_rate = np.array([field(sc, "burn_rate", 1.0) for sc in listed])
        self.n = len(listed)

        self.point = np.array(rot["rotation_point"], dtype=float)
        z = np.array(rot["axis"], dtype=float)
        self.z = z / np.linalg.norm(z)
        self.angle = math.radians(rot["angle_deg"])
        self.duration = float(rot["duration"])
        self.pulse_width = float(rot["pulse_width"])
        # The profile's phi'' as pivot computed it (angle / (t_w (t_f - t_w))), to the bit.
        self.accel = float(rot["angular_acceleration"])
        self.euclidean = plan["model"] != "jgcd"
        # The planned end: the start rotated rigidly about the point (plan.rs, fixed_flight).
        turn = rotation_matrix(self.z, self.angle)
        self.planned_end = self.point + (self.position - self.point) @ turn.T

        simulation = raw.get("simulation", {})
        self.steps = int(simulation.get("steps", DEFAULT_STEPS))
        omega = 20.0 / self.duration  # PdGains::tracking: critically damped, 20 rad per maneuver
        self.kp = float(simulation.get("tracking_kp", omega * omega))
        self.kd = float(simulation.get("tracking_kd", 2.0 * omega))

        env = raw.get("environment", {})
        self.mean_motion = None
        if env.get("dynamics", "free") == "hill":
            if "mean_motion" in env:
                self.mean_motion = float(env["mean_motion"])
            else:
                r = float(env["orbit_radius"])
                self.mean_motion = math.sqrt(MU_EARTH / (r * r * r))

        d = raw.get("dispersions", {})
        self.sigma = {k: float(d.get(k, 0.0)) for k in (
            "thrust_scale", "thrust_misalignment_deg", "mass", "fuel", "burn_rate",
            "position_noise", "velocity_noise", "initial_position", "initial_velocity")}
        self.distribution = d.get("distribution", "normal")
        self.seed = int(d.get("seed", 0))

    # The bang-off-bang profile (src/sim/profile.rs).
    def rate_at(self, t):
        a, tw, tf = self.accel, self.pulse_width, self.duration
        t = min(max(t, 0.0), tf)
        if t <= tw:
            return a * t
        if t <= tf - tw:
            return a * tw
        return a * (tf - t)

    def acceleration_at(self, t):
        tw, tf = self.pulse_width, self.duration
        if not 0.0 <= t < tf:
            return 0.0
        if t < tw:
            return self.accel
        if t < tf - tw:
            return 0.0
        return -self.accel

    def phase_grid(self):
        """[(t_start, t_end, steps)] per phase: steps in proportion to its length, at least 1."""
        tw, tf = self.pulse_width, self.duration
        steps = max(self.steps, 3)
        bounds = [0.0, tw, tf - tw, tf]
        grid = []
        for a, b in zip(bounds, bounds[1:]):
            if b - a <= 0.0:
                continue
            # Rust's f64::round rounds half away from zero.
            grid.append((a, b, max(int(math.floor(steps * (b - a) / tf + 0.5)), 1)))
        return grid


def rotation_matrix(axis, angle):
    """Rodrigues: the rotation by `angle` about the unit `axis` (Rotation3::from_axis_angle)."""
    k = skew(axis)
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def skew(w):
    """[w]x: skew(w) @ x = w x x, so that (n, 3) @ skew(w).T is w x each row."""
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


# ----------------------------------------------------------------------------------------------
# The errors of one run (src/sim/dispersion.rs, draw_run), from numpy's generator.

class Draws:
    def __init__(self, rng, distribution):
        self.rng, self.uniform = rng, distribution == "uniform"

    def standard(self, shape):
        if self.uniform:
            return (2.0 * self.rng.random(shape) - 1.0) * math.sqrt(3.0)
        x = self.rng.standard_normal(shape)
        bad = np.abs(x) > TRUNCATION
        while bad.any():
            x[bad] = self.rng.standard_normal(int(bad.sum()))
            bad = np.abs(x) > TRUNCATION
        return x


class Errors:
    """Truth per spacecraft, the true start, the navigation noise of every step."""

    def __init__(self, s, run, nominal, steps_total):
        n = s.n
        if nominal:
            self.thrust_scale = np.ones(n)
            self.misalignment = None
            self.mass = s.mass.copy()
            self.fuel0 = s.fuel.copy()
            self.burn = s.burn_rate.copy()
            self.position0 = s.position.copy()
            self.velocity0 = np.zeros((n, 3))
            self.noise = None
            return
        sg = s.sigma
        d = Draws(np.random.default_rng(s.seed + run), s.distribution)
        self.thrust_scale = 1.0 + sg["thrust_scale"] * d.standard(n)
        # Misalignment: axis uniform on the sphere, angle misalignment_deg x.
        zc = 2.0 * d.rng.random(n) - 1.0
        lon = 2.0 * math.pi * d.rng.random(n)
        sz = np.sqrt(np.maximum(1.0 - zc * zc, 0.0))
        axes = np.stack([sz * np.cos(lon), sz * np.sin(lon), zc], axis=1)
        angles = np.radians(sg["thrust_misalignment_deg"] * d.standard(n))
        self.misalignment = None
        if np.any(angles != 0.0):
            self.misalignment = np.array([rotation_matrix(a, g) for a, g in zip(axes, angles)])
        self.mass = s.mass * (1.0 + sg["mass"] * d.standard(n))
        self.fuel0 = s.fuel * (1.0 + sg["fuel"] * d.standard(n))
        self.burn = s.burn_rate * (1.0 + sg["burn_rate"] * d.standard(n))
        self.position0 = s.position + sg["initial_position"] * d.standard((n, 3))
        self.velocity0 = sg["initial_velocity"] * d.standard((n, 3))
        self.noise = None
        if sg["position_noise"] > 0.0 or sg["velocity_noise"] > 0.0:
            # One (position, velocity) draw per spacecraft and RK4 step, held over its stages.
            self.noise = d.standard((steps_total, 2, n, 3))
            self.noise[:, 0] *= sg["position_noise"]
            self.noise[:, 1] *= sg["velocity_noise"]


# ----------------------------------------------------------------------------------------------
# The closed loop (src/sim/engine/, RotationRun::run_into with tracking and truth).

def fly(s, e):
    """One run: returns (fuel initial, fuel used, final positions, worst tracking, dry times)."""
    n = s.n
    z, r_r = s.z, s.point
    v_r = np.zeros(3)  # the fixed point does not move
    kz = skew(z)
    mass_planned, tau = s.mass, s.max_thrust
    scale_col = e.thrust_scale[:, None]
    mis = e.misalignment
    mass_true = e.mass[:, None]
    burn = s.gamma * e.burn
    kp, kd = s.kp, s.kd
    hill = s.mean_motion
    euclidean = s.euclidean

    def derivative(t, dw_scalar, p, r, v, f, dr, dv):
        """(p', r', v', f') at one RK4 stage; dr, dv: the step's navigation noise (or None)."""
        w = z * s.rate_at(t)
        dw = z * dw_scalar
        kw, kdw = skew(w), skew(dw)
        rel = p - r_r
        v_ref = rel @ kw.T
        a_ref = rel @ kdw.T + (v_ref - v_r) @ kw.T
        empty = f <= 0.0
        rm, vm = (r, v) if dr is None else (r + dr, v + dv)
        u = (a_ref + (p - rm) * kp + (v_ref - vm) * kd) * mass_planned[:, None]
        norm = np.sqrt(np.einsum("ij,ij->i", u, u))
        over = norm > tau
        if over.any():
            u[over] *= (tau[over] / norm[over])[:, None]
        if empty.any():
            u[empty] = 0.0
        # The dynamics see the delivered thrust and the true mass.
        u = u * scale_col
        if mis is not None:
            u = np.einsum("ijk,ik->ij", mis, u)
        acc = u / mass_true
        if hill is not None:
            n2 = hill * hill
            acc = acc + np.stack([3.0 * n2 * r[:, 0] + 2.0 * hill * v[:, 1],
                                  -2.0 * hill * v[:, 0], -n2 * r[:, 2]], axis=1)
        # Fuel rate (eq. 1): JGCD |T_a| + |T_r| + |T_t| about the axis at the true position.
        if euclidean:
            tn = np.sqrt(np.einsum("ij,ij->i", u, u))
        else:
            rel_true = r - r_r
            axial = u @ z
            dvec = rel_true - np.outer(rel_true @ z, z)
            dn = np.sqrt(np.einsum("ij,ij->i", dvec, dvec))
            rest = u - np.outer(axial, z)
            on_axis = dn <= 0.0
            radial_dir = dvec / np.where(on_axis, 1.0, dn)[:, None]
            radial = np.einsum("ij,ij->i", rest, radial_dir)
            transverse = np.einsum("ij,ij->i", rest, radial_dir @ kz.T)
            tn = np.abs(axial) + np.abs(radial) + np.abs(transverse)
            if on_axis.any():
                tn[on_axis] = (np.abs(axial) + np.sqrt(np.einsum("ij,ij->i", rest, rest)))[on_axis]
        fdot = np.where(empty, 0.0, -burn * tn)
        return v_ref, v, acc, fdot

    p = s.position.copy()  # the template starts at the plan's positions
    r = e.position0.copy()
    v = e.velocity0.copy()
    f = e.fuel0.copy()
    was_dry = f <= 0.0
    dry_at = [None] * n
    worst = np.zeros(n)
    step_index = 0
    for a, b, steps in s.phase_grid():
        dt = (b - a) / steps
        half, sixth = 0.5 * dt, dt / 6.0
        dw = s.acceleration_at(0.5 * (a + b))  # phi'' of this phase, held to its end
        for k in range(steps):
            t = a + k * dt
            if e.noise is None:
                dr = dv = None
            else:
                dr, dv = e.noise[step_index]
            before = f.copy()
            k1 = derivative(t, dw, p, r, v, f, dr, dv)
            k2 = derivative(t + 0.5 * dt, dw, p + half * k1[0], r + half * k1[1],
                            v + half * k1[2], f + half * k1[3], dr, dv)
            k3 = derivative(t + 0.5 * dt, dw, p + half * k2[0], r + half * k2[1],
                            v + half * k2[2], f + half * k2[3], dr, dv)
            k4 = derivative(t + dt, dw, p + dt * k3[0], r + dt * k3[1], v + dt * k3[2],
                            f + dt * k3[3], dr, dv)
            p = p + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
            r = r + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
            v = v + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
            f = f + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
            # record_dry: a tank that ran out in this step is emptied, its time interpolated.
            newly = ~was_dry & (f <= 0.0)
            if newly.any():
                for i in np.flatnonzero(newly):
                    frac = before[i] / (before[i] - f[i]) if before[i] > f[i] else 1.0
                    dry_at[i] = t + frac * dt
                f[newly] = 0.0
                was_dry |= newly
            worst = np.maximum(worst, np.sqrt(np.einsum("ij,ij->i", r - p, r - p)))
            step_index += 1
    f_end = np.maximum(f, 0.0)
    return e.fuel0, e.fuel0 - f_end, r, worst, dry_at


def attitude_error_deg(planned, actual):
    """Kabsch: the angle of the best-fit proper rotation of planned onto actual (about centroids)."""
    p = planned - planned.mean(axis=0)
    q = actual - actual.mean(axis=0)
    u, sv, vt = np.linalg.svd(p.T @ q)
    d = np.sign(np.linalg.det(vt.T @ u.T))
    fix = np.eye(3)
    fix[np.argmin(sv), np.argmin(sv)] = d
    rot = vt.T @ fix @ u.T
    skew_part = np.array([rot[2, 1] - rot[1, 2], rot[0, 2] - rot[2, 0], rot[1, 0] - rot[0, 1]])
    return math.degrees(math.atan2(0.5 * np.linalg.norm(skew_part), 0.5 * (np.trace(rot) - 1.0)))


def one_run(s, run, nominal):
    """A whole run as pivot's fly_run does it: draw the errors, fly, record."""
    steps_total = sum(st for _, _, st in s.phase_grid())
    e = Errors(s, run, nominal, steps_total)
    fuel0, used, r_end, worst, dry_at = fly(s, e)
    return {
        "fuel_initial": fuel0,
        "fuel_used": used,
        "fuel_used_total": float(used.sum()),
        "final_attitude_error_deg": attitude_error_deg(s.planned_end, r_end),
        "final_position_error": np.linalg.norm(r_end - s.planned_end, axis=1),
        "max_tracking_error": worst,
        "dry_at": dry_at,
    }


# ----------------------------------------------------------------------------------------------
# The nominal check and the timings.

def nominal_check(pivot, scene, s):
    """The peer's run with every dispersion zero against pivot's two nominal closed loops:
    `pivot simulate` (free space, the scalar engine) and the `nominal` record of
    `pivot montecarlo` (the scene's dynamics)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "simulate.json")
        subprocess.run([pivot, "simulate", scene, "--json", out], check=True,
                       capture_output=True)
        with open(out) as f:
            sim = json.load(f)
    mc = json.loads(subprocess.run([pivot, "montecarlo", scene, "--runs", "1", "--json"],
                                   check=True, capture_output=True, text=True).stdout)["nominal"]
    begin = time.perf_counter()
    mine = one_run(s, 0, nominal=True)
    took = time.perf_counter() - begin
    ours = mine["fuel_used"]
    columns = [("pivot montecarlo nominal", np.array(mc["fuel_used"]))]
    if s.mean_motion is None:  # pivot simulate flies free space only
        columns.insert(0, ("pivot simulate", np.array([sc["fuel_used"] for sc in sim["spacecraft"]])))
    print(f"nominal closed loop ({took:.2f} s here), fuel used per spacecraft (kg), and the "
          f"relative difference of the peer's from each:")
    head = "".join(f" {name:>24} {'rel. diff.':>10}" for name, _ in columns)
    print(f"  {'':6} {'peer':>24}{head}")
    worst = 0.0
    for i, name in enumerate(s.names):
        line = f"  {name:6} {ours[i]:24.17g}"
        for _, theirs in columns:
            rel = abs(ours[i] - theirs[i]) / abs(theirs[i])
            worst = max(worst, rel)
            line += f" {theirs[i]:24.17g} {rel:10.2e}"
        print(line)
    print(f"  largest relative difference {worst:.2e}")
    print("  max tracking error (m), peer / montecarlo nominal: " + ", ".join(
        f"{a:.6e} / {b:.6e}" for a, b in zip(mine["max_tracking_error"], mc["max_tracking_error"])))
    print(f"  final attitude error (deg), peer / montecarlo nominal: "
          f"{mine['final_attitude_error_deg']:.6e} / {mc['final_attitude_error_deg']:.6e}")
    if any(x is not None for x in mine["dry_at"] + mc["dry_at"]):
        print("  ran dry at (s), peer / montecarlo nominal: " + ", ".join(
            f"{a} / {b}" for a, b in zip(mine["dry_at"], mc["dry_at"])))
    return worst


def time_peer(s, repeat, first_run):
    walls, cpus, last = [], [], None
    for k in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        last = one_run(s, first_run + k, nominal=False)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
    return float(np.median(walls)), float(np.median(cpus)), walls, last


def time_pivot(pivot, scene, runs, threads):
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    out = subprocess.run([pivot, "montecarlo", scene, "--runs", str(runs), "--json"], env=env,
                         check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - w0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, json.loads(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", nargs="?", default="scenes/montecarlo-table1.toml")
    parser.add_argument("--pivot", default="target/release/pivot", help="the pivot binary")
    parser.add_argument("--repeat", type=int, default=3,
                        help="dispersed Python runs per round; the median is printed")
    parser.add_argument("--nominal", action="store_true",
                        help="only the nominal check (every dispersion zero) against pivot")
    parser.add_argument("--pivot-runs", type=int, default=2000, help="runs of pivot montecarlo")
    parser.add_argument("--rounds", type=int, default=2,
                        help="alternations of (Python, pivot) timings, so that drift shows")
    parser.add_argument("--seed", type=int, default=None,
                        help="seed of the Python draws (default: the scene's)")
    args = parser.parse_args()
    plan, raw = read_plan(args.pivot, args.scene), read_scene(args.scene)
    s = Setup(plan, raw)
    if args.seed is not None:
        s.seed = args.seed
    grid = s.phase_grid()
    print(f"{args.scene}: {s.n} spacecraft, model {plan['model']}, t_f = {s.duration} s, "
          f"t_w = {s.pulse_width:.6f} s, {sum(g[2] for g in grid)} RK4 steps "
          f"({', '.join(str(g[2]) for g in grid)}), k_p = {s.kp:.6g}, k_d = {s.kd:.6g}, "
          f"numpy {np.__version__}")
    worst = nominal_check(args.pivot, args.scene, s)
    if args.nominal:
        return 0 if worst < 1e-9 else 1

    print(f"\ntimings: {args.rounds} rounds of (Python {args.repeat} dispersed runs, pivot "
          f"montecarlo --runs {args.pivot_runs} at 1 and 2 threads); load average "
          f"{os.getloadavg()[0]:.2f}, {time.strftime('%H:%M:%S', time.gmtime())} UTC")
    rows = []
    for k in range(args.rounds):
        began, load = time.strftime('%H:%M:%S', time.gmtime()), os.getloadavg()[0]
        wall, cpu, walls, last = time_peer(s, args.repeat, k * args.repeat)
        w1, c1, mc = time_pivot(args.pivot, args.scene, args.pivot_runs, 1)
        w2, c2, _ = time_pivot(args.pivot, args.scene, args.pivot_runs, 2)
        per1_cpu, per2_wall = c1 / args.pivot_runs, w2 / args.pivot_runs
        rows.append((wall, cpu, per1_cpu, per2_wall))
        print(f"round {k + 1} ({began} to {time.strftime('%H:%M:%S', time.gmtime())} UTC, "
              f"load average {load:.2f} at its start, {os.getloadavg()[0]:.2f} at its end):")
        print(f"  Python: {wall:.3f} s wall, {cpu:.3f} s CPU per run (median of {args.repeat}: "
              f"{', '.join(f'{x:.3f}' for x in walls)} s wall); last run's fuel "
              f"{last['fuel_used_total']:.6e} kg, attitude error "
              f"{last['final_attitude_error_deg']:.3e} deg")
        print(f"  pivot 1 thread: {w1:.3f} s wall, {c1:.3f} s CPU for {args.pivot_runs} runs = "
              f"{1e3 * per1_cpu:.3f} ms CPU per run; 2 threads: {w2:.3f} s wall, {c2:.3f} s CPU "
              f"= {1e3 * per2_wall:.3f} ms wall per run; mean fuel "
              f"{mc['fuel_used_total']['mean']:.6e} kg (std {mc['fuel_used_total']['std']:.2e})")
        print(f"  ratio Python/pivot per core (CPU/CPU): {cpu / per1_cpu:.0f}; whole machine "
              f"(Python one process, pivot 2 threads, wall/wall): {wall / per2_wall:.0f} "
              f"({wall / per2_wall / 2:.0f} if two Python processes scaled perfectly)")
    med = np.median(np.array(rows), axis=0)
    print(f"\nmedian over rounds: Python {med[0]:.3f} s wall, {med[1]:.3f} s CPU per run; pivot "
          f"{1e3 * med[2]:.3f} ms CPU per run (1 thread), {1e3 * med[3]:.3f} ms wall per run "
          f"(2 threads); Python/pivot per core {med[1] / med[2]:.0f}, whole machine "
          f"{med[0] / med[3]:.0f} (ratios of the medians)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
