/* stance — bytes of binary files (checkpoints): little-endian integers and IEEE
 * doubles whatever the host, the CRC-32 that closes a file, and the FNV-1a hash that
 * names a run's settings. */
#ifndef STANCE_BASE_BYTES_H
#define STANCE_BASE_BYTES_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* n bytes (n <= 8) of v, least significant first, into p; and back */
void     stance_le_put(unsigned char *p, uint64_t v, int n);
uint64_t stance_le_get(const unsigned char *p, int n);
/* a double's bit pattern as a u64 and back */
uint64_t stance_f64_bits(double x);
double   stance_f64_from_bits(uint64_t v);

/* CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, initial and final value
 * 0xFFFFFFFF): the checksum of zlib and PNG; "123456789" gives 0xCBF43926 */
uint32_t stance_crc32(const unsigned char *p, size_t n);

/* FNV-1a 64 (offset basis 14695981039346656037, prime 1099511628211) */
#define STANCE_FNV_BASIS 14695981039346656037ull
typedef struct stance_fnv {
    uint64_t h;
} stance_fnv;

void stance_fnv_bytes(stance_fnv *f, const void *p, size_t n);
void stance_fnv_u64(stance_fnv *f, uint64_t v);     /* 8 bytes, little-endian */
void stance_fnv_f64(stance_fnv *f, double x);       /* its bits; -0 hashes as +0 */
void stance_fnv_str(stance_fnv *f, const char *s);  /* length (u64), then the bytes */

#ifdef __cplusplus
}
#endif

#endif
