/*
 * serial.c: COBS, CRC-32C and the postcard encoding of a batch (serial.h).
 */
#include "serial.h"

/* ---- CRC-32C, table driven ---- */
static uint32_t crc_table[256];

void crc32c_init(void)
{
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int k = 0; k < 8; k++)
            c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
        crc_table[i] = c;
    }
}

uint32_t crc32c_update(uint32_t crc, const uint8_t *bytes, size_t n)
{
    crc = ~crc;
    for (size_t i = 0; i < n; i++)
        crc = crc_table[(crc ^ bytes[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

/* ---- COBS ---- */

/* Decodes in place; returns the decoded length, or -1 for a packet that
 * ends inside a block. */
static int cobs_decode(uint8_t *buf, uint32_t n)
{
    uint32_t in = 0, out = 0;
    while (in < n) {
        uint32_t code = buf[in++];
        if (code == 0)
            return -1;
        for (uint32_t k = 1; k < code; k++) {
            if (in >= n)
                return -1;
            buf[out++] = buf[in++];
        }
        if (code != 0xFFu && in < n)
            buf[out++] = 0;
    }
    return (int)out;
}

/* Encodes n bytes; returns the encoded length (at most n + n / 254 + 1). */
static size_t cobs_encode(const uint8_t *in, size_t n, uint8_t *out)
{
    size_t code_at = 0, o = 1;
    uint8_t code = 1;
    for (size_t i = 0; i < n; i++) {
        if (in[i] == 0) {
            out[code_at] = code;
            code_at = o++;
            code = 1;
        } else {
            out[o++] = in[i];
            if (++code == 0xFFu && i + 1 < n) {
                out[code_at] = code;
                code_at = o++;
                code = 1;
            }
        }
    }
    out[code_at] = code;
    return o;
}

/* ---- postcard ---- */

/* Reads a LEB128 varint of at most max_bytes; returns 0 on a short or overlong one. */
static int read_varint(const uint8_t **p, const uint8_t *end, uint32_t max_bytes, uint32_t *value)
{
    uint32_t v = 0;
    for (uint32_t i = 0; i < max_bytes; i++) {
        if (*p >= end)
            return 0;
        uint8_t b = *(*p)++;
        v |= (uint32_t)(b & 0x7Fu) << (7u * i);
        if (!(b & 0x80u)) {
            *value = v;
            return 1;
        }
    }
    return 0;
}

static uint8_t *write_varint(uint8_t *p, uint32_t v)
{
    while (v >= 0x80u) {
        *p++ = (uint8_t)(v | 0x80u);
        v >>= 7;
    }
    *p++ = (uint8_t)v;
    return p;
}

/* The batch in body[0..n) (postcard), or 0 if it is not one. */
static int parse_batch(const uint8_t *body, uint32_t n, batch_t *out)
{
    const uint8_t *p = body, *end = body + n;
    uint32_t count;
    if (!read_varint(&p, end, 5, &out->tick) || !read_varint(&p, end, 5, &count))
        return 0;
    if (count > BATCH_MAX_FRAMES)
        return 0;
    for (uint32_t i = 0; i < count; i++) {
        can_frame_t *f = &out->frames[i];
        uint32_t id;
        if (!read_varint(&p, end, 3, &id) || id > 0x7FFu || end - p < 9)
            return 0;
        uint8_t len = *p++;
        if (len > 8)
            return 0;
        f->id = (uint16_t)id;
        f->len = len;
        for (uint32_t k = 0; k < 8; k++)
            f->data[k] = k < len ? p[k] : 0;
        p += 8;
    }
    out->count = count;
    return p == end;
}

int decoder_push(decoder_t *d, uint8_t byte, batch_t *out)
{
    if (byte != 0) {
        if (d->overlong)
            return 0;
        if (d->len == SERIAL_MAX_PACKET) {
            d->overlong = 1;
            d->len = 0;
            return 0;
        }
        d->buf[d->len++] = byte;
        return 0;
    }
    if (d->overlong) {
        d->overlong = 0;
        d->stats.overlong++;
        return 0;
    }
    uint32_t n = d->len;
    d->len = 0;
    if (n == 0)
        return 0; /* two delimiters in a row */
    int m = cobs_decode(d->buf, n);
    if (m < 6) {
        d->stats.truncated++;
        return 0;
    }
    uint32_t announced = (uint32_t)d->buf[0] | (uint32_t)d->buf[1] << 8;
    uint32_t present = (uint32_t)m - 6u;
    if (present < announced) {
        d->stats.truncated++;
        return 0;
    }
    const uint8_t *c = d->buf + m - 4;
    uint32_t sent =
        (uint32_t)c[0] | (uint32_t)c[1] << 8 | (uint32_t)c[2] << 16 | (uint32_t)c[3] << 24;
    if (present > announced || crc32c_update(0, d->buf, (size_t)m - 4u) != sent) {
        d->stats.bad_crc++;
        return 0;
    }
    if (!parse_batch(d->buf + 2, present, out)) {
        d->stats.malformed++;
        return 0;
    }
    d->stats.ok++;
    return 1;
}

size_t batch_encode(const batch_t *b, uint8_t *out)
{
    uint8_t payload[2u + BATCH_MAX_PAYLOAD + 4u];
    uint8_t *p = write_varint(payload + 2, b->tick);
    uint32_t count = b->count > BATCH_MAX_FRAMES ? BATCH_MAX_FRAMES : b->count;
    p = write_varint(p, count);
    for (uint32_t i = 0; i < count; i++) {
        const can_frame_t *f = &b->frames[i];
        p = write_varint(p, f->id);
        *p++ = f->len;
        for (uint32_t k = 0; k < 8; k++)
            *p++ = k < f->len ? f->data[k] : 0;
    }
    uint32_t n = (uint32_t)(p - payload) - 2u;
    payload[0] = (uint8_t)n;
    payload[1] = (uint8_t)(n >> 8);
    uint32_t crc = crc32c_update(0, payload, 2u + n);
    for (uint32_t k = 0; k < 4; k++)
        *p++ = (uint8_t)(crc >> (8u * k));
    out[0] = 0;
    size_t m = cobs_encode(payload, (size_t)(p - payload), out + 1);
    out[1 + m] = 0;
    return m + 2;
}
