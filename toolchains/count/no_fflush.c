/* LD_PRELOAD for the host's qemu-user (count-aarch64.sh): QEMU flushes its log after every line,
   one write(2) per executed guest instruction under -singlestep -d exec; this makes fflush a no-op
   for every FILE other than stdout and stderr, so the log leaves in stdio-sized blocks (fclose and
   exit still flush it). It changes how fast the log arrives, not what it says: the calibration
   loop reads back the same count with and without it. Host code (x86-64), built by the script. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>

int fflush(FILE* f) {
  static int (*real)(FILE*);
  if (!real) real = (int (*)(FILE*))dlsym(RTLD_NEXT, "fflush");
  if (f && f != stdout && f != stderr) return 0;
  return real(f);
}
