/*
 * The Cortex-M7 image's start (make flight, scripts/flight.sh): the vector
 * table, and a reset handler that enables the FPU, copies .data from flash,
 * zeroes .bss and calls main. Minimal on purpose: the image exists to prove
 * that the control layer and the C interface link for the flight processor
 * without the heap or the C++ runtime's exception support, and to measure
 * them (docs/c_api.md, "Flight builds"). It runs on no board here.
 */
#include <stdint.h>

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack; /* link.ld */
int main(void);

void Reset_Handler(void);
void Default_Handler(void);

void Reset_Handler(void) {
  /* CP10 and CP11 (the FPU) to full access, SCB->CPACR, before any floating-point instruction. */
  *(volatile uint32_t*)0xE000ED88u |= 0xFu << 20;
  __asm volatile("dsb\n\tisb" ::: "memory");
  {
    const uint32_t* from = &_sidata;
    uint32_t* to = &_sdata;
    while (to < &_edata) *to++ = *from++;
    for (to = &_sbss; to < &_ebss;) *to++ = 0u;
  }
  (void)main();
  for (;;) {
  }
}

void Default_Handler(void) {
  for (;;) {
  }
}

/* The ARMv7-M vector table: the initial stack pointer, then the handlers
 * (reset, NMI, hard fault, memory management, bus and usage faults, four
 * reserved words, SVCall, debug monitor, a reserved word, PendSV, SysTick). */
typedef void (*handler)(void);
__attribute__((section(".isr_vector"), used)) const handler vector_table[16] = {
    (handler)(uintptr_t)&_estack, Reset_Handler, Default_Handler, Default_Handler,
    Default_Handler, Default_Handler, Default_Handler, 0,
    0, 0, 0, Default_Handler,
    Default_Handler, 0, Default_Handler, Default_Handler,
};
