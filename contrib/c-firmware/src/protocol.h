/*
 * protocol.h: every number of the hexapod bus protocol this firmware uses,
 * in one place: the protocol version, the identifiers, the frame lengths,
 * the codes, and the indices of the Config parameters it reads.
 *
 * The protocol's definition is the Rust crate protocol/ (protocol/src/id.rs,
 * one file per frame in protocol/src/wire/, protocol/src/params.rs,
 * protocol/src/param.rs) and its CAN database protocol/hexapod.dbc.
 * hil/tests/c_firmware.rs reads this file and checks PROTOCOL_VERSION, the
 * identifier bases and every PARAM_ index below against that crate, so a
 * change of the protocol fails a test instead of a walk.
 *
 * When the protocol moves to a new version:
 *   - set PROTOCOL_VERSION to it (the ConfigCommit's and ConfigAck's first
 *     byte; a plant of another version is refused with VERSION_MISMATCH);
 *   - new Config parameters are appended after the last index: the firmware
 *     stores every raw word it receives by index (up to PARAM_SLOTS) and
 *     takes the count from the ConfigCommit, so appended parameters are
 *     hashed and acknowledged without a change here; add a PARAM_* line
 *     only for a parameter the firmware starts to use (and raise
 *     PARAM_COUNT_MIN if it cannot run without it).
 */
#ifndef PROTOCOL_H
#define PROTOCOL_H

/* The protocol version (protocol::PROTOCOL_VERSION, protocol/src/wire/config.rs). */
#define PROTOCOL_VERSION 5

/* ---- Identifiers: id = base + node, 11 bits (protocol/src/id.rs) ---- */
#define NODE_PLANT 0u      /* the plant's node number (broadcasts) */
#define NODE_MASK 0x1Fu    /* the node field: the low 5 bits */
#define MAX_LEGS 31u       /* nodes 1..31 */

#define ID_SYNC 0x080u            /* plant -> all, 1 byte */
#define ID_STATUS_BASE 0x100u     /* leg n -> plant, 8 bytes */
#define ID_COMMAND_BASE 0x120u    /* leg n -> plant, 6 bytes */
#define ID_SENSOR_BASE 0x140u     /* plant -> leg n, 8 bytes */
#define ID_CLOCK 0x160u           /* plant -> all, 4 bytes */
#define ID_HEARTBEAT_BASE 0x700u  /* leg n -> all, 1 byte */
#define ID_CONFIG_BASE 0x780u     /* plant -> leg n, 5 bytes */
#define ID_COMMIT_BASE 0x7A0u     /* plant -> leg n, 6 bytes */
#define ID_ACK_BASE 0x7C0u        /* leg n -> plant, 6 bytes */

/* ---- Data lengths (each frame's LEN, protocol/src/wire/) ---- */
#define LEN_SYNC 1u
#define LEN_CLOCK 4u
#define LEN_SENSOR 8u
#define LEN_COMMAND 6u
#define LEN_STATUS 8u
#define LEN_HEARTBEAT 1u
#define LEN_CONFIG 5u
#define LEN_COMMIT 6u
#define LEN_ACK 6u

/* ---- Sync (wire/sync.rs, seq.rs): COUNTER = tick mod 240 + 1 ---- */
#define SYNC_COUNTER_MAX 240u

/* ---- Sensor (wire/sensor.rs), little-endian bit fields of a 64-bit word:
 * THETA1 bits 0-14, THETA2 15-29 (i15, 1e-4 rad), FX 30-44, FY 45-59 (i15,
 * counts of FORCE_LSB newtons), SEQ4 60-63 (tick mod 16). The raw value
 * -16384 of a field means "not available". */
#define SENSOR_ANGLE_LSB 1e-4f
#define SENSOR_NOT_AVAILABLE (-16384)

/* ---- Command (wire/command.rs): TAU1 bits 0-15, TAU2 16-31 (i16, 0.02 N m;
 * -32768 "not available"), SEQ8 32-39 (tick mod 256), status byte 40-47. */
#define COMMAND_TORQUE_STEPS_PER_NM 50.0f /* 1 / 0.02 N m */
#define COMMAND_TORQUE_RAW_MAX 32767

/* ---- Status byte (wire/state.rs): STATE bits 0-1, FAULT 2-5, SAT1 6, SAT2 7 ---- */
#define STATE_INIT 0u
#define STATE_READY 1u
#define STATE_RUNNING 2u
#define STATE_FAULT 3u

#define FAULT_NONE 0u
#define FAULT_WATCHDOG 1u
#define FAULT_STALE_SENSOR 2u
#define FAULT_SENSOR_NOT_AVAILABLE 3u
#define FAULT_CONFIG_INVALID 4u
#define FAULT_NOT_FINITE 5u
#define FAULT_PLANNING 6u
#define FAULT_OVERRUN 7u

/* Status (wire/status.rs): at most one per STATUS_MIN_INTERVAL_TICKS. */
#define STATUS_MIN_INTERVAL_TICKS 20u

/* Heartbeat (wire/heartbeat.rs): CiA 301 NMT state, every 200 ticks,
 * sent when (tick + leg) is a multiple of the period. */
#define HEARTBEAT_PERIOD_TICKS 200u
#define NMT_BOOT_UP 0x00u
#define NMT_OPERATIONAL 0x05u
#define NMT_PRE_OPERATIONAL 0x7Fu

/* ConfigAck results (wire/config.rs, AckResult). */
#define ACK_ACCEPTED 0u
#define ACK_HASH_MISMATCH 1u
#define ACK_INCOMPLETE 2u
#define ACK_INVALID_VALUE 3u
#define ACK_VERSION_MISMATCH 4u

/* ---- Config parameters: the index byte of a Config frame (protocol/src/params.rs).
 * u32 values as they are, f32 values as their IEEE 754 bits. The names are
 * the DBC's (PARAM_ + the signal name), which the Rust test matches. */
#define PARAM_GAIT 0            /* u32: 0 wg, 1 ephc, 2 epfc, 3 bw, 4 bephc, 5 bepfc */
#define PARAM_TRAJECTORY 1      /* u32: 0 cycloid, 1 sine, 2 sine-printed */
#define PARAM_LEG_INDEX 2       /* u32: = node number */
#define PARAM_N_LEGS 3          /* u32 */
#define PARAM_DUTY_FACTOR 4     /* f32: beta */
#define PARAM_KP1 5             /* f32: K_p hip [N m/rad] */
#define PARAM_KP2 6             /* f32: K_p knee [N m/rad] */
#define PARAM_TORQUE_MAX 11     /* f32: tau_max [N m] */
#define PARAM_STEP_LENGTH 12    /* f32: L_S [m] */
#define PARAM_BODY_HEIGHT 13    /* f32: H_B [m] */
#define PARAM_FOOT_CLEARANCE 14 /* f32: F_C [m] */
#define PARAM_BODY_VELOCITY 15  /* f32: V_F [m/s] */
#define PARAM_STROKE_PITCH 16   /* f32: S_P [m] (read for the check only) */
#define PARAM_FOOT_OFFSET 17    /* f32: O_i [m] */
#define PARAM_LINK_LENGTH1 18   /* f32: L_i1 [m] */
#define PARAM_LINK_LENGTH2 19   /* f32: L_i2 [m] */
#define PARAM_FORCE_FEEDBACK 20 /* u32: 0 off, 1 on */
#define PARAM_K_C2 21           /* f32: force-loop gain */
#define PARAM_WATCHDOG_TICKS 22 /* u32: >= 1 */
#define PARAM_TIME_ORIGIN 23    /* u32: 0 liftoff, 1 touchdown */
#define PARAM_FORCE_LSB 24      /* u32: 1, 2, 4 or 8 N per count of FX, FY */
/* Not used here (the fractional-order law's): K_ALPHA1 7, K_ALPHA2 8, ALPHA1 9, ALPHA2 10. */

/* A commit announcing fewer parameters than this is refused (INCOMPLETE):
 * the firmware reads indices up to PARAM_FORCE_LSB. */
#define PARAM_COUNT_MIN 25u
/* Raw words stored by index (a commit announcing more is refused). */
#define PARAM_SLOTS 64u

#endif /* PROTOCOL_H */
