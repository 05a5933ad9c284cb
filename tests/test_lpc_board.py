"""The LPC1752 board code at the register level: boards/lpc1752/board.c built for the host
with every register access logged (tests/c/lpc_reglog.c answers as the part would), its
log checked against NXP's UM10360 (LPC176x/5x user manual): addresses, values, and the
order rules of the clock set-up; and every pin it configures checked against the pins
the LPC1752's LQFP80 package has."""

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BOARD = ROOT / "firmware" / "boards" / "lpc1752" / "board.c"

# UM10360 register addresses
FLASHCFG, PLL0CON, PLL0CFG, PLL0STAT, PLL0FEED = (
    0x400FC000,
    0x400FC080,
    0x400FC084,
    0x400FC088,
    0x400FC08C,
)
PCONP, CCLKCFG, CLKSRCSEL, RSID, SCS, PCLKSEL0 = (
    0x400FC0C4,
    0x400FC104,
    0x400FC10C,
    0x400FC180,
    0x400FC1A0,
    0x400FC1A8,
)
PINSEL = {0x4002C000 + 4 * k: k for k in range(11)}  # PINSEL0..PINSEL10
PINMODE = {0x4002C040 + 4 * k: k for k in range(10)}  # PINMODE0..PINMODE9
UART0, UART1 = 0x4000C000, 0x40010000
WDMOD, WDTC, WDFEED, WDCLKSEL = 0x40000000, 0x40000004, 0x40000008, 0x40000010
SYST_CSR, SYST_RVR = 0xE000E010, 0xE000E014

# The port pins bonded out on the LQFP80 (LPC1751/52/54/56/58 data sheet, pin
# description): P0.23, P0.24 (AD0.0, AD0.1), P0.4-P0.5, P0.19-P0.21, P0.27-P0.28 and
# most of P1 are not.
LQFP80 = (
    {(0, b) for b in (0, 1, 2, 3, 6, 7, 8, 9, 10, 11, 15, 16, 17, 18, 22, 25, 26, 29, 30)}
    | {(1, b) for b in (0, 1, 4, 8, 9, 10, 14, 15, 18, 19, 20, 22, 23, 24, 25, 26, 28, 29, 30, 31)}
    | {(2, b) for b in range(11)}
    | {(4, 28), (4, 29)}
)


def reglog(tmp_path, source=BOARD, rsid=1):
    exe = tmp_path / "reglog"
    subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-DBOARD_REGLOG",
            f"-I{ROOT / 'firmware' / 'boards' / 'common'}",
            str(source),
            str(ROOT / "tests" / "c" / "lpc_reglog.c"),
            "-o",
            str(exe),
        ],
        check=True,
    )
    out = subprocess.run(
        [str(exe), str(rsid)], capture_output=True, text=True, check=True, timeout=30
    ).stdout
    log = []
    for line in out.splitlines():
        f = line.split()
        if f[0] in "WR":
            log.append((f[0], int(f[1], 16), int(f[2], 16)))
        elif f[0] == "F":
            log.append(("F", int(f[1], 16), None))
        elif f[0] == "T":
            log.append(("T", None, None))
    return log, out


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    return reglog(tmp_path_factory.mktemp("lpc"))[0]


def first(log, pred, what):
    for k, e in enumerate(log):
        if pred(e):
            return k
    raise AssertionError(f"never: {what}")


def writes(log, addr):
    return [(k, v) for k, (op, a, v) in enumerate(log) if op == "W" and a == addr]


def last_write(log, addr):
    w = writes(log, addr)
    assert w, f"{addr:#x} never written"
    return w[-1][1]


def check_clock_order(log):
    """UM10360's PLL0 sequence and errata PCLKSELx.1; returns the failures as text."""
    bad = []
    feeds = [k for k, (op, a, _) in enumerate(log) if op == "F" and a == PLL0FEED]
    connect = next((k for k in feeds if any(v & 2 for _, v in writes(log[:k], PLL0CON)[-1:])), None)
    enable = next(
        (
            k
            for k in feeds
            if any(v & 1 for _, v in writes(log[:k], PLL0CON)[-1:]) and writes(log[:k], PLL0CFG)
        ),
        None,
    )
    if connect is None or enable is None:
        return ["PLL0 never enabled and connected"]
    flash = writes(log, FLASHCFG)
    if not flash or flash[0][0] > enable or (flash[0][1] >> 12) & 0xF != 4:
        bad.append("FLASHCFG = 5 CPU clocks before the clock goes up")
    pclk = writes(log, PCLKSEL0)
    if not pclk or pclk[-1][0] > enable:
        bad.append("PCLKSEL0 written after PLL0 is enabled (errata PCLKSELx.1)")
    lock = [k for k, (op, a, v) in enumerate(log) if op == "R" and a == PLL0STAT and v >> 26 & 1]
    if not lock or not enable < lock[0] < connect:
        bad.append("PLL0 lock (PLOCK0) polled between enable and connect")
    osc = [k for k, (op, a, v) in enumerate(log) if op == "R" and a == SCS and v >> 6 & 1]
    src = writes(log, CLKSRCSEL)
    if not osc or not src or osc[0] > src[0][0]:
        bad.append("main oscillator ready (OSCSTAT) before it is selected")
    cclk = writes(log, CCLKCFG)
    if not cclk or cclk[-1][0] > connect:
        bad.append("CCLKCFG set before PLL0 is connected (else the core runs at FCCO)")
    # UM10360 4.5.13: the clock source and PLL0CFG change only while PLL0 is off, as the
    # last fed PLL0CON says (disabled and disconnected; unknown before the first feed)
    fed, pending = None, None
    for k, (op, a, v) in enumerate(log):
        if op == "W" and a == PLL0CON:
            pending = v
        elif op == "F" and a == PLL0FEED and pending is not None:
            fed, pending = pending, None
        elif op == "W" and a in (CLKSRCSEL, PLL0CFG) and fed != 0:
            name = "CLKSRCSEL" if a == CLKSRCSEL else "PLL0CFG"
            bad.append(f"{name} written while PLL0 may be on (log line {k})")
    # every PLL0CON / PLL0CFG write takes effect by a feed before the next such write
    pll = [
        (k, op)
        for k, (op, a, _) in enumerate(log)
        if (op == "W" and a in (PLL0CON, PLL0CFG)) or (op == "F" and a == PLL0FEED)
    ]
    for (k, op), (_, nxt) in zip(pll, pll[1:] + [(None, None)]):
        if op == "W" and nxt != "F":
            bad.append(f"a PLL0 write (log line {k}) not followed by its feed")
    return bad


def test_clock_sequence(log):
    assert check_clock_order(log) == []
    assert last_write(log, CLKSRCSEL) == 1  # PLL0 from the oscillator
    assert last_write(log, PLL0CFG) == (25 - 1) | (2 - 1) << 16  # M 25, N 2: 300 MHz
    assert last_write(log, CCLKCFG) == 3 - 1  # CCLK = 300 / 3 = 100 MHz
    assert last_write(log, PLL0CON) == 3  # enabled and connected
    assert (last_write(log, PCLKSEL0) >> 8) & 3 == 1  # UART1 at CCLK
    assert (last_write(log, PCLKSEL0) >> 6) & 3 == 0  # UART0 at CCLK/4


def test_the_old_order_is_caught(tmp_path):
    """The check above fails on the board code as it was (PCLKSEL0 after the PLL)."""
    src = BOARD.read_text()
    moved = src.replace(
        "    WR(PCLKSEL0, (RD(PCLKSEL0) & ~((3u << 6) | (3u << 8))) | (1u << 8));\n", ""
    )
    assert moved != src
    moved = moved.replace(
        "    SET(PCONP, (1u << 3) | (1u << 4));    /* UART0, UART1 */\n",
        "    SET(PCONP, (1u << 3) | (1u << 4));\n"
        "    WR(PCLKSEL0, (RD(PCLKSEL0) & ~((3u << 6) | (3u << 8))) | (1u << 8));\n",
    )
    (tmp_path / "board.c").write_text(moved)
    old, _ = reglog(tmp_path, tmp_path / "board.c")
    assert check_clock_order(old) == ["PCLKSEL0 written after PLL0 is enabled (errata PCLKSELx.1)"]


CLOCK_LINES = {
    "cclk": "    WR(CCLKCFG, 3u - 1u);               /* CCLK = FCCO / 3 = 100 MHz */\n",
    "src": "    WR(CLKSRCSEL, 1u);                  /* PLL0 from the main oscillator */\n",
    "cfg": "    WR(PLL0CFG, (25u - 1u) | (2u - 1u) << 16); /* M = 25, N = 2: FCCO = 300 MHz */\n",
}
CONNECT = "    WR(PLL0CON, 3u); /* enable and connect */\n    pll_feed();\n"
DISABLE = "    WR(PLL0CON, 1u); /* disconnect, then disable */\n"


@pytest.mark.parametrize(
    "line, where, says",
    [
        ("cclk", "after the connect", "CCLKCFG set before PLL0 is connected"),
        ("src", "before the disable", "CLKSRCSEL written while PLL0 may be on"),
        ("cfg", "before the disable", "PLL0CFG written while PLL0 may be on"),
    ],
)
def test_each_reordering_of_the_clock_is_caught(tmp_path, line, where, says):
    """The order NXP calls critical, not only the values: each of these moves leaves every
    value as it was and must fail the check."""
    src = BOARD.read_text()
    moved = src.replace(CLOCK_LINES[line], "")
    assert moved != src and CONNECT in moved and DISABLE in moved
    if where == "after the connect":
        moved = moved.replace(CONNECT, CONNECT + CLOCK_LINES[line])
    else:
        moved = moved.replace(DISABLE, CLOCK_LINES[line] + DISABLE)
    (tmp_path / "board.c").write_text(moved)
    bad = check_clock_order(reglog(tmp_path, tmp_path / "board.c")[0])
    assert any(says in b for b in bad), bad


def test_uart1_is_the_rs485_bus_at_1_mbps(log):
    assert last_write(log, PCONP) & (1 << 4) and last_write(log, PCONP) & (1 << 3)
    dll, dlm, fdr = divisor(log, UART1)
    assert (dll, dlm) == (5, 0) and fdr == (4 << 4) | 1  # MULVAL 4, DIVADDVAL 1
    pclk = 100e6
    assert pclk / (16 * (dlm * 256 + dll) * (1 + (fdr & 15) / (fdr >> 4))) == 1e6
    assert last_write(log, UART1 + 0x4C) == 0x30  # DCTRL | OINV
    dl0, dlm0, fdr0 = divisor(log, UART0)
    baud0 = 25e6 / (16 * (dlm0 * 256 + dl0) * (1 + (fdr0 & 15) / (fdr0 >> 4)))
    assert abs(baud0 / 115200 - 1) < 0.005


def divisor(log, uart):
    """(DLL, DLM, FDR) as written while the divisor latch was open (LCR 0x83 .. 0x03)."""
    lcr = writes(log, uart + 0x0C)
    assert [v for _, v in lcr] == [0x83, 0x03]  # DLAB on, then 8N1
    inside = log[lcr[0][0] : lcr[1][0]]
    return tuple(last_write(inside, uart + o) for o in (0x00, 0x04, 0x28))


def test_watchdog_armed_and_fed_by_the_loop(log):
    assert last_write(log, WDCLKSEL) == 0  # 4 MHz IRC, /4
    timeout_s = last_write(log, WDTC) * 4 / 4e6
    assert 0.1 < timeout_s <= 1.0  # longer than the 5-tick stall handler, short for safety
    assert last_write(log, WDMOD) == 3  # enable and reset
    feeds = [k for k, (op, a, _) in enumerate(log) if op == "F" and a == WDFEED]
    ticks = [k for k, (op, *_) in enumerate(log) if op == "T"]
    assert len(ticks) == 3 and feeds[0] < ticks[0]  # armed at init
    assert all(any(t < f < u for f in feeds) for t, u in zip(ticks, ticks[1:] + [len(log)]))
    assert last_write(log, SYST_RVR) == 100_000_000 // 50 - 1 and last_write(log, SYST_CSR) == 7


def test_watchdog_reset_is_seen_and_cleared(tmp_path):
    log, out = reglog(tmp_path, rsid=1 << 2)  # RSID: WDTR
    assert "watchdog reset 1" in out
    assert (RSID, 1 << 2) in [(a, v) for op, a, v in log if op == "W"]
    assert "watchdog reset 0" in reglog(tmp_path, rsid=1)[1]  # power-on reset


def test_every_configured_pin_exists_on_the_lqfp80(log):
    pins = set()
    for op, a, v in log:
        if op == "W" and a in PINSEL:
            k = PINSEL[a]
            for i in range(16):
                if (v >> 2 * i) & 3:  # a function other than GPIO
                    pins.add((k // 2, (k % 2) * 16 + i))
    assert pins == {(0, 2), (0, 3), (0, 15), (0, 16), (0, 22)}  # UART0, TXD1 RXD1 RTS1
    assert pins <= LQFP80, pins - LQFP80
    assert not any(op == "W" and a in PINMODE for op, a, _ in log)  # UART pins: pull-ups
