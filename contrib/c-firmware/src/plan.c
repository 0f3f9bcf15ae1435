/*
 * plan.c: the leg's foot reference and inverse kinematics (plan.h).
 */
#include "plan.h"
#include "fmath.h"

/* Phase phi_i in [0, 1) of leg `leg` (1-based) for the gait (gait.rs, leg_phase). */
static float leg_phase(uint32_t gait, uint32_t leg, uint32_t n_legs, float beta)
{
    uint32_t i = leg > 0 ? leg - 1 : 0;
    float m = (float)(i / 2);
    float p = (float)(n_legs / 2 > 0 ? n_legs / 2 : 1);
    float left;
    switch (gait) {
    case GAIT_WG:
        left = ffrac(m * beta);
        break;
    case GAIT_BW:
        left = ffrac(m * (1.0f - beta));
        break;
    case GAIT_EPHC:
        left = ffrac(-m / (2.0f * p));
        break;
    case GAIT_BEPHC:
        left = ffrac(m / (2.0f * p));
        break;
    case GAIT_EPFC:
        left = ffrac(-m / p);
        break;
    default: /* GAIT_BEPFC */
        left = ffrac(m / p);
        break;
    }
    return (i % 2 == 0) ? left : ffrac(left + 0.5f);
}

void planner_init(planner_t *p, const plan_config_t *c)
{
    float beta = c->duty_factor;
    float phase = leg_phase(c->gait, c->leg, c->n_legs, beta);
    if (c->time_origin == ORIGIN_TOUCHDOWN)
        phase = ffrac(phase + beta); /* leg 1 touches down at t = 0: every lift-off beta T later */
    float cycle_time = c->step_length / c->body_velocity;
    float transfer_time = (1.0f - beta) * cycle_time;
    float ticks = cycle_time * c->control_rate_hz;
    float whole = ffloor(ticks + 0.5f);

    p->trajectory = c->trajectory;
    p->phase = phase;
    int is_whole = whole >= 2.0f && whole < 16777216.0f && fabs_f(ticks - whole) < 1e-4f;
    p->cycle_ticks = is_whole ? (uint32_t)whole : 0;
    p->cycles_per_tick = 1.0f / ticks;
    p->phase_ticks = phase * (float)p->cycle_ticks;
    p->transfer_fraction = 1.0f - beta;
    p->half_beta = 0.5f * beta;
    p->support_end = 1.0f - 0.5f * beta;
    p->step_length = c->step_length;
    p->body_height = c->body_height;
    p->body_velocity = c->body_velocity;
    p->foot_offset = c->foot_offset;
    p->vx = c->step_length / transfer_time;
    p->y = 0.5f * c->foot_clearance;
    p->vy = PI_F * c->foot_clearance / transfer_time;
    p->sine_y0 = 2.0f * c->foot_clearance;
    p->sine_y1 = c->foot_clearance / TWO_PI_F;
    p->sine_vy = 2.0f * c->foot_clearance / transfer_time;
    p->link[0] = c->link[0];
    p->link[1] = c->link[1];
}

void planner_at_tick(const planner_t *p, uint32_t k, foot_ref_t *out)
{
    float w;
    if (p->cycle_ticks) {
        /* A whole number of ticks per cycle: the cycle position in integers, exact for any k. */
        float r = (float)(k % p->cycle_ticks) - p->phase_ticks;
        if (r < 0.0f)
            r += (float)p->cycle_ticks;
        w = r / (float)p->cycle_ticks;
        if (w >= 1.0f)
            w = 0.0f;
    } else {
        /* Otherwise in f32: within 2^-24 of t/T relative, fine for a 3 s walk. */
        w = ffrac((float)k * p->cycles_per_tick - p->phase);
    }
    planner_at_w(p, w, out);
}

/* The sinusoid's y of eq. (1b), folded at s = 1/2 (trajectory.rs, sine_y). */
static void sine_y(const planner_t *p, float s, float *y, float *vy)
{
    float sp = s < 0.5f ? s : 1.0f - s;
    float s4, c4;
    fsincos(2.0f * TWO_PI_F * sp, &s4, &c4);
    *y = p->sine_y0 * sp - p->sine_y1 * s4;
    *vy = (s < 0.5f ? p->sine_vy : -p->sine_vy) * (1.0f - c4);
}

void planner_at_w(const planner_t *p, float w, foot_ref_t *out)
{
    float ls = p->step_length;
    if (w < p->transfer_fraction) {
        /* Transfer, s = tau / t_T in [0, 1): eq. (1a) cycloid or (1b) sinusoid. */
        float s = w / p->transfer_fraction;
        float s2, c2, fx, fvx, y, vy;
        fsincos(TWO_PI_F * s, &s2, &c2);
        if (p->trajectory == TRAJ_SINE_PRINTED) {
            float c = p->transfer_fraction;
            fx = s - c * s2 / TWO_PI_F;
            fvx = p->vx * (1.0f - c * c2);
        } else {
            fx = s - s2 / TWO_PI_F;
            fvx = p->vx * (1.0f - c2);
        }
        if (p->trajectory == TRAJ_CYCLOID) {
            y = p->y * (1.0f - c2);
            vy = p->vy * s2;
        } else {
            sine_y(p, s, &y, &vy);
        }
        out->d[0] = p->foot_offset + ls * (fx - w - p->half_beta);
        out->d[1] = y - p->body_height;
        out->v[0] = fvx - p->body_velocity;
        out->v[1] = vy;
        out->support = 0;
    } else {
        /* Support, eq. (2): the foot stays where it landed, the hip moves on at V_F. */
        out->d[0] = p->foot_offset + ls * (p->support_end - w);
        out->d[1] = -p->body_height;
        out->v[0] = -p->body_velocity;
        out->v[1] = 0.0f;
        out->support = 1;
    }
}

int joint_reference(const foot_ref_t *f, const float link[2], joint_ref_t *out)
{
    float l1 = link[0], l2 = link[1];
    float dx = f->d[0], dy = f->d[1];
    float r2 = dx * dx + dy * dy;
    float dist = fsqrt(r2);
    if (!(dist <= l1 + l2) || dist < fabs_f(l1 - l2))
        return 0;
    float c2 = (r2 - l1 * l1 - l2 * l2) / (2.0f * l1 * l2);
    c2 = c2 > 1.0f ? 1.0f : (c2 < -1.0f ? -1.0f : c2);
    float s2 = -fsqrt((1.0f - c2) * (1.0f + c2)); /* forward knee */
    if (fabs_f(s2) < 1e-3f)
        return 0;
    /* With k = (L1 + L2 c2, L2 s2): theta_1 = atan2(d_x, -d_y) - atan2(k_y, k_x). */
    float k1 = l1 + l2 * c2, k2 = l2 * s2;
    float s1 = (dx * k1 + dy * k2) / r2;
    float c1 = (dx * k2 - dy * k1) / r2;
    out->theta[0] = fatan2(s1, c1);
    out->theta[1] = fatan2(s2, c2);
    /* theta_dot = J^-1 v, det J = L1 L2 sin(theta_2). */
    float s12 = s1 * c2 + c1 * s2, c12 = c1 * c2 - s1 * s2;
    float j11 = l1 * c1 + l2 * c12, j12 = l2 * c12;
    float j21 = l1 * s1 + l2 * s12, j22 = l2 * s12;
    float inv_det = 1.0f / (l1 * l2 * s2);
    out->theta_dot[0] = inv_det * (j22 * f->v[0] - j12 * f->v[1]);
    out->theta_dot[1] = inv_det * (-j21 * f->v[0] + j11 * f->v[1]);
    return 1;
}

void jacobian(const float theta[2], const float link[2], float j[2][2])
{
    float s1, c1, s12, c12;
    fsincos(theta[0], &s1, &c1);
    fsincos(theta[0] + theta[1], &s12, &c12);
    j[0][0] = link[0] * c1 + link[1] * c12;
    j[0][1] = link[1] * c12;
    j[1][0] = link[0] * s1 + link[1] * s12;
    j[1][1] = link[1] * s12;
}
