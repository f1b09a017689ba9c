/*
 * ai_ir.c - the IR logging module: readings, filtering, the gap filter.
 *
 * Each step samples the five rangefinders.  For the two side sensors:
 *   - a median of the last five readings that saw something removes the
 *     odd wild reading (black filing cabinets give them);
 *   - the gap filter: contact with a wall is declared lost only after
 *     P_LOSS_N readings in a row see nothing (or nothing near enough), and
 *     gained only after P_GAIN_N in a row see it, so a gap of a few
 *     centimetres between two objects, which the narrow beam looks
 *     through, is ignored (the thesis's fix after its first mapping run);
 *   - the filtered distances of the last second, with their steps, give
 *     the drift towards or away from the wall by a least-squares slope,
 *     which the follow-wall module steers on.
 * The front sensors report the nearest thing ahead, with two readings in a
 * row needed before it counts as a blockage.
 */
#include "ai/ai_internal.h"

#include <string.h>

#define MEDIAN_N 5
#define SERIES_N 28 /* about a second of steps */
#define SLOPE_MIN 10 /* samples needed before a slope is trusted */

typedef struct Side {
    uint8_t raw;
    uint8_t hist[MEDIAN_N];
    uint8_t nhist, hhist;
    int16_t dist;
    bool wall;
    uint8_t none_run, seen_run;
    int16_t series[SERIES_N]; /* filtered distance per step, oldest first */
    uint8_t nseries;
} Side;

typedef struct IrLog {
    Side side[IR_SIDES];
    uint8_t front;
    uint8_t blocked_run;
} IrLog;

static IrLog ir;

void irlog_init(void)
{
    memset(&ir, 0, sizeof ir);
    for (int s = 0; s < IR_SIDES; s++) ir.side[s].raw = IR_NONE;
    ir.front = IR_NONE;
}

static int16_t median(const Side *s)
{
    uint8_t v[MEDIAN_N];
    uint8_t n = s->nhist;
    for (uint8_t i = 0; i < n; i++) {
        uint8_t x = s->hist[i];
        uint8_t j = i;
        while (j > 0 && v[j - 1] > x) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = x;
    }
    return v[n / 2];
}

static void push_series(Side *s, int16_t d)
{
    if (s->nseries == SERIES_N) {
        memmove(s->series, s->series + 1, (SERIES_N - 1) * sizeof s->series[0]);
        s->nseries--;
    }
    s->series[s->nseries++] = d;
}

static void sample_side(Side *s, uint8_t raw)
{
    s->raw = raw;
    bool seen = raw != IR_NONE && raw <= (uint8_t)param(P_CONTACT_MAX);
    if (!seen) {
        if (s->none_run < 255) s->none_run++;
        s->seen_run = 0;
        if (s->none_run >= param(P_LOSS_N)) {
            s->wall = false;
            s->nhist = 0; /* old readings say nothing about the next wall */
            s->hhist = 0;
        }
        return;
    }
    if (s->seen_run < 255) s->seen_run++;
    s->none_run = 0;
    s->hist[s->hhist] = raw;
    s->hhist = (uint8_t)((s->hhist + 1) % MEDIAN_N);
    if (s->nhist < MEDIAN_N) s->nhist++;
    s->dist = median(s);
    if (!s->wall && s->seen_run >= param(P_GAIN_N)) {
        s->wall = true;
        s->nseries = 0;
    }
    if (s->wall) push_series(s, s->dist);
}

void irlog_update(void)
{
    sample_side(&ir.side[ROBOT_SIDE_RIGHT], IRGetRightD());
    sample_side(&ir.side[ROBOT_SIDE_LEFT], IRGetLeftD());
    uint8_t f = IRGetFrontD(), l = IRGetLFrontD(), r = IRGetRFrontD();
    uint8_t m = f < l ? f : l;
    m = m < r ? m : r;
    ir.front = m;
    if (m != IR_NONE && m < (uint8_t)param(P_FRONT_STOP)) {
        if (ir.blocked_run < 255) ir.blocked_run++;
    } else {
        ir.blocked_run = 0;
    }
}

bool irlog_wall(uint8_t side) { return ir.side[side & 1].wall; }
int16_t irlog_dist(uint8_t side) { return ir.side[side & 1].dist; }
int16_t irlog_raw(uint8_t side) { return ir.side[side & 1].raw; }
uint8_t irlog_front(void) { return ir.front; }
bool irlog_front_blocked(void) { return ir.blocked_run >= 2; }
void irlog_front_clear(void) { ir.blocked_run = 0; }

void irlog_forget(uint8_t side)
{
    Side *s = &ir.side[side & 1];
    s->nseries = 0;
    s->nhist = 0;
    s->hhist = 0;
    if (s->wall) {
        s->hist[0] = s->raw != IR_NONE ? s->raw : (uint8_t)s->dist;
        s->nhist = 1;
        s->hhist = 1;
    }
}

/* Integer square root, bit by bit. */
static uint32_t isqrt32(uint32_t v)
{
    uint32_t r = 0, bit = 1ul << 30;
    while (bit > v) bit >>= 2;
    while (bit) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

bool irlog_slope(uint8_t side, int16_t *cm_s_x10, int16_t *scatter_x10)
{
    const Side *s = &ir.side[side & 1];
    int32_t n = s->nseries;
    if (n < SLOPE_MIN) return false;
    /* least squares over i = 0..n-1: slope = (n Sxy - Sx Sy) / (n Sxx - Sx^2) */
    int32_t sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (int32_t i = 0; i < n; i++) {
        int32_t y = s->series[i];
        sx += i;
        sy += y;
        sxx += i * i;
        sxy += i * y;
        syy += y * y;
    }
    int32_t den = n * sxx - sx * sx;
    int32_t num = n * sxy - sx * sy; /* cm per step, times den */
    /* slope in hundredths of a cm per step, then cm/s x 10 (a step is
     * 35 ms: x 1000 / 35 x 10 / 100 = x 20 / 7) */
    int32_t per_step_x100 = num * 100 / den;
    *cm_s_x10 = (int16_t)(per_step_x100 * 20 / 7);
    /* the scatter about the line: n SSE = (n Syy - Sy^2) - num^2 / den */
    int32_t syy_n = n * syy - sy * sy;
    int32_t sse_n2 = syy_n - num * per_step_x100 / 100; /* n^2 times the mean square residual */
    if (sse_n2 < 0) sse_n2 = 0;
    /* sqrt(sse_n2) / n, in tenths of a cm */
    *scatter_x10 = (int16_t)(isqrt32((uint32_t)sse_n2 * 100u) / (uint32_t)n);
    return true;
}
