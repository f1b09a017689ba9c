/*
 * sim_ir.c - the Sharp GP2D12 rangefinders.
 *
 * Each sensor takes a reading every `period` ms (35 by default, the
 * sensor's refresh; the five are staggered).  The beam is about 1 cm wide:
 * three parallel rays, on the axis and half a width either side of it, the
 * nearest hit counting, so a gap wider than the beam between two objects
 * shows through, and anything the beam covers is seen, however thin (the
 * centre ray catches a post narrower than the beam standing on the axis,
 * which two edge rays would pass either side of).
 * The distance becomes the sensor's output voltage on the GP2D12's curve,
 * noise is added to the voltage (so the reading's noise grows with distance
 * as the curve flattens, as the real sensor's does), and the voltage is
 * turned back into centimetres the way the firmware's lookup table does,
 * on the curve's monotonic part.  Nearer than 10 cm the curve folds back,
 * so a very near wall reads as a farther one.
 *
 * Surfaces: reflectivity R (1 = white paper) limits how far the sensor
 * sees (150 cm at R = 1, as sqrt(R) below), raises the voltage noise as
 * 1/sqrt(R), and dark surfaces (R < 0.3) give a share of wrong readings
 * (anywhere in 10..80 cm), as the thesis's black filing cabinets did.
 * Reflectivity does not bias the mean reading: the GP2D12 triangulates
 * (the returning spot's position on its position-sensing detector gives
 * the angle, hence the distance), so a darker target weakens the signal -
 * less reach, more noise, gross errors when too weak - but does not move
 * the spot; the datasheet's curve is for a 90% white card and gives no
 * reflectivity term.  Readings beyond 120 cm, or with nothing seen, are
 * IR_NONE.
 *
 * The voltage of each reading is kept too (sim_ir_mv): under botsim
 * --firmware it is what the firmware's A/D converter samples, and the
 * firmware does the conversion to centimetres itself.
 *
 * Cost: a reading's three rays are most of it.  The robot stands still
 * for a tenth of a run (scans, waits, stops), and the world never changes
 * during a run (the map's gaps and dark segments are made before it
 * starts), so a sensor's rays cast from the same body pose, bit for bit,
 * hit what they hit last time: each sensor keeps its last cast with the
 * pose it came from and casts again only when the pose differs.  The
 * noise is drawn afterwards, from the same stream in the same order,
 * whether the hit was cast or kept.
 */
#include "sim/sim_internal.h"

#include "api/gp2d12.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#define SEE_WHITE 150.0 /* cm a white wall is detected out to */
#define DARK 0.3        /* reflectivity below which readings go wrong */
#define DARK_WRONG 0.25 /* share of wrong readings on a black surface (R=0) at noise 1 */

/* The GP2D12's curve is the shared table (src/api/gp2d12.h); here it is
 * interpolated in floating point. */
static double curve_cm(size_t i) { return gp2d12_curve[i].cm; }
static double curve_mv(size_t i) { return gp2d12_curve[i].mv; }

/* The first point of the curve's [lo, hi) at or beyond `v` on the way
 * `past` says (hi if none): a binary search, the same point as a scan
 * from lo would stop at, since the curve rises in cm and, on its
 * monotonic part, falls in mV. */
static size_t first_point(size_t lo, size_t hi, bool (*past)(size_t, double), double v)
{
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (past(mid, v)) hi = mid;
        else lo = mid + 1;
    }
    return lo;
}

static bool cm_reached(size_t i, double cm) { return cm <= curve_cm(i); }
static bool mv_reached(size_t i, double mv) { return mv >= curve_mv(i); }

static double volts_at(double cm)
{
    if (cm <= curve_cm(0)) return curve_mv(0);
    size_t i = first_point(1, gp2d12_curve_len, cm_reached, cm);
    if (i == gp2d12_curve_len) return curve_mv(gp2d12_curve_len - 1u);
    double f = (cm - curve_cm(i - 1)) / (curve_cm(i) - curve_cm(i - 1));
    return curve_mv(i - 1) + f * (curve_mv(i) - curve_mv(i - 1));
}

/* The firmware's conversion: mV back to cm on the monotonic part (from
 * 10 cm on; beyond 120 cm the simulator goes on along the far points, and
 * the sensor's `max` cuts the reading off). */
static double cm_at(double mv)
{
    size_t first = gp2d12_range_first;
    if (mv >= curve_mv(first)) return curve_cm(first);
    size_t i = first_point(first + 1, gp2d12_curve_len, mv_reached, mv);
    if (i == gp2d12_curve_len) return INFINITY;
    double f = (curve_mv(i - 1) - mv) / (curve_mv(i - 1) - curve_mv(i));
    return curve_cm(i - 1) + f * (curve_cm(i) - curve_cm(i - 1));
}

/* The beam's origin and direction in the world: the heading's cos and sin
 * (sim_trig) turned by the sensor's fixed angle (kept since init). */
static void sensor_pose(Sim *s, int k, double *x, double *y, double *dx, double *dy)
{
    const MapIr *ir = &s->r->ir[k];
    const IrState *st = &s->ir[k];
    double c, sn;
    sim_trig(&s->trig, s->pose.heading * SIM_RAD, &c, &sn);
    *x = s->pose.x + c * ir->x - sn * ir->y;
    *y = s->pose.y + sn * ir->x + c * ir->y;
    *dx = c * st->cos_a - sn * st->sin_a;
    *dy = sn * st->cos_a + c * st->sin_a;
}

/* Sensor k's three rays from the body's pose: the nearest hit (st->hit,
 * best, refl, the origin and the hit point). */
static void cast(Sim *s, int k)
{
    const MapIr *ir = &s->r->ir[k];
    IrState *st = &s->ir[k];
    double x, y, dx, dy;
    sensor_pose(s, k, &x, &y, &dx, &dy);
    st->ox = x, st->oy = y;
    /* the beam's two edges and its axis; once one has hit, the next need
     * look no farther than that hit (only a nearer one counts) */
    double half = ir->width / 2, best = INFINITY, refl = 1;
    st->hit = false;
    for (int e = -1; e <= 1; e++) {
        QtHit h;
        double ex = x - dy * half * e, ey = y + dx * half * e;
        if (qt_ray(s->qt, ex, ey, dx, dy, st->hit ? best : SEE_WHITE, &h) && h.t < best) {
            best = h.t;
            refl = s->seg_ir[h.seg];
            st->hit = true;
            st->hx = x + dx * h.t, st->hy = y + dy * h.t;
        }
    }
    st->best = best, st->refl = refl;
}

/* Cast again unless the kept cast is from this very pose. */
static void cast_at_pose(Sim *s, int k)
{
    IrState *st = &s->ir[k];
    const uint64_t bits[3] = { sim_bits(s->pose.x), sim_bits(s->pose.y), sim_bits(s->pose.heading) };
    if (st->cast_kept && memcmp(bits, st->cast_pose, sizeof bits) == 0) return;
    cast(s, k);
    memcpy(st->cast_pose, bits, sizeof bits);
    st->cast_kept = true;
}

static void reading(Sim *s, int k)
{
    const MapIr *ir = &s->r->ir[k];
    IrState *st = &s->ir[k];
    cast_at_pose(s, k);
    double best = st->best, refl = st->refl;
    s->stats.ir_readings++;
    SimRng *rng = &s->rng_ir[k];
    double level = s->opt.noise * s->opt.ir_noise;
    if (!st->hit || best > SEE_WHITE * sqrt(fmin(refl, 1.0))) {
        st->value = IR_NONE;
        st->mv = volts_at(INFINITY);
        return;
    }
    if (refl < DARK && level > 0 && sim_rng_uniform(rng) < DARK_WRONG * level * (DARK - refl) / DARK) {
        st->value = (uint8_t)(IR_MIN_CM + (int)(sim_rng_uniform(rng) * 70));
        st->mv = volts_at(st->value);
        return;
    }
    double mv = volts_at(best) + sim_rng_gauss(rng) * ir->noise * level / sqrt(fmin(fmax(refl, 0.05), 1.0));
    st->mv = mv;
    double cm = cm_at(mv);
    if (!(cm <= ir->max)) {
        st->value = IR_NONE;
    } else {
        double v = round(cm < ir->min ? ir->min : cm);
        st->value = (uint8_t)v;
    }
}

/* The first tick at which some sensor is due. */
static uint32_t first_due(const Sim *s)
{
    uint32_t t = s->ir[0].next_ms;
    for (int k = 1; k < RP_IR_COUNT; k++) t = s->ir[k].next_ms < t ? s->ir[k].next_ms : t;
    return t;
}

void sim_ir_init(Sim *s)
{
    for (int k = 0; k < RP_IR_COUNT; k++) {
        s->ir[k].value = IR_NONE;
        s->ir[k].mv = volts_at(INFINITY);
        s->ir[k].cast_kept = false; /* nothing cast yet */
        /* staggered like free-running sensors, the same for every seed */
        s->ir[k].next_ms = (uint32_t)(k * 7 % (int)s->r->ir[k].period);
        s->ir[k].cos_a = cos(s->r->ir[k].angle * M_PI / 180);
        s->ir[k].sin_a = sin(s->r->ir[k].angle * M_PI / 180);
    }
    s->ir_due = first_due(s);
}

/* Most ticks no sensor is due: that costs one comparison. */
void sim_ir_tick(Sim *s)
{
    if (s->t < s->ir_due) return;
    for (int k = 0; k < RP_IR_COUNT; k++) {
        if (s->t < s->ir[k].next_ms) continue;
        reading(s, k);
        s->ir[k].next_ms = s->t + (uint32_t)s->r->ir[k].period;
    }
    s->ir_due = first_due(s);
}
