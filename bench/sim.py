"""Simulation speed: real-time factor of a walk, and where the time goes, measured side
by side in one run, on every terrain (the outdoor ones' walks straight ahead: the course's
on its granite) with both steppers: the full walk (Python servo
loop, bindings) with ODE's solver and collider calls timed inside it, then bare
dWorldStep calls on the same world. The collider is dSpaceCollide2 with the near
callback in C (hexapod/sim/_contacts.pyx: ODE's broad and narrow phase and the contact
joints, no Python); without that extension the Python callback runs inside it, and only
its dCollide calls are ODE's. `--json` for one JSON object."""

import argparse
import json
import time

from hexapod import Params
from hexapod.sim import SimConfig, SimRobot, Terrain, world
from hexapod.walks import settled_controller


class Timed:
    """Wraps a ctypes function, adding the time spent inside it to a counter."""

    def __init__(self, fn, acc, key):
        self.fn, self.acc, self.key = fn, acc, key

    def __call__(self, *a):
        t = time.perf_counter()
        r = self.fn(*a)
        self.acc[self.key] += time.perf_counter() - t
        return r


def walk_timing(terrain, cfg, seconds):
    par = Params()
    ctl = settled_controller(par, 4)
    robot = SimRobot(par, terrain, cfg)
    acc = {"solver": 0.0, "collider": 0.0}
    L = robot.L
    step_name = "dWorldStep" if cfg.stepper == "world" else "dWorldQuickStep"
    originals = {n: getattr(L, n) for n in (step_name, "dCollide", "dSpaceCollide2")}
    steps = int(seconds / par.dt)
    in_c = world.Contacts is not None
    try:
        setattr(L, step_name, Timed(originals[step_name], acc, "solver"))
        collider = "dSpaceCollide2" if in_c else "dCollide"  # all C, or ODE's part only
        setattr(L, collider, Timed(originals[collider], acc, "collider"))
        t0 = time.perf_counter()
        for _ in range(steps):
            s = robot.read_sensors()
            robot.write_targets(ctl.step(s.forces).joints)
            robot.advance()
        total = time.perf_counter() - t0
    finally:
        for n, f in originals.items():
            setattr(L, n, f)
    # bare ODE on the same world: the solver alone, with the contacts of the last step
    for a, b, callback, data in robot._pairs:
        L.dSpaceCollide2(a, b, data, callback)
    fn = originals[step_name]
    n_bare = robot.substeps * 100
    t0 = time.perf_counter()
    for _ in range(n_bare):
        fn(robot.world, robot.h)
    bare = (time.perf_counter() - t0) / n_bare
    robot.close()
    sub = steps * robot.substeps
    return {
        "terrain": terrain.kind,
        "stepper": cfg.stepper,
        "callback_in_c": in_c,
        "physics_dt": cfg.physics_dt,
        "seconds_simulated": seconds,
        "wall_s": total,
        "real_time_factor": seconds / total,
        "us_per_control_step": total / steps * 1e6,
        "us_per_physics_step": total / sub * 1e6,
        "solver_us_per_physics_step": acc["solver"] / sub * 1e6,
        "collider_us_per_physics_step": acc["collider"] / sub * 1e6,
        "bare_solver_us_per_physics_step": bare * 1e6,
        "share_outside_ode": 1.0 - (acc["solver"] + acc["collider"]) / total,
        "real_time_factor_if_ode_only": seconds / (acc["solver"] + acc["collider"]),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    quick = SimConfig(stepper="quick", physics_dt=0.005, quick_iterations=100)
    rows = [
        walk_timing(Terrain(kind, 0), cfg, args.seconds)
        for cfg in (SimConfig(), quick)
        for kind in ("flat", "rough", "smooth", "granite", "gravel", "grass", "course")
    ]
    if world.Contacts is not None:  # the same walk with the Python callback, beside it
        in_c, world.Contacts = world.Contacts, None
        try:
            rows.append(walk_timing(Terrain("rough", 0), SimConfig(), args.seconds))
        finally:
            world.Contacts = in_c
    if args.json:
        print(json.dumps(rows, indent=1))
        return
    print(
        f"{'terrain':<8} {'stepper':<14} {'RTF':>5} {'us/phys step':>12} {'solver':>7} "
        f"{'bare solver':>11} {'collider':>8} {'outside ODE':>11}"
    )
    for r in rows:
        st = f"{r['stepper']} {r['physics_dt'] * 1000:g} ms"
        how = "dSpaceCollide2, callback in C" if r["callback_in_c"] else "Python callback"
        print(
            f"{r['terrain']:<8} {st:<14} {r['real_time_factor']:>5.1f} "
            f"{r['us_per_physics_step']:>12.0f} {r['solver_us_per_physics_step']:>7.0f} "
            f"{r['bare_solver_us_per_physics_step']:>11.0f} "
            f"{r['collider_us_per_physics_step']:>8.1f} "
            f"{r['share_outside_ode'] * 100:>10.1f}%   {how}"
        )


if __name__ == "__main__":
    main()
