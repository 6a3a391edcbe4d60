/* Stack painting for the Cortex-M7 image: see stack_paint.h. */
#include "stack_paint.h"

#include <stdint.h>

extern uint32_t __stack_limit__, __stack_top__;

#define MF_STACK_PATTERN 0xC5A3E10Fu
/* Left unpainted below the stack pointer: the frames of the painting loop itself. */
#define MF_STACK_MARGIN 64u

static uintptr_t current_sp(void) {
  uintptr_t sp;
  __asm volatile("mov %0, sp" : "=r"(sp));
  return sp;
}

size_t mf_stack_size(void) { return (size_t)((uintptr_t)&__stack_top__ - (uintptr_t)&__stack_limit__); }

size_t mf_stack_free(void) { return (size_t)(current_sp() - (uintptr_t)&__stack_limit__); }

/* The painted region: from the stack's limit up to MF_STACK_MARGIN below `sp`, 8-aligned. */
static volatile uint32_t* paint_top(uintptr_t sp) {
  return (volatile uint32_t*)((sp & ~(uintptr_t)7u) - MF_STACK_MARGIN);
}

__attribute__((noinline)) size_t mf_stack_paint(void) {
  const uintptr_t sp = current_sp();
  volatile uint32_t* const hi = paint_top(sp);
  /* A volatile loop: no memset call (whose frame would sit below the stack pointer). */
  for (volatile uint32_t* p = &__stack_limit__; p < hi; ++p) *p = MF_STACK_PATTERN;
  return (size_t)sp;
}

size_t mf_stack_used_since(size_t ref) {
  volatile uint32_t* const hi = paint_top((uintptr_t)ref);
  volatile uint32_t* p = &__stack_limit__;
  while (p < hi && *p == MF_STACK_PATTERN) ++p;
  return (size_t)((uintptr_t)ref - (uintptr_t)p);
}

__attribute__((noinline)) size_t mf_stack_measure(mf_stack_fn fn, void* arg) {
  /* fn's frames start at this frame's stack pointer; mf_stack_paint's own frame (a few words
   * below it) is gone when fn runs, and fn writes further down than that. */
  const uintptr_t sp = current_sp();
  (void)mf_stack_paint();
  fn(arg);
  return mf_stack_used_since((size_t)sp);
}
