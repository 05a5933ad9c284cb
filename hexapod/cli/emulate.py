"""`hexapod emulate`: a virtual servo bus on a pseudo-terminal, plain or the simulated
robot."""

import os
import sys

from ._args import (
    UsageError,
    add_command,
    baud_arg,
    protocol_arg,
    terrain_args,
)
from ._battery import battery_args, check_battery


def add_parser(sub):
    em = add_command(
        sub,
        "emulate",
        "a virtual servo bus on a pseudo-terminal: 19 servos and "
        "the foot-sensor node (prints the port's path)",
        cmd_emulate,
    )
    protocol_arg(em, "Dynamixel protocol: 1 (RX-28 servos) or 2 (XM430)")
    baud_arg(em, "the wire's bit rate (for --pace and --half-duplex)")
    em.add_argument(
        "--pace", action="store_true", help="deliver each reply when a real wire would have"
    )
    em.add_argument(
        "--half-duplex",
        action="store_true",
        help="one shared pair, in wire time at --baud: statuses after each servo's return "
        "delay, and talkers that overlap garble each other (docs/bus.md); not with --sim",
    )
    em.add_argument(
        "--sim",
        action="store_true",
        help="the servos are the simulated robot's joints and the node reports "
        "its forces and IMU; the simulation advances one control period "
        "per SYNC_WRITE of goal positions",
    )
    terrain_args(em, "with --sim: ")
    battery_args(em, "with --sim: ")
    em.add_argument(
        "--fault",
        action="append",
        metavar="KIND[=VALUE]",
        help="inject: drop=RATE, corrupt=RATE, missing=ID, overheat=ID, node-silent, "
        "brownout=ID@S, factory-reset=ID@S (S s after the first request; with --sim, of "
        "simulated time), battery-sag=OHM@S (with --sim --battery)",
    )
    em.add_argument(
        "--link",
        metavar="PATH",
        help="also reach the port by this symlink, kept across an unplug "
        "(SIGUSR1), as udev's /dev/serial/by-id",
    )


def cmd_emulate(args):
    import signal
    import threading

    from ..bus.emulator import GAP_S, Emulator, fault_set, faults_from_text

    if args.link and os.path.lexists(args.link) and not os.path.islink(args.link):
        raise UsageError(f"--link {args.link}: exists and is not a symlink")
    if args.link and not os.path.isdir(os.path.dirname(os.path.abspath(args.link))):
        raise UsageError(f"--link {args.link}: no such directory to make it in")
    if args.half_duplex and args.sim:
        raise UsageError("--half-duplex is the plain emulator's: not with --sim")
    if args.battery and not args.sim:
        raise UsageError("--battery powers the simulated robot: it needs --sim")
    check_battery(args)
    try:
        faults = fault_set(faults_from_text(args.fault or ()))
    except ValueError as e:
        raise UsageError(str(e)) from None
    if faults is not None and faults.sags and not args.battery:
        raise UsageError("--fault battery-sag sags the simulated pack: it needs --sim --battery")
    robot = sim = None
    em: Emulator
    if args.sim:
        from ..bus.sim_servos import SimServos
        from ..params import Params
        from ..sim import SimConfig, SimRobot, Terrain

        config = SimConfig(battery=args.battery, battery_soc=args.battery_soc)
        robot = SimRobot(Params(), Terrain(args.terrain, args.seed), config)
        # the gap rule as for any external client (docs/bus.md): only a walk's own master,
        # in lockstep in one process, does without it (hexapod.bus.sim_servos)
        em = sim = SimServos(
            robot,
            args.protocol,
            baud=args.baud,
            pace=args.pace,
            link=args.link,
            gap_s=GAP_S,
            faults=faults,
            timed=True,
        )
    else:
        em = Emulator(
            args.protocol,
            args.baud,
            pace=args.pace,
            link=args.link,
            half_duplex=args.half_duplex,
            faults=faults,
        )
    print(args.link or em.path, flush=True)
    kind = "RX-28, Protocol 1.0" if args.protocol == 1 else "XM430, Protocol 2.0"
    paced = (", paced" if args.pace else "") + (", half duplex" if args.half_duplex else "")
    what = (
        f"the simulated robot on {args.terrain} ground (19 servos, {kind}, in lockstep: "
        "one control period per goal SYNC_WRITE) and its foot-sensor node"
        if args.sim
        else f"19 servos ({kind}) and the foot-sensor node (ID 100)"
    )
    print(
        f"serving {what} at {args.baud} baud{paced} on {em.path}; SIGUSR1 unplugs and "
        "replugs the adapter; Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    unplug = threading.Event()
    signal.signal(signal.SIGUSR1, lambda *_: unplug.set())
    signal.signal(signal.SIGTERM, lambda *_: em.stop())
    try:
        em.serve(unplug)
    except KeyboardInterrupt:
        pass
    finally:
        em.stop()
        if robot is not None and sim is not None:
            start, end = sim.truth[0]["body"], sim.truth[-1]["body"]
            print(
                f"simulated {sim.frames} control cycles ({sim.frames * robot.dt:.2f} s): body "
                f"from ({start[0]:+.3f}, {start[1]:+.3f}) to ({end[0]:+.3f}, {end[1]:+.3f}) m",
                file=sys.stderr,
                flush=True,
            )
            robot.close()
    return 0
