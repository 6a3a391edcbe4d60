/* Startup for the Cortex-M7 image on QEMU's mps2-an500: vector table, reset handler, faults.
 *
 * Reset_Handler runs straight out of reset (SP from vector 0): it enables the FPU (the core is
 * built with -mfloat-abi=hard, so no FP instruction may run before), copies .data from its load
 * address, zeroes .bss, sets up semihosting stdio (librdimon), runs static constructors, calls
 * main() and passes its return value to exit(): newlib flushes stdio and librdimon's _exit
 * reports the status to QEMU (SYS_EXIT_EXTENDED), which exits with it.
 *
 * Every other exception ends the run with status 128 + exception number (HardFault = 131), so a
 * fault fails the test at once instead of hanging until the ctest timeout.
 */
#include <stdint.h>
#include <stdlib.h>
#include <unistd.h>

extern uint32_t __data_load__, __data_start__, __data_end__, __bss_start__, __bss_end__;
extern uint32_t __stack_top__;

int main(void);
void initialise_monitor_handles(void); /* librdimon: opens the semihosting stdin/stdout/stderr */
void __libc_init_array(void);          /* newlib: preinit_array, _init, init_array */

void Reset_Handler(void) __attribute__((noreturn));
void Default_Handler(void) __attribute__((noreturn));

/* System Control Block: Coprocessor Access Control Register. */
#define MF_SCB_CPACR (*(volatile uint32_t*)0xE000ED88u)

/* The loops below must not become memcpy/memset calls (nothing is set up yet). */
__attribute__((optimize("no-tree-loop-distribute-patterns"))) void Reset_Handler(void) {
  /* CP10 and CP11 (the FPU): full access for privileged and unprivileged code. */
  MF_SCB_CPACR |= (0xFu << 20);
  __asm volatile("dsb\n\tisb" ::: "memory");

  const uint32_t* src = &__data_load__;
  for (uint32_t* dst = &__data_start__; dst < &__data_end__;) *dst++ = *src++;
  for (uint32_t* dst = &__bss_start__; dst < &__bss_end__;) *dst++ = 0u;

  initialise_monitor_handles();
  __libc_init_array();
  exit(main());
}

void Default_Handler(void) {
  uint32_t ipsr;
  __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
  static const char msg[] = "mf_mcu: unexpected exception, stopping\n";
  (void)write(2, msg, sizeof msg - 1);
  _exit((int)(128u + (ipsr & 0x1FFu)));
}

/* crti.o is not linked (-nostartfiles drops rdimon-crt0 with it); __libc_init_array and exit
 * call these. */
void _init(void) {}
void _fini(void) {}

/* Cortex-M7 system exceptions (16 entries incl. the initial SP) + AN500's 32 external IRQs. */
#define MF_NUM_IRQ 32
#define MF_H8 \
  Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, Default_Handler, \
      Default_Handler, Default_Handler
typedef void (*mf_handler)(void);
typedef struct {
  uint32_t* initial_sp;
  mf_handler exceptions[15];
  mf_handler irqs[MF_NUM_IRQ];
} mf_vector_table;

__attribute__((section(".isr_vector"), used)) const mf_vector_table g_mf_vectors = {
    &__stack_top__,
    {
        Reset_Handler,   /*  1 Reset */
        Default_Handler, /*  2 NMI */
        Default_Handler, /*  3 HardFault */
        Default_Handler, /*  4 MemManage */
        Default_Handler, /*  5 BusFault */
        Default_Handler, /*  6 UsageFault */
        0, 0, 0, 0,      /*  7..10 reserved */
        Default_Handler, /* 11 SVCall */
        Default_Handler, /* 12 DebugMonitor */
        0,               /* 13 reserved */
        Default_Handler, /* 14 PendSV */
        Default_Handler, /* 15 SysTick */
    },
    {MF_H8, MF_H8, MF_H8, MF_H8}, /* IRQ 0..31 */
};
