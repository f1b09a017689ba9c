/*
 * sim_rng.c - seeded random numbers for the simulator.
 *
 * xoshiro256** (Blackman and Vigna), seeded through splitmix64 from the
 * run's seed and a stream number, so each noise source has its own
 * independent, repeatable sequence.  Never rand(): results must not depend
 * on the C library.  Normal values come in pairs (the polar method); a
 * stream keeps the second of a pair for its next normal draw, so a
 * stream's state is its generator's and that kept value, and uniform
 * draws in between take nothing from it.
 */
#include "sim/sim_internal.h"

#include <math.h>

static uint64_t splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

void sim_rng_seed(SimRng *r, uint64_t seed, uint64_t stream)
{
    uint64_t x = seed ^ (stream * 0xD1B54A32D192ED03ull);
    for (int i = 0; i < 4; i++) r->s[i] = splitmix(&x);
    r->has_spare = false;
}

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

uint64_t sim_rng_u64(SimRng *r)
{
    uint64_t *s = r->s;
    uint64_t out = rotl(s[1] * 5, 7) * 9;
    uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return out;
}

double sim_rng_uniform(SimRng *r) { return (double)(sim_rng_u64(r) >> 11) * (1.0 / 9007199254740992.0); }

/* Marsaglia's polar method: a point drawn uniformly in the unit disc
 * gives two independent normal values for one log and one sqrt (no cos,
 * unlike Box-Muller); the second is kept for the stream's next call. */
double sim_rng_gauss(SimRng *r)
{
    if (r->has_spare) {
        r->has_spare = false;
        return r->spare;
    }
    double u, v, q;
    do { /* 79% of the draws land in the disc */
        u = 2 * sim_rng_uniform(r) - 1;
        v = 2 * sim_rng_uniform(r) - 1;
        q = u * u + v * v;
    } while (q >= 1 || q == 0);
    double m = sqrt(-2 * log(q) / q);
    r->spare = v * m;
    r->has_spare = true;
    return u * m;
}
