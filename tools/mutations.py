"""The mutations `tools/mutate.py` applies, one realistic mistake each. `both` marks a
mistake made the same way in the C core and its Python mirror (the identity tests
cannot see those); `C` one made in C alone; the others change a Python-only part.
Each has the fast tests to try first; the whole suite runs when they pass."""


def M(id, area, what, edits, tests):
    return {"id": id, "area": area, "what": what, "edits": edits, "tests": tests}


def both(c_file, c_old, c_new, py_file, py_old, py_new):
    return [(c_file, c_old, c_new), (py_file, py_old, py_new)]


CPG_C, CPG_PY = "csrc/hx_cpg.c", "hexapod/reference/hx_cpg.py"
POST_C, POST_PY = "csrc/hx_post.c", "hexapod/reference/hx_post.py"
TRAJ_C, TRAJ_PY = "csrc/hx_traj.c", "hexapod/reference/hx_traj.py"
IK_C, IK_PY = "csrc/hx_ik.c", "hexapod/reference/hx_ik.py"
FORCE_C, FORCE_PY = "csrc/hx_force.c", "hexapod/reference/hx_force.py"
CTRL_C, CTRL_PY = "csrc/hx_ctrl.c", "hexapod/reference/hx_ctrl.py"
CMD_C, CMD_PY = "csrc/hx_cmd.c", "hexapod/reference/hx_cmd.py"
BODY_C, BODY_PY = "csrc/hx_body.c", "hexapod/reference/hx_body.py"
DXL_C, DXL_PY = "csrc/dxl.c", "hexapod/reference/dxl.py"
CORE_TESTS = [
    "tests/test_golden.py",
    "tests/test_identity.py",
    "tests/test_gaits.py",
    "tests/test_cpg.py",
    "tests/test_force.py",
    "tests/test_kinematics.py",
    "tests/test_trajectory.py",
    "tests/test_boundaries.py",
    "tests/test_params.py",
    "tests/test_bad_input.py",
]
BUS_TESTS = ["tests/test_dxl.py", "tests/test_bus.py", "tests/test_faults.py"]
SIM_TESTS = ["tests/test_sim.py", "tests/test_metrics.py", "tests/test_video.py"]
STEER_TESTS = ["tests/test_steering.py", "tests/test_golden.py", "tests/test_steering_sim.py"]
FW_TESTS = ["tests/test_firmware.py"]
BODY_TESTS = ["tests/test_body.py", "tests/test_golden.py", "tests/test_body_sim.py"]

MUTATIONS = [
    # --- CPG (docs/spec.md section 2) -----------------------------------------------
    M(
        "cpg-rate-both",
        "both",
        "mu grows twice as fast",
        both(
            CPG_C,
            "st->mu += hx_div(par->cpg_rate * (d1 * d1 + d2 * d2), (double)p);",
            "st->mu += hx_div(2.0 * par->cpg_rate * (d1 * d1 + d2 * d2), (double)p);",
            CPG_PY,
            "st.mu += par.cpg_rate * (d1 * d1 + d2 * d2) / float(p)",
            "st.mu += 2.0 * par.cpg_rate * (d1 * d1 + d2 * d2) / float(p)",
        ),
        CORE_TESTS,
    ),
    M(
        "cpg-control-w12-both",
        "both",
        "control input uses w21 in place of w12",
        both(
            CPG_C,
            "c1 = st->mu * (par->w11 * d1 + par->w12 * d2);",
            "c1 = st->mu * (par->w11 * d1 + par->w21 * d2);",
            CPG_PY,
            "c1 = st.mu * (par.w11 * d1 + par.w12 * d2)",
            "c1 = st.mu * (par.w11 * d1 + par.w21 * d2)",
        ),
        CORE_TESTS,
    ),
    M(
        "cpg-restart-ge-both",
        "both",
        "restart at mu >= 0 instead of > 0",
        both(
            CPG_C,
            "if (st->mu > 0.0) {",
            "if (st->mu >= 0.0) {",
            CPG_PY,
            "if st.mu > 0.0:",
            "if st.mu >= 0.0:",
        ),
        CORE_TESTS,
    ),
    M(
        "cpg-timing-both",
        "both",
        "control event every p steps (the paper's wording)",
        [
            (CPG_C, "if (st->cpg_phase == p) {", "if (st->cpg_phase == p - 1) {"),
            (
                CPG_C,
                "st->cpg_phase = st->cpg_phase == p ? 0 :",
                "st->cpg_phase = st->cpg_phase == p - 1 ? 0 :",
            ),
            (CPG_PY, "if st.cpg_phase == p:", "if st.cpg_phase == p - 1:"),
            (
                CPG_PY,
                "st.cpg_phase = 0 if st.cpg_phase == p else",
                "st.cpg_phase = 0 if st.cpg_phase == p - 1 else",
            ),
        ],
        CORE_TESTS,
    ),
    M(
        "cpg-theta-c",
        "C",
        "neuron 2 takes theta1 (C only)",
        [(CPG_C, "n2 = hx_sigmoid(par->theta2 +", "n2 = hx_sigmoid(par->theta1 +")],
        CORE_TESTS,
    ),
    # --- correctly rounded sqrt and division in integers (csrc/hx_math.c) -----------
    M(
        "sqrt-truncated-c",
        "C",
        "root truncated instead of rounded (C only)",
        [("csrc/hx_math.c", "((r + 1) >> 1) - IMPLICIT", "(r >> 1) - IMPLICIT")],
        ["tests/test_math.py", "tests/test_identity.py"],
    ),
    M(
        "div-sticky-c",
        "C",
        "quotient rounded without the remainder's sticky bit (C only)",
        [("csrc/hx_math.c", "(rem != 0 || (q & 2))", "(q & 2)")],
        ["tests/test_math.py", "tests/test_identity.py"],
    ),
    # --- the ARM boards' soft float (firmware/boards/common/darith.S) ---------------
    M(
        "darith-add-tie-up-c",
        "C",
        "the add rounds a tie up, not to even (the boards' assembly)",
        [
            (
                "firmware/boards/common/darith.S",
                "    tst \\xl, #1                     @ a tie: to even\n    beq .Lpack\\sfx\n.Lup",
                "    b .Lup\\sfx\n.Lup",
            )
        ],
        ["tests/test_darith.py"],
    ),
    M(
        "darith-mul-sticky-c",
        "C",
        "the multiply's low word left out of the sticky bit (the boards' assembly)",
        [
            (
                "firmware/boards/common/dmul53.inc",
                "    cbnz r1, 3f                     @ or in the low word\n",
                "",
            )
        ],
        ["tests/test_darith.py"],
    ),
    M(
        "darith-cmp-zeros-c",
        "C",
        "-0 and +0 compared as different numbers (the boards' assembly)",
        [("firmware/boards/common/darith.S", "    moveq r0, #\\zeros", "    moveq r0, #0")],
        ["tests/test_darith.py"],
    ),
    # --- the ARM boards' polynomials (firmware/boards/common/dpoly.S) -----------------
    M(
        "dpoly-sticky-c",
        "C",
        "the sum's bits shifted past g left out of the sticky bit (the boards' assembly)",
        [("firmware/boards/common/dpoly.S", "    orr r4, r4, #1\n6:", "    nop\n6:")],
        ["tests/test_darith.py"],
    ),
    M(
        "dpoly-minus-exponent-c",
        "C",
        "a difference moved a place up without its exponent lowered (the boards' assembly)",
        [
            (
                "firmware/boards/common/dpoly.S",
                "    sub r3, r3, #0x100000\n.Lround:",
                "    nop\n.Lround:",
            )
        ],
        ["tests/test_darith.py"],
    ),
    # --- post-processing and delay line (section 3) ---------------------------------
    M(
        "post-offset-both",
        "both",
        "hysteresis input with its sign flipped",
        both(
            POST_C,
            "par->hyst_gain * (x1 - par->hyst_offset)",
            "par->hyst_gain * (par->hyst_offset - x1)",
            POST_PY,
            "par.hyst_gain * (x1 - par.hyst_offset)",
            "par.hyst_gain * (par.hyst_offset - x1)",
        ),
        CORE_TESTS,
    ),
    M(
        "post-offset-shift-both",
        "both",
        "hysteresis offset shifted by 0.05",
        both(
            POST_C,
            "par->hyst_gain * (x1 - par->hyst_offset)",
            "par->hyst_gain * (x1 - par->hyst_offset - 0.05)",
            POST_PY,
            "par.hyst_gain * (x1 - par.hyst_offset)",
            "par.hyst_gain * (x1 - par.hyst_offset - 0.05)",
        ),
        CORE_TESTS,
    ),
    M(
        "post-window-both",
        "both",
        "window W = 2p instead of 2p + 1",
        both(
            POST_C,
            "st->win = 2 * p + 1;",
            "st->win = 2 * p;",
            POST_PY,
            "st.win = 2 * p + 1",
            "st.win = 2 * p",
        ),
        CORE_TESTS,
    ),
    M(
        "post-down-both",
        "both",
        "stance slope over p windows instead of p - 1",
        both(
            POST_C,
            "2.0 / (double)((p - 1) * st->win)",
            "2.0 / (double)(p * st->win)",
            POST_PY,
            "2.0 / float((p - 1) * st.win)",
            "2.0 / float(p * st.win)",
        ),
        CORE_TESTS,
    ),
    M(
        "post-delay-lh-both",
        "both",
        "left side delayed by tau_L - tau",
        both(
            POST_C,
            "(leg >= 3 ? st->par.tau_l : 0)",
            "(leg >= 3 ? st->par.tau_l - st->par.tau : 0)",
            "hexapod/reference/hx_post.py",
            "(st.par.tau_l if leg >= 3 else 0)",
            "(st.par.tau_l - st.par.tau if leg >= 3 else 0)",
        ),
        CORE_TESTS,
    ),
    M(
        "post-legs-swapped-both",
        "both",
        "RF and RH delays swapped (which hip is front)",
        both(
            POST_C,
            "static const int n_tau[HX_LEGS] = {2, 1, 0, 2, 1, 0};",
            "static const int n_tau[HX_LEGS] = {0, 1, 2, 2, 1, 0};",
            POST_PY,
            "N_TAU = (2, 1, 0, 2, 1, 0)",
            "N_TAU = (0, 1, 2, 2, 1, 0)",
        ),
        CORE_TESTS,
    ),
    M(
        "post-clip-c",
        "C",
        "integrator clipped at 0.99 (C only)",
        [
            (
                POST_C,
                "if (st->o > 1.0)\n            st->o = 1.0;",
                "if (st->o > 0.99)\n            st->o = 0.99;",
            )
        ],
        CORE_TESTS,
    ),
    # --- trajectory (section 4) -----------------------------------------------------
    M(
        "traj-tent-both",
        "both",
        "tent peaks at s = 0.5",
        both(
            TRAJ_C,
            "*tz = s <= 0.0 ? s + 1.0 : 1.0 - s;",
            "*tz = s <= 0.5 ? s + 1.0 : 1.0 - s;",
            TRAJ_PY,
            "tz = s + 1.0 if s <= 0.0 else 1.0 - s",
            "tz = s + 1.0 if s <= 0.5 else 1.0 - s",
        ),
        CORE_TESTS,
    ),
    M(
        "traj-stride-both",
        "both",
        "the whole stride each side of neutral",
        both(
            CMD_C,
            "st->half_stride[leg][1] = 0.5 * dy;",
            "st->half_stride[leg][1] = dy;",
            CMD_PY,
            "0.5 * dy))",
            "dy))",
        ),
        CORE_TESTS,
    ),
    M(
        "traj-direction-both",
        "both",
        "stance pushes the foot forward (robot walks backwards)",
        both(
            CTRL_C,
            "foot[1] = par->neutral_y + ty * st->half_stride[leg][1];",
            "foot[1] = par->neutral_y - ty * st->half_stride[leg][1];",
            CTRL_PY,
            "par.neutral_y + ty * half_y",
            "par.neutral_y - ty * half_y",
        ),
        CORE_TESTS,
    ),
    M(
        "swing-ge-both",
        "both",
        "swing while the signal does not fall",
        both(
            CTRL_C,
            "sw[leg] = sig[leg] > st->sig_prev[leg];",
            "sw[leg] = sig[leg] >= st->sig_prev[leg];",
            CTRL_PY,
            "sw = [sig[leg] > st.sig_prev[leg]",
            "sw = [sig[leg] >= st.sig_prev[leg]",
        ),
        CORE_TESTS,
    ),
    # --- inverse kinematics (section 5) ---------------------------------------------
    M(
        "ik-reach-ge-both",
        "both",
        "a target exactly at full reach counts as out of reach",
        both(
            IK_C,
            "if (l_sq > g->lmax_sq) {",
            "if (l_sq >= g->lmax_sq) {",
            IK_PY,
            "if l_sq > g.lmax_sq:",
            "if l_sq >= g.lmax_sq:",
        ),
        CORE_TESTS,
    ),
    M(
        "ik-l1-both",
        "both",
        "coxa length left out (IK and FK alike)",
        both(
            IK_C,
            "rr = hx_sqrt(x * x + y * y) - par->l1;",
            "rr = hx_sqrt(x * x + y * y);",
            IK_PY,
            "rr = math.sqrt(x * x + y * y) - par.l1",
            "rr = math.sqrt(x * x + y * y)",
        )
        + [
            (
                IK_C,
                "r = par->l1 + par->l2 * c1 + par->l3 * c12;",
                "r = par->l2 * c1 + par->l3 * c12;",
            ),
            (IK_PY, "r = par.l1 + par.l2 * c1 + par.l3 * c12", "r = par.l2 * c1 + par.l3 * c12"),
        ],
        CORE_TESTS,
    ),
    M(
        "ik-tc-sign-both",
        "both",
        "TC sign flipped in IK and FK alike (a convention slip)",
        both(
            IK_C,
            "q[0] = clampd(hx_atan2(y, x),",
            "q[0] = clampd(hx_atan2(-y, x),",
            IK_PY,
            "q0, hit = _clamp(hx_atan2(y, x),",
            "q0, hit = _clamp(hx_atan2(-y, x),",
        )
        + [
            (IK_C, "foot[1] = r * s0;", "foot[1] = -r * s0;"),
            (
                IK_PY,
                "return (r * c0, r * s0, par.l2 * s1 + par.l3 * s12)",
                "return (r * c0, -r * s0, par.l2 * s1 + par.l3 * s12)",
            ),
        ],
        CORE_TESTS,
    ),
    M(
        "ik-fti-limit-both",
        "both",
        "FTi clamped to its lower limit on both sides",
        both(
            IK_C,
            "q[2] = clampd(hx_atan2(-s, -ca), par->fti_min, par->fti_max, &hit);",
            "q[2] = clampd(hx_atan2(-s, -ca), par->fti_min, par->fti_min, &hit);",
            IK_PY,
            "q2, hit = _clamp(hx_atan2(-s, -ca), par.fti_min, par.fti_max, hit)",
            "q2, hit = _clamp(hx_atan2(-s, -ca), par.fti_min, par.fti_min, hit)",
        ),
        CORE_TESTS,
    ),
    M(
        "ik-clamp-flag-c",
        "C",
        "an out-of-reach target not flagged (C only)",
        [(IK_C, "        l_sq = g->lmax_sq;\n        hit = 1u;", "        l_sq = g->lmax_sq;")],
        CORE_TESTS,
    ),
    # --- force feedback (section 6) -------------------------------------------------
    M(
        "force-s1-lt-both",
        "both",
        "S1 only below F_L, not at it",
        both(
            FORCE_C,
            "if (f <= par->f_low) {",
            "if (f < par->f_low) {",
            FORCE_PY,
            "if f <= par.f_low:",
            "if f < par.f_low:",
        ),
        CORE_TESTS,
    ),
    M(
        "force-s3-gt-both",
        "both",
        "S3 only above F_H, not at it",
        both(
            FORCE_C,
            "} else if (f >= par->f_high) {",
            "} else if (f > par->f_high) {",
            FORCE_PY,
            "elif f >= par.f_high:",
            "elif f > par.f_high:",
        ),
        CORE_TESTS,
    ),
    M(
        "force-s3-sign-both",
        "both",
        "S3 depresses instead of elevating",
        both(
            FORCE_C,
            "dz += par->r_slow;\n            state = HX_FB_S3;",
            "dz -= par->r_slow;\n            state = HX_FB_S3;",
            FORCE_PY,
            "dz += par.r_slow\n            state = FB_S3",
            "dz -= par.r_slow\n            state = FB_S3",
        ),
        CORE_TESTS,
    ),
    M(
        "force-load-both",
        "both",
        "static leg load over 4 legs, not 6",
        both(
            CTRL_C,
            "st->inv_leg_load = (double)HX_LEGS / (total_mass(par) * par->gravity);",
            "st->inv_leg_load = 4.0 / (total_mass(par) * par->gravity);",
            CTRL_PY,
            "st.inv_leg_load = float(NLEGS) / (_total_mass(par) * par.gravity)",
            "st.inv_leg_load = 4.0 / (_total_mass(par) * par.gravity)",
        ),
        CORE_TESTS,
    ),
    M(
        "force-reject-negative-both",
        "both",
        "negative readings accepted",
        both(
            CTRL_C,
            "int valid = hx_isfinite(f) && f >= 0.0;",
            "int valid = hx_isfinite(f);",
            CTRL_PY,
            "valid = is_finite(f) and f >= 0.0",
            "valid = is_finite(f)",
        ),
        CORE_TESTS,
    ),
    M(
        "force-clamp-c",
        "C",
        "dz not clamped at dz_max (C only)",
        [(FORCE_C, "        else if (dz > par->dz_max)\n            dz = par->dz_max;", "")],
        CORE_TESTS,
    ),
    M(
        "params-delay-limit-both",
        "both",
        "delay sum allowed one past the line",
        both(
            CTRL_C,
            "par->tau_l + 2 * par->tau > HX_DELAY_LEN - 1",
            "par->tau_l + 2 * par->tau > HX_DELAY_LEN",
            CTRL_PY,
            "par.tau_l + 2 * par.tau <= DELAY_LEN - 1",
            "par.tau_l + 2 * par.tau <= DELAY_LEN",
        ),
        CORE_TESTS,
    ),
    # --- the Dynamixel codec --------------------------------------------------------
    M(
        "dxl-p1-checksum-both",
        "both",
        "P1 checksum without the length byte",
        both(
            DXL_C,
            "sum = (unsigned)id + buf[3] + inst;",
            "sum = (unsigned)id + inst;",
            DXL_PY,
            'return b"\\xff\\xff" + body + bytes([~sum(body) & 0xFF])',
            'return b"\\xff\\xff" + body + bytes([~(sum(body) - body[1]) & 0xFF])',
        ),
        BUS_TESTS,
    ),
    M(
        "dxl-stuffing-both",
        "both",
        "P2 unstuffing never drops the stuffed FD",
        both(
            DXL_C,
            "if (m >= 3 && body[m - 3] == 0xFF && body[m - 2] == 0xFF && body[m - 1] == 0xFD)",
            "if (0)",
            DXL_PY,
            "if len(body) >= 3 and body[-3] == 0xFF and body[-2] == 0xFF and body[-1] == 0xFD:",
            "if False:",
        ),
        BUS_TESTS,
    ),
    M(
        "dxl-gap-gt-both",
        "both",
        "gap rule fires only beyond the bound",
        both(
            DXL_C,
            "(uint32_t)(now - d->last) >= d->gap",
            "(uint32_t)(now - d->last) > d->gap",
            DXL_PY,
            "(now - self.last) & 0xFFFFFFFF >= self.gap",
            "(now - self.last) & 0xFFFFFFFF > self.gap",
        ),
        BUS_TESTS,
    ),
    M(
        "dxl-crc-c",
        "C",
        "CRC polynomial 0x8408 (C only)",
        [(DXL_C, "((unsigned)crc << 1) ^ 0x8005u", "((unsigned)crc << 1) ^ 0x8408u")],
        BUS_TESTS,
    ),
    # --- bus master, emulator, calibration ------------------------------------------
    M(
        "master-retries",
        "bus",
        "one retry fewer than asked",
        [
            (
                "hexapod/bus/master.py",
                "for attempt in range(self.retries + 1):",
                "for attempt in range(self.retries):",
            )
        ],
        BUS_TESTS,
    ),
    M(
        "master-no-flush",
        "bus",
        "stale input not flushed before a request",
        [("hexapod/bus/master.py", "            self.ser.reset_input_buffer()\n", "")],
        BUS_TESTS,
    ),
    M(
        "master-timeout-double",
        "bus",
        "the reply timeout doubled",
        [
            (
                "hexapod/bus/master.py",
                "            for chunk in self._chunks(time.monotonic() + self.timeout):\n                if take(",
                "            for chunk in self._chunks(time.monotonic() + 2 * self.timeout):\n                if take(",
            )
        ],
        BUS_TESTS,
    ),
    M(
        "emulator-delay-units",
        "bus",
        "return delay in 4 us units instead of 2",
        [
            (
                "hexapod/bus/emulator.py",
                "            self.sleep(RETURN_DELAY_UNIT_S * delay)",
                "            self.sleep(2 * RETURN_DELAY_UNIT_S * delay)",
            )
        ],
        BUS_TESTS,
    ),
    M(
        "emulator-srl",
        "bus",
        "status return level 1 also answers writes",
        [
            (
                "hexapod/bus/emulator.py",
                "and level >= 1)\n            or level >= 2\n",
                "and level >= 1)\n            or level >= 1\n",
            )
        ],
        BUS_TESTS,
    ),
    M(
        "calibration-sign",
        "bus",
        "calibration sign ignored when converting to ticks",
        [
            (
                "hexapod/bus/calibration.py",
                "joint.zero + joint.sign * q * tab.ticks_per_rad()",
                "joint.zero + q * tab.ticks_per_rad()",
            )
        ],
        BUS_TESTS,
    ),
    M(
        "torque-off-no-verify",
        "bus",
        "torque-off read-back reports every servo off",
        [
            (
                "hexapod/bus/robot.py",
                "(rep.on if self.bus.read_int(ident, self.tab.torque_enable) else rep.off).append(\n                    ident\n                )",
                "rep.off.append(ident)",
            )
        ],
        BUS_TESTS,
    ),
    # --- the simulation and its metrics ---------------------------------------------
    M(
        "sim-roll-sign",
        "sim",
        "roll's sign flipped in the IMU",
        [
            (
                "hexapod/sim/world.py",
                "roll = math.atan2(-right[2], up[2])",
                "roll = math.atan2(right[2], up[2])",
            )
        ],
        SIM_TESTS,
    ),
    M(
        "sim-foot-force",
        "sim",
        "foot sensor reads half the spring force",
        [
            (
                "hexapod/sim/world.py",
                "max(0.0, -k * get(leg.slider))",
                "max(0.0, -0.5 * k * get(leg.slider))",
            )
        ],
        SIM_TESTS,
    ),
    M(
        "metrics-window",
        "sim",
        "distance measured from step 0, not the window's start",
        [
            (
                "hexapod/sim/metrics.py",
                '"forward_distance_m": float(d[1]),',
                '"forward_distance_m": float(body[-1, 1] - log["body"][0, 1]),',
            )
        ],
        SIM_TESTS,
    ),
    M(
        "metrics-stance-ge",
        "sim",
        "stance at exactly F_L",
        [
            (
                "hexapod/sim/metrics.py",
                'return log["forces"] > params.f_low * params.leg_load',
                'return log["forces"] >= params.f_low * params.leg_load',
            )
        ],
        SIM_TESTS,
    ),
    M(
        "metrics-heading",
        "sim",
        "heading drift from the first sample to the mean",
        [
            (
                "hexapod/sim/metrics.py",
                '"heading_drift_deg": math.degrees(yaw[-1] - yaw[0])',
                '"heading_drift_deg": math.degrees(yaw.mean() - yaw[0])',
            )
        ],
        SIM_TESTS,
    ),
    M(
        "metrics-body-frame",
        "sim",
        "body-frame velocity turned by +yaw, not -yaw",
        [
            (
                "hexapod/sim/metrics.py",
                "[c * step[:, 0] + s * step[:, 1], -s * step[:, 0] + c * step[:, 1], np.diff(yaw)]",
                "[c * step[:, 0] - s * step[:, 1], s * step[:, 0] + c * step[:, 1], np.diff(yaw)]",
            )
        ],
        SIM_TESTS,
    ),
    # --- steering (docs/spec.md section 10) -----------------------------------------
    M(
        "cmd-mirror-both",
        "both",
        "left legs' sideways stride not mirrored into the leg frame",
        both(
            CMD_C,
            "st->half_stride[leg][0] = 0.5 * (leg < 3 ? dx : -dx);",
            "st->half_stride[leg][0] = 0.5 * dx;",
            CMD_PY,
            "half.append((0.5 * (dx if leg < 3 else -dx), 0.5 * dy))",
            "half.append((0.5 * dx, 0.5 * dy))",
        ),
        STEER_TESTS,
    ),
    M(
        "cmd-yaw-sign-both",
        "both",
        "turning term of the forward stride with the wrong sign",
        both(
            CMD_C,
            "dy = D[1] + D[2] * st->foot_x[leg];\n        st->half_stride",
            "dy = D[1] - D[2] * st->foot_x[leg];\n        st->half_stride",
            CMD_PY,
            "half.append((0.5 * (dx if leg < 3 else -dx), 0.5 * dy))",
            "half.append((0.5 * (dx if leg < 3 else -dx), 0.5 * (D[1] - D[2] * st.foot_x[leg])))",
        ),
        STEER_TESTS,
    ),
    M(
        "cmd-no-ramp-both",
        "both",
        "the stride jumps to its goal (no rate limit)",
        both(
            CMD_C,
            "lim = hx_div(st->par.stride, (double)hx_stance_steps(st));",
            "lim = 1e3;",
            CMD_PY,
            "lim = st.par.stride / float(hx_stance_steps(st))",
            "lim = 1e3",
        ),
        STEER_TESTS,
    ),
    M(
        "cmd-stance-steps-both",
        "both",
        "stance duration counted as the whole cycle",
        both(
            CMD_C,
            "int n = (st->p - 1) * (2 * st->p + 1);",
            "int n = st->p * (2 * st->p + 1);",
            CMD_PY,
            "n = (st.p - 1) * (2 * st.p + 1)",
            "n = st.p * (2 * st.p + 1)",
        ),
        STEER_TESTS,
    ),
    M(
        "cmd-reach-min-both",
        "both",
        "reach scale from the least loaded leg, not the most",
        both(
            CMD_C,
            "        if (q > m)\n            m = q;\n    }\n    return m;",
            "        if (q < m || leg == 0)\n            m = q;\n    }\n    return m;",
            CMD_PY,
            "        if q > m:\n            m = q\n    return m",
            "        if q < m or leg == 0:\n            m = q\n    return m",
        ),
        STEER_TESTS,
    ),
    M(
        "cmd-period-both",
        "both",
        "a gait change keeps the old gait's stride goal",
        both(
            CTRL_C,
            "        hx_cmd_set_period(st);\n",
            "",
            CTRL_PY,
            "        hx_cmd_set_period(st)\n",
            "",
        ),
        STEER_TESTS,
    ),
    M(
        "cmd-nan-c",
        "C",
        "the C core takes a NaN yaw rate",
        [
            (
                CMD_C,
                "if (!hx_isfinite(vx) || !hx_isfinite(vy) || !hx_isfinite(wz) ||",
                "if (!hx_isfinite(vx) || !hx_isfinite(vy) ||",
            )
        ],
        STEER_TESTS,
    ),
    # --- the simulated robot on the bus, the firmware in the loop ----------------------
    M(
        "simbus-any-sync",
        "bus",
        "the simulation steps at every SYNC_WRITE, not only goals",
        [
            (
                "hexapod/bus/sim_servos.py",
                "            if addr <= self.cal.table.goal_position.addr < addr + n:\n                self.step()",
                "            self.step()",
            )
        ],
        ["tests/test_simbus.py", "tests/test_firmware_loop.py"],
    ),
    M(
        "fil-no-token",
        "firmware",
        "no silence token after a lost reply (the FIL wire)",
        [
            (
                "hexapod/bus/sim_servos.py",
                '            super().write_wire(FIL_ESCAPE + b"\\x00")',
                "            pass",
            )
        ],
        ["tests/test_firmware_loop.py"],
    ),
    M(
        "fil-no-escape",
        "firmware",
        "0xFD bytes of replies not escaped on the FIL wire",
        [
            (
                "hexapod/bus/sim_servos.py",
                "super().write_wire(data.replace(FIL_ESCAPE, FIL_ESCAPE * 2) if self.fil else data)",
                "super().write_wire(data)",
            )
        ],
        ["tests/test_firmware_loop.py"],
    ),
    # --- the firmware loop ----------------------------------------------------------
    M(
        "fw-roundrobin",
        "firmware",
        "round-robin starts at servo 2",
        [
            (
                "firmware/main.c",
                "uint8_t id = (uint8_t)(tick % NSERVOS + 1);",
                "uint8_t id = (uint8_t)((tick + 1) % NSERVOS + 1);",
            ),
            (
                "hexapod/firmware/mirror.py",
                "ident = self.tick % NJOINTS + 1",
                "ident = (self.tick + 1) % NJOINTS + 1",
            ),
        ],
        FW_TESTS,
    ),
    M(
        "fw-clamp",
        "firmware",
        "goal clamped at 1022 (firmware and model alike)",
        [
            (
                "firmware/main.c",
                "    if (t > 1023.0)\n        t = 1023.0;",
                "    if (t > 1022.0)\n        t = 1022.0;",
            ),
            (
                "hexapod/firmware/mirror.py",
                "    if t > 1023.0:\n        t = 1023.0",
                "    if t > 1022.0:\n        t = 1022.0",
            ),
        ],
        FW_TESTS,
    ),
    M(
        "fw-stall-ignored",
        "firmware",
        "a stall does not stop the loop",
        [
            (
                "firmware/main.c",
                '        running = 0;\n            put("W stall: safe stance\\n");',
                '        put("W stall: safe stance\\n");',
            )
        ],
        FW_TESTS,
    ),
    M(
        "fw-v-units-c",
        "firmware",
        "v command read in cm/s (firmware only)",
        [
            (
                "firmware/main.c",
                "hx_set_command(&st, c->v[0] / 1000.0, c->v[1] / 1000.0, c->v[2] / 1000.0)",
                "hx_set_command(&st, c->v[0] / 100.0, c->v[1] / 100.0, c->v[2] / 1000.0)",
            )
        ],
        FW_TESTS,
    ),
    M(
        "fw-v-sign-both",
        "firmware",
        "v's minus sign dropped (firmware and model alike)",
        [
            ("firmware/main.c", "*v = neg ? -(int32_t)u : (int32_t)u;", "*v = (int32_t)u;"),
            (
                "hexapod/firmware/mirror.py",
                "return None if r is None else (-r[0] if neg else r[0], r[1])",
                "return None if r is None else (r[0], r[1])",
            ),
        ],
        FW_TESTS,
    ),
    M(
        "fw-leg-fault-c",
        "firmware",
        "the overloaded leg's torque not cut (firmware only)",
        [
            (
                "firmware/main.c",
                "        torque((uint8_t)(3 * leg + 1), 3, 0);",
                "        torque((uint8_t)(3 * leg + 1), 3, 1);",
            )
        ],
        FW_TESTS,
    ),
    M(
        "fw-power-on-torque-c",
        "firmware",
        "the last servo left without torque at power-on (firmware only)",
        [("firmware/main.c", "    torque(1, NSERVOS, 1);", "    torque(1, NSERVOS - 1, 1);")],
        FW_TESTS,
    ),
    # --- body-level feedback (docs/spec.md section 11) -------------------------------
    M(
        "body-heading-sign-both",
        "both",
        "heading error with its sign flipped",
        both(
            BODY_C,
            "hx_wrap(st->hh_target - hx_wrap(yaw))",
            "hx_wrap(hx_wrap(yaw) - st->hh_target)",
            BODY_PY,
            "wrap(st.hh_target - wrap(yaw))",
            "wrap(wrap(yaw) - st.hh_target)",
        ),
        BODY_TESTS,
    ),
    M(
        "body-heading-fixed-both",
        "both",
        "the held heading ignores the commanded yaw rate",
        both(
            BODY_C,
            "(st->cmd_on ? st->cmd[2] : 0.0) * par->dt",
            "0.0 * par->dt",
            BODY_PY,
            "(st.cmd[2] if st.cmd_on else 0.0) * par.dt",
            "0.0 * par.dt",
        ),
        BODY_TESTS,
    ),
    M(
        "body-level-roll-sign-both",
        "both",
        "levelling pushes the high side down in roll",
        both(
            BODY_C,
            "(st->foot_x[leg] - st->lv_cx) * st->lv_u[0]) * st->inv_lift",
            "(st->lv_cx - st->foot_x[leg]) * st->lv_u[0]) * st->inv_lift",
            BODY_PY,
            "(st.foot_x[leg] - st.lv_cx) * st.lv_u[0]) * st.inv_lift",
            "(st.lv_cx - st.foot_x[leg]) * st.lv_u[0]) * st.inv_lift",
        ),
        BODY_TESTS,
    ),
    M(
        "body-level-in-swing-both",
        "both",
        "levelling offsets swing legs too",
        both(
            BODY_C,
            "    if (!swing)\n        goal = clampd(",
            "    if (swing || !swing)\n        goal = clampd(",
            BODY_PY,
            "    if not swing:\n        goal = _clamp(",
            "    if True:\n        goal = _clamp(",
        ),
        BODY_TESTS,
    ),
    M(
        "body-deadband-both",
        "both",
        "deadband ignored",
        both(
            BODY_C,
            "static double deadband(double e, double d) { return e > d ? e - d : e < -d ? e + d : 0.0; }",
            "static double deadband(double e, double d) { return d == d ? e : 0.0; }",
            BODY_PY,
            "return e - d if e > d else e + d if e < -d else 0.0",
            "return e",
        ),
        BODY_TESTS,
    ),
    M(
        "body-level-jump-both",
        "both",
        "levelling offset jumps to its goal (no rate limit)",
        both(
            BODY_C,
            "st->dzl[leg] = d > r ? st->dzl[leg] + r : d < -r ? st->dzl[leg] - r : goal;",
            "st->dzl[leg] = d == d ? goal : goal;",
            BODY_PY,
            "st.dzl[leg] = st.dzl[leg] + r if d > r else st.dzl[leg] - r if d < -r else goal",
            "st.dzl[leg] = goal",
        ),
        BODY_TESTS,
    ),
    M(
        "body-lifted-searched-both",
        "both",
        "a leg levelling lifts is searched for ground anyway",
        both(
            FORCE_C,
            "            if (!lifted)\n",
            "            if (lifted || !lifted)\n",
            FORCE_PY,
            "            if not lifted:",
            "            if lifted or not lifted:",
        ),
        BODY_TESTS,
    ),
    M(
        "body-lifted-sign-both",
        "both",
        "the legs levelling pushes down are the ones not searched",
        both(
            CTRL_C,
            "hx_force_step(st, leg, swing, valid, f, par->level && lz > 0.0)",
            "hx_force_step(st, leg, swing, valid, f, par->level && lz < 0.0)",
            CTRL_PY,
            "hx_force_step(st, leg, swing, valid, f, par.level and lz > 0.0)",
            "hx_force_step(st, leg, swing, valid, f, par.level and lz < 0.0)",
        ),
        BODY_TESTS,
    ),
    M(
        "body-imu-range-c",
        "C",
        "IMU readings beyond 2 pi accepted (C only)",
        [
            (
                "csrc/hx_math.c",
                "return hx_isfinite(a) && a >= -2.0 * HX_PI && a <= 2.0 * HX_PI;",
                "return hx_isfinite(a);",
            )
        ],
        BODY_TESTS,
    ),
    # --- pose estimate, navigator, stalls (docs/spec.md section 14) -------------------
    M(
        "pose-rotation-sign-both",
        "both",
        "the odometry's rotation with its sign flipped",
        both(
            "csrc/hx_pose.c",
            "num += qy * dx - qx * dy;",
            "num += qx * dy - qy * dx;",
            "hexapod/reference/hx_pose.py",
            "num += qy * dx - qx * dy",
            "num += qx * dy - qy * dx",
        ),
        ["tests/test_pose.py"],
    ),
    M(
        "pose-sincos-stale-c",
        "C",
        "the estimate's yaw's sine and cosine kept for ever (C only)",
        [
            (
                "csrc/hx_pose.c",
                "if (!hx_same(st->pose[2], st->pose_sc_at)) {",
                "if (!hx_same(st->pose_sc_at, st->pose_sc_at)) {",
            )
        ],
        ["tests/test_pose.py"],
    ),
    M(
        "nav-goal-left-c",
        "C",
        "the navigator's command never marks the stride's goal stale (C only)",
        [
            (
                "csrc/hx_nav.c",
                "    st->cmd_on = 1;\n    st->cmd_stale = 1;\n}",
                "    st->cmd_on = 1;\n}",
            )
        ],
        ["tests/test_pose.py"],
    ),
    M(
        "plan-switch-c",
        "C",
        "the plan takes the other side on any step fewer: no hysteresis (C only)",
        [
            (
                "csrc/hx_nav.c",
                "steps += side ? PLAN_SWITCH : 0;",
                "steps += 0;",
            )
        ],
        ["tests/test_obstacles.py"],
    ),
    M(
        "map-forgotten-both",
        "both",
        "the plan's walls leave out the map's points",
        both(
            "csrc/hx_nav.c",
            "for (k = 0; k < st->obst_n + st->map_n; k++) { /* the walls",
            "for (k = 0; k < st->obst_n; k++) { /* the walls",
            "hexapod/reference/hx_nav.py",
            "for ox, oy in st.obst + st.map:  # the walls",
            "for ox, oy in st.obst:  # the walls",
        ),
        ["tests/test_obstacles.py"],
    ),
    M(
        "nav-turn-sign-both",
        "both",
        "the navigator turns away from its look-ahead point",
        both(
            "csrc/hx_nav.c",
            "e = hx_atan2(-bx, by);",
            "e = hx_atan2(bx, by);",
            "hexapod/reference/hx_nav.py",
            "e = hx_atan2(-bx, by)",
            "e = hx_atan2(bx, by)",
        ),
        ["tests/test_pose.py"],
    ),
    M(
        "stall-never-gives-up-both",
        "both",
        "the navigator recovers from stalls for ever",
        both(
            "csrc/hx_nav.c",
            "if (++st->nav_tries > st->par.stall_tries) {",
            "if (++st->nav_tries > 1000000) {",
            "hexapod/reference/hx_nav.py",
            "if st.nav_tries > st.par.stall_tries:",
            "if st.nav_tries > 1000000:",
        ),
        ["tests/test_pose.py"],
    ),
    M(
        "stall-window-of-steps-both",
        "both",
        "the progress window counts steps, not the speed asked (the rule before 2026-12-25)",
        both(
            "csrc/hx_nav.c",
            "if ((st->nav_tw += asked) >= steps_of(st, par->stall_window)) {",
            "if ((st->nav_tw += 1.0) >= steps_of(st, par->stall_window)) {",
            "hexapod/reference/hx_nav.py",
            "st.nav_tw += asked",
            "st.nav_tw += 1.0",
        ),
        ["tests/test_pose.py"],
    ),
    M(
        "stall-turn-not-turned-both",
        "both",
        "a turn held at its limit is a stall however far the heading turned",
        both(
            "csrc/hx_nav.c",
            "if (st->nav_sat_turned < par->stall_progress * lim * par->stall_turn_s)",
            "if (st->nav_sat_turned < 1e9 * lim)",
            "hexapod/reference/hx_nav.py",
            "if st.nav_sat_turned < par.stall_progress * lim * par.stall_turn_s:",
            "if st.nav_sat_turned < 1e9 * lim:",
        ),
        ["tests/test_pose.py"],
    ),
    M(
        "avoid-turn-sign-both",
        "both",
        "avoidance turns towards the near side",
        both(
            "csrc/hx_nav.c",
            "*wz = s == 0 ? lim : -lim;",
            "*wz = s == 0 ? -lim : lim;",
            "hexapod/reference/hx_nav.py",
            "return True, lim if s == 0 else -lim, k",
            "return True, -lim if s == 0 else lim, k",
        ),
        ["tests/test_obstacles.py"],
    ),
    M(
        "avoid-no-hysteresis-both",
        "both",
        "avoidance leaves at the threshold it entered by (dithering)",
        both(
            "csrc/hx_nav.c",
            "st->avoid_near[s] ? d[s] <= par->avoid_clear : d[s] < par->avoid_near;",
            "d[s] < par->avoid_near;",
            "hexapod/reference/hx_nav.py",
            "d[s] <= par.avoid_clear if st.avoid_near[s] else d[s] < par.avoid_near",
            "d[s] < par.avoid_near",
        ),
        ["tests/test_obstacles.py"],
    ),
    M(
        "avoid-memory-forgets-both",
        "both",
        "avoidance's memory keeps nothing (its ring never fills)",
        both(
            "csrc/hx_nav.c",
            "        if (st->obst_n < HX_OBST_MAX)\n            st->obst_n++;",
            "",
            "hexapod/reference/hx_nav.py",
            "        if len(st.obst) < OBST_MAX:\n            st.obst.append((wx, wy))\n"
            "        else:\n            st.obst[st.obst_next] = (wx, wy)\n",
            "",
        ),
        ["tests/test_obstacles.py"],
    ),
    M(
        "avoid-plan-no-walls-both",
        "both",
        "the avoidance's plan puts up no walls",
        both(
            "csrc/hx_nav.c",
            "d[(y + 1) * w + x + 1] = PLAN_WALL;",
            "(void)0;",
            "hexapod/reference/hx_nav.py",
            "                    d[y * n + x] = _PLAN_WALL",
            "                    pass",
        ),
        ["tests/test_obstacles.py"],
    ),
    M(
        "avoid-plan-blocked-ways-both",
        "both",
        "the avoidance's plan takes a way without testing it is free",
        both(
            "csrc/hx_nav.c",
            "free_along(st, q, n, v[0], v[1], look, -1.0) < look)",
            "free_along(st, q, n, v[0], v[1], look, -1.0) < 0.0)",
            "hexapod/reference/hx_nav.py",
            "_free_along(st.par, q, vx, vy, look, -1.0) < look:",
            "_free_along(st.par, q, vx, vy, look, -1.0) < 0.0:",
        ),
        ["tests/test_obstacles.py"],
    ),
    M(
        "fw-imu-order-c",
        "firmware",
        "roll and pitch registers swapped (firmware only)",
        [
            ("firmware/main.c", "in.roll = node ? node_value(6,", "in.roll = node ? node_value(7,"),
            (
                "firmware/main.c",
                "in.pitch = node ? node_value(7,",
                "in.pitch = node ? node_value(6,",
            ),
        ],
        FW_TESTS,
    ),
]
