/* stance — random numbers: xoshiro256** (Blackman & Vigna 2018), our own
 * implementation, seeded by splitmix64. One stance_rng per stream; the state is four
 * plain words, so a checkpoint saves it as such. Used by CMA-ES (the candidates) and
 * by the random baseline of Eq 15. */
#ifndef STANCE_BASE_RNG_H
#define STANCE_BASE_RNG_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct stance_rng {
    uint64_t s[4];
} stance_rng;

/* seed the four words from splitmix64 of seed (any seed, 0 included) */
void     stance_rng_seed(stance_rng *r, uint64_t seed);
/* the next 64 random bits */
uint64_t stance_rng_next(stance_rng *r);
/* uniform in [0, 1): the top 53 bits of the next output */
double   stance_rng_uniform(stance_rng *r);

#ifdef __cplusplus
}
#endif

#endif
