/* C-level checks of the core's contract, built with the core's flags plus
 * AddressSanitizer/UBSan by tests/test_c_api.py: error codes leave the state
 * untouched, bad sensor input never yields a non-finite output. */
#include <stdio.h>
#include <string.h>

#include "hx.h"
#include "hx_math.h"

static int failures;
#define CHECK(c) do { if (!(c)) { printf("FAIL %s:%d %s\n", __FILE__, __LINE__, #c); failures++; } } while (0)

static int outputs_finite(const hx_outputs *o)
{
    int i, j;
    for (i = 0; i < HX_NJOINTS; i++)
        if (!hx_isfinite(o->joints[i]))
            return 0;
    for (i = 0; i < HX_LEGS; i++) {
        for (j = 0; j < 3; j++)
            if (!hx_isfinite(o->foot[i][j]))
                return 0;
        if (!hx_isfinite(o->signal[i]) || !hx_isfinite(o->dz[i]))
            return 0;
    }
    return hx_isfinite(o->x1) && hx_isfinite(o->x2) && hx_isfinite(o->mu);
}

int main(void)
{
    static const int bad_periods[] = {0, -1, -1000, HX_PMAX + 1, 1000};
    const double nasty[] = {0.0 / 1.0, -1.0, 1e308, -1e-300};
    hx_params par, bad;
    hx_state st, copy;
    hx_inputs in;
    hx_outputs out;
    unsigned i, t;
    int leg;

    hx_params_default(&par);
    CHECK(hx_params_check(&par) == HX_OK);
    CHECK(hx_init(&st, &par, 4) == HX_OK);
    for (i = 0; i < sizeof bad_periods / sizeof bad_periods[0]; i++) {
        CHECK(hx_init(&copy, &par, bad_periods[i]) == HX_EINVAL);
        memcpy(&copy, &st, sizeof st);
        CHECK(hx_set_period(&st, bad_periods[i]) == HX_EINVAL);
        CHECK(memcmp(&copy, &st, sizeof st) == 0);
    }
    bad = par;
    bad.l2 = -1.0;
    CHECK(hx_init(&copy, &bad, 4) == HX_EINVAL);
    bad = par;
    bad.tau = 100; /* tau_l + 2 tau beyond the delay line */
    CHECK(hx_init(&copy, &bad, 4) == HX_EINVAL);
    bad = par; /* the longest lag the line holds, and one more */
    bad.tau = 18;
    bad.tau_l = HX_DELAY_LEN - 1 - 36;
    CHECK(hx_params_check(&bad) == HX_OK);
    bad.tau_l = HX_DELAY_LEN - 36;
    CHECK(hx_params_check(&bad) == HX_EINVAL);
    bad = par;
    bad.f_low = 0.0 * (1.0 / 0.0); /* NaN */
    CHECK(hx_init(&copy, &bad, 4) == HX_EINVAL);
    bad = par; /* the odometry's calibration: in (0, 2] */
    bad.pose_stride_x = 2.0;
    CHECK(hx_params_check(&bad) == HX_OK);
    bad.pose_stride_x = 0.0;
    CHECK(hx_params_check(&bad) == HX_EINVAL);
    bad.pose_stride_x = 1.0;
    bad.pose_stride_y = 0.0 * (1.0 / 0.0);
    CHECK(hx_params_check(&bad) == HX_EINVAL);
    bad = par; /* the avoidance's plan is its memory's */
    bad.pose = bad.nav = bad.avoid = bad.avoid_plan = 1;
    CHECK(hx_params_check(&bad) == HX_EINVAL);
    bad.avoid_memory = 1;
    CHECK(hx_params_check(&bad) == HX_OK);
    bad.avoid_plan = 2;
    CHECK(hx_params_check(&bad) == HX_EINVAL);

    /* every period, both models, sensor readings good and bad */
    for (t = 0; t < 24000; t++) {
        if (t % 2000 == 0) {
            par.model = (t / 2000) % 2 ? HX_MODEL_FORWARD : HX_MODEL_IK;
            CHECK(hx_init(&st, &par, 1 + (int)(t / 2000) % HX_PMAX) == HX_OK);
        }
        for (leg = 0; leg < HX_LEGS; leg++) {
            unsigned k = (t * 7u + (unsigned)leg * 13u) % 23u;
            in.force[leg] = k < 4 ? nasty[k] : (double)k;
        }
        if (t % 17 == 0)
            in.force[t % HX_LEGS] = 1.0 / 0.0;
        if (t % 19 == 0)
            in.force[(t + 1) % HX_LEGS] = 0.0 * (1.0 / 0.0);
        hx_step(&st, &in, &out);
        CHECK(outputs_finite(&out));
        CHECK(out.sensor_rejected <= 0x3Fu && out.ik_clamped <= 0x3Fu);
        if (failures > 10)
            break;
    }
    printf("%s (%d failures)\n", failures ? "FAILED" : "OK", failures);
    return failures != 0;
}
