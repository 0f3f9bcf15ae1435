/*
 * serial.h: the serial framing of protocol/src/serial.rs, the CAN frames of
 * one tick in one packet:
 *
 *   0x00, COBS(L ++ postcard(Batch) ++ CRC), 0x00
 *
 * L: the postcard length, u16 little-endian. CRC: CRC-32C (Castagnoli,
 * reflected polynomial 0x82F63B78, init and final xor 0xFFFFFFFF) of
 * L ++ postcard, u32 little-endian. postcard(Batch): varint tick (u32),
 * varint frame count, then per frame varint id (u16), one length byte and
 * always 8 data bytes (bytes past the length are zero). Varints are LEB128:
 * 7 bits per byte, least significant first, high bit set on all but the last.
 */
#ifndef SERIAL_H
#define SERIAL_H

#include <stddef.h>
#include <stdint.h>

/* A classic CAN frame: 11-bit identifier, 0..8 data bytes. */
typedef struct {
    uint16_t id;
    uint8_t len;
    uint8_t data[8];
} can_frame_t;

/* Most frames in one batch (protocol::serial::MAX_FRAMES). */
#define BATCH_MAX_FRAMES 64u
/* Largest postcard batch: tick varint 5, count varint 1, 11 per frame. */
#define BATCH_MAX_PAYLOAD (5u + 1u + BATCH_MAX_FRAMES * 11u)
/* Largest COBS packet without its delimiters. */
#define SERIAL_MAX_PACKET (2u + BATCH_MAX_PAYLOAD + 4u + (2u + BATCH_MAX_PAYLOAD + 4u) / 254u + 1u)
/* Largest packet on the wire, delimiters included. */
#define SERIAL_MAX_WIRE (SERIAL_MAX_PACKET + 2u)

typedef struct {
    uint32_t tick;
    uint32_t count;
    can_frame_t frames[BATCH_MAX_FRAMES];
} batch_t;

/* Packets refused by the decoder, by reason (protocol::serial::DecoderStats). */
typedef struct {
    uint32_t ok;
    uint32_t truncated;
    uint32_t bad_crc;
    uint32_t malformed;
    uint32_t overlong;
} decoder_stats_t;

typedef struct {
    uint8_t buf[SERIAL_MAX_PACKET];
    uint32_t len;
    int overlong;
    decoder_stats_t stats;
} decoder_t;

void crc32c_init(void);
uint32_t crc32c_update(uint32_t crc, const uint8_t *bytes, size_t n); /* crc starts at 0 */

/* Takes one received byte; returns 1 when it ended a valid packet (then
 * *out holds its batch), 0 otherwise. Resynchronises on the next 0x00. */
int decoder_push(decoder_t *d, uint8_t byte, batch_t *out);

/* Encodes a batch into out (SERIAL_MAX_WIRE bytes); returns the length. */
size_t batch_encode(const batch_t *b, uint8_t *out);

#endif /* SERIAL_H */
