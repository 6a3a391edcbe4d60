/* The peak stack of a whole run of the Cortex-M7 core test image (mcu_catch's image hooks): the
 * free stack is painted before the first test case, and after the last the peak is printed and
 * the run fails if the test code came within 1 KiB of the stack's end (on this board nothing
 * stops a stack from overflowing into the heap: the check is what notices it). */
#include <stdio.h>

#include "stack_paint.h"

static size_t g_ref;

void mcu_catch_image_begin(void) { g_ref = mf_stack_paint(); }

int mcu_catch_image_end(void) {
  const size_t used = mf_stack_used_since(g_ref);
  const size_t avail = mf_stack_free(); /* called from main, as the first hook: the same frame depth */
  printf("stack: the test cases used at most %u of the %u bytes free below main (stack %u bytes)\n", (unsigned)used,
         (unsigned)avail, (unsigned)mf_stack_size());
  if (used + 1024u <= avail) return 0;
  printf("stack: FAIL - within 1 KiB of the end of the stack (raise MF_MCU_TEST_STACK)\n");
  return 1;
}
