/*
 * leg.h: one leg's node: the configuration exchange, the tick sequencing,
 * the controller (planner, inverse kinematics, PD law per joint, optional
 * force feedback, torque limit, faults) and the frames it answers with.
 * The node follows controller/src/node.rs frame by frame; the law is a
 * plain PD instead of the Rust firmware's fractional-order one.
 */
#ifndef LEG_H
#define LEG_H

#include <stdint.h>

#include "plan.h"
#include "protocol.h"
#include "serial.h"

/* The control rate f_sc [Hz]: a node setting, not sent in the configuration
 * (the plant's controller.control_rate_hz must be this; the qemu transport
 * refuses any other). */
#define CONTROL_RATE_HZ 2000.0f

/* Most frames one received frame can cause (Status, Heartbeat, Command). */
#define LEG_MAX_REPLIES 3u

typedef struct {
    uint32_t missed;   /* ticks without a valid sensor frame */
    uint32_t rejected; /* sensor frames stale, reordered, or for an unconfigured node */
    uint32_t faults;   /* faults entered */
    uint32_t ticks;    /* controller ticks run on a sensor frame */
    uint32_t configs;  /* configurations accepted */
} leg_counters_t;

typedef struct {
    uint8_t leg; /* node number, 1..6 */

    /* The configuration being received: raw words by index. */
    uint32_t raw[PARAM_SLOTS];
    uint64_t received;

    /* The accepted configuration. */
    int configured;
    planner_t planner;
    float kp[2], kd[2];
    float torque_max;
    int force_feedback;
    float k_c2;
    float force_lsb; /* newtons per count of FX, FY */
    uint32_t watchdog_ticks;

    /* State. */
    uint8_t state, fault;
    uint8_t saturated[2];
    joint_ref_t ref; /* the last reachable reference */

    /* Ticks: the node's tick (from Sync and Clock), the tick whose sensor frame is awaited. */
    int has_tick;
    uint32_t tick;
    int has_pending;
    uint32_t pending;
    uint32_t missed_run; /* consecutive ticks without a sample */

    /* The last fresh sample and the filtered joint rates. */
    int has_held;
    uint32_t held_tick;
    float held_theta[2], held_force[2];
    float omega[2];

    /* Status frames: the last one sent, the tick of the last fault. */
    int has_status;
    uint8_t status_state, status_fault;
    uint32_t status_tick;
    uint32_t fault_tick;

    leg_counters_t counters;
} leg_t;

void leg_init(leg_t *l, uint8_t leg);
/* True for a frame this leg's acceptance filter passes: the protocol's
 * frames whose node field is the plant's (broadcasts) or this leg's. */
int leg_accepts(const leg_t *l, uint16_t id);
/* Handles one received frame; appends its replies (at most LEG_MAX_REPLIES)
 * to `reply` (lockstep: the Sync moves the tick, the Sensor frame runs it). */
void leg_handle(leg_t *l, const can_frame_t *f, batch_t *reply);

#endif /* LEG_H */
