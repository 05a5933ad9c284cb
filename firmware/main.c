/* The board-independent control loop of the hexapod firmware.
 *
 * Every tick: read the foot forces and the IMU (the foot-sensor node on the bus), step
 * the controller, send all 19 goal positions in one Protocol 1.0 SYNC_WRITE, read the
 * state of half the servos (torque enable to present voltage; the odd IDs, then the
 * even), cut the torque of a leg whose servo reports overload or overheating and switch
 * on again the torque of a servo that has restarted (a brownout); with the power guard
 * (HX_GUARD), a slower gait on a low supply and a sit-down on a flat pack or a lost
 * servo; then serve the command channel and stream telemetry.
 * hexapod/firmware/mirror.py mirrors this loop in Python, byte for byte on the bus. */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "cmd_text.h"
#include "dxl.h"
#include "footnode.h"
#include "hx.h"

#define PROTO 1
#define NSERVOS HX_NJOINTS
#define ADDR_TORQUE_ENABLE 24          /* RX-28 control table */
#define ADDR_GOAL_POSITION 30
#define ADDR_PRESENT_POSITION 36
#define ADDR_PRESENT_VOLTAGE 42
#define STATE_LEN (ADDR_PRESENT_VOLTAGE + 1 - ADDR_TORQUE_ENABLE) /* one READ: 24..42 */
#define ERR_OVERHEATING (1u << 2)
#define ERR_OVERLOAD (1u << 5)
#define TICKS_PER_RAD 0x1.86c1d8ed13414p+7 /* 1023 / (300 deg in rad), as in Python */
#define CENTRE 512.0
#define REPLY_TIMEOUT_US 3000u
/* build options of a walk in the loop (docs/firmware.md); the defaults are the robot's */
#ifndef HX_PERIOD
#define HX_PERIOD 4    /* the gait at power-up */
#endif
#ifndef HX_WARMUP
#define HX_WARMUP 0    /* controller steps on static loads before the first tick */
#endif
#ifndef HX_BLEND
#define HX_BLEND 0     /* ticks to hand over from the safe stance to the controller */
#endif
/* HX_COMMAND=vx,vy,yaw (mm/s, mm/s, mrad/s, as the `v` line): set before the warm-up */
#ifndef HX_HEADING_HOLD
#define HX_HEADING_HOLD 0 /* body-level feedback (ours, docs/spec.md section 11): off */
#endif
#ifdef HX_ROUTE /* a route (ours, docs/spec.md section 14): x0,y0,x1,y1,... in mm */
static const int32_t route_mm[] = {HX_ROUTE};
#define HX_NAV 1
#endif
#ifndef HX_NAV
#define HX_NAV 0 /* 1: pose estimate and navigator, routes by "w" and "n" (ours) */
#endif
#ifndef HX_AVOID
#define HX_AVOID 0 /* with HX_NAV: obstacle avoidance by the IR (ours, section 14) */
#endif
#ifndef HX_AVOID_MEMORY
#define HX_AVOID_MEMORY 0 /* with HX_AVOID: remember the IR's hits, walk round them (ours) */
#endif
#ifndef HX_AVOID_PLAN
#define HX_AVOID_PLAN 0 /* with HX_AVOID_MEMORY: the way round by a plan (ours) */
#endif
#ifdef HX_MAP /* with HX_AVOID_MEMORY: obstacles known in advance, x0,y0,... in mm (ours) */
static const int32_t map_mm[] = {HX_MAP};
static double map[2 * HX_MAP_MAX];
#endif
#ifndef HX_NAV_CRAB
#define HX_NAV_CRAB 0 /* with HX_NAV: routes walked keeping the first heading (ours) */
#endif
#ifndef HX_LEVEL
#define HX_LEVEL 0
#endif
#ifndef HX_AUTO_GAIT
#define HX_AUTO_GAIT 0 /* the gait by the sensed ground (ours, docs/spec.md section 15): off */
#endif
#ifndef HX_INCLINE
#define HX_INCLINE 0 /* the inclination posture (ours, docs/spec.md section 15): off */
#endif
#ifndef HX_GUARD
#define HX_GUARD 0 /* the power guard (ours, docs/power.md): hexapod/power.py to the bit */
#endif
#if HX_GUARD /* its limits, from hexapod.power.PowerLimits (hexapod/firmware/fil.py) */
#if !defined HX_GUARD_WARN || !defined HX_GUARD_CRIT || !defined HX_GUARD_HOLD || \
    !defined HX_GUARD_SIT || !defined HX_GUARD_SLOW || !defined HX_GUARD_SEAT_Z
#error "HX_GUARD needs HX_GUARD_WARN, _CRIT (0.1 V), _HOLD, _SIT (ticks), _SLOW, _SEAT_Z (m)"
#endif
#endif

static hx_params par;
static hx_state st;
static hx_inputs in;
static hx_outputs out;
static dxl_decoder dec;
static dxl_packet pkt;
static uint8_t tx[DXL_MAX_PACKET];
static double stance[NSERVOS];         /* safe stance: the neutral posture */
static uint32_t tick;
static unsigned leg_fault;             /* bit i: leg i's torque was cut */
#define VOLTS_NONE 255u
static uint8_t volts[NSERVOS];         /* each servo's last present voltage, 0.1 V */
static unsigned volts_said;            /* the lowest of a round, as last said ("V") */
static uint32_t lost;                  /* bit id - 1: the servo stopped answering */
static int lost_new;                   /* a servo was lost this tick */
static int all_off;                    /* the guard cut every servo's torque */
static int running = 1, telemetry;
static uint32_t cost_sum[HX_PMAX + 1], cost_max[HX_PMAX + 1], cost_n[HX_PMAX + 1];

/* --- the bus ----------------------------------------------------------------------------- */
/* send a request and wait for the status of `id`; 1 if it came. The decoder's clock
 * counts bus turns: a packet begun before our request cannot continue after it, so its
 * bytes are dropped (the gap rule) instead of swallowing the reply. */
static uint32_t bus_turn;

static int request(int n, uint8_t id)
{
    uint8_t c;
    if (n <= 0)
        return 0;
    board_bus_write(tx, (size_t)n);
    bus_turn++;
    while (board_bus_getc(&c, REPLY_TIMEOUT_US))
        if (dxl_feed(&dec, c, bus_turn, &pkt) && pkt.id == id)
            return 1;
    return 0;
}

static double nan_value(void)
{
    union { uint64_t u; double d; } v;
    v.u = 0x7FF8000000000000ull; /* one fixed pattern, never 0/0's */
    return v.d;
}

static double node_value(int k, int none, double unit)
{
    int16_t raw = (int16_t)(pkt.params[2 * k] | pkt.params[2 * k + 1] << 8);
    return raw == none ? nan_value() : raw * unit;
}

/* the foot forces, the IMU's roll, pitch, yaw and the IR distances: one read of the
 * node's sensor block */
static void read_sensors(void)
{
    int i, node;
    if (board_forces(in.force)) { /* wired sensors: no node, no IMU */
        in.roll = in.pitch = in.yaw = nan_value();
        return;
    }
    node = request(dxl_read(PROTO, tx, sizeof tx, NODE_ID, NODE_ADDR_FORCES, NODE_SENSORS_LEN),
                   NODE_ID) &&
           pkt.inst == 0 && pkt.nparams == NODE_SENSORS_LEN;
    /* no node: no readings, the controller flags them */
    for (i = 0; i < HX_LEGS; i++)
        in.force[i] = node ? node_value(i, NODE_FORCE_NONE, NODE_FORCE_UNIT) : nan_value();
    in.roll = node ? node_value(6, NODE_ANGLE_NONE, NODE_ANGLE_UNIT) : nan_value();
    in.pitch = node ? node_value(7, NODE_ANGLE_NONE, NODE_ANGLE_UNIT) : nan_value();
    in.yaw = node ? node_value(8, NODE_ANGLE_NONE, NODE_ANGLE_UNIT) : nan_value();
    for (i = 0; i < HX_LEGS; i++) { /* mm, or nothing in range: 0 */
        unsigned mm = node ? (unsigned)(pkt.params[18 + 2 * i] | pkt.params[19 + 2 * i] << 8)
                           : NODE_IR_NONE;
        in.ir[i] = mm == NODE_IR_NONE ? 0.0 : mm / 1000.0;
    }
}

/* joint angle -> RX-28 position: centred, clamped to the servo's range before the
 * conversion to an integer (an out-of-range float-to-int cast is undefined) */
static uint16_t to_ticks(double q)
{
    double t = CENTRE + q * TICKS_PER_RAD;
    if (!(t >= 0.0))
        t = 0.0; /* also NaN */
    if (t > 1023.0)
        t = 1023.0;
    return (uint16_t)(t + 0.5);
}

#if HX_BLEND
/* the first HX_BLEND ticks move the goals from the safe stance to the controller's */
static const double *blend(const double *q)
{
    static double goal[NSERVOS];
    static int k;
    double a;
    int i;
    if (k >= HX_BLEND)
        return q;
    a = (double)(k + 1) / (double)HX_BLEND;
    k++;
    for (i = 0; i < NSERVOS; i++)
        goal[i] = (1.0 - a) * stance[i] + a * q[i];
    return goal;
}
#else
static const double *blend(const double *q) { return q; }
#endif

static void send_goals(const double *q)
{
    uint8_t ids[NSERVOS], data[2 * NSERVOS];
    int i, n;
    for (i = 0; i < NSERVOS; i++) {
        uint16_t t = to_ticks(q[i]);
        ids[i] = (uint8_t)(i + 1);
        data[2 * i] = (uint8_t)(t & 0xFF);
        data[2 * i + 1] = (uint8_t)(t >> 8);
    }
    n = dxl_sync_write(PROTO, tx, sizeof tx, ADDR_GOAL_POSITION, 2, ids, data, NSERVOS);
    if (n > 0)
        board_bus_write(tx, (size_t)n);
}

/* torque on or off for servos first..first+n-1 in one broadcast SYNC_WRITE: no servo
 * answers it, so nothing collides on the half-duplex bus (a WRITE per servo, sent back
 * to back, would meet the first servos' statuses after their return delay) */
static void torque(uint8_t first, int n, uint8_t on)
{
    uint8_t ids[NSERVOS], data[NSERVOS];
    int i, k;
    for (i = 0; i < n; i++) {
        ids[i] = (uint8_t)(first + i);
        data[i] = on;
    }
    k = dxl_sync_write(PROTO, tx, sizeof tx, ADDR_TORQUE_ENABLE, 1, ids, data, (size_t)n);
    if (k > 0)
        board_bus_write(tx, (size_t)k);
}

/* the lowest supply read (VOLTS_NONE: none yet) */
static unsigned lowest(void)
{
    unsigned low = VOLTS_NONE;
    int i;
    for (i = 0; i < NSERVOS; i++)
        if (volts[i] < low)
            low = volts[i];
    return low;
}

/* one servo's state: a leg whose servo overheats or is overloaded goes limp; a servo
 * that reads torque off unasked has restarted (its RAM table's defaults: a brownout)
 * and gets its torque back; one that does not answer `tries` times is lost */
static void check_servo(uint8_t id, int tries)
{
    int leg = (id - 1) / 3, k;
    for (k = 0; k < tries; k++) /* a reply lost to noise is asked for again */
        if (request(dxl_read(PROTO, tx, sizeof tx, id, ADDR_TORQUE_ENABLE, STATE_LEN), id) &&
            pkt.nparams == STATE_LEN)
            break;
    if (k == tries) {
        if (!(lost >> (id - 1) & 1)) {
            lost |= 1u << (id - 1);
            lost_new = 1;
            put("L servo ");
            put_u(id);
            put(" lost\n");
        }
        return;
    }
    lost &= ~(1u << (id - 1));
    if (pkt.inst) { /* an error: a leg whose servo overheats or is overloaded goes limp */
        if ((pkt.inst & (ERR_OVERHEATING | ERR_OVERLOAD)) && id <= 18 &&
            !(leg_fault >> leg & 1)) {
            leg_fault |= 1u << leg;
            torque((uint8_t)(3 * leg + 1), 3, 0);
            put("F leg ");
            put_u((uint32_t)leg);
            put(" torque off\n");
        }
        return;
    }
    if (!pkt.params[0] && !all_off && !(id <= 18 && (leg_fault >> leg & 1))) {
        torque(id, 1, 1);
        put("R servo ");
        put_u(id);
        put(" restarted: torque on\n");
    }
    volts[id - 1] = pkt.params[ADDR_PRESENT_VOLTAGE - ADDR_TORQUE_ENABLE];
}

/* half the servos per tick, each every two ticks: a restart is found within two; a lost
 * one is asked again once in NSERVOS ticks, one at a time (a timeout each: all of them
 * every tick would overrun it); after the even half, the lowest supply if it changed
 * ("V" in 0.1 V) */
static void check_servos(void)
{
    static uint8_t probe; /* the lost servo last asked again */
    unsigned low;
    int i;
    for (i = (int)(tick & 1u); i < NSERVOS; i += 2)
        if (!(lost >> i & 1))
            check_servo((uint8_t)(i + 1), 3); /* as the bus master's retries */
    if (lost && tick % NSERVOS == 0) {
        do
            probe = (uint8_t)(probe % NSERVOS + 1);
        while (!(lost >> (probe - 1) & 1));
        check_servo(probe, 1);
    }
    low = lowest();
    if ((tick & 1u) && low != VOLTS_NONE && low != volts_said) {
        volts_said = low;
        put("V ");
        put_u(low);
        put("\n");
    }
}

#if HX_GUARD
/* the power guard (hexapod/power.py): the lowest supply under a level for HX_GUARD_HOLD
 * ticks in a row: the warning (the slow gait) or the critical level, where the sit-down
 * replaces the goals: to the safe stance over a third of HX_GUARD_SIT ticks, then to
 * the seat; seated, every servo's torque goes off. A lost servo sits it down at once. */
enum { PW_NORMAL, PW_WARNING, PW_SITTING, PW_SAT };
static int pw_state, pw_below[2], pw_sit;
static double pw_from[NSERVOS], pw_seat[NSERVOS], pw_goal[NSERVOS];

static void guard_init(void)
{
    double foot[3], q[3];
    int i;
    foot[0] = par.neutral_x;
    foot[1] = par.neutral_y;
    foot[2] = HX_GUARD_SEAT_Z;
    hx_ik(&par, foot, q);
    for (i = 0; i < NSERVOS - 1; i++)
        pw_seat[i] = q[i % 3];
    pw_seat[NSERVOS - 1] = 0.0;
}

static const double *guard(const double *q)
{
    unsigned low = lowest();
    int i, k, first = HX_GUARD_SIT / 3;
    double a;
    if (pw_state <= PW_WARNING) {
        if (low != VOLTS_NONE) {
            pw_below[0] = low < HX_GUARD_WARN ? pw_below[0] + 1 : 0;
            pw_below[1] = low < HX_GUARD_CRIT ? pw_below[1] + 1 : 0;
        }
        if (pw_state == PW_NORMAL && pw_below[0] >= HX_GUARD_HOLD) {
            pw_state = PW_WARNING;
            hx_set_period(&st, HX_GUARD_SLOW);
            put("P warning: supply ");
            put_u(low);
            put(": slow gait\n");
        }
        if (pw_below[1] >= HX_GUARD_HOLD || lost_new) {
            pw_state = PW_SITTING;
            for (i = 0; i < NSERVOS; i++)
                pw_from[i] = q[i];
            put(lost_new ? "P servo lost: sitting down\n" : "P critical: sitting down\n");
        }
    }
    lost_new = 0;
    if (pw_state < PW_SITTING)
        return q;
    if (pw_sit < HX_GUARD_SIT)
        pw_sit++;
    k = pw_sit;
    for (i = 0; i < NSERVOS; i++) {
        if (k <= first) {
            a = (double)k / (double)first;
            pw_goal[i] = (1.0 - a) * pw_from[i] + a * stance[i];
        } else {
            a = (double)(k - first) / (double)(HX_GUARD_SIT - first);
            pw_goal[i] = (1.0 - a) * stance[i] + a * pw_seat[i];
        }
    }
    if (k == HX_GUARD_SIT)
        pw_state = PW_SAT;
    return pw_goal;
}

/* seated: every servo limp, once */
static void guard_seated(void)
{
    if (pw_state != PW_SAT || all_off)
        return;
    all_off = 1;
    torque(1, NSERVOS, 0);
    put("P seated: torque off\n");
}
#else
static void guard_init(void) {}
static const double *guard(const double *q) { lost_new = 0; return q; }
static void guard_seated(void) {}
#endif

/* --- the command channel: "g<p>" gait period 1..12, "s" stop, "r" run, "t" telemetry
 * on/off, "v <vx> <vy> <yaw>" body velocity command in mm/s, mm/s, mrad/s (each within
 * +-V_MAX; docs/spec.md section 10); "w <x> <y>" a waypoint in mm (world frame, |v| <=
 * W_MAX) after those given before, "n" the route of them to the navigator (from where
 * the robot stands; an image built with HX_NAV; section 14); "@<tick> <command>" runs
 * the command at that tick
 * (scripts stay deterministic).
 * A line is one whole command or it is refused whole: numbers range-checked, nothing
 * after the command, lines over LINE_MAX characters dropped. Scheduled commands run in
 * tick order, whatever order they came in. --------------------------------------------- */
#define LINE_MAX 47
#define NSCHED 16
#define V_MAX 10000u /* mm/s, mrad/s: HX_MAX_SPEED */
#define W_MAX 1000000000u /* mm: HX_MAX_POSITION */
static double route[2 * HX_ROUTE_MAX]; /* waypoints given by "w", m */
static int route_n;
typedef struct { char kind; uint32_t arg; int32_t v[3]; } cmd_t;
static char line[LINE_MAX + 1];
static int line_n, line_long;
static struct { uint32_t tick; cmd_t cmd; } sched[NSCHED]; /* sorted by tick */
static int sched_n;

/* decimal digits at *s, at most max; 0 if none or too large */
static int parse_u(const char **s, uint32_t max, uint32_t *v)
{
    const char *p = *s;
    *v = 0;
    if (*p < '0' || *p > '9')
        return 0;
    while (*p >= '0' && *p <= '9') {
        uint32_t d = (uint32_t)(*p++ - '0');
        if (*v > (max - d) / 10u)
            return 0;
        *v = *v * 10u + d;
    }
    *s = p;
    return 1;
}

/* " <integer>" at *s, |value| <= max */
static int parse_arg(const char **s, uint32_t max, int32_t *v)
{
    const char *p = *s;
    int neg;
    uint32_t u;
    if (*p++ != ' ')
        return 0;
    neg = *p == '-';
    p += neg;
    if (!parse_u(&p, max, &u))
        return 0;
    *v = neg ? -(int32_t)u : (int32_t)u;
    *s = p;
    return 1;
}

/* one command (no schedule prefix), the whole of s; an error message or NULL */
static const char *parse_cmd(const char *s, cmd_t *c)
{
    int i;
    c->kind = s[0];
    c->arg = 0;
    if (s[0] == 'v') {
        static const char *err = "error: v <vx mm/s> <vy mm/s> <yaw mrad/s>, each "
                                 "-10000..10000\n";
        s++;
        for (i = 0; i < 3; i++)
            if (!parse_arg(&s, V_MAX, &c->v[i]))
                return err;
        return *s ? err : 0;
    }
    if (s[0] == 'w') {
        static const char *err = "error: w <x mm> <y mm>, each -1000000000..1000000000\n";
        s++;
        for (i = 0; i < 2; i++)
            if (!parse_arg(&s, W_MAX, &c->v[i]))
                return err;
        return *s ? err : 0;
    }
    if (s[0] == 'g') {
        s++;
        if (!parse_u(&s, HX_PMAX, &c->arg) || c->arg < 1 || *s)
            return "error: period 1..12\n";
        return 0;
    }
    if ((s[0] == 's' || s[0] == 'r' || s[0] == 't' || s[0] == 'n') && !s[1])
        return 0;
    return "error: unknown command\n";
}

static void execute(const cmd_t *c)
{
    if (c->kind == 'g') {
        if (hx_set_period(&st, (int)c->arg) == HX_OK) {
            put("ok p=");
            put_u(c->arg);
            put("\n");
        } else {
            put("error: period 1..12\n");
        }
    } else if (c->kind == 's') {
        running = 0;
        put("stopped\n");
    } else if (c->kind == 'r') {
        running = 1;
        put("running\n");
    } else if (c->kind == 't') {
        telemetry = !telemetry;
    } else if (c->kind == 'w') {
        if (route_n == HX_ROUTE_MAX) {
            put("error: route full\n");
        } else {
            route[2 * route_n] = c->v[0] / 1000.0;
            route[2 * route_n + 1] = c->v[1] / 1000.0;
            route_n++;
            put("ok w ");
            put_u((uint32_t)route_n);
            put("\n");
        }
    } else if (c->kind == 'n') {
        put(route_n && hx_set_route(&st, route, route_n) == HX_OK ? "ok n\n"
                                                                  : "error: route refused\n");
        route_n = 0;
    } else if (c->kind == 'v') {
        if (hx_set_command(&st, c->v[0] / 1000.0, c->v[1] / 1000.0, c->v[2] / 1000.0) == HX_OK)
            put("ok v\n");
        else
            put("error: v refused\n");
    }
}

static void command(const char *s)
{
    cmd_t c;
    const char *err;
    uint32_t at = 0;
    int i, scheduled = s[0] == '@';
    if (!s[0])
        return;
    if (scheduled) {
        s++;
        if (!parse_u(&s, 0xFFFFFFFFu, &at) || *s != ' ') {
            put("error: @<tick> <command>\n");
            return;
        }
        while (*s == ' ')
            s++;
    }
    if ((err = parse_cmd(s, &c)) != 0) {
        put(err);
        return;
    }
    if (!scheduled) {
        execute(&c);
        return;
    }
    if (sched_n == NSCHED) {
        put("error: schedule full\n");
        return;
    }
    for (i = sched_n; i > 0 && sched[i - 1].tick > at; i--) /* after equal ticks */
        sched[i] = sched[i - 1];
    sched[i].tick = at;
    sched[i].cmd = c;
    sched_n++;
}

static void serve_commands(void)
{
    uint8_t c;
    while (board_cmd_getc(&c)) {
        if (c == '\n' || c == '\r') {
            line[line_n] = 0;
            if (line_long)
                put("error: line too long\n");
            else
                command(line);
            line_n = line_long = 0;
        } else if (line_n < LINE_MAX) {
            line[line_n++] = (char)c;
        } else {
            line_long = 1;
        }
    }
    while (sched_n > 0 && tick >= sched[0].tick) {
        cmd_t c = sched[0].cmd;
        int i;
        for (i = 1; i < sched_n; i++)
            sched[i - 1] = sched[i];
        sched_n--;
        execute(&c);
    }
}

static void report(void)
{
    int p;
    extern uint32_t stack_high_water(void) __attribute__((weak));
    for (p = 1; p <= HX_PMAX && board_cycles_scale(); p++) {
        if (!cost_n[p])
            continue;
        put("C p=");
        put_u((uint32_t)p);
        put(" steps=");
        put_u(cost_n[p]);
        put(" mean=");
        put_u(cost_sum[p] / cost_n[p] * board_cycles_scale());
        put(" max=");
        put_u(cost_max[p] * board_cycles_scale());
        put("\n");
    }
    if (stack_high_water) {
        put("S stack=");
        put_u(stack_high_water());
        put("\n");
    }
}

int main(void)
{
    double neutral[3], q[3];
    int i;
    board_init();
    hx_params_default(&par);
    par.heading_hold = HX_HEADING_HOLD;
    par.level = HX_LEVEL;
    par.incline = HX_INCLINE;
    par.auto_gait = HX_AUTO_GAIT;
    par.pose = par.nav = HX_NAV; /* the navigator walks routes on the pose estimate */
    par.avoid = HX_NAV && HX_AVOID;
    par.avoid_memory = HX_NAV && HX_AVOID && HX_AVOID_MEMORY;
    par.avoid_plan = par.avoid_memory && HX_AVOID_PLAN;
    par.nav_crab = HX_NAV && HX_NAV_CRAB;
#ifdef HX_POSE_STRIDE /* the odometry's calibration x, y (ours, section 14), C99 hex floats */
    {
        static const double stride[2] = {HX_POSE_STRIDE};
        par.pose_stride_x = stride[0];
        par.pose_stride_y = stride[1];
    }
#endif
    if (hx_init(&st, &par, HX_PERIOD) != HX_OK)
        board_exit(2);
#ifdef HX_COMMAND
    {
        static const int32_t v[3] = {HX_COMMAND};
        if (hx_set_command(&st, v[0] / 1000.0, v[1] / 1000.0, v[2] / 1000.0) != HX_OK)
            board_exit(2);
    }
#endif
#if HX_WARMUP
    { /* the gait settles before the robot moves (hexapod.sim.walk.settled_controller) */
        double load = (par.body_mass + 6.0 * (par.coxa_mass + par.femur_mass +
                                              par.tibia_mass + par.foot_mass)) *
                      par.gravity / 6.0;
        for (i = 0; i < HX_LEGS; i++)
            in.force[i] = load;
        in.roll = in.pitch = in.yaw = nan_value(); /* no IMU yet: nothing latched */
        for (i = 0; i < HX_WARMUP; i++)
            hx_step(&st, &in, &out);
    }
#endif
#if HX_NAV /* from the start at the origin facing +y, whatever the warm-up counted */
    if (hx_set_pose_fix(&st, 0.0, 0.0, 0.0) != HX_OK)
        board_exit(2);
#endif
#ifdef HX_ROUTE
    {
        int n = (int)(sizeof route_mm / sizeof route_mm[0]);
        for (i = 0; i < n && i < 2 * HX_ROUTE_MAX; i++)
            route[i] = route_mm[i] / 1000.0;
        if (hx_set_route(&st, route, n / 2) != HX_OK)
            board_exit(2);
    }
#endif
#ifdef HX_MAP
    {
        int n = (int)(sizeof map_mm / sizeof map_mm[0]);
        for (i = 0; i < n && i < 2 * HX_MAP_MAX; i++)
            map[i] = map_mm[i] / 1000.0;
        if (hx_set_obstacles(&st, map, n / 2) != HX_OK)
            board_exit(2);
    }
#endif
    dxl_decoder_init(&dec, PROTO);
    neutral[0] = par.neutral_x;
    neutral[1] = par.neutral_y;
    neutral[2] = par.neutral_z;
    hx_ik(&par, neutral, q);
    for (i = 0; i < NSERVOS - 1; i++)
        stance[i] = q[i % 3];
    stance[NSERVOS - 1] = 0.0;
    for (i = 0; i < NSERVOS; i++)
        volts[i] = VOLTS_NONE;
    guard_init();
    torque(1, NSERVOS, 1);
    put("hexapod firmware: p=");
    put_u(HX_PERIOD);
    put("\n");
    if (board_watchdog_reset()) { /* the loop stopped: do not walk off again by itself */
        running = 0;
        put("W watchdog reset: safe stance\n");
    }

    while (board_tick_wait()) {
        board_watchdog_kick();
        if (board_stalled()) { /* the loop missed ticks: stand still, wait for "r" */
            running = 0;
            put("W stall: safe stance\n");
        }
        read_sensors();
        if (running) {
            uint32_t c0 = board_cycles(), c;
            hx_step(&st, &in, &out);
            c = board_cycles() - c0;
            cost_sum[st.p] += c;
            cost_n[st.p]++;
            if (c > cost_max[st.p])
                cost_max[st.p] = c;
            send_goals(guard(blend(out.joints)));
        } else {
            send_goals(guard(stance));
        }
        check_servos();
        guard_seated();
        serve_commands();
        if (telemetry) {
            put("T ");
            put_u(tick);
            put(" p=");
            put_u((uint32_t)st.p);
            put(" flags=");
            put_u(out.flags);
            put(" faults=");
            put_u(leg_fault);
            put("\n");
        }
        tick++;
    }
    report();
    board_exit(0);
    return 0;
}
