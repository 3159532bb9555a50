/* hintdb_crc.c — CRC-32 of the hint database's sections (hintdb.h): zlib's
 * crc32 (polynomial 0xEDB88320, reflected, initial and final inversion),
 * or on aarch64 the same checksum with the ARMv8 CRC32 instructions
 * (crc32x over 8 bytes, crc32w/crc32h/crc32b for the tail), which compute
 * exactly that polynomial.  Whether the CPU has them is the caller's to
 * know (the platform asks the kernel's hardware capabilities); this file
 * only computes.  On other machines the ARMv8 request falls back to zlib.
 *
 * Depends on zlib; on aarch64 GCC or clang's arm_acle.h. */
#include "hintdb.h"

#include <zlib.h>

#if defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
#define TM_DB_HAVE_ARMV8_CRC 1
#pragma GCC push_options
#pragma GCC target("+crc")
#include <arm_acle.h>
#include <string.h>

/* The ARMv8 instructions work on the register value without zlib's
 * inversions, so the CRC is inverted on the way in and out. */
__attribute__((target("+crc"))) static uint32_t crc32_armv8(uint32_t crc, const uint8_t *p, uint64_t n)
{
    crc = ~crc;
    while (n && ((uintptr_t)p & 7)) { crc = __crc32b(crc, *p++); n--; }
    /* four independent loads a round: the loop is bound by the CRC unit */
    while (n >= 32) {
        uint64_t a, b, c, d;
        memcpy(&a, p, 8);
        memcpy(&b, p + 8, 8);
        memcpy(&c, p + 16, 8);
        memcpy(&d, p + 24, 8);
        crc = __crc32d(crc, a);
        crc = __crc32d(crc, b);
        crc = __crc32d(crc, c);
        crc = __crc32d(crc, d);
        p += 32;
        n -= 32;
    }
    while (n >= 8) {
        uint64_t a;
        memcpy(&a, p, 8);
        crc = __crc32d(crc, a);
        p += 8;
        n -= 8;
    }
    if (n >= 4) {
        uint32_t a;
        memcpy(&a, p, 4);
        crc = __crc32w(crc, a);
        p += 4;
        n -= 4;
    }
    while (n--) crc = __crc32b(crc, *p++);
    return ~crc;
}
#pragma GCC pop_options
#else
#define TM_DB_HAVE_ARMV8_CRC 0
#endif

int tm_db_crc32_armv8_built(void) { return TM_DB_HAVE_ARMV8_CRC; }

uint32_t tm_db_crc32(uint32_t crc, const void *p, uint64_t n, int armv8)
{
#if TM_DB_HAVE_ARMV8_CRC
    if (armv8) return crc32_armv8(crc, (const uint8_t *)p, n);
#endif
    (void)armv8;
    return (uint32_t)crc32_z(crc, (const Bytef *)p, (z_size_t)n);
}
