/* Guard for the test harness itself: this image exits with status 3, and the ctest test
 * `mcu_exit_status_propagates` passes only if QEMU exits with exactly 3. If semihosting ever
 * stopped carrying the status (every run exiting 0), `mcu_demo` could no longer fail; this
 * test would. */
#include <stdio.h>

int main(void) {
  printf("mf_mcu_exit_status_check: exiting with status 3 on purpose\n");
  return 3;
}
