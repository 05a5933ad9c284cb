"""Control tables: the servos' (RX-28 for Protocol 1.0, XM430-W350 for 2.0) and the
project's foot-sensor node. The node's table is defined here once; csrc/footnode.h
carries the same numbers for the firmware (tests/test_bus.py proves them equal)."""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Item:
    """A control-table item: address and size in bytes."""

    addr: int
    size: int


@dataclass(frozen=True)
class ServoTable:
    """The control-table items and ranges of one servo model."""

    name: str
    protocol: int
    model: int
    model_number: Item
    firmware: Item
    id: Item
    baud_rate: Item
    return_delay: Item
    status_return_level: Item
    torque_enable: Item
    goal_position: Item
    moving_speed: Item  # RX: moving speed; X: profile velocity
    present_position: Item
    present_load: Item  # RX: load estimate; X: present current
    present_voltage: Item  # 0.1 V
    present_temperature: Item
    voltage_low: Item  # the input voltage error's limits (EEPROM), 0.1 V
    voltage_high: Item
    limit_low: Item  # RX: CW angle limit; X: min position limit
    limit_high: Item  # RX: CCW angle limit; X: max position limit
    torque_limit: Item  # RX: torque limit (RAM); X: goal PWM
    hardware_error: Item  # X only: hardware error status (alert bit's cause)
    size: int  # bytes of the table
    ticks: int  # position units per `span` radians
    span: float
    centre: int
    torque_max: int  # full value of torque_limit
    rated_v: tuple  # the e-manual's input voltage range, 0.1 V

    def ticks_per_rad(self):
        """Position units per radian."""
        return self.ticks / self.span


RX28 = ServoTable(
    name="RX-28",
    protocol=1,
    model=28,
    model_number=Item(0, 2),
    firmware=Item(2, 1),
    id=Item(3, 1),
    baud_rate=Item(4, 1),
    return_delay=Item(5, 1),
    status_return_level=Item(16, 1),
    torque_enable=Item(24, 1),
    goal_position=Item(30, 2),
    moving_speed=Item(32, 2),
    present_position=Item(36, 2),
    present_load=Item(40, 2),
    present_voltage=Item(42, 1),
    present_temperature=Item(43, 1),
    voltage_low=Item(12, 1),
    voltage_high=Item(13, 1),
    limit_low=Item(6, 2),
    limit_high=Item(8, 2),
    torque_limit=Item(34, 2),
    hardware_error=Item(0, 0),
    size=50,
    ticks=1023,
    span=math.radians(300.0),
    centre=512,
    torque_max=1023,
    rated_v=(120, 185),
)

XM430 = ServoTable(
    name="XM430-W350",
    protocol=2,
    model=1020,
    model_number=Item(0, 2),
    firmware=Item(6, 1),
    id=Item(7, 1),
    baud_rate=Item(8, 1),
    return_delay=Item(9, 1),
    status_return_level=Item(68, 1),
    torque_enable=Item(64, 1),
    goal_position=Item(116, 4),
    moving_speed=Item(112, 4),
    present_position=Item(132, 4),
    present_load=Item(126, 2),
    present_voltage=Item(144, 2),
    present_temperature=Item(146, 1),
    voltage_low=Item(34, 2),
    voltage_high=Item(32, 2),
    limit_low=Item(52, 4),
    limit_high=Item(48, 4),
    torque_limit=Item(100, 2),
    hardware_error=Item(70, 1),
    size=150,
    ticks=4096,
    span=2 * math.pi,
    centre=2048,
    torque_max=885,
    rated_v=(100, 148),
)

TABLES = {1: RX28, 2: XM430}

# Baud-rate register values (RX: 2000000 / (value + 1); X: an index)
BAUD_CODES = {
    1: {
        1_000_000: 1,
        500_000: 3,
        400_000: 4,
        250_000: 7,
        200_000: 9,
        115_200: 16,
        57_600: 34,
        19_200: 103,
        9_600: 207,
    },
    2: {
        9_600: 0,
        57_600: 1,
        115_200: 2,
        1_000_000: 3,
        2_000_000: 4,
        3_000_000: 5,
        4_000_000: 6,
        4_500_000: 7,
    },
}

# Protocol 1.0 error bits, and Protocol 2.0 error numbers (bit 7 = hardware alert)
P1_ERRORS = {
    0: "input voltage",
    1: "angle limit",
    2: "overheating",
    3: "range",
    4: "checksum",
    5: "overload",
    6: "instruction",
}
P2_ERRORS = {
    1: "result fail",
    2: "instruction",
    3: "CRC",
    4: "data range",
    5: "data length",
    6: "data limit",
    7: "access",
}
# hardware error status bits of X-series servos
P2_HARDWARE = {
    0: "input voltage",
    2: "overheating",
    3: "motor encoder",
    4: "electrical shock",
    5: "overload",
}


def error_names(protocol, err):
    """Names of what a status packet's ERR byte reports."""
    if protocol == 1:
        return [name for bit, name in P1_ERRORS.items() if err >> bit & 1]
    names = (
        [P2_ERRORS[err & 0x7F]]
        if err & 0x7F in P2_ERRORS
        else ([f"error {err & 0x7F}"] if err & 0x7F else [])
    )
    return names + (["hardware alert"] if err & 0x80 else [])


# --- the foot-sensor node (this project's device) -------------------------------------
NODE_ID = 100
NODE_MODEL = 0x4858  # "HX"
NODE_FIRMWARE = 1
NODE_MODEL_NUMBER = Item(0, 2)
NODE_FIRMWARE_VERSION = Item(2, 1)
NODE_ID_ITEM = Item(3, 1)
NODE_BAUD_RATE = Item(4, 1)
NODE_RETURN_DELAY = Item(5, 1)
NODE_STATUS_RETURN_LEVEL = Item(6, 1)
NODE_STATUS_RETURN_DEFAULT = 1  # the node answers PING and READ, never writes
NODE_FORCES = Item(24, 12)  # six int16, leg order RF RM RH LF LM LH
NODE_RPY = Item(36, 6)  # roll, pitch, yaw: three int16
NODE_IR = Item(42, 12)  # six uint16 IR distances, mm, leg order (ours: docs/spec.md 14)
NODE_SENSORS = Item(24, 30)  # forces, attitude and IR in one read
NODE_SIZE = 54
FORCE_UNIT = 0.01  # N per count (-327.67 .. 327.67 N; load cells drift below 0)
FORCE_NONE = -32768  # no reading (sensor fault, out of range)
ANGLE_UNIT = 1e-4  # rad per count (+-3.2767 rad)
ANGLE_NONE = -32768  # no reading (IMU fault)
IR_NONE = 0xFFFF  # nothing in range (or no sensor)


def encode_sensors(forces, rpy, ir=None):
    """The node's sensor registers from forces (N, NaN = no reading), rpy (rad, NaN =
    no reading) and ir (m, NaN = nothing in range; None: no IR sensors)."""
    out = bytearray()
    for f in forces:
        c = int(round(f / FORCE_UNIT)) if f == f and abs(f) <= 32767 * FORCE_UNIT else FORCE_NONE
        out += c.to_bytes(2, "little", signed=True)
    for a in rpy:
        c = max(-32767, min(32767, int(round(a / ANGLE_UNIT)))) if a == a else ANGLE_NONE
        out += c.to_bytes(2, "little", signed=True)
    for d in ir if ir is not None else [math.nan] * 6:
        c = int(round(d * 1000.0)) if 0.0 < d < IR_NONE / 1000.0 else IR_NONE
        out += c.to_bytes(2, "little")
    return bytes(out)


def decode_sensors(raw):
    """(forces N, rpy rad; NaN for no reading; ir m, NaN for nothing in range, or None
    when no sensor sees anything) from the node's 30 sensor bytes."""
    if len(raw) != NODE_SENSORS.size:
        raise ValueError(f"expected {NODE_SENSORS.size} sensor bytes, got {len(raw)}")
    forces = []
    for i in range(6):
        c = int.from_bytes(raw[2 * i : 2 * i + 2], "little", signed=True)
        forces.append(math.nan if c == FORCE_NONE else c * FORCE_UNIT)
    rpy = []
    for i in range(3):
        c = int.from_bytes(raw[12 + 2 * i : 14 + 2 * i], "little", signed=True)
        rpy.append(math.nan if c == ANGLE_NONE else c * ANGLE_UNIT)
    mm = [int.from_bytes(raw[18 + 2 * i : 20 + 2 * i], "little") for i in range(6)]
    ir = (
        None
        if all(c == IR_NONE for c in mm)
        else [math.nan if c == IR_NONE else c / 1000.0 for c in mm]
    )
    return forces, rpy, ir
