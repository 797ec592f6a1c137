/* stance — bytes of binary files (include/stance/base/bytes.h). */
#include <string.h>

#include "stance/base/bytes.h"

void stance_le_put(unsigned char *p, uint64_t v, int n)
{
    int i;
    for (i = 0; i < n; i++) p[i] = (unsigned char)(v >> (8 * i));
}

uint64_t stance_le_get(const unsigned char *p, int n)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < n; i++) v |= (uint64_t)p[i] << (8 * i);
    return v;
}

uint64_t stance_f64_bits(double x)
{
    uint64_t v;
    memcpy(&v, &x, sizeof v);
    return v;
}

double stance_f64_from_bits(uint64_t v)
{
    double x;
    memcpy(&x, &v, sizeof x);
    return x;
}

/* bit by bit: no table, no static data */
uint32_t stance_crc32(const unsigned char *p, size_t n)
{
    uint32_t c = 0xFFFFFFFFu;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        c ^= p[i];
        for (k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

void stance_fnv_bytes(stance_fnv *f, const void *p, size_t n)
{
    const unsigned char *b = p;
    size_t i;
    for (i = 0; i < n; i++) {
        f->h ^= b[i];
        f->h *= 1099511628211ull;
    }
}

void stance_fnv_u64(stance_fnv *f, uint64_t v)
{
    unsigned char b[8];
    stance_le_put(b, v, 8);
    stance_fnv_bytes(f, b, 8);
}

void stance_fnv_f64(stance_fnv *f, double x)
{
    if (x == 0) x = 0.0;               /* -0 and +0 hash alike */
    stance_fnv_u64(f, stance_f64_bits(x));
}

void stance_fnv_str(stance_fnv *f, const char *s)
{
    size_t n = strlen(s);
    stance_fnv_u64(f, n);
    stance_fnv_bytes(f, s, n);
}
