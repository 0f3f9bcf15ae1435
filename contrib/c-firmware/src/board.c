/*
 * board.c: the CMSDK APB UART0 with its receive interrupt and ring,
 * SysTick, semihosting (see board.h).
 */
#include "board.h"

/* ---- CMSDK APB UART ---- */
#define UART_DATA REG32(UART0_BASE + 0x00u)
#define UART_STATE REG32(UART0_BASE + 0x04u)
#define UART_CTRL REG32(UART0_BASE + 0x08u)
#define UART_INTCLEAR REG32(UART0_BASE + 0x0Cu)
#define UART_BAUDDIV REG32(UART0_BASE + 0x10u)

#define STATE_TX_FULL (1u << 0)
#define STATE_RX_FULL (1u << 1)
#define CTRL_TX_EN (1u << 0)
#define CTRL_RX_EN (1u << 1)
#define CTRL_RX_INT_EN (1u << 3)
#define INT_RX (1u << 1)
#define INT_RX_OVERRUN (1u << 3)

/* Single producer (the RX interrupt, or the main loop with interrupts
 * masked), single consumer (the main loop): free-running indices. */
static uint8_t ring[RX_RING_BYTES];
static volatile uint32_t ring_head; /* written by the producer */
static volatile uint32_t ring_tail; /* written by the consumer */

void uart_init(void)
{
    UART_BAUDDIV = 16; /* any divider >= 16; QEMU does not pace bytes by it */
    UART_CTRL = CTRL_TX_EN | CTRL_RX_EN | CTRL_RX_INT_EN;
    /* Reading DATA once makes QEMU ask its chardev for input now (else the
     * first byte waits about a second). */
    (void)UART_DATA;
    UART_INTCLEAR = INT_RX | INT_RX_OVERRUN;
    NVIC_ISER0 = 1u << UART0_RX_IRQ;
}

uint32_t uart_drain(void)
{
    /* Acknowledge first, then drain: a byte landing after the last STATE
     * read raises the interrupt again instead of being acknowledged unseen. */
    UART_INTCLEAR = INT_RX | INT_RX_OVERRUN;
    uint32_t head = ring_head, n = 0;
    while (head - ring_tail < RX_RING_BYTES && (UART_STATE & STATE_RX_FULL)) {
        ring[head % RX_RING_BYTES] = (uint8_t)UART_DATA;
        head++;
        n++;
    }
    __asm volatile("" ::: "memory");
    ring_head = head;
    return n;
}

void uart0_rx_irq(void) { (void)uart_drain(); }

int uart_pop(void)
{
    uint32_t tail = ring_tail;
    if (tail == ring_head)
        return -1;
    __asm volatile("" ::: "memory");
    int b = ring[tail % RX_RING_BYTES];
    ring_tail = tail + 1;
    return b;
}

uint32_t uart_pending(void) { return ring_head - ring_tail; }

void uart_write(const uint8_t *bytes, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        while (UART_STATE & STATE_TX_FULL) {
        }
        UART_DATA = bytes[i];
    }
}

/* ---- SysTick ---- */
#define CSR_ENABLE (1u << 0)
#define CSR_CLKSOURCE_CORE (1u << 2)

void systick_start(void)
{
    SYST_CSR = 0;
    SYST_RVR = SYSTICK_MASK;
    SYST_CVR = 0; /* any write clears it */
    SYST_CSR = CSR_CLKSOURCE_CORE | CSR_ENABLE;
}

void systick_pause(void) { SYST_CSR = CSR_CLKSOURCE_CORE; }
void systick_resume(void) { SYST_CSR = CSR_CLKSOURCE_CORE | CSR_ENABLE; }

/* ---- Semihosting: BKPT 0xAB, operation in r0, argument in r1 ---- */
#define SYS_WRITE0 0x04u
#define SYS_EXIT 0x18u
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u /* QEMU exits with status 0 */
#define ADP_STOPPED_RUN_TIME_ERROR 0x20023u   /* QEMU exits with status 1 */

static uint32_t semihost(uint32_t op, uint32_t arg)
{
    register uint32_t r0 __asm("r0") = op;
    register uint32_t r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void semihost_write(const char *text) { (void)semihost(SYS_WRITE0, (uint32_t)text); }

void semihost_exit(int ok)
{
    (void)semihost(SYS_EXIT, ok ? ADP_STOPPED_APPLICATION_EXIT : ADP_STOPPED_RUN_TIME_ERROR);
    for (;;) {
    }
}
