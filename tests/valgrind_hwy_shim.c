/* valgrind_hwy_shim.c - LD_PRELOAD shim for running maskbake under Valgrind 3.19 (Debian 12).
 *
 * OpenImageIO pulls in libjxl, which pulls in libhwy 1.0.3, whose static initializer calls
 * hwy::platform::TimerResolution(); that executes RDTSCP without checking CPUID. On CPUs (or VMs)
 * whose CPUID hides RDTSCP, Valgrind refuses the instruction and kills the process with SIGILL
 * before main. The initializer calls the function through the PLT, so this definition replaces
 * it. The value only feeds Highway's nanobenchmark timer, which maskbake never uses. Used by
 * tests/slow_valgrind_bake.sh only; never linked into maskbake. */
#include <stdint.h>

/* hwy::platform::TimerResolution(): the timer's resolution in ticks; 1 is a valid answer. */
uint64_t _ZN3hwy8platform15TimerResolutionEv(void);
uint64_t _ZN3hwy8platform15TimerResolutionEv(void) { return 1; }
