/* Stack use measured by painting (Cortex-M7 image, mps2_an500.ld).
 *
 * mf_stack_measure(fn, arg) fills the free stack - from the linker script's __stack_limit__ up
 * to 64 bytes below the current stack pointer - with a pattern, calls fn(arg) and returns how
 * many bytes below the stack pointer at the call fn (and all it called) wrote: the distance to
 * the lowest word no longer holding the pattern. Cost: one pass over the free stack before and
 * one after the call (about 32 KiB each with the default stack); no heap. A function that
 * writes the pattern itself, or reserves stack it never writes, is under-counted by that much.
 * If every painted word was overwritten the result equals mf_stack_free() (the stack overflowed
 * or was about to): compare with it.
 */
#ifndef MF_MCU_STACK_PAINT_H
#define MF_MCU_STACK_PAINT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef void (*mf_stack_fn)(void* arg);

/** Bytes of stack fn(arg) used below the caller's stack pointer (see above). */
size_t mf_stack_measure(mf_stack_fn fn, void* arg);

/** The two halves of mf_stack_measure, for a measurement that spans calls: paints the free
 *  stack below the caller and returns the reference stack pointer for mf_stack_used_since. */
size_t mf_stack_paint(void);
/** Bytes below `ref` (from mf_stack_paint) written since it painted. */
size_t mf_stack_used_since(size_t ref);

/** Stack size the linker script gives (__stack_top__ - __stack_limit__), bytes. */
size_t mf_stack_size(void);

/** Bytes between __stack_limit__ and the current stack pointer (what a call may still use). */
size_t mf_stack_free(void);

#ifdef __cplusplus
}
#endif

#endif
