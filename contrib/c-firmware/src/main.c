/*
 * main.c: one image serves legs 1-6 over UART0, lockstep.
 *
 * Boot: calibrate SysTick as an instruction counter, enable UART0 and its
 * receive interrupt, then sleep (WFI) until bytes arrive. The interrupt
 * moves bytes into a ring; the main loop decodes them into batches, hands
 * every frame of a batch to each leg whose acceptance filter passes it, and
 * sends the legs' replies as one batch with the received tick. An empty
 * batch with tick 0xFFFFFFFF asks for the report: one line
 * `firmware-report key=value ...` on semihosting stdout, then QEMU exits
 * with status 0.
 */
#include "board.h"
#include "leg.h"
#include "serial.h"

#define LEGS 6u
#define REPORT_REQUEST_TICK 0xFFFFFFFFu

/* ---- Instruction counts: exact histograms of SysTick counts, one bin per count ---- */
#define LEG_BINS 1024u
#define BATCH_BINS 4096u

typedef struct {
    uint16_t *bins;
    uint32_t nbins, n, max, overflow;
} histogram_t;

static uint16_t leg_bins[LEGS][LEG_BINS];
static uint16_t batch_bins[BATCH_BINS];
static histogram_t leg_hist[LEGS];
static histogram_t batch_hist;

static void record(histogram_t *h, uint32_t counts)
{
    if (counts < h->nbins) {
        if (h->bins[counts] < 0xFFFFu)
            h->bins[counts]++;
    } else {
        h->overflow++;
    }
    if (counts > h->max)
        h->max = counts;
    h->n++;
}

/* The lower median (the sample of rank ceil(n/2)); the maximum if it lies past the bins. */
static uint32_t median_of(const histogram_t *const *hs, uint32_t k)
{
    uint32_t n = 0, max = 0;
    for (uint32_t i = 0; i < k; i++) {
        n += hs[i]->n;
        max = hs[i]->max > max ? hs[i]->max : max;
    }
    uint32_t want = (n + 1) / 2, seen = 0;
    if (want == 0)
        return 0;
    for (uint32_t b = 0; b < hs[0]->nbins; b++) {
        for (uint32_t i = 0; i < k; i++)
            seen += hs[i]->bins[b];
        if (seen >= want)
            return b;
    }
    return max;
}

/* Instructions per SysTick count, measured at boot. */
static uint32_t calib_instructions, calib_counts;

/* Exactly 2 n instructions (subs + bne per iteration), n >= 1. */
static __attribute__((noinline)) void spin(uint32_t n)
{
    __asm volatile("1:\n\tsubs %0, %0, #1\n\tbne 1b" : "+r"(n) : : "cc");
}

static void calibrate(void)
{
    const uint32_t loops = 1000000u;
    uint32_t t0 = systick_now();
    spin(loops);
    calib_counts = systick_elapsed(t0, systick_now());
    calib_instructions = 2u * loops;
}

static uint32_t instructions_of(uint32_t counts)
{
    uint64_t c = calib_counts ? calib_counts : 1u;
    return (uint32_t)(((uint64_t)counts * calib_instructions + c / 2u) / c);
}

/* ---- The report line ---- */
static char line[2048];
static uint32_t line_len;

static void put(const char *s)
{
    while (*s && line_len + 1 < sizeof line)
        line[line_len++] = *s++;
    line[line_len] = 0;
}

static void put_u32(uint32_t v)
{
    char d[11];
    int i = 10;
    d[i] = 0;
    do {
        d[--i] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v);
    put(d + i);
}

static void put_kv(const char *key, uint32_t v)
{
    put(" ");
    put(key);
    put("=");
    put_u32(v);
}

/* " NAME_ticks=N NAME_median=I NAME_max=I" over the histograms hs (pooled). */
static void put_counts(const char *name, const histogram_t *const *hs, uint32_t k)
{
    uint32_t n = 0, max = 0;
    for (uint32_t i = 0; i < k; i++) {
        n += hs[i]->n;
        max = hs[i]->max > max ? hs[i]->max : max;
    }
    put(" ");
    put(name);
    put("_ticks=");
    put_u32(n);
    put(" ");
    put(name);
    put("_median=");
    put_u32(instructions_of(median_of(hs, k)));
    put(" ");
    put(name);
    put("_max=");
    put_u32(instructions_of(max));
}

/* ---- The link ---- */
static leg_t legs[LEGS];
static decoder_t decoder;
static batch_t rx;
static batch_t reply;
static uint8_t wire[SERIAL_MAX_WIRE];
static uint32_t batches, replies;

static void flush(void)
{
    size_t n = batch_encode(&reply, wire);
    uart_write(wire, n);
    replies += reply.count;
    reply.count = 0;
}

static __attribute__((noreturn)) void report(void)
{
    line_len = 0;
    put("\nfirmware-report");
    /* What built the image (the plant would otherwise name its Rust target). */
    put(" target=arm-none-eabi");
    put_kv("calib_instructions", calib_instructions);
    put_kv("calib_counts", calib_counts);
    put_kv("batches", batches);
    put_kv("replies", replies);
    put_kv("encode_errors", 0);
    const decoder_stats_t *ds = &decoder.stats;
    put_kv("decode_errors", ds->truncated + ds->bad_crc + ds->malformed + ds->overlong);
    put_kv("stack_high_water_bytes", stack_high_water_bytes());
    put_kv("stack_size_bytes", stack_size_bytes());
    const histogram_t *all[LEGS];
    for (uint32_t i = 0; i < LEGS; i++) {
        char name[5] = {'l', 'e', 'g', (char)('0' + legs[i].leg), 0};
        const histogram_t *one = &leg_hist[i];
        put_counts(name, &one, 1);
        all[i] = &leg_hist[i];
    }
    put_counts("leg", all, LEGS);
    const histogram_t *b = &batch_hist;
    put_counts("batch", &b, 1);
    for (uint32_t i = 0; i < LEGS; i++) {
        char key[16] = "legN_faults";
        key[3] = (char)('0' + legs[i].leg);
        put_kv(key, legs[i].counters.faults);
    }
    put("\n");
    semihost_write(line);
    semihost_exit(1);
}

/* One received batch: every frame to each leg it is addressed to, the
 * replies out as one batch with the received tick. A leg's work (its
 * share of the batch: parsing, the tick, its replies) is counted when it
 * ticked; so is the whole batch with the encoding of the reply. */
static void on_batch(const batch_t *b)
{
    uint32_t t_batch = systick_now();
    int ticked = 0;
    batches++;
    reply.tick = b->tick;
    reply.count = 0;
    for (uint32_t i = 0; i < LEGS; i++) {
        leg_t *l = &legs[i];
        uint32_t before = l->counters.ticks;
        uint32_t t0 = systick_now();
        for (uint32_t k = 0; k < b->count; k++) {
            if (!leg_accepts(l, b->frames[k].id))
                continue;
            if (reply.count + LEG_MAX_REPLIES > BATCH_MAX_FRAMES)
                flush();
            leg_handle(l, &b->frames[k], &reply);
        }
        uint32_t d = systick_elapsed(t0, systick_now());
        if (l->counters.ticks != before) {
            record(&leg_hist[i], d);
            ticked = 1;
        }
    }
    size_t n = batch_encode(&reply, wire);
    if (ticked)
        record(&batch_hist, systick_elapsed(t_batch, systick_now()));
    if (reply.count) {
        uart_write(wire, n);
        replies += reply.count;
    }
}

int main(void)
{
    crc32c_init();
    for (uint32_t i = 0; i < LEGS; i++) {
        leg_init(&legs[i], (uint8_t)(i + 1));
        leg_hist[i] = (histogram_t){.bins = leg_bins[i], .nbins = LEG_BINS};
    }
    batch_hist = (histogram_t){.bins = batch_bins, .nbins = BATCH_BINS};
    systick_start();
    calibrate();

    line_len = 0;
    put("c-firmware: legs 1-6 on mps2-an386's UART0, protocol version ");
    put_u32(PROTOCOL_VERSION);
    put(", ");
    put_u32(calib_instructions);
    put(" instructions per ");
    put_u32(calib_counts);
    put(" SysTick counts\n");
    semihost_write(line);

    uart_init();
    irq_enable();
    for (;;) {
        int byte = uart_pop();
        if (byte < 0) {
            /* Sleep with interrupts masked, so a byte arriving between the
             * check and WFI still wakes us; bytes the UART held back while
             * the ring was full are taken first (they raise no interrupt).
             * SysTick stops meanwhile: idle time never enters a count. */
            irq_disable();
            if (uart_drain() == 0 && uart_pending() == 0) {
                systick_pause();
                __asm volatile("dsb\n\twfi" ::: "memory");
                systick_resume();
            }
            irq_enable();
            continue;
        }
        if (!decoder_push(&decoder, (uint8_t)byte, &rx))
            continue;
        if (rx.tick == REPORT_REQUEST_TICK && rx.count == 0)
            report();
        on_batch(&rx);
    }
}
