"""The controller on real servos (or the emulator) at the 50 Hz tick, `hexapod bench`: the
package's most safety-critical sequence, here so that tests and scripts reach it.

Every servo must answer first; the torque is ramped up; the joint limits are enforced
(BusRobot); and however the run ends (its end, a bus error, a lost port, SIGINT, SIGTERM,
SIGHUP) signals are then held off, every servo's torque is switched off and read back
(docs/bus.md, "Failure behaviour")."""

import time
from dataclasses import dataclass

from .._select import Controller
from ..loop import control_loop, steps_done
from ..mcap_log import McapLog, nanoseconds
from ..params import FLAG_SENSOR_REJECTED, Params
from .master import BusClosed, BusError
from .robot import BusRobot, TorqueReport
from .signals import StopOnSignal, Stopped


@dataclass
class BenchReport:
    """How a bench run ended: `ok` (it walked to the end with its reads good), the signal
    that stopped it (or None), and what the torque-off could verify."""

    ok: bool
    signum: int | None
    torque: TorqueReport

    @property
    def exit_code(self):
        """0 when it walked and ended safe, 128 + the signal when one stopped it, else 1."""
        if self.signum is not None:
            return 128 + self.signum
        return 0 if self.ok and self.torque.safe else 1


def run_bench(bus, calibration, period, seconds, ramp_s, say, params=None, log_path=None):
    """Walk the gait `period` for `seconds` on the servos of `bus` (a ServoBus, closed at
    the end), the torque ramped over `ramp_s`; `say(line)` reports progress and errors.
    With `log_path`, the steps walked (joints, forces, IMU, the controller's outputs) and
    the bus's counts go there as MCAP (docs/logs.md), however the run ended, after the
    torque is off. Returns a BenchReport."""
    par = params if params is not None else Params()
    robot = BusRobot(bus, calibration, par, realtime=True)
    ctl = Controller(par, period)
    steps = max(1, int(round(seconds / robot.dt)))  # a log of at least one row
    ok, signum = False, None
    log: dict = {}
    with StopOnSignal() as stop:
        try:
            missing = robot.check()
            if missing:
                raise BusError(
                    f"servo(s) {missing} do not answer (protocol {bus.protocol}, "
                    f"{bus.baudrate} baud): check power, wiring, IDs, protocol and baud"
                )
            say(f"torque on (ramp {ramp_s:g} s) ...")
            robot.start(ramp_s)
            t0 = time.monotonic()
            control_loop(ctl, robot, steps, progress=None, label=f"bench p={period}", log=log)
            el = time.monotonic() - t0
            rejected = int((log["flags"] & FLAG_SENSOR_REJECTED != 0).sum())
            say(
                f"{steps} ticks in {el:.2f} s ({steps / el:.1f} Hz, target {1 / robot.dt:g} "
                f"Hz); bus: {bus.stats}; targets clamped {robot.clamped} times; sensor "
                f"readings rejected in {rejected} ticks"
                + (f"; servo faults {robot.faults}" if robot.faults else "")
                + (
                    f"; servos restarted (a brownout?), torque on again: {robot.restored}"
                    if robot.restored
                    else ""
                )
            )
            ok = True
            if robot.read_failures * 2 > robot.reads:
                say(f"error: {robot.read_failures} of {robot.reads} servo reads failed")
                ok = False
            elif robot.lost:
                say(
                    f"error: servo(s) {sorted(robot.lost)} stopped answering (reset to "
                    "factory ID 1 by a brownout? unplugged?)"
                )
                ok = False
        except Stopped as e:
            say(f"\n{e}")
            signum = e.signum
        except BusClosed as e:
            say(f"error: port lost: {e}")
        except BusError as e:
            say(f"bus error: {e}")
        finally:
            stop.hold()  # nothing interrupts what follows
            torque = robot.close()  # every servo torque off, whatever happened
            bus.close()
            say(str(torque))
            if log_path:
                walked = steps_done(log)
                record = {"bus": dict(bus.stats), "ok": ok, "torque": str(torque)}
                with McapLog(log_path, {"bench": {"period": period, "seconds": seconds}}) as m:
                    if walked:
                        m.write_log(walked)
                    end = nanoseconds(walked["t"][-1:])[0] if walked else 0
                    m.write("/bench", "hexapod.Record", end, record)
                say(f"log: {log_path} ({len(walked.get('t', ()))} steps)")
    return BenchReport(ok, signum, torque)
