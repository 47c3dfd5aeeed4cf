/*
 * Reset handler and vector table for the bare-metal Cortex-M7 and Cortex-M4F images (no OS, no C
 * library start-up).
 *
 * Reset: copy .data from flash, zero .bss, enable the FPU (CP10/CP11 full access), call main().
 * Every other exception parks the core in a loop: on a drive controller the watchdog then resets
 * it and the drive-side logic brakes (docs/DEPLOYMENT.md).
 */
#include <stdint.h>

extern uint32_t _sidata;
extern uint32_t _sdata;
extern uint32_t _edata;
extern uint32_t _sbss;
extern uint32_t _ebss;
extern uint32_t _estack;

int main(void);
void Reset_Handler(void);
void Default_Handler(void);

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88UL)

void Default_Handler(void)
{
    for (;;) {
        /* wait for the watchdog */
    }
}

void Reset_Handler(void)
{
    const uint32_t *src = &_sidata;
    for (uint32_t *dst = &_sdata; dst < &_edata; ++dst) {
        *dst = *src;
        ++src;
    }
    for (uint32_t *dst = &_sbss; dst < &_ebss; ++dst) {
        *dst = 0U;
    }
    SCB_CPACR |= (0xFUL << 20); /* CP10, CP11: full access */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    (void)main();
    Default_Handler();
}

/* Cortex-M core exceptions (the same on M4 and M7): initial SP, reset, NMI, HardFault, MemManage, BusFault, UsageFault,
 * 4 reserved, SVCall, DebugMonitor, reserved, PendSV, SysTick. No peripheral interrupts are used. */
__attribute__((section(".isr_vector"), used)) const uintptr_t crane_vectors[16] = {
    (uintptr_t)&_estack,        (uintptr_t)&Reset_Handler,   (uintptr_t)&Default_Handler,
    (uintptr_t)&Default_Handler, (uintptr_t)&Default_Handler, (uintptr_t)&Default_Handler,
    (uintptr_t)&Default_Handler, 0U, 0U, 0U, 0U,             (uintptr_t)&Default_Handler,
    (uintptr_t)&Default_Handler, 0U,                         (uintptr_t)&Default_Handler,
    (uintptr_t)&Default_Handler};
