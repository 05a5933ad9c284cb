/* Pipeline stages, one file each, in the paper's order (internal to the core). */
#ifndef HX_STAGES_H
#define HX_STAGES_H

#include "hx.h"

void hx_cpg_restart(hx_state *st);
int hx_cpg_step(hx_state *st);                       /* 1 if mu > 0 forced a restart */

void hx_post_set_period(hx_state *st);
void hx_post_reset(hx_state *st);
void hx_post_step(hx_state *st, double x1);
double hx_post_signal(const hx_state *st, int leg);

void hx_traj(const hx_params *par, double s, int swing, double *ty, double *tz);

int hx_stance_steps(const hx_state *st); /* stance steps per gait cycle, at least 1 */
void hx_cmd_init(hx_state *st);
void hx_cmd_set_period(hx_state *st);
void hx_cmd_step(hx_state *st);

void hx_body_init(hx_state *st);
void hx_body_set_period(hx_state *st);
unsigned hx_body_step(hx_state *st, const hx_inputs *in); /* HX_FLAG_IMU_REJECTED or 0 */
void hx_body_pivot(hx_state *st, const int swing[HX_LEGS]); /* levelling's pivot */
double hx_body_level(hx_state *st, int leg, int swing);    /* leg's levelling offset */

void hx_nav_init(hx_state *st);
unsigned hx_nav_step(hx_state *st, const hx_inputs *in); /* HX_FLAG_WAYPOINT, _STALL, _AVOID or 0 */

void hx_terrain_init(hx_state *st);
void hx_terrain_set_period(hx_state *st);
/* at a gait cycle's end the period the sensed ground asks for, else 0 */
int hx_terrain_step(hx_state *st, const hx_inputs *in, const int swing[HX_LEGS]);

void hx_pose_init(hx_state *st);
void hx_pose_step(hx_state *st, const hx_inputs *in, const hx_outputs *out);
void hx_pose_sincos(hx_state *st, double *s, double *c);

void hx_ik_geom_init(const hx_params *par, hx_ik_geom *g);
unsigned hx_ik_solve(const hx_params *par, const hx_ik_geom *g, const double foot[3], double q[3]);

/* HX_FB_*; lifted: levelling holds the leg up, unloaded it is not searched for ground */
int hx_force_step(hx_state *st, int leg, int swing, int valid, double force, int lifted);

#endif
