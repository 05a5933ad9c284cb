"""Post-processing and delay line (paper 2.2, eq 5; docs/spec.md section 3): mirror of
csrc/hx_post.c."""
from ..params import DELAY_LEN, LEGS
from .hx_math import hx_tanh

N_TAU = (2, 1, 0, 2, 1, 0)  # RF, RM, RH, LF, LM, LH in multiples of tau


def hx_post_set_period(st):
    p = st.p
    st.win = 2 * p + 1
    st.win_phase = 0
    st.up = 2.0 / float(st.win)
    st.down = 2.0 / float((p - 1) * st.win) if p > 1 else 0.0


def hx_post_reset(st):
    st.a = 0.0
    st.o = 0.0
    st.g_in = 0.0
    st.g_out = 0.0  # tanh(0)
    st.delay = [0.0] * DELAY_LEN
    st.head = 0
    st.sig_prev = [0.0] * len(LEGS)


def hx_post_step(st, x1):
    par = st.par
    u = par.hyst_gain * (x1 - par.hyst_offset) if st.win_phase == 0 else 0.0
    s = par.hyst_steep * (par.hyst_self * st.a + u)
    if s != st.g_in:  # between kicks the latch repeats its argument: keep the value
        st.g_in = s
        st.g_out = hx_tanh(s)
    a = st.g_out
    st.win_phase = 0 if st.win_phase + 1 == st.win else st.win_phase + 1
    if par.latch_reset and (a - st.a > 0.5 or st.a - a > 0.5):
        st.o = -1.0 if a > 0.0 else 1.0
    if st.p > 1:  # p = 1: stand still, output held
        st.o += st.up if a > 0.0 else -st.down
        if st.o > 1.0:
            st.o = 1.0
        elif st.o < -1.0:
            st.o = -1.0
    st.a = a
    st.head = 0 if st.head + 1 == DELAY_LEN else st.head + 1
    st.delay[st.head] = st.o


def hx_post_signal(st, leg):
    """RH o(t), RM o(t - tau), RF o(t - 2 tau), left legs tau_l later."""
    lag = N_TAU[leg] * st.par.tau + (st.par.tau_l if leg >= 3 else 0)
    j = st.head - lag
    if j < 0:
        j += DELAY_LEN
    return st.delay[j]
