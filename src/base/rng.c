/* stance — xoshiro256** seeded by splitmix64 (include/stance/base/rng.h). */
#include "stance/base/rng.h"

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += UINT64_C(0x9E3779B97F4A7C15));
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t v, int k)
{
    return (v << k) | (v >> (64 - k));
}

void stance_rng_seed(stance_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    int k;
    for (k = 0; k < 4; k++) r->s[k] = splitmix64(&x);
}

uint64_t stance_rng_next(stance_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t out = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

double stance_rng_uniform(stance_rng *r)
{
    return (double)(stance_rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}
