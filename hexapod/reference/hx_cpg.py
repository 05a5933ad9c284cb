"""Chaos-control CPG (paper 2.1, eqs 1-4; docs/spec.md section 2): mirror of csrc/hx_cpg.c."""
from ..params import PMAX
from .hx_math import hx_sigmoid


def hx_cpg_restart(st):
    st.x1 = 0.0
    st.x2 = 0.0
    st.mu = st.par.mu_init
    st.cpg_phase = 0
    st.hist_idx = 0
    st.h1[0] = 0.0
    st.h2[0] = 0.0


def hx_cpg_step(st):
    """One network step; True if mu > 0 forced a restart."""
    par = st.par
    c1 = c2 = 0.0
    p = st.p
    if st.cpg_phase == p:  # control event: compare with x(t - p)
        j = st.hist_idx - p
        if j < 0:
            j += PMAX + 1
        d1 = st.x1 - st.h1[j]
        d2 = st.x2 - st.h2[j]
        c1 = st.mu * (par.w11 * d1 + par.w12 * d2)
        c2 = st.mu * (par.w21 * d1 + par.w22 * d2)
        st.mu += par.cpg_rate * (d1 * d1 + d2 * d2) / float(p)
    n1 = hx_sigmoid(par.theta1 + par.w11 * st.x1 + par.w12 * st.x2 + c1)
    n2 = hx_sigmoid(par.theta2 + par.w21 * st.x1 + par.w22 * st.x2 + c2)
    st.x1 = n1
    st.x2 = n2
    st.cpg_phase = 0 if st.cpg_phase == p else st.cpg_phase + 1
    st.hist_idx = 0 if st.hist_idx == PMAX else st.hist_idx + 1
    st.h1[st.hist_idx] = n1
    st.h2[st.hist_idx] = n2
    if st.mu > 0.0:  # mu only grows: past 0 the control has failed for good
        hx_cpg_restart(st)
        return True
    return False
