/* A minimal start for the generated controller's closed loop on QEMU's
 * mps2-an386 (Cortex-M4F; tests/codegen/test_export_c.cpp): the vector
 * table, the FPU switched on, .bss zeroed, main, and its status reported by
 * semihosting (rdimon: printf reaches the host's stdout). */
#include <stdio.h>
#include <stdlib.h>

extern int main(void);
extern void initialise_monitor_handles(void);
extern unsigned long __bss_start__, __bss_end__, __stack;

void Reset_Handler(void);
/* -nostartfiles: newlib's exit runs the (empty) init/fini hooks */
void _init(void);
void _fini(void);
void _init(void) {}
void _fini(void) {}
static void Fault_Handler(void) {
  printf("cortex-m4: fault\n");
  exit(99);
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))&__stack, Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, 0, 0, Fault_Handler, Fault_Handler};

void Reset_Handler(void) {
  volatile unsigned long *const cpacr = (volatile unsigned long *)0xE000ED88ul;
  unsigned long *p;
  int status;
  *cpacr |= 0xFul << 20; /* CP10, CP11: full access to the FPU */
  __asm__ volatile("dsb\n isb" ::: "memory");
  for (p = &__bss_start__; p < &__bss_end__; ++p) *p = 0ul;
  initialise_monitor_handles();
  status = main();
  printf("exit %d\n", status);
  fflush(stdout);
  exit(status);
}
