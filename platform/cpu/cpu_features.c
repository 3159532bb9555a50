/* cpu_features.c — what the CPU offers that the core may use, asked of the
 * kernel at run time (platform/cpu/cpu_features.h): on aarch64 Linux the
 * ARMv8 CRC32 instructions (getauxval(AT_HWCAP) & HWCAP_CRC32); elsewhere
 * nothing.  The result is passed to the core in its configuration.
 *
 * Depends on glibc's getauxval (sys/auxv.h) on Linux. */
#include "cpu_features.h"

#include <stdlib.h>
#include <string.h>

#if defined(__linux__) && defined(__aarch64__)
#include <asm/hwcap.h>
#include <sys/auxv.h>
#endif

int tm_cpu_has_crc32(void)
{
    /* TM_NO_CPU_CRC32 set: as if the CPU had none (to compare the paths) */
    const char *off = getenv("TM_NO_CPU_CRC32");
    if (off && *off && strcmp(off, "0") != 0) return 0;
#if defined(__linux__) && defined(__aarch64__) && defined(HWCAP_CRC32)
    return (getauxval(AT_HWCAP) & HWCAP_CRC32) != 0;
#else
    return 0;
#endif
}
