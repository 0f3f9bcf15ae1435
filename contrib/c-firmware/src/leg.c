/*
 * leg.c: one leg's node (leg.h).
 *
 * Per tick k, as controller/src/node.rs does it:
 *  1. Sync(k) moves the node's tick to k (the counter k mod 240 + 1 extended
 *     from the tick it knew). A tick whose Sensor frame never came, and every
 *     Sync missed in between (at most WATCHDOG_TICKS + 1 of them), runs the
 *     controller without a sample: the watchdog counts.
 *  2. The Sensor frame of tick k (SEQ4 = k mod 16) runs one controller tick
 *     and answers: a Status frame if the state or fault changed (at most one
 *     per 20 ticks), a Heartbeat when (k + leg) is a multiple of 200, and
 *     the Command (SEQ8 = k mod 256) last. Another SEQ4 is rejected (counted).
 *  3. Config frames are stored by index; at the ConfigCommit the node checks
 *     the set, answers ConfigAck with the CRC-32C over what it received, and
 *     on success starts the controller (which clears a latched fault).
 */
#include "leg.h"
#include "fmath.h"

_Static_assert(PARAM_SLOTS <= 64u, "the received-index mask is 64 bits");
_Static_assert(PARAM_COUNT_MIN <= PARAM_SLOTS, "the parameters used fit the slots");

/* ---- The PD law's own constants (not in the configuration) ---- */

/* Derivative gains [N m s/rad], hip and knee, on the joint-rate error
 * theta_d_dot - theta_dot (tuned on the default walk: README.md; `make
 * EXTRA_CFLAGS='-DKD_HIP=60.0f'` overrides them for an experiment). */
#ifndef KD_HIP
#define KD_HIP 120.0f
#endif
#ifndef KD_KNEE
#define KD_KNEE 4.0f
#endif
/* The measured joint rate is the backward difference of the quantised
 * Sensor angles (1e-4 rad: 0.2 rad/s per count at 2 kHz), low-pass
 * filtered at this corner [Hz]. */
#ifndef RATE_FILTER_HZ
#define RATE_FILTER_HZ 150.0f
#endif
static const float KD[2] = {KD_HIP, KD_KNEE};
/* The filter's gain per tick: 1 - 1 / (1 + 2 pi f_c / f_sc). */
#define RATE_FILTER_GAIN (1.0f - 1.0f / (1.0f + TWO_PI_F * RATE_FILTER_HZ / CONTROL_RATE_HZ))

/* ---- Bits and bytes ---- */

static uint32_t le32(const uint8_t *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static void put_le32(uint8_t *b, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        b[i] = (uint8_t)(v >> (8 * i));
}

static uint8_t sat8(uint32_t x) { return x > 255u ? 255u : (uint8_t)x; }

/* The signed `bits`-wide field at bit `start` of a little-endian word. */
static int32_t field_signed(uint64_t word, unsigned start, unsigned bits)
{
    uint32_t v = (uint32_t)(word >> start) & ((1u << bits) - 1u);
    uint32_t sign = 1u << (bits - 1u);
    return (int32_t)(v ^ sign) - (int32_t)sign;
}

/* Rounds half away from zero (protocol/src/signal.rs, round). */
static int32_t round_half_away(float x)
{
    int32_t t = (int32_t)x;
    float f = x - (float)t;
    return f >= 0.5f ? t + 1 : (f <= -0.5f ? t - 1 : t);
}

static int push(batch_t *reply, uint16_t id, const uint8_t *data, uint8_t len)
{
    if (reply->count >= BATCH_MAX_FRAMES)
        return 0;
    can_frame_t *f = &reply->frames[reply->count++];
    f->id = id;
    f->len = len;
    for (uint8_t i = 0; i < 8; i++)
        f->data[i] = i < len ? data[i] : 0;
    return 1;
}

static int is_float_param(uint32_t i)
{
    return (i >= PARAM_DUTY_FACTOR && i <= PARAM_LINK_LENGTH2) || i == PARAM_K_C2;
}

static float f32_of(uint32_t raw)
{
    union {
        uint32_t u;
        float f;
    } v = {.u = raw};
    return v.f;
}

/* ---- Setup ---- */

void leg_init(leg_t *l, uint8_t leg)
{
    uint8_t *p = (uint8_t *)l;
    for (uint32_t i = 0; i < sizeof *l; i++)
        p[i] = 0;
    l->leg = leg;
    l->state = STATE_INIT;
}

int leg_accepts(const leg_t *l, uint16_t id)
{
    uint32_t node = id & NODE_MASK, base = id & ~NODE_MASK;
    switch (base) {
    case ID_SYNC:
    case ID_CLOCK: /* broadcasts: node 0 only */
        return node == NODE_PLANT;
    case ID_SENSOR_BASE:
    case ID_CONFIG_BASE:
    case ID_COMMIT_BASE:
        return node == l->leg;
    default:
        return 0; /* the legs' own frames, other traffic */
    }
}

/* ---- The configuration exchange ---- */

static void reset_assembler(leg_t *l)
{
    for (uint32_t i = 0; i < PARAM_SLOTS; i++)
        l->raw[i] = 0;
    l->received = 0;
}

/* CRC-32C over (index byte, value as 4 bytes little-endian) for each slot
 * 0..n-1, missing slots as 0 (protocol/src/params.rs, raw_hash). */
static uint32_t raw_hash(const uint32_t *raw, uint32_t n)
{
    uint32_t crc = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint8_t b[5] = {(uint8_t)i};
        put_le32(b + 1, raw[i]);
        crc = crc32c_update(crc, b, sizeof b);
    }
    return crc;
}

/* The parameters as this controller takes them; 0 if one is refused. */
static int configure(leg_t *l, const uint32_t *raw)
{
    for (uint32_t i = 0; i < PARAM_COUNT_MIN; i++)
        if (is_float_param(i) && !fisfinite(f32_of(raw[i])))
            return 0;
    float f[PARAM_COUNT_MIN];
    for (uint32_t i = 0; i < PARAM_COUNT_MIN; i++)
        f[i] = f32_of(raw[i]);
    uint32_t lsb = raw[PARAM_FORCE_LSB];
    if (raw[PARAM_GAIT] >= GAIT_COUNT || raw[PARAM_TRAJECTORY] >= TRAJ_COUNT ||
        raw[PARAM_TIME_ORIGIN] >= ORIGIN_COUNT || raw[PARAM_LEG_INDEX] != l->leg ||
        raw[PARAM_N_LEGS] < 1 || raw[PARAM_N_LEGS] > MAX_LEGS || l->leg > raw[PARAM_N_LEGS] ||
        raw[PARAM_FORCE_FEEDBACK] > 1 || raw[PARAM_WATCHDOG_TICKS] < 1 ||
        !(lsb == 1 || lsb == 2 || lsb == 4 || lsb == 8))
        return 0;
    float beta = f[PARAM_DUTY_FACTOR];
    if (!(beta > 0.0f && beta < 1.0f) || !(f[PARAM_STEP_LENGTH] > 0.0f) ||
        !(f[PARAM_BODY_VELOCITY] > 0.0f) || !(f[PARAM_LINK_LENGTH1] > 0.0f) ||
        !(f[PARAM_LINK_LENGTH2] > 0.0f) || !(f[PARAM_TORQUE_MAX] > 0.0f) ||
        !(f[PARAM_KP1] >= 0.0f) || !(f[PARAM_KP2] >= 0.0f) || !(f[PARAM_K_C2] >= 0.0f))
        return 0;
    plan_config_t c = {
        .gait = raw[PARAM_GAIT],
        .trajectory = raw[PARAM_TRAJECTORY],
        .time_origin = raw[PARAM_TIME_ORIGIN],
        .leg = l->leg,
        .n_legs = raw[PARAM_N_LEGS],
        .duty_factor = beta,
        .step_length = f[PARAM_STEP_LENGTH],
        .body_height = f[PARAM_BODY_HEIGHT],
        .foot_clearance = f[PARAM_FOOT_CLEARANCE],
        .body_velocity = f[PARAM_BODY_VELOCITY],
        .foot_offset = f[PARAM_FOOT_OFFSET],
        .link = {f[PARAM_LINK_LENGTH1], f[PARAM_LINK_LENGTH2]},
        .control_rate_hz = CONTROL_RATE_HZ,
    };
    if (!(c.step_length / c.body_velocity * CONTROL_RATE_HZ >= 2.0f))
        return 0;
    planner_t p;
    planner_init(&p, &c);
    /* The plan must stay reachable over a whole cycle (the foot-hip motion
     * is periodic): 256 points and both phase switches. */
    joint_ref_t j;
    foot_ref_t fr;
    for (uint32_t i = 0; i < 258; i++) {
        float w = i < 256 ? (float)i / 256.0f : (i == 256 ? 1.0f - beta : 1.0f - 1e-6f);
        planner_at_w(&p, w, &fr);
        if (!joint_reference(&fr, c.link, &j))
            return 0;
    }

    l->planner = p;
    l->kp[0] = f[PARAM_KP1];
    l->kp[1] = f[PARAM_KP2];
    l->kd[0] = KD[0];
    l->kd[1] = KD[1];
    l->torque_max = f[PARAM_TORQUE_MAX];
    l->force_feedback = raw[PARAM_FORCE_FEEDBACK] == 1;
    l->k_c2 = f[PARAM_K_C2];
    l->force_lsb = (float)lsb;
    l->watchdog_ticks = raw[PARAM_WATCHDOG_TICKS];
    planner_at_w(&p, 0.0f, &fr);
    (void)joint_reference(&fr, c.link, &l->ref);
    /* Running, with a clean slate (a latched fault is cleared). */
    l->configured = 1;
    l->state = STATE_RUNNING;
    l->fault = FAULT_NONE;
    l->saturated[0] = l->saturated[1] = 0;
    l->has_pending = 0;
    l->missed_run = 0;
    l->has_held = 0;
    l->omega[0] = l->omega[1] = 0.0f;
    l->has_status = 0;
    l->counters.configs++;
    return 1;
}

static void ack(leg_t *l, batch_t *reply, uint32_t hash, uint8_t result)
{
    uint8_t d[LEN_ACK] = {PROTOCOL_VERSION};
    put_le32(d + 1, hash);
    d[5] = result;
    push(reply, (uint16_t)(ID_ACK_BASE + l->leg), d, LEN_ACK);
}

static void on_commit(leg_t *l, const can_frame_t *f, batch_t *reply)
{
    /* The version byte first, whatever the length: another version is refused with ours. */
    if (f->len >= 1 && f->data[0] != PROTOCOL_VERSION) {
        reset_assembler(l);
        ack(l, reply, 0, ACK_VERSION_MISMATCH);
        return;
    }
    if (f->len != LEN_COMMIT)
        return;
    uint32_t hash = le32(f->data + 1);
    uint32_t count = f->data[5];
    uint32_t slots = count < PARAM_SLOTS ? count : PARAM_SLOTS;
    uint32_t computed = raw_hash(l->raw, slots);
    uint8_t result = ACK_ACCEPTED;
    uint64_t want = slots >= 64u ? ~(uint64_t)0 : (((uint64_t)1 << slots) - 1u);
    if (count < PARAM_COUNT_MIN || count > PARAM_SLOTS || (l->received & want) != want)
        result = ACK_INCOMPLETE;
    else if (computed != hash)
        result = ACK_HASH_MISMATCH;
    else if (!configure(l, l->raw))
        result = ACK_INVALID_VALUE;
    reset_assembler(l);
    ack(l, reply, computed, result);
}

/* ---- The controller ---- */

/* A sensor sample: angles [rad], foot force [N]; `bad` if a field was "not available". */
typedef struct {
    float theta[2];
    float force[2];
    int bad;
} sample_t;

static void enter_fault(leg_t *l, uint32_t now, uint8_t code)
{
    l->state = STATE_FAULT;
    l->fault = code;
    l->fault_tick = now;
    l->counters.faults++;
}

/* Eq. (7): the demand clamped to +-tau_max, and whether it had to be. */
static float clamp_torque(float u, float max, uint8_t *saturated)
{
    *saturated = u > max || u < -max;
    return u > max ? max : (u < -max ? -max : u);
}

/* One controller tick for tick `now` with this tick's sample (NULL if none
 * came); the torques [N m], zero unless running with a sample in hand. */
static void control(leg_t *l, uint32_t now, const sample_t *s, float tau[2])
{
    tau[0] = tau[1] = 0.0f;
    l->saturated[0] = l->saturated[1] = 0;

    foot_ref_t fr;
    joint_ref_t jr;
    planner_at_tick(&l->planner, now, &fr);
    int reachable = joint_reference(&fr, l->planner.link, &jr);
    if (reachable)
        l->ref = jr;

    int bad = 0;
    if (!s) {
        l->missed_run++;
    } else if (s->bad) {
        bad = 1;
    } else {
        l->missed_run = 0;
        if (l->has_held) {
            uint32_t dt = now - l->held_tick;
            if (dt > 0 && dt < 0x80000000u) {
                /* One-pole low-pass of the backward difference; after a gap, restart from it. */
                float k = CONTROL_RATE_HZ / (float)dt;
                float a = dt == 1 ? RATE_FILTER_GAIN : 1.0f;
                for (int j = 0; j < 2; j++) {
                    float raw = (s->theta[j] - l->held_theta[j]) * k;
                    l->omega[j] += a * (raw - l->omega[j]);
                }
            }
        }
        l->has_held = 1;
        l->held_tick = now;
        for (int j = 0; j < 2; j++) {
            l->held_theta[j] = s->theta[j];
            l->held_force[j] = s->force[j];
        }
    }

    if (l->state != STATE_RUNNING)
        return; /* latched fault: zero torque */
    if (bad) {
        enter_fault(l, now, FAULT_SENSOR_NOT_AVAILABLE);
        return;
    }
    if (l->missed_run > l->watchdog_ticks) {
        enter_fault(l, now, FAULT_WATCHDOG);
        return;
    }
    if (!reachable) {
        enter_fault(l, now, FAULT_PLANNING);
        return;
    }
    if (!l->has_held)
        return; /* no sample yet */

    /* PD per joint on the last fresh sample (held over a missed tick). */
    float u[2];
    for (int j = 0; j < 2; j++) {
        float e = l->ref.theta[j] - l->held_theta[j];
        float e_dot = l->ref.theta_dot[j] - l->omega[j];
        u[j] = l->kp[j] * e + l->kd[j] * e_dot;
    }
    if (l->force_feedback) {
        /* Minus K_c2 J^T F: the joint torque that balances the measured ground force. */
        float jm[2][2];
        jacobian(l->held_theta, l->planner.link, jm);
        const float *F = l->held_force;
        u[0] -= l->k_c2 * (jm[0][0] * F[0] + jm[1][0] * F[1]);
        u[1] -= l->k_c2 * (jm[0][1] * F[0] + jm[1][1] * F[1]);
    }
    if (!fisfinite(u[0]) || !fisfinite(u[1])) {
        enter_fault(l, now, FAULT_NOT_FINITE);
        return;
    }
    for (int j = 0; j < 2; j++)
        tau[j] = clamp_torque(u[j], l->torque_max, &l->saturated[j]);
}

static uint8_t status_byte(const leg_t *l)
{
    return (uint8_t)(l->state | l->fault << 2 | l->saturated[0] << 6 | l->saturated[1] << 7);
}

/* A tick on this tick's sample, and its Status, Heartbeat and Command, in that order. */
static void run_tick(leg_t *l, uint32_t now, const sample_t *s, batch_t *reply)
{
    float tau[2];
    control(l, now, s, tau);
    l->counters.ticks++;
    uint8_t status = status_byte(l);

    int changed = !l->has_status || l->status_state != l->state || l->status_fault != l->fault;
    int may_send = !l->has_status || now - l->status_tick >= STATUS_MIN_INTERVAL_TICKS;
    if (changed && may_send) {
        l->has_status = 1;
        l->status_state = l->state;
        l->status_fault = l->fault;
        l->status_tick = now;
        uint8_t d[LEN_STATUS];
        d[0] = status;
        put_le32(d + 1, l->state == STATE_FAULT ? l->fault_tick : now);
        d[5] = sat8(l->counters.missed);
        d[6] = sat8(l->counters.rejected);
        d[7] = sat8(l->counters.faults);
        push(reply, (uint16_t)(ID_STATUS_BASE + l->leg), d, LEN_STATUS);
    }
    if ((now + l->leg) % HEARTBEAT_PERIOD_TICKS == 0) {
        int operational = l->state == STATE_RUNNING || l->state == STATE_FAULT;
        uint8_t nmt = operational ? NMT_OPERATIONAL : NMT_PRE_OPERATIONAL;
        push(reply, (uint16_t)(ID_HEARTBEAT_BASE + l->leg), &nmt, LEN_HEARTBEAT);
    }
    uint8_t d[LEN_COMMAND];
    for (int j = 0; j < 2; j++) {
        int32_t raw = round_half_away(tau[j] * COMMAND_TORQUE_STEPS_PER_NM);
        if (raw > COMMAND_TORQUE_RAW_MAX)
            raw = COMMAND_TORQUE_RAW_MAX;
        if (raw < -COMMAND_TORQUE_RAW_MAX)
            raw = -COMMAND_TORQUE_RAW_MAX;
        d[2 * j] = (uint8_t)raw;
        d[2 * j + 1] = (uint8_t)((uint32_t)raw >> 8);
    }
    d[4] = (uint8_t)now; /* SEQ8 = tick mod 256 */
    d[5] = status;
    push(reply, (uint16_t)(ID_COMMAND_BASE + l->leg), d, LEN_COMMAND);
}

/* ---- Ticks ---- */

/* The tick whose Sync counter is `counter`, nearest to `reference` (seq.rs, extend_sync). */
static uint32_t extend_sync(uint32_t reference, uint8_t counter)
{
    uint32_t m = SYNC_COUNTER_MAX;
    uint32_t want = (uint32_t)(uint8_t)(counter - 1u) % m;
    uint32_t ahead = (want + m - reference % m) % m;
    return ahead > m / 2 ? reference - (m - ahead) : reference + ahead;
}

static void on_sync(leg_t *l, uint8_t counter)
{
    uint32_t t, skipped = 0;
    if (!l->has_tick) {
        t = (uint32_t)(uint8_t)(counter - 1u) % SYNC_COUNTER_MAX;
    } else {
        t = extend_sync(l->tick, counter);
        uint32_t step = t - l->tick;
        if (step == 0 || step > SYNC_COUNTER_MAX / 2)
            return; /* stale: ignored */
        skipped = step - 1;
    }
    l->has_tick = 1;
    l->tick = t;
    if (l->configured) {
        /* The awaited tick and every skipped one had no sample: they run now without one. */
        uint32_t missing = (l->has_pending ? 1u : 0u) + skipped;
        uint32_t first = t - missing;
        uint32_t cap = l->watchdog_ticks + 1u;
        if (missing > cap)
            missing = cap;
        for (uint32_t i = 0; i < missing; i++) {
            float tau[2];
            control(l, first + i, 0, tau);
            l->counters.missed++;
        }
    }
    l->has_pending = 1;
    l->pending = t;
}

static void on_sensor(leg_t *l, const can_frame_t *f, batch_t *reply)
{
    if (!l->configured || !l->has_pending || f->len != LEN_SENSOR) {
        l->counters.rejected++;
        return;
    }
    uint64_t w = 0;
    for (int i = 7; i >= 0; i--)
        w = w << 8 | f->data[i];
    if ((uint32_t)(w >> 60) != (l->pending & 0xFu)) {
        l->counters.rejected++; /* stale or reordered */
        return;
    }
    int32_t raw[4] = {field_signed(w, 0, 15), field_signed(w, 15, 15), field_signed(w, 30, 15),
                      field_signed(w, 45, 15)};
    sample_t s = {.bad = 0};
    for (int j = 0; j < 4; j++)
        s.bad |= raw[j] == SENSOR_NOT_AVAILABLE;
    s.theta[0] = (float)raw[0] * SENSOR_ANGLE_LSB;
    s.theta[1] = (float)raw[1] * SENSOR_ANGLE_LSB;
    s.force[0] = (float)raw[2] * l->force_lsb;
    s.force[1] = (float)raw[3] * l->force_lsb;
    l->has_pending = 0;
    run_tick(l, l->pending, &s, reply);
}

void leg_handle(leg_t *l, const can_frame_t *f, batch_t *reply)
{
    if (!leg_accepts(l, f->id))
        return;
    uint32_t base = f->id & ~NODE_MASK;
    if (f->id == ID_SYNC) {
        if (f->len == LEN_SYNC && f->data[0] >= 1 && f->data[0] <= SYNC_COUNTER_MAX)
            on_sync(l, f->data[0]);
    } else if (f->id == ID_CLOCK) {
        if (f->len == LEN_CLOCK) {
            l->has_tick = 1;
            l->tick = le32(f->data);
        }
    } else if (base == ID_SENSOR_BASE) {
        on_sensor(l, f, reply);
    } else if (base == ID_CONFIG_BASE) {
        if (f->len == LEN_CONFIG && f->data[0] < PARAM_SLOTS) {
            l->raw[f->data[0]] = le32(f->data + 1);
            l->received |= (uint64_t)1 << f->data[0];
        }
    } else if (base == ID_COMMIT_BASE) {
        on_commit(l, f, reply);
    }
}
