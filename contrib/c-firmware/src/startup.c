/*
 * startup.c: the vector table and the reset handler (no C library).
 *
 * Reset: enable the FPU (CPACR) before any floating-point instruction,
 * copy .data from flash, zero .bss, paint the unused stack with STACK_PAINT
 * (for the high-water mark), then main(). A fault prints its name on
 * semihosting stdout and exits QEMU with status 1.
 */
#include "board.h"

/* The linker script's symbols (link.ld). */
extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[];
extern uint32_t _stack_bottom[], _stack_top[];

#define STACK_PAINT 0xCCCCCCCCu

int main(void);
void uart0_rx_irq(void);

/* Runs before .data and .bss are set up, with nothing on the stack but its
 * own frame: integer code only (the FPU is off until its first lines). */
__attribute__((noreturn)) void reset_handler(void)
{
    /* CP10 and CP11 full access: the FPU is usable after the barriers. */
    SCB_CPACR |= 0xFu << 20;
    __asm volatile("dsb\n\tisb" ::: "memory");

    uint32_t *src = _sidata;
    for (uint32_t *dst = _sdata; dst < _edata;)
        *dst++ = *src++;
    for (uint32_t *dst = _sbss; dst < _ebss;)
        *dst++ = 0;

    /* Paint the stack from its bottom up to just below this frame. */
    uint32_t sp;
    __asm volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *p = _stack_bottom; (uint32_t)p < sp - 64u; p++)
        *p = STACK_PAINT;

    main();
    semihost_write("c-firmware: main returned\n");
    semihost_exit(0); /* not ok: main never returns */
}

uint32_t stack_size_bytes(void)
{
    return (uint32_t)_stack_top - (uint32_t)_stack_bottom;
}

/* From the bottom of the stack up to the first word no longer painted. */
uint32_t stack_high_water_bytes(void)
{
    const volatile uint32_t *p = _stack_bottom;
    while ((uint32_t)p < (uint32_t)_stack_top && *p == STACK_PAINT)
        p++;
    return (uint32_t)_stack_top - (uint32_t)p;
}

static __attribute__((noreturn)) void fault(const char *what)
{
    semihost_write("c-firmware: ");
    semihost_write(what);
    semihost_write("\n");
    semihost_exit(0);
}

static void nmi_handler(void) { fault("NMI"); }
static void hard_fault_handler(void) { fault("HardFault"); }
static void mem_manage_handler(void) { fault("MemManage fault"); }
static void bus_fault_handler(void) { fault("BusFault"); }
static void usage_fault_handler(void) { fault("UsageFault"); }
static void unexpected_handler(void) { fault("unexpected exception or interrupt"); }

typedef void (*vector_t)(void);

/* 16 system exceptions, then the machine's 32 interrupt lines (UART0 RX on line 0). */
__attribute__((section(".vectors"), used)) const vector_t vector_table[16 + 32] = {
    [0] = (vector_t)(uintptr_t)_stack_top,
    [1] = reset_handler,
    [2] = nmi_handler,
    [3] = hard_fault_handler,
    [4] = mem_manage_handler,
    [5] = bus_fault_handler,
    [6] = usage_fault_handler,
    [11] = unexpected_handler, /* SVCall */
    [12] = unexpected_handler, /* DebugMonitor */
    [14] = unexpected_handler, /* PendSV */
    [15] = unexpected_handler, /* SysTick (its interrupt stays off) */
    [16 + UART0_RX_IRQ] = uart0_rx_irq,
    [17 ... 47] = unexpected_handler,
};
