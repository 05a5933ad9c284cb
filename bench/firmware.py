"""Firmware cost on the Cortex-M3, measured in QEMU (mps2-an385, -icount shift=0, SysTick
read around each hx_step: one count = 40 instructions, +-40): instructions per
controller step, mean and max over at least one gait cycle for each p, without and with a
body velocity command (an arc, set before the first step: each gait change then ramps the
stride too), and with the body-level feedback on (heading hold and levelling, ours: an
image built with HX_HEADING_HOLD=1 HX_LEVEL=1, the IMU swaying and turning), and with
the pose estimate, the navigator and avoidance on (ours: HX_NAV=1 HX_AVOID=1, a route built
into the image, IR readings near and far), and with all of those at once (the
body-level feedback, the inclination posture, the pose estimate, the navigator,
avoidance and the auto gait: HX_INCLINE=1 HX_AUTO_GAIT=1), turning and crabbing
(HX_NAV_CRAB=1); the navigation image again with avoidance's memory (HX_AVOID_MEMORY=1,
the same readings), and with its plan too (HX_AVOID_PLAN=1); flash and RAM of the
LPC1752 image; the stack high-water mark; the boards' own soft float's cost a call beside
libgcc's (firmware/check/darith_check.c).

Then where a step's instructions go, for the paper's controller and with every feature
on: QEMU traces every block of code it runs (-d in_asm,exec,nochain), each block's
instructions are counted once from its translation, and a call stack rebuilt from the
blocks that start a function gives each stage its instructions with what it calls
(inclusive) and each function those in its own code (self: soft float, the core's own
maths, the rest). `--json` for one JSON object."""

import argparse
import bisect
import json
import re
import subprocess
import tempfile
from collections import Counter
from pathlib import Path

import numpy as np

from hexapod import firmware as fw
from hexapod.firmware.mirror import script
from hexapod.params import Params

PERIODS = (4, 5, 6, 8, 9)
GOAL = 60_000
COMMAND = "v 20 30 150"  # mm/s, mm/s, mrad/s: within every gait's reach but p = 9's
# mm, far enough to walk on throughout; built in, so that it starts at tick 0 (by the
# command channel it would start when QEMU has served it, at the host's pace, and the
# images whose navigator stalls, and recovers in another gait, would vary run to run)
ROUTE = "0,3000;2000,3000"
NAV = f"-DHX_NAV=1 -DHX_AVOID=1 -DHX_ROUTE={ROUTE.replace(';', ',')}"
EVERY = f"-DHX_HEADING_HOLD=1 -DHX_LEVEL=1 -DHX_INCLINE=1 {NAV} -DHX_AUTO_GAIT=1"
PROFILE_TICKS, PROFILE_P = 50, 5  # the trace: ~3 MB a tick with every feature
STAGES = (  # (label, the core's function; its inclusive cost)
    ("CPG", "hx_cpg_step"),
    ("post-processing, delay line", "hx_post_step"),
    ("command: stride, rate limit", "hx_cmd_step"),
    ("trajectory", "hx_traj"),
    ("inverse kinematics", "hx_ik_solve"),
    ("force feedback", "hx_force_step"),
    ("body: heading hold, posture", "hx_body_step"),
    ("body: levelling", "hx_body_level"),
    ("pose estimate", "hx_pose_step"),
    ("navigator, avoidance", "hx_nav_step"),
    ("auto gait", "hx_terrain_step"),
)
KINDS = (  # (label, name prefixes of the functions whose own code it counts)
    (
        "soft float: add, subtract",  # the boards' own (darith.S), and libgcc's behind them
        ("__wrap___aeabi_dadd", "__wrap___aeabi_dsub", "__aeabi_dadd", "__aeabi_dsub")
        + ("__aeabi_drsub",),
    ),
    ("soft float: multiply", ("__wrap___aeabi_dmul", "__aeabi_dmul")),
    ("soft float: compare", ("__wrap___aeabi_dcmp", "__aeabi_cd", "__aeabi_dcmp", "__eqdf2")),
    ("soft float: divide, convert", ("__aeabi_ddiv", "__aeabi_i2d", "__aeabi_ui2d", "__aeabi_d2")),
    ("own polynomials (dpoly.S)", ("__wrap_hx_horner", "hx_horner")),
    ("own atan2", ("hx_atan2", "atan_ratio", "atan_kernel")),
    ("own sin, cos", ("hx_sincos", "sin_kernel", "cos_kernel")),
    ("own exp, tanh, sigmoid", ("hx_exp", "hx_tanh", "hx_sigmoid", "expm1_kernel", "tanh_kernel")),
    ("own square root, division", ("hx_sqrt", "hx_div", "scaled")),
)


def functions(elf):
    """The image's functions: (sorted start addresses, {address: name}), a name from the
    aliases at an address (libgcc's __aeabi_ ones first)."""
    nm = subprocess.run(
        ["arm-none-eabi-nm", "--defined-only", str(elf)], capture_output=True, text=True
    )
    names: dict[int, list[str]] = {}
    for line in nm.stdout.splitlines():
        addr, kind, name = line.split()
        if kind in "tTwW":
            names.setdefault(int(addr, 16) & ~1, []).append(name)
    canon = {
        a: min(v, key=lambda n: (not n.startswith("__aeabi"), len(n))) for a, v in names.items()
    }
    return sorted(canon), canon


def profile(elf, bus_in):
    """(steps, self, inclusive): instructions per hx_step by function name, from QEMU's
    trace of the scripted run; only what runs inside hx_step counts."""
    starts, name = functions(elf)
    step = next(a for a, n in name.items() if n == "hx_step")
    size: dict[str, int] = {}  # instructions of each translated block (by its host address)
    own, incl, steps = Counter(), Counter(), 0
    stack: list[int] = []
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "trace"
        run = fw.run_qemu(elf, bus_in, qemu_args=("-d", "in_asm,exec,nochain", "-D", str(log)))
        if run.returncode != 0:
            raise SystemExit(f"QEMU exit status {run.returncode}:\n{run.telemetry}")
        block, count = None, 0
        with open(log) as f:
            for line in f:
                if line.startswith("0x"):
                    count += 1
                elif line.startswith("IN:"):
                    block, count = True, 0
                elif line.startswith("Trace"):
                    fields = line.split()
                    if block:  # the block just translated is this one
                        size[fields[2]], block = count, None
                    pc = int(fields[3].strip("[]").split("/")[1], 16)
                    fn = starts[bisect.bisect_right(starts, pc) - 1]
                    if pc == fn:  # a call (or a jump to a function's start: a tail call)
                        stack.append(fn)
                        steps += fn == step
                    elif fn in stack:  # back in a caller
                        del stack[len(stack) - stack[::-1].index(fn) :]
                    else:  # entered other than at its start
                        stack.append(fn)
                    if step in stack:
                        k = size.get(fields[2], 0)
                        own[name[fn]] += k
                        for g in set(stack):
                            incl[name[g]] += k
    return steps, own, incl


def where_it_goes(n, forces, rpy, ir):
    """{"paper", "all_features"}: per step, each stage's inclusive and each kind's own
    instructions over n ticks at PROFILE_P: images with the gait and the route built in,
    so that every tick profiled runs them (the command channel takes a byte or so a
    tick)."""
    at_p = f"-DHX_PERIOD={PROFILE_P}"
    out = {}
    for key, defs, bus in (
        ("paper", at_p, script(forces)),
        ("all_features", f"{at_p} {EVERY}", script(forces, rpy, ir=ir)),
    ):
        elf = fw.build("mps2_an385", ticks=n, variant=f"profile-{key}", make_vars=[f"DEFS={defs}"])
        steps, own, incl = profile(elf, bus)
        kinds = {
            label: sum(v for name, v in own.items() if name.startswith(prefixes)) / steps
            for label, prefixes in KINDS
        }
        kinds["the controller's own code"] = sum(own.values()) / steps - sum(kinds.values())
        out[key] = {
            "steps": steps,
            "total": incl["hx_step"] / steps,
            "stages": {label: incl[fn] / steps for label, fn in STAGES},
            "kinds": kinds,
        }
    return out


def soft_float_per_call():
    """{op: {"ours", "libgcc"}}: instructions a call of the boards' own soft float
    (firmware/boards/common/darith.S) and of libgcc's, beyond the call itself, side by
    side in one run of the check image (firmware/check/darith_check.c: SysTick over
    10,000 pairs of magnitudes 2^-8 to 2^8, either sign); and "polynomial": 8 terms by
    the boards' Horner (dpoly.S), under "libgcc" by the C's loop (on the boards' ops)."""
    elf = fw.build("mps2_an385", variant="darith-check", make_vars=["MAIN=check/darith_check.c"])
    run = fw.run_qemu(elf, b"", timeout=300)
    if run.returncode != 0:
        raise SystemExit(f"the soft-float check failed:\n{run.telemetry}")
    names = {"+": "add", "-": "subtract", "*": "multiply", "<": "compare"}
    names["horner8"] = "polynomial"
    return {
        names[m[1]]: {"ours": int(m[2]) / 10, "libgcc": int(m[3]) / 10}
        for m in re.finditer(r"cost (\S+) ours=(\d+) (?:libgcc|c)=(\d+)", run.telemetry)
    }


def print_profile(prof):
    a, b = prof["paper"], prof["all_features"]
    print(
        f"\nwhere a step's instructions go (QEMU's trace, {a['steps']} steps at p = "
        f"{PROFILE_P}; per step):"
    )
    print(f"  {'stage, with what it calls':<34} {'paper':>9} {'all features':>13}")
    for label in a["stages"]:
        print(f"  {label:<34} {a['stages'][label]:>9,.0f} {b['stages'][label]:>13,.0f}")
    print(f"  {'the whole step (hx_step)':<34} {a['total']:>9,.0f} {b['total']:>13,.0f}")
    print(f"  {'in its own code':<34} {'paper':>9} {'all features':>13}")
    for label in a["kinds"]:
        print(f"  {label:<34} {a['kinds'][label]:>9,.0f} {b['kinds'][label]:>13,.0f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument(
        "--ticks-per-gait",
        type=int,
        default=400,
        help="ticks at each p (>= the slowest gait cycle, 171 steps)",
    )
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    n = args.ticks_per_gait * len(PERIODS)
    p = Params()
    load = p.leg_load
    rng = np.random.default_rng(0)
    forces = rng.uniform(0.3, 2.5, (n, 6)) * load  # feedback in every state
    forces[rng.random(forces.shape) < 0.2] = 0.0
    gaits = "".join(f"@{k * args.ticks_per_gait} g{q}\n" for k, q in enumerate(PERIODS))
    t = np.arange(n) * p.dt
    rpy = np.stack(
        [0.08 * np.sin(2.3 * t), 0.06 * np.cos(1.7 * t), (0.3 * t + np.pi) % (2 * np.pi) - np.pi],
        axis=1,
    )
    elf = fw.build("mps2_an385", ticks=n)
    body = fw.build(
        "mps2_an385", ticks=n, variant="body", make_vars=["DEFS=-DHX_HEADING_HOLD=1 -DHX_LEVEL=1"]
    )
    nav = fw.build("mps2_an385", ticks=n, variant="nav", make_vars=[f"DEFS={NAV}"])
    navm = fw.build(
        "mps2_an385",
        ticks=n,
        variant="nav-memory",
        make_vars=[f"DEFS={NAV} -DHX_AVOID_MEMORY=1"],
    )
    navp = fw.build(
        "mps2_an385",
        ticks=n,
        variant="nav-plan",
        make_vars=[f"DEFS={NAV} -DHX_AVOID_MEMORY=1 -DHX_AVOID_PLAN=1"],
    )
    alls = [
        fw.build("mps2_an385", ticks=n, variant=name, make_vars=[f"DEFS={EVERY}{crab}"])
        for name, crab in (("all", ""), ("all-crab", " -DHX_NAV_CRAB=1"))
    ]
    ir = rng.uniform(0.05, 0.35, (n, 6))  # near (avoiding), in range, and nothing
    ir[rng.random(ir.shape) < 0.7] = np.nan
    runs = [
        fw.run_qemu(elf, script(forces), gaits),
        fw.run_qemu(elf, script(forces), f"@0 {COMMAND}\n" + gaits),
        fw.run_qemu(body, script(forces, rpy), gaits),
        fw.run_qemu(nav, script(forces, ir=ir), gaits),
        *(fw.run_qemu(elf_all, script(forces, rpy, ir=ir), gaits) for elf_all in alls),
        fw.run_qemu(navm, script(forces, ir=ir), gaits),
        fw.run_qemu(navp, script(forces, ir=ir), gaits),
    ]
    for run in runs:  # a route the navigator refuses ends the image with status 2
        if run.returncode != 0:
            raise SystemExit(f"QEMU exit status {run.returncode}:\n{run.telemetry}")
    if "ok v" not in runs[1].telemetry:
        raise SystemExit(f"the command was not taken:\n{runs[1].telemetry}")
    k = PROFILE_TICKS
    prof = where_it_goes(k, forces[:k], rpy[:k], ir[:k])
    per_call = soft_float_per_call()
    sizes = fw.size(fw.build("lpc1752"))
    run = runs[0]
    costs, steered, held, navd = run.costs(), runs[1].costs(), runs[2].costs(), runs[3].costs()
    every_on, crabbing, remembered = runs[4].costs(), runs[5].costs(), runs[6].costs()
    planned = runs[7].costs()

    def per_gait(c):
        return {
            str(q): {"steps": s, "mean": mean, "max": top}
            for q, (s, mean, top) in sorted(c.items())
        }

    out = {
        "instructions_per_step": per_gait(costs),
        "with_command": {"command": COMMAND, "instructions_per_step": per_gait(steered)},
        "with_body_feedback": {"instructions_per_step": per_gait(held)},
        "with_navigation": {"route": ROUTE, "instructions_per_step": per_gait(navd)},
        "with_avoidance_memory": {"route": ROUTE, "instructions_per_step": per_gait(remembered)},
        "with_avoidance_plan": {"route": ROUTE, "instructions_per_step": per_gait(planned)},
        "with_all_features": {
            "features": "heading hold, levelling, inclination posture, pose estimate, "
            "navigation, avoidance, auto gait",
            "route": ROUTE,
            "instructions_per_step": per_gait(every_on),
            "crabbing": {"instructions_per_step": per_gait(crabbing)},
        },
        "goal_instructions": GOAL,
        "lpc1752_flash_bytes": sizes.flash,
        "lpc1752_ram_bytes": sizes.ram,
        "stack_high_water_bytes": run.stack(),
        "ms_per_step_at_100MHz_cpi_1": max(c[2] for c in costs.values()) / 1e5,
        "profile": prof,
        "soft_float_per_call": per_call,
    }
    if args.json:
        print(json.dumps(out, indent=1))
        return
    print(
        f"{'':>10} {'no command':>22}   {'command ' + COMMAND:>22}   {'ratio':>13}   "
        f"{'body feedback on':>22}   {'ratio':>13}   {'pose, nav, avoid':>22}   {'ratio':>13}"
    )
    print(
        f"{'p':>3} {'steps':>6} {'mean':>11} {'max':>10}   {'mean':>11} {'max':>10}   "
        f"{'mean':>6} {'max':>6}   {'mean':>11} {'max':>10}   {'mean':>6} {'max':>6}"
        f"   {'mean':>11} {'max':>10}   {'mean':>6} {'max':>6}"
    )
    for q, c in sorted(costs.items()):
        s, h, v = steered[q], held[q], navd[q]
        print(
            f"{q:>3} {c[0]:>6} {c[1]:>11,} {c[2]:>10,}   {s[1]:>11,} {s[2]:>10,}   "
            f"{s[1] / c[1]:>6.3f} {s[2] / c[2]:>6.3f}   {h[1]:>11,} {h[2]:>10,}   "
            f"{h[1] / c[1]:>6.3f} {h[2] / c[2]:>6.3f}   {v[1]:>11,} {v[2]:>10,}   "
            f"{v[1] / c[1]:>6.3f} {v[2] / c[2]:>6.3f}"
        )
    print(
        f"all {'':>6} {max(c[1] for c in costs.values()):>11,} "
        f"{max(c[2] for c in costs.values()):>10,}   "
        f"{max(c[1] for c in steered.values()):>11,} {max(c[2] for c in steered.values()):>10,}"
        f"   {'':>13}   {max(c[1] for c in held.values()):>11,} "
        f"{max(c[2] for c in held.values()):>10,}   {'':>13}   "
        f"{max(c[1] for c in navd.values()):>11,} {max(c[2] for c in navd.values()):>10,}"
        "   (worst over the gaits)"
    )
    print(
        f"\n{'':>10} {'all features, turning':>22}   {'ratio':>13}   {'all, crabbing':>22}"
        f"   {'nav with memory':>22}   {'to nav':>13}   {'and plan':>22}   {'to memory':>13}"
    )
    for q, c in sorted(costs.items()):
        a, b, m, v, w = every_on[q], crabbing[q], remembered[q], navd[q], planned[q]
        print(
            f"{q:>3} {c[0]:>6} {a[1]:>11,} {a[2]:>10,}   {a[1] / c[1]:>6.3f} {a[2] / c[2]:>6.3f}"
            f"   {b[1]:>11,} {b[2]:>10,}   {m[1]:>11,} {m[2]:>10,}"
            f"   {m[1] / v[1]:>6.3f} {m[2] / v[2]:>6.3f}   {w[1]:>11,} {w[2]:>10,}"
            f"   {w[1] / m[1]:>6.3f} {w[2] / m[2]:>6.3f}"
        )
    worst = max(c[2] for c in costs.values())
    print(
        f"\nworst step {worst:,} instructions: {worst / GOAL:.2f} x the {GOAL:,} goal; "
        f"{worst / 1e5:.2f} ms at 100 MHz if CPI were 1 (flash wait states make it more), "
        f"{worst / 1e5 / 20 * 100:.1f} % of the 20 ms tick"
    )
    print(
        f"LPC1752 image: flash {sizes.flash:,} B of 65,536; RAM {sizes.ram:,} B of 16,352 "
        f"(+ stack); stack high-water {run.stack()} B"
    )
    print(
        "soft float, instructions a call beyond the call (the boards' own vs libgcc's, "
        "10,000 pairs of magnitudes 2^-8 to 2^8; a polynomial of 8 terms vs the C's loop):"
    )
    for op, c in per_call.items():
        print(f"  {op:<10} {c['ours']:6.1f} {c['libgcc']:6.1f}  {c['ours'] / c['libgcc']:.2f}x")
    print_profile(prof)


if __name__ == "__main__":
    main()
