/*
 * board.h: QEMU's mps2-an386 (Cortex-M4F, FPv4-SP) as this firmware uses
 * it: the CMSDK APB UART0 that carries the serial link, its receive
 * interrupt, SysTick as an instruction counter, semihosting for the report
 * line and the exit status.
 */
#ifndef BOARD_H
#define BOARD_H

#include <stddef.h>
#include <stdint.h>

#define REG32(addr) (*(volatile uint32_t *)(addr))

/* Cortex-M system control space. */
#define SCB_CPACR REG32(0xE000ED88u)  /* coprocessor access: CP10, CP11 = the FPU */
#define NVIC_ISER0 REG32(0xE000E100u) /* interrupt set-enable, lines 0-31 */
#define SYST_CSR REG32(0xE000E010u)   /* SysTick control and status */
#define SYST_RVR REG32(0xE000E014u)   /* SysTick reload value */
#define SYST_CVR REG32(0xE000E018u)   /* SysTick current value */

/* CMSDK APB UART0 of mps2-an386 (QEMU's model: one byte each way, no FIFO);
 * its receive interrupt is NVIC line 0. */
#define UART0_BASE 0x40004000u
#define UART0_RX_IRQ 0u

/* The received-byte ring between the RX interrupt and the main loop (a power of two). */
#define RX_RING_BYTES 4096u

void uart_init(void);
/* Moves received bytes into the ring while it has room (the UART holds
 * back the rest: no byte is ever dropped); returns how many moved. Called
 * by the RX interrupt, and by the main loop with interrupts masked. */
uint32_t uart_drain(void);
/* Takes the next received byte, or -1 if the ring is empty. */
int uart_pop(void);
/* Bytes in the ring. */
uint32_t uart_pending(void);
/* Blocking write of every byte. */
void uart_write(const uint8_t *bytes, size_t n);

/* SysTick, free running from the processor clock (25 MHz); read as an
 * up-counter, 24 bits. Under QEMU's -icount shift=0 one count is a fixed
 * number of instructions (measured by meter_calibrate). */
#define SYSTICK_MASK 0x00FFFFFFu
void systick_start(void);
void systick_pause(void);
void systick_resume(void);
static inline uint32_t systick_now(void) { return SYSTICK_MASK - SYST_CVR; }
static inline uint32_t systick_elapsed(uint32_t t0, uint32_t t1)
{
    return (t1 - t0) & SYSTICK_MASK;
}

/* Semihosting (QEMU -semihosting-config enable=on,target=native): a string
 * on QEMU's stdout, and QEMU's exit with status 0 (ok) or 1. */
void semihost_write(const char *text);
__attribute__((noreturn)) void semihost_exit(int ok);

/* The stack: its region (the linker script's) and the most of it used. */
uint32_t stack_size_bytes(void);
uint32_t stack_high_water_bytes(void);

/* Interrupt masking. */
static inline void irq_disable(void) { __asm volatile("cpsid i" ::: "memory"); }
static inline void irq_enable(void) { __asm volatile("cpsie i" ::: "memory"); }

#endif /* BOARD_H */
