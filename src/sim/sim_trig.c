/*
 * sim_trig.c - cos and sin of an angle that moves little from call to call.
 *
 * The body's heading changes by a small fraction of a degree a tick, yet
 * the drive needed its cos and sin every tick and the IR and the sonar
 * again for their poses: libm's sincos was a tenth of a run's time.  Here
 * the angle x (radians) is split into the nearest multiple of 1/32 rad,
 * a, and the rest e = x - a (|e| <= 1/64).  The cos and sin of a come from
 * libm and are kept until the angle leaves a's cell (a robot turning at
 * 90 degrees a second stays about 20 ticks in one); those of e from their
 * Taylor series, which at |e| <= 1/64 the terms kept give to below 1e-19;
 * the angle-addition formulas join the two.  So the result is a function
 * of x alone (not of the calls before it, so no error can build up from
 * call to call), and differs from libm's by at most half a unit in the
 * last place of 1 (1.1e-16, over 20 million angles within 100 rad of 0);
 * the kept cell changes only the time it takes.
 */
#include "sim/sim_internal.h"

#include <math.h>

#define CELLS_PER_RAD 32.0

/* 1 - cos e and sin e for |e| <= 1/64: the next terms are e^8 / 8! and
 * e^9 / 9!, below 1e-19.  One minus the cosine, so that the sum below
 * adds a small correction to the kept value instead of scaling it. */
static void small_angle(double e, double *one_minus_cos, double *sin_e)
{
    double e2 = e * e;
    *one_minus_cos = e2 * (1.0 / 2 - e2 * (1.0 / 24 - e2 * (1.0 / 720)));
    *sin_e = e * (1 - e2 * (1.0 / 6 - e2 * (1.0 / 120 - e2 * (1.0 / 5040))));
}

void sim_trig(SimTrig *t, double x, double *c, double *s)
{
    if (!(fabs(x) < 1e15)) { /* no cell to round to (or not a number): libm's own */
        *c = cos(x);
        *s = sin(x);
        return;
    }
    int64_t k = (int64_t)(x * CELLS_PER_RAD + (x < 0 ? -0.5 : 0.5));
    if (!t->valid || k != t->cell) {
        t->cell = k;
        t->valid = true;
        t->c = cos((double)k / CELLS_PER_RAD);
        t->s = sin((double)k / CELLS_PER_RAD);
    }
    double mc, se;
    small_angle(x - (double)k / CELLS_PER_RAD, &mc, &se);
    *c = t->c - (t->c * mc + t->s * se);
    *s = t->s - (t->s * mc - t->c * se);
}
