/* cpu_features.h — run-time CPU feature detection for the core's
 * configuration (cpu_features.c).  Linux; anything else reports nothing. */
#ifndef TM_CPU_FEATURES_H
#define TM_CPU_FEATURES_H

/* 1 when the CPU has the ARMv8 CRC32 instructions (aarch64 HWCAP_CRC32)
 * and $TM_NO_CPU_CRC32 does not ask to do without them. */
int tm_cpu_has_crc32(void);

#endif
