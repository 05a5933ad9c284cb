"""Contact-force feedback (paper 2.5; docs/spec.md section 6): mirror of csrc/hx_force.c."""
from ..params import FB_NONE, FB_S1, FB_S2, FB_S3, FB_S4


def hx_force_step(st, leg, swing, valid, force, lifted):
    par = st.par
    dz = st.dz[leg]
    if not par.feedback or swing or not valid:  # back to the predefined path at 2/W per step
        if dz > st.up:
            dz -= st.up
        elif dz < -st.up:
            dz += st.up
        else:
            dz = 0.0
        state = FB_NONE
    else:
        f = force * st.inv_leg_load
        d = -dz
        if f <= par.f_low:
            if not lifted:  # levelling holds it up (ours): it lost its load by that
                dz -= par.r_fast
            state = FB_S1
        elif d <= par.d_pre:
            dz -= par.r_slow
            state = FB_S4
        elif f >= par.f_high:
            dz += par.r_slow
            state = FB_S3
        else:
            state = FB_S2
        if dz < par.dz_min:
            dz = par.dz_min
        elif dz > par.dz_max:
            dz = par.dz_max
    st.dz[leg] = dz
    return state
