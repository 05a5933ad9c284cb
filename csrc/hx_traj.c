/* Foot trajectory (paper 2.3, eqs 6-8; docs/spec.md section 4), normalised: ty = s in [-1, 1],
 * tz in [0, 1] lifts the foot during swing (tent of eq 8, or a semicircle). */
#include "hx_math.h"
#include "hx_stages.h"

void hx_traj(const hx_params *par, double s, int swing, double *ty, double *tz)
{
    *ty = s;
    if (!swing)
        *tz = 0.0;
    else if (par->swing_profile == HX_SWING_SEMICIRCLE)
        *tz = s * s < 1.0 ? hx_sqrt(1.0 - s * s) : 0.0;
    else
        *tz = s <= 0.0 ? s + 1.0 : 1.0 - s;
}
