/* The fixed-step pipeline: sensors -> CPG -> post-processing -> trajectory ->
 * force feedback -> kinematics -> joint targets. Parameters and their checks. */
#include "hx_math.h"
#include "hx_stages.h"

void hx_params_default(hx_params *par)
{
    static const hx_params d = { /* in flash, not 850 bytes of the M3's stack */
        .dt = 0.02,
        .w11 = -22.0, .w12 = 5.9, .w21 = -6.6, .w22 = 0.0,
        .theta1 = -3.4, .theta2 = 3.8,
        .cpg_rate = 0.05, .mu_init = -1.0,
        .hyst_gain = 8.0, .hyst_offset = 0.5, .hyst_self = 1.1, .hyst_steep = 5.0,
        .latch_reset = 0,
        .tau = 18, .tau_l = 90,
        .stride = 0.10, .lift = 0.05, .swing_profile = HX_SWING_TENT,
        .model = HX_MODEL_IK,
        .l1 = 0.05, .l2 = 0.08, .l3 = 0.12,
        .neutral_x = 0.13, .neutral_y = 0.0, .neutral_z = -0.10,
        .tc_min = -1.2, .tc_max = 1.2, .ctr_min = -1.5, .ctr_max = 1.5,
        .fti_min = -2.8, .fti_max = 0.0,
        .fwd_k1 = 0.37, .fwd_k2 = 0.6,
        .feedback = 1,
        .f_low = 0.3, .f_high = 0.6, .r_fast = 0.06, .r_slow = 0.02, .d_pre = 0.0,
        .dz_min = -0.5, .dz_max = 0.5,
        .gravity = 9.81,
        .body_length = 0.36, .body_width = 0.14, .body_height = 0.05, .body_mass = 1.6,
        .hip_x = 0.07, .hip_y = 0.15,
        .coxa_mass = 0.04, .femur_mass = 0.07, .tibia_mass = 0.05, .foot_mass = 0.01,
        .servo_torque = 2.5, .servo_speed = 6.0, .servo_range = 0x1.4f1a6c638d03fp+2,
        .servo_steps = 1024,
        .foot_k = 1500.0, .foot_c = 20.0, .foot_travel = 0.01,
        .heading_hold = 0, .heading_gain = 16.0, .heading_max = 0.4,
        .level = 0, .level_kp = 3.0, .level_ki = 8.0, .level_deadband = 0.0025,
        .level_i_max = 0.1, .level_tau = 0.0, .level_max = 0.25, .level_rate = 1.0,
        .incline = 0, .incline_tau = 1.0, .incline_max = 0.05,
        .auto_gait = 0, .terrain_tilt = 0.12, .terrain_rough = 0.28, .terrain_bumpy = 0.08,
        .terrain_soft = 1.1, .terrain_calm4 = 0.0031, .terrain_calm5 = 0.0082,
        .terrain_calm6 = 0.0104, .terrain_calm8 = 0.0062, .terrain_calm9 = 0.0068,
        .terrain_hold = 2, .terrain_settle = 2, .terrain_turn = 0.1,
        .gait_firm = 4, .gait_gravel = 6, .gait_grass = 5, .gait_slope = 9,
        .pose = 0, .pose_stride_x = 1.0, .pose_stride_y = 1.0,
        .nav = 0, .nav_lookahead = 0.3, .nav_arrive = 0.15, .nav_slow = 0.3, .nav_speed = 0.6,
        .nav_turn = 2.0, .nav_turn_max = 0.4, .nav_heading_full = 0x1.657184ae74487p-2,
        .nav_crab = 0,
        .stall_window = 3.0, .stall_progress = 0.1, .stall_turn_s = 6.0, .stall_back = 0.1,
        .stall_tries = 3,
        .avoid = 0, .avoid_near = 0.2, .avoid_clear = 0.26, .avoid_stop = 0.08, .avoid_turn = 0.4,
        .avoid_memory = 0, .avoid_radius = 0.32, .avoid_look = 0.5, .avoid_plan = 0,
    };
    *par = d;
}

static int pos(double v) { return v > 0.0 && hx_isfinite(v); }
static int nonneg(double v) { return v >= 0.0 && hx_isfinite(v); }
/* a length a robot can have: beyond it squares and sums of lengths in the IK lose all
 * precision or overflow, and the joint targets would not be finite */
static int length(double v) { return v >= -HX_MAX_LENGTH && v <= HX_MAX_LENGTH; }
/* a body-feedback gain or limit: beyond HX_MAX_GAIN its products could overflow */
static int gain(double v) { return v >= 0.0 && v <= HX_MAX_GAIN; }
/* an odometry scale: the ground takes some of the stride, never none, never twice it */
static int share(double v) { return v > 0.0 && v <= 2.0; }

int hx_params_check(const hx_params *par)
{
    const double *d[] = {
        &par->w11, &par->w12, &par->w21, &par->w22, &par->theta1, &par->theta2,
        &par->mu_init, &par->hyst_offset, &par->hyst_self, &par->neutral_x,
        &par->neutral_y, &par->neutral_z, &par->tc_min, &par->tc_max, &par->ctr_min,
        &par->ctr_max, &par->fti_min, &par->fti_max, &par->fwd_k1, &par->fwd_k2,
        &par->f_low, &par->f_high, &par->d_pre, &par->dz_min, &par->dz_max,
    };
    unsigned i;
    for (i = 0; i < sizeof d / sizeof d[0]; i++)
        if (!hx_isfinite(*d[i]))
            return HX_EINVAL;
    if (!pos(par->dt) || !(par->dt <= HX_MAX_DT) || !nonneg(par->cpg_rate) || !(par->mu_init < 0.0))
        return HX_EINVAL;
    if (!nonneg(par->hyst_gain) || !nonneg(par->hyst_steep))
        return HX_EINVAL;
    if (par->tau < 0 || par->tau_l < 0 || par->tau_l + 2 * par->tau > HX_DELAY_LEN - 1)
        return HX_EINVAL;
    if (!nonneg(par->stride) || !nonneg(par->lift))
        return HX_EINVAL;
    if (!nonneg(par->l1) || !pos(par->l2) || !pos(par->l3))
        return HX_EINVAL;
    if (!length(par->stride) || !length(par->lift) || !length(par->l1) || !length(par->l2) ||
        !length(par->l3) || !length(par->neutral_x) || !length(par->neutral_y) ||
        !length(par->neutral_z) || !length(par->hip_x) || !length(par->hip_y))
        return HX_EINVAL;
    if (!(par->tc_min <= par->tc_max && par->ctr_min <= par->ctr_max && par->fti_min <= par->fti_max))
        return HX_EINVAL;
    if (!(par->f_low <= par->f_high) || !nonneg(par->r_fast) || !nonneg(par->r_slow))
        return HX_EINVAL;
    if (!(par->dz_min <= 0.0 && 0.0 <= par->dz_max) || !pos(par->gravity))
        return HX_EINVAL;
    if (!pos(par->body_mass) || !nonneg(par->coxa_mass) || !nonneg(par->femur_mass) ||
        !nonneg(par->tibia_mass) || !nonneg(par->foot_mass))
        return HX_EINVAL;
    if (!gain(par->heading_gain) || !gain(par->heading_max) || !gain(par->level_kp) ||
        !gain(par->level_ki) || !gain(par->level_deadband) || !gain(par->level_i_max) ||
        !gain(par->level_tau) || !gain(par->level_max) || !gain(par->level_rate) ||
        !gain(par->incline_tau) || !gain(par->incline_max) || !gain(par->terrain_tilt) ||
        !gain(par->terrain_rough) || !gain(par->terrain_bumpy) || !gain(par->terrain_soft) ||
        !gain(par->terrain_calm4) || !gain(par->terrain_calm5) || !gain(par->terrain_calm6) ||
        !gain(par->terrain_calm8) || !gain(par->terrain_calm9) || !gain(par->terrain_turn) ||
        par->terrain_hold < 1 || par->terrain_hold > 1000 ||
        par->terrain_settle < 1 || par->terrain_settle > 1000 ||
        par->gait_firm < 1 || par->gait_firm > HX_PMAX ||
        par->gait_gravel < 1 || par->gait_gravel > HX_PMAX ||
        par->gait_grass < 1 || par->gait_grass > HX_PMAX ||
        par->gait_slope < 1 || par->gait_slope > HX_PMAX ||
        !share(par->pose_stride_x) || !share(par->pose_stride_y) ||
        !gain(par->nav_lookahead) || !gain(par->nav_arrive) || !gain(par->nav_slow) ||
        !gain(par->nav_speed) || !gain(par->nav_turn) || !gain(par->nav_turn_max) ||
        !gain(par->nav_heading_full) || !gain(par->stall_window) ||
        !gain(par->stall_progress) || !gain(par->stall_turn_s) || !gain(par->stall_back) ||
        par->stall_tries < 0 || par->stall_tries > 1000 || !gain(par->avoid_near) ||
        !gain(par->avoid_clear) || !gain(par->avoid_stop) || !gain(par->avoid_turn) ||
        !(par->avoid_stop < par->avoid_near && par->avoid_near <= par->avoid_clear) ||
        !gain(par->avoid_radius) || !gain(par->avoid_look))
        return HX_EINVAL;
    if (par->nav && (!par->pose || par->model != HX_MODEL_IK))
        return HX_EINVAL; /* the navigator steers by the pose estimate */
    if ((par->avoid && !par->nav) || (par->avoid_memory && !par->avoid) ||
        (par->avoid_plan && !par->avoid_memory))
        return HX_EINVAL; /* avoidance steers the navigator's command; memory is avoidance's,
                             the plan the memory's */
    if ((par->heading_hold && par->model != HX_MODEL_IK) || (par->level && !pos(par->lift)))
        return HX_EINVAL; /* heading hold steers; levelling counts in lifts */
    if (par->incline && par->model != HX_MODEL_IK)
        return HX_EINVAL; /* the posture moves the feet's Cartesian targets */
    if ((par->latch_reset != 0 && par->latch_reset != 1) ||
        (par->feedback != 0 && par->feedback != 1) ||
        (par->heading_hold != 0 && par->heading_hold != 1) ||
        (par->level != 0 && par->level != 1) || (par->pose != 0 && par->pose != 1) ||
        (par->nav != 0 && par->nav != 1) || (par->avoid != 0 && par->avoid != 1) ||
        (par->nav_crab != 0 && par->nav_crab != 1) ||
        (par->avoid_memory != 0 && par->avoid_memory != 1) ||
        (par->avoid_plan != 0 && par->avoid_plan != 1) ||
        (par->incline != 0 && par->incline != 1) ||
        (par->auto_gait != 0 && par->auto_gait != 1) ||
        (par->model != HX_MODEL_IK && par->model != HX_MODEL_FORWARD) ||
        (par->swing_profile != HX_SWING_TENT && par->swing_profile != HX_SWING_SEMICIRCLE))
        return HX_EINVAL;
    return HX_OK;
}

static double total_mass(const hx_params *par)
{
    return par->body_mass +
           HX_LEGS * (par->coxa_mass + par->femur_mass + par->tibia_mass + par->foot_mass);
}

int hx_init(hx_state *st, const hx_params *par, int period)
{
    double neutral[3], q[3];
    if (hx_params_check(par) != HX_OK || period < 1 || period > HX_PMAX)
        return HX_EINVAL;
    st->par = *par;
    hx_ik_geom_init(par, &st->geom);
    st->inv_leg_load = (double)HX_LEGS / (total_mass(par) * par->gravity);
    neutral[0] = par->neutral_x;
    neutral[1] = par->neutral_y;
    neutral[2] = par->neutral_z;
    hx_ik_solve(par, &st->geom, neutral, q);
    st->ctr0 = q[1];
    st->fti0 = q[2];
    st->p = period;
    hx_cpg_restart(st);
    hx_post_set_period(st);
    hx_post_reset(st);
    for (int i = 0; i < HX_LEGS; i++)
        st->dz[i] = 0.0;
    hx_cmd_init(st);
    hx_body_init(st);
    hx_pose_init(st);
    hx_nav_init(st);
    hx_terrain_init(st);
    return HX_OK;
}

int hx_set_period(hx_state *st, int period)
{
    if (period < 1 || period > HX_PMAX)
        return HX_EINVAL;
    if (period != st->p) { /* restart the CPG; latch, integrator and delay line go on */
        st->p = period;
        hx_cpg_restart(st);
        hx_post_set_period(st);
        hx_cmd_set_period(st);
        hx_body_set_period(st);
        hx_terrain_set_period(st);
    }
    return HX_OK;
}

static double clampd(double v, double lo, double hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* forward model (the paper's baseline): leg signal straight to the joints */
static void forward_model(const hx_state *st, double s, double z, double q[3])
{
    const hx_params *par = &st->par;
    q[0] = clampd(par->fwd_k1 * s, par->tc_min, par->tc_max);
    q[1] = clampd(st->ctr0 + par->fwd_k2 * z, par->ctr_min, par->ctr_max);
    q[2] = clampd(st->fti0, par->fti_min, par->fti_max);
}

void hx_step(hx_state *st, const hx_inputs *in, hx_outputs *out)
{
    const hx_params *par = &st->par;
    unsigned flags = 0u;
    double sig[HX_LEGS];
    int sw[HX_LEGS], leg, i;

    out->ik_clamped = 0u;
    out->sensor_rejected = 0u;
    if (hx_cpg_step(st))
        flags |= HX_FLAG_CPG_RESTART;
    hx_post_step(st, st->x1);
    if (par->nav) { /* the command first: heading hold's target follows it */
        flags |= hx_nav_step(st, in);
        if (st->nav_switch) {
            hx_set_period(st, st->nav_switch);
            st->nav_switch = 0;
        }
    }
    flags |= hx_body_step(st, in);
    hx_cmd_step(st);
    for (leg = 0; leg < HX_LEGS; leg++) { /* swing while the leg signal rises */
        sig[leg] = hx_post_signal(st, leg);
        sw[leg] = sig[leg] > st->sig_prev[leg];
    }
    if (par->level) /* levelling pivots on this step's stance feet */
        hx_body_pivot(st, sw);

    for (leg = 0; leg < HX_LEGS; leg++) {
        double s = sig[leg], ty, tz, z, lz, f = in->force[leg];
        double *foot = out->foot[leg], *q = &out->joints[3 * leg];
        int swing = sw[leg];
        int valid = hx_isfinite(f) && f >= 0.0;

        st->sig_prev[leg] = s;
        if (!valid)
            out->sensor_rejected |= 1u << leg;
        hx_traj(par, s, swing, &ty, &tz);
        lz = hx_body_level(st, leg, swing); /* 0 with levelling off */
        /* the switch first: a double compare is a libgcc call on the M3 */
        out->fb_state[leg] = hx_force_step(st, leg, swing, valid, f, par->level && lz > 0.0);
        z = tz + (par->level ? clampd(st->dz[leg] + lz, par->dz_min, par->dz_max) : st->dz[leg]);
        if (par->model == HX_MODEL_IK) {
            foot[0] = par->neutral_x + ty * st->half_stride[leg][0];
            foot[1] = par->neutral_y + ty * st->half_stride[leg][1];
            foot[2] = par->neutral_z + z * par->lift;
            if (par->incline) { /* the body uphill: the feet back under it (leg frame x
                                   mirrored on the left) */
                foot[0] -= leg < 3 ? st->in_shift[0] : -st->in_shift[0];
                foot[1] -= st->in_shift[1];
            }
            if (hx_ik_solve(par, &st->geom, foot, q))
                out->ik_clamped |= 1u << leg;
        } else {
            forward_model(st, s, z, q);
            hx_fk(par, q, foot);
        }
        out->signal[leg] = s;
        out->dz[leg] = st->dz[leg];
        out->dz_level[leg] = lz;
        out->swing[leg] = swing;
    }
    out->joints[HX_NJOINTS - 1] = 0.0;
    if (out->ik_clamped)
        flags |= HX_FLAG_IK_CLAMPED;
    if (out->sensor_rejected)
        flags |= HX_FLAG_SENSOR_REJECTED;
    if (st->cmd_sat)
        flags |= HX_FLAG_CMD_SATURATED;
    out->flags = flags;
    out->x1 = st->x1;
    out->x2 = st->x2;
    out->mu = st->mu;
    for (i = 0; i < 3; i++)
        out->command[i] = st->cmd_vel[i];
    out->yaw_correction = st->yaw_corr;
    out->period = st->p;
    if (par->pose)
        hx_pose_step(st, in, out);
    for (i = 0; i < 3; i++)
        out->pose[i] = st->pose[i];
    out->waypoint = st->route_i;
    out->nav_state = st->nav_state;
    if (par->auto_gait) { /* last: a new gait starts with the next step */
        int p = hx_terrain_step(st, in, sw);
        if (p)
            hx_set_period(st, p);
    }
    out->terrain = st->tr_class;
    for (i = 0; i < 3; i++)
        out->terrain_features[i] = st->tr_feat[i];
}
