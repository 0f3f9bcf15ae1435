/*
 * plan.h: one leg's foot trajectory and inverse kinematics, ported from
 * controller/src/gait.rs (the leg phases of the six gaits and the time
 * origin), controller/src/trajectory.rs (eq. 1-3: the foot's transfer,
 * cycloid or sinusoid, and support, relative to the hip) and
 * controller/src/kinematics.rs (eq. 4: the forward-knee inverse and the
 * Jacobian), in single precision.
 *
 * Angles as the plant measures them (docs/MODEL.md section 2): theta_1 the
 * hip from the downward vertical, theta_2 the knee relative to link 1;
 * foot - hip = L1 (sin t1, -cos t1) + L2 (sin(t1 + t2), -cos(t1 + t2)),
 * x forward, y up.
 */
#ifndef PLAN_H
#define PLAN_H

#include <stdint.h>

enum { GAIT_WG, GAIT_EPHC, GAIT_EPFC, GAIT_BW, GAIT_BEPHC, GAIT_BEPFC, GAIT_COUNT };
enum { TRAJ_CYCLOID, TRAJ_SINE, TRAJ_SINE_PRINTED, TRAJ_COUNT };
enum { ORIGIN_LIFTOFF, ORIGIN_TOUCHDOWN, ORIGIN_COUNT };

/* What the planner needs of the configuration. */
typedef struct {
    uint32_t gait, trajectory, time_origin;
    uint32_t leg, n_legs;
    float duty_factor;    /* beta */
    float step_length;    /* L_S [m] */
    float body_height;    /* H_B [m] */
    float foot_clearance; /* F_C [m] */
    float body_velocity;  /* V_F [m/s] */
    float foot_offset;    /* O_i [m] */
    float link[2];        /* L1, L2 [m] */
    float control_rate_hz;
} plan_config_t;

/* The planner of one leg, its constants computed once per configuration. */
typedef struct {
    uint32_t trajectory;
    float phase;             /* cycle fraction of t = 0 after which the leg first lifts off */
    uint32_t cycle_ticks;    /* ticks per cycle when whole (the paper's 2000), else 0 */
    float cycles_per_tick;   /* V_F / (L_S f_sc) */
    float phase_ticks;       /* phase * cycle_ticks */
    float transfer_fraction; /* 1 - beta */
    float half_beta, support_end;
    float step_length, body_height, body_velocity, foot_offset;
    float vx, y, vy, sine_y0, sine_y1, sine_vy; /* eq. 1a/1b's factors */
    float link[2];
} planner_t;

/* The foot relative to the hip and its velocity [m, m/s]. */
typedef struct {
    float d[2];
    float v[2];
    int support;
} foot_ref_t;

/* The joint reference: theta_d [rad] and theta_d_dot [rad/s]. */
typedef struct {
    float theta[2];
    float theta_dot[2];
} joint_ref_t;

void planner_init(planner_t *p, const plan_config_t *c);
/* The foot reference at control tick k (t = k / f_sc). */
void planner_at_tick(const planner_t *p, uint32_t k, foot_ref_t *out);
/* The foot reference at cycle fraction w in [0, 1) of the leg's cycle (0 at its lift-off). */
void planner_at_w(const planner_t *p, float w, foot_ref_t *out);
/* Inverse kinematics (forward knee, theta_2 < 0) and theta_dot = J^-1 v;
 * returns 0 if the foot is out of reach or the leg stretched (|sin t2| < 1e-3). */
int joint_reference(const foot_ref_t *f, const float link[2], joint_ref_t *out);
/* The Jacobian J = d(foot - hip)/d(theta) at theta, J[row][col]. */
void jacobian(const float theta[2], const float link[2], float j[2][2]);

#endif /* PLAN_H */
