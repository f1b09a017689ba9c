/*
 * sim_trig.c - cos and sin of an angle that moves little from call to call.
 *
 * The body's heading changes by a small fraction of a degree a tick, yet
 * the drive needed its cos and sin every tick and the IR and the sonar
 * again for their poses: libm's sincos was a tenth of a run's time.  Here
 * the angle x (radians) is split into the nearest multiple of 1/128 rad,
 * a, and the rest e = x - a (|e| <= 1/256).  The cos and sin of a come
 * from libm and are kept until the angle leaves a's cell (a robot turning
 * at 90 degrees a second stays about 5 ticks in one, one going straight
 * for good); those of e from their Taylor series, which at |e| <= 1/256
 * the terms kept give to within 5e-18; the angle-addition formulas join
 * the two.  So the result is a function of x alone (not of the calls
 * before it, so no error can build up from call to call), and differs
 * from libm's by at most half a unit in the last place of 1 (1.1e-16,
 * over 20 million angles within 100 rad of 0); the kept cell changes only
 * the time it takes.
 *
 * The path is short on purpose, since the body's move waits for it: an
 * angle strictly inside the kept cell goes straight to the series (the
 * cell's angle is then the one the rounding would give); the rounding
 * adds and takes away 1.5 * 2^52 (no conversion to an integer and back);
 * the polynomials are of degree 4 and 5; and that path is inline
 * (sim_internal.h), only the move to another cell, with its libm calls,
 * here.
 */
#include "sim/sim_internal.h"

#include <math.h>

#define ROUNDER 0x1.8p52 /* x + ROUNDER - ROUNDER is x rounded to a whole number, |x| < 2^51 */

void sim_trig_cell(SimTrig *t, double x)
{
    t->a = (x * SIM_TRIG_CELLS + ROUNDER - ROUNDER) / SIM_TRIG_CELLS;
    t->valid = true;
    t->c = cos(t->a);
    t->s = sin(t->a);
}

void sim_trig_libm(double x, double *c, double *s)
{
    *c = cos(x);
    *s = sin(x);
}
