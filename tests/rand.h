/* stance tests — deterministic uniform numbers (a 64-bit linear congruential
 * generator, Knuth's MMIX constants), the same sequence for a seed on every machine:
 * the random poses and states of the tests. */
#ifndef STANCE_TEST_RAND_H
#define STANCE_TEST_RAND_H

/* the next number of *s, uniform in [lo, hi) (53 bits) */
static inline double tr_uniform(unsigned long long *s, double lo, double hi)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

#endif
