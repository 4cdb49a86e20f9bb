/* startup.c - reset and vector table of a Cortex-M4F for the exported controller's test program.
 *
 * The reset handler enables the FPU (CPACR: full access to CP10, CP11) before any floating-point
 * instruction runs, then enters newlib's _start (rdimon-crt0 with --specs=rdimon.specs), which
 * zeroes .bss, sets up semihosting (printf, exit) and calls main.  On the QEMU mps2-an386 board
 * the ELF is loaded at its load addresses, so .data is linked where it runs (board/mps2_an386.ld);
 * a board booting from flash copies .data from its load address at this point instead. */
#include <stdint.h>

extern void _start(void);
extern uint32_t __stack_top;

void Reset_Handler(void);
static void Default_Handler(void) {
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top, /* initial stack pointer */
    Reset_Handler,
    Default_Handler, /* NMI */
    Default_Handler, /* HardFault */
    Default_Handler, /* MemManage */
    Default_Handler, /* BusFault */
    Default_Handler, /* UsageFault */
    0,
    0,
    0,
    0,
    Default_Handler, /* SVCall */
    Default_Handler, /* DebugMonitor */
    0,
    Default_Handler, /* PendSV */
    Default_Handler, /* SysTick */
};

void Reset_Handler(void) {
    volatile uint32_t *const cpacr = (volatile uint32_t *)0xE000ED88u;
    *cpacr |= 0xFu << 20; /* CP10 and CP11: the single-precision FPU */
    __asm volatile("dsb\n\tisb" ::: "memory");
    _start();
}
