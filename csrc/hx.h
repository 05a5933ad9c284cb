/* hexapod controller core: public API.
 *
 * Chen et al. 2014: chaos-controlled CPG -> post-processing + delay line ->
 * per-leg trajectory -> contact-force feedback -> inverse kinematics.
 * C99, no heap, no libm but sqrt, all state in hx_state (no globals). The
 * pure-Python mirror in hexapod/reference/ gives the same bits. Beyond the paper
 * (ours, off by default): steering (hx_cmd.c) and body-level feedback (hx_body.c).
 *
 * Legs, in this order everywhere: 0 RF, 1 RM, 2 RH, 3 LF, 4 LM, 5 LH.
 * Leg frame: origin at the TC joint, y forward, z up, x away from the body
 * (mirrored for left legs). Joint j of leg i is joints[3 i + j]:
 *   j = 0 TC  rotation about z, 0 = coxa along +x, positive towards +y (forward);
 *   j = 1 CTr femur elevation above the horizontal, positive up;
 *   j = 2 FTi tibia angle relative to the femur's line, 0 = straight,
 *         negative = flexed down (knee-up posture).
 * joints[18] is the backbone joint, held at 0. Servo ID of joints[n] is n + 1. */
#ifndef HX_H
#define HX_H

#define HX_LEGS 6
#define HX_NJOINTS 19
#define HX_PMAX 12
#define HX_DELAY_LEN 127
#define HX_MAX_LENGTH 10.0 /* m: no leg, stride or foot position is longer (hx_params_check) */
#define HX_MAX_DT 1.0      /* s: the longest control step (hx_params_check) */
#define HX_MAX_SPEED 10.0  /* m/s, rad/s: a command component beyond it is clamped */
#define HX_MAX_GAIN 1000.0 /* the largest body-feedback gain or limit (hx_params_check) */
#define HX_MAX_POSITION 1.0e6 /* m: the largest pose fix or waypoint coordinate */
#define HX_ROUTE_MAX 16       /* waypoints in a route (hx_set_route) */
#define HX_OBST_MAX 32        /* IR hits the avoidance remembers (par.avoid_memory) */
#define HX_MAP_MAX 32         /* points of a map it is given (hx_set_obstacles) */
#define HX_PLAN_N 32          /* cells a side of the avoidance's plan (par.avoid_plan) */
#define HX_PLAN_W (HX_PLAN_N + 2) /* a row of its grid, with a border of walls */

enum { HX_OK = 0, HX_EINVAL = -1 };
enum { HX_MODEL_IK = 0, HX_MODEL_FORWARD = 1 };
enum { HX_SWING_TENT = 0, HX_SWING_SEMICIRCLE = 1 };
enum { HX_FLAG_IK_CLAMPED = 1u, HX_FLAG_SENSOR_REJECTED = 2u, HX_FLAG_CPG_RESTART = 4u,
       HX_FLAG_CMD_SATURATED = 8u, HX_FLAG_IMU_REJECTED = 16u, HX_FLAG_WAYPOINT = 32u,
       HX_FLAG_STALL = 64u, HX_FLAG_AVOID = 128u };
enum { HX_NAV_OFF = 0, HX_NAV_GOING = 1, HX_NAV_ARRIVED = 2, HX_NAV_BACKING = 3,
       HX_NAV_WAVE = 4, HX_NAV_GAVE_UP = 5 };
enum { HX_TERRAIN_NONE = 0, HX_TERRAIN_FIRM = 1, HX_TERRAIN_GRAVEL = 2, HX_TERRAIN_GRASS = 3,
       HX_TERRAIN_SLOPE = 4 };
enum { HX_FB_NONE = 0, HX_FB_S1 = 1, HX_FB_S2 = 2, HX_FB_S3 = 3, HX_FB_S4 = 4 };

/* One parameter set: controller constants and robot model (docs/spec.md, sections 2-7).
 * hexapod/params.py mirrors it field for field, in this order. */
typedef struct {
    double dt;                       /* control step, s */
    /* chaos-control CPG */
    double w11, w12, w21, w22;
    double theta1, theta2;
    double cpg_rate;                 /* adaption rate lambda */
    double mu_init;
    /* post-processing and delay line */
    double hyst_gain, hyst_offset;   /* u = gain (x1 - offset) once per window */
    double hyst_self, hyst_steep;    /* a <- tanh of steep (self a + u) */
    int latch_reset;                 /* 1: jump o to -1/+1 on a latch flip (docs/spec.md) */
    int tau, tau_l;                  /* delays in steps: ipsilateral, contralateral */
    /* trajectory */
    double stride, lift;             /* m */
    int swing_profile;               /* HX_SWING_* */
    /* kinematics */
    int model;                       /* HX_MODEL_* */
    double l1, l2, l3;               /* coxa, femur, tibia to the foot contact, m */
    double neutral_x, neutral_y, neutral_z; /* neutral foot in the leg frame, m */
    double tc_min, tc_max, ctr_min, ctr_max, fti_min, fti_max; /* joint limits, rad */
    double fwd_k1, fwd_k2;           /* forward model: TC = k1 s, CTr = CTr0 + k2 z */
    /* contact-force feedback */
    int feedback;                    /* 0 off, 1 on */
    double f_low, f_high;            /* thresholds, in units of the static per-leg load */
    double r_fast, r_slow;           /* dz per step, units of lift (docs/simulation.md) */
    double d_pre;                    /* predefined depression */
    double dz_min, dz_max;           /* dz clamp, in units of lift */
    double gravity;                  /* m/s^2 */
    /* robot model (docs/spec.md section 7) */
    double body_length, body_width, body_height, body_mass;
    double hip_x, hip_y;             /* TC joints at (+-hip_x, +hip_y / 0 / -hip_y) */
    double coxa_mass, femur_mass, tibia_mass, foot_mass;
    double servo_torque, servo_speed, servo_range; /* N m, rad/s, rad over servo_steps */
    int servo_steps;
    double foot_k, foot_c, foot_travel; /* foot spring N/m, damper N s/m, travel m */
    /* body-level feedback (ours, docs/spec.md section 11; off by default) */
    int heading_hold;                /* 1: hold the IMU heading through the yaw rate */
    double heading_gain, heading_max; /* per rad of error; at most (gait's yaw limits) */
    int level;                       /* 1: level the body from the IMU roll and pitch */
    double level_kp, level_ki;       /* PI: tilt per rad, tilt per rad s */
    double level_deadband, level_i_max; /* rad */
    double level_tau;                /* low-pass time constant on roll and pitch, s */
    double level_max;                /* each leg's levelling offset, units of lift */
    double level_rate;               /* its change per stance step, lifts (<= 2/W) */
    int incline;                     /* 1: shift the body uphill over the feet (posture) */
    double incline_tau;              /* low-pass time constant on roll and pitch, s */
    double incline_max;              /* the largest shift each way, m */
    int auto_gait;                   /* 1: the gait by the sensed ground (hx_terrain.c) */
    double terrain_tilt;             /* rad: a slope beyond this mean pitch */
    double terrain_rough, terrain_bumpy; /* irregularity (leg loads): gravel, bumpy firm */
    double terrain_soft;             /* grass: rocking beyond this many times calm ground's */
    double terrain_calm4, terrain_calm5, terrain_calm6, terrain_calm8, terrain_calm9; /* rad */
    int terrain_hold;                /* cycles a class is seen in a row before its gait */
    int terrain_settle;              /* cycles of a new period not classified (>= 1) */
    double terrain_turn;             /* steady: turn, change within this share of limits */
    int gait_firm, gait_gravel, gait_grass, gait_slope; /* each class's period */
    /* pose estimate (ours, docs/spec.md section 14; off by default) */
    int pose;                        /* 1: dead reckoning from the feet and the IMU's yaw */
    double pose_stride_x, pose_stride_y; /* share of the stride the ground takes, body x, y */
    /* navigator (ours, docs/spec.md section 14; off by default; needs pose) */
    int nav;                         /* 1: walk the route of hx_set_route */
    double nav_lookahead, nav_arrive, nav_slow; /* m */
    double nav_speed;                /* forward speed, share of the gait's */
    double nav_turn, nav_turn_max;   /* yaw rate per rad of error; at most: gait's limits */
    double nav_heading_full;         /* rad: full speed within it, none beyond 3 times */
    int nav_crab;                    /* 1: keep the route's first heading, walk any way */
    double stall_window;             /* s of full speed asked: progress judged over it */
    double stall_progress;           /* a stall: less progress than this share of it */
    double stall_turn_s;             /* or the turn at its limit this long, s (turning less) */
    double stall_back;               /* m: recovery steps back (and aside) this far */
    int stall_tries;                 /* recoveries before it gives up */
    /* obstacle avoidance (ours, docs/spec.md section 14; off by default; needs nav) */
    int avoid;                       /* 1: turn away from what the IR sensors see */
    double avoid_near, avoid_clear;  /* m: near below the one, clear again beyond the other */
    double avoid_stop;               /* m: no forward speed at or below it */
    double avoid_turn;               /* the yaw rate away, in the gait's yaw limits */
    int avoid_memory;                /* 1: remember what they saw, steer clear of it */
    double avoid_radius;             /* m: a remembered hit kept this far off the way */
    double avoid_look;               /* m: a way is free this far ahead */
    int avoid_plan;                  /* 1: weigh the ways by a plan round what it saw */
} hx_params;

typedef struct {
    double force[HX_LEGS];           /* foot forces, N; non-finite or negative = no reading */
    double roll, pitch, yaw;         /* IMU, rad (docs/spec.md section 11); unused by the
                                        paper's controller */
    double ir[HX_LEGS];              /* IR distances, m; non-finite or <= 0 = nothing in
                                        range; used by avoidance only (ours) */
} hx_inputs;

typedef struct {
    double joints[HX_NJOINTS];       /* joint targets, rad */
    double foot[HX_LEGS][3];         /* foot targets in the leg frames, m */
    double signal[HX_LEGS];          /* leg signals after the delay line, [-1, 1] */
    double dz[HX_LEGS];              /* force-feedback z offset, units of lift */
    double dz_level[HX_LEGS];        /* levelling z offset, units of lift (0: off) */
    int swing[HX_LEGS];              /* 1 swing, 0 stance */
    int fb_state[HX_LEGS];           /* HX_FB_* */
    double x1, x2, mu;               /* CPG outputs and control gain */
    double command[3];               /* velocity in effect (vx, vy, wz): m/s, m/s, rad/s */
    double yaw_correction;           /* heading hold's share of command[2], rad/s */
    double pose[3];                  /* estimated x, y (m, world: the start at the origin
                                        facing +y) and yaw (rad); 0 with it off */
    int waypoint;                    /* the route's waypoint being walked to (n: all) */
    int nav_state;                   /* HX_NAV_* */
    int terrain;                     /* HX_TERRAIN_*: the ground sensed (auto_gait) */
    double terrain_features[3];      /* the last cycle's tilt, rocking (rad), irregularity */
    int period;                      /* current CPG period p */
    unsigned flags;                  /* HX_FLAG_* */
    unsigned ik_clamped;             /* bit i: leg i's target was out of reach */
    unsigned sensor_rejected;        /* bit i: leg i's force reading was rejected */
} hx_outputs;

typedef struct {                     /* leg geometry derived from hx_params, for the IK */
    double lmax, lmin, lmax_sq, lmin_sq, d_sq, cb0, ca0;
} hx_ik_geom;

typedef struct {
    hx_params par;
    /* derived from par */
    hx_ik_geom geom;
    double inv_leg_load;             /* 6 / (m g) */
    double ctr0, fti0;               /* neutral-posture joints, forward model */
    /* CPG */
    int p;
    int cpg_phase;                   /* steps since restart, mod p + 1 */
    int hist_idx;                    /* slot of x(t) in h1/h2 */
    double x1, x2, mu;
    double h1[HX_PMAX + 1], h2[HX_PMAX + 1];
    /* post-processing */
    int win, win_phase;              /* window W = 2p + 1, steps mod W */
    double up, down;                 /* integrator slopes 2/W and 2/((p-1) W) */
    double a, o;                     /* latch and integrator outputs */
    double g_in, g_out;              /* last argument and value of the latch's tanh */
    double delay[HX_DELAY_LEN];
    int head;                        /* slot of o(t) */
    double sig_prev[HX_LEGS];
    /* force feedback */
    double dz[HX_LEGS];
    /* body velocity command (hx_cmd.c) */
    double foot_x[HX_LEGS], foot_y[HX_LEGS]; /* neutral feet in the body frame, m */
    int cmd_on;                      /* a command was set: else the paper's stride */
    int cmd_clamped, cmd_sat;        /* clamped to HX_MAX_SPEED; clamped or scaled */
    int cmd_stale;                   /* the goal's inputs changed: hx_cmd_step redoes it */
    double cmd[3];                   /* the command as set (clamped) */
    double cmd_goal[3];              /* its stride per stance (Dx, Dy, Dth), m, m, rad */
    double cmd_stride[3];            /* the stride per stance in effect, rate-limited */
    double cmd_vel[3];               /* cmd_stride over the stance duration */
    double half_stride[HX_LEGS][2];  /* each leg's d_i / 2 in its leg frame, m */
    /* body-level feedback (hx_body.c) */
    double foot_r;                   /* furthest neutral foot from the body centre, m */
    double yaw_lim;                  /* the gait's yaw-rate limit, rad/s */
    int hh_latched;                  /* the heading to hold has been taken */
    double hh_target;                /* the heading to hold, rad, in (-pi, pi] */
    double yaw_corr;                 /* the yaw-rate correction, rad/s */
    double lv_i[2], lv_u[2];         /* levelling integral and output (roll, pitch) */
    double lv_cx, lv_cy;             /* levelling's pivot: the stance feet's centroid, m */
    double lv_a, lv_f[2];            /* the low-pass's step dt / (tau + dt), its state */
    double inv_lift;                 /* 1 / lift (levelling only) */
    double dzl[HX_LEGS];             /* each leg's levelling offset, units of lift */
    double in_a, in_f[2];            /* inclination: low-pass step and state (roll, pitch) */
    double in_shift[2];              /* the body's shift uphill, body frame x, y, m */
    int tr_k, tr_cycles, tr_n;       /* terrain: step in the cycle, cycles in this period,
                                        IMU samples in this cycle */
    double tr_sp, tr_sp2;            /* their pitch sums */
    double tr_peak[HX_LEGS], tr_last[HX_LEGS]; /* stance peak forces: now (N), last (loads) */
    int tr_class, tr_seen, tr_run;   /* the class sensed; the one seen, how many in a row */
    double tr_feat[3];               /* the last cycle's tilt, rocking (rad), irregularity */
    double tr_cmd[3];                /* the command as the cycle began */
    int tr_steady;                   /* the last cycle was walked at a steady command */
    /* pose estimate (hx_pose.c) */
    double pose[3];                  /* x, y (m), yaw (rad) */
    double pose_foot[HX_LEGS][2];    /* last step's foot targets in the body frame, m */
    int pose_down[HX_LEGS];          /* last step's feet down */
    int pose_imu;                    /* the IMU's yaw has been seen */
    double pose_yaw_off;             /* estimate's yaw minus the IMU's, rad */
    int pose_fix_pending;            /* a fix waits for the next step */
    double pose_fix[3];
    double pose_sc[2], pose_sc_at;   /* sin, cos of the yaw pose_sc_at: the last asked */
    /* navigator (hx_nav.c) */
    double route[2 * HX_ROUTE_MAX];  /* waypoints x, y, world frame, m */
    int route_n, route_i;            /* waypoints; the one walked to */
    double route_x0, route_y0;       /* where the route began */
    double route_yaw0;               /* the heading it began with (nav_crab) */
    int nav_state;                   /* HX_NAV_* */
    int nav_t;                       /* steps in the state */
    double nav_tw;                   /* the progress window: steps of full speed asked */
    double nav_d0;                   /* distance to the waypoint as the window began, m */
    double nav_p0[3];                /* and the pose estimate then: x, y (m), yaw (rad) */
    int nav_avoided;                 /* it avoided within the window (avoid_memory) */
    int nav_turn_sat;                /* steps with the turn at its limit, one way */
    unsigned nav_sat_how;            /* that way: pursue()'s 1 left, 2 right; or 0 */
    double nav_sat_yaw, nav_sat_turned; /* the heading last step; turned that way so, rad */
    int nav_tries, nav_period;       /* recoveries so far; the period to return to */
    int nav_switch;                  /* a gait period the navigator asks for, or 0 */
    double nav_turn_k;               /* turn authority: 1, halved after a stall */
    double nav_back[2];              /* the way it walked as it stalled (body frame, unit) */
    int avoid_near[2];               /* the right, left side is near (hysteresis) */
    double obst[HX_OBST_MAX][2];     /* remembered IR hits, world frame, m */
    int obst_n, obst_next;           /* how many; the slot written next (a ring) */
    double map[HX_MAP_MAX][2];       /* points of the map given, world frame, m */
    int map_n;                       /* how many */
    int obst_side;                   /* the side of the last detour: 1 left, -1 right */
    unsigned char plan_d[HX_PLAN_W * HX_PLAN_W]; /* the plan: steps to the waypoint a cell */
    unsigned short plan_q[HX_PLAN_N * HX_PLAN_N]; /* its search's queue */
    int plan_o[2];                   /* its first cell, in cells from -HX_MAX_POSITION */
    int plan_ok, plan_t, plan_wp;    /* it holds; steps to the next; for which waypoint */
} hx_state;

void hx_params_default(hx_params *par);
int hx_params_check(const hx_params *par);            /* HX_OK or HX_EINVAL */
int hx_init(hx_state *st, const hx_params *par, int period); /* HX_OK or HX_EINVAL */
int hx_set_period(hx_state *st, int period);          /* no-op if unchanged; HX_EINVAL leaves st as it was */
/* body velocity command (docs/spec.md section 10), body frame: m/s, m/s, rad/s.
 * HX_EINVAL (command kept) if not finite or with the forward model. */
int hx_set_command(hx_state *st, double vx, double vy, double wz);
/* pose estimate (docs/spec.md section 14): replace it with (x, y, yaw) from outside (GPS,
 * motion capture) at the next step. HX_EINVAL (nothing changed) if x or y is beyond
 * +-HX_MAX_POSITION or NaN, or yaw is not finite or beyond +-2 pi. */
int hx_set_pose_fix(hx_state *st, double x, double y, double yaw);
/* navigator (docs/spec.md section 14): walk to the n waypoints xy[2 i], xy[2 i + 1] (world
 * frame, m) in turn, from where the pose estimate stands now. HX_EINVAL (nothing changed)
 * with par.nav off, n outside 1..HX_ROUTE_MAX, or a coordinate NaN or beyond
 * +-HX_MAX_POSITION. */
int hx_set_route(hx_state *st, const double *xy, int n);
/* avoidance's map (docs/spec.md section 14): n points xy[2 i], xy[2 i + 1] (world frame,
 * m) on obstacles known in advance (walls, furniture), kept beside what the IR sensors
 * see and never written over; n = 0 forgets them. HX_EINVAL (nothing changed) with
 * par.avoid_memory off, n outside 0..HX_MAP_MAX, or a coordinate NaN or beyond
 * +-HX_MAX_POSITION. */
int hx_set_obstacles(hx_state *st, const double *xy, int n);
void hx_step(hx_state *st, const hx_inputs *in, hx_outputs *out);

/* kinematics in one leg's frame; also used by tests and the simulation */
unsigned hx_ik(const hx_params *par, const double foot[3], double q[3]); /* 1 if clamped */
void hx_fk(const hx_params *par, const double q[3], double foot[3]);

#endif
