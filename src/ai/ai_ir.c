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
 *   - the filtered distances of the last second, each stamped with
 *     KRNLGetTicksL(), give the drift towards or away from the wall by a
 *     least-squares slope against time, which the follow-wall module
 *     steers on: a step that comes late is as far from the others as the
 *     clock says, so it does not bend the rate (a reading the gap filter
 *     passes over adds no time, as it adds no sample);
 *   - the same gap filter out to the sensor's reach (ai_ir_seen), with a
 *     median of its own: a hallway's width is measured by walls that can
 *     stand beyond following contact (a 160 cm hallway with the robot in
 *     its middle puts both at the edge of P_CONTACT_MAX);
 *   - a change log: a small ring of (time, filtered distance) entries, one
 *     each time the filtered value changes (contact lost counts as a
 *     change to IR_NONE), so the history says when, not only what.
 * Why a median and not a mean: the follower starts a transition on a jump
 * of P_JUMP cm between two filtered readings; a median passes a step in
 * the wall through whole (three readings after it), where even the mean
 * of the middle three would spread it over three readings, a third each,
 * and a 15 cm step would never jump P_JUMP (6) at once.  The median's
 * 1 cm graininess is all the smoothing the slope needs: it is a fit over
 * 28 readings.
 * The front sensors' readings are points ahead of the robot; the nearest
 * one in its path (its width and a margin: a diagonal reading beside the
 * path is no obstacle) counts as a blockage when it is within
 * P_FRONT_STOP - 10 cm of the bumper (P_FRONT_STOP of the sensor) two
 * readings in a row.
 */
#include "ai_internal.h"

#include <string.h>

#define MEDIAN_N 5
#define DIAG_AHEAD 45 /* cm ahead of the bumper a diagonal sensor's point in the path counts */
#define SERIES_N 28 /* about a second of steps */
#define SLOPE_MIN 10 /* samples needed before a slope is trusted */
/* The slope's window: 28 steps of 35 ms span 945 ms, so at the nominal
 * rate every sample is in it; it also keeps the time sums inside 32 bits
 * (28 * 28 * 1000^2 < 2^31). */
#define SLOPE_SPAN_MS 1000u

/* The gap filter over one sensor's readings: contact on after P_GAIN_N
 * readings in a row that count, off after P_LOSS_N that do not, and a
 * median of the last ones that did (forgotten with the contact). */
typedef struct Gap {
    uint8_t hist[MEDIAN_N];
    uint8_t nhist, hhist;
    uint8_t seen_run, none_run;
    bool on;
} Gap;

typedef struct Side {
    Gap near;    /* readings within P_CONTACT_MAX: the wall followed */
    Gap far;     /* any reading, out to the sensor's reach (ai_ir_seen) */
    int16_t dist; /* near's median, while it has readings */
    int16_t series[SERIES_N]; /* filtered distance per step, oldest first */
    uint32_t stamp[SERIES_N]; /* ... and when it was read, ms */
    uint8_t nseries;
    IrChange log[IR_LOG_N];   /* the change log, a ring */
    uint8_t log_head, nlog;   /* the next slot; entries held */
    int16_t logged;           /* the value last logged */
} Side;

typedef struct IrLog {
    Side side[IR_SIDES];
    uint8_t front;
    uint8_t reading[AI_IR_N]; /* this step's five readings, cm (AI_IR_*) */
    uint8_t blocked_run;
    uint8_t blocked_who; /* the sensors that saw the blockage (ai_ir_blocked_who) */
    int16_t ahead;       /* cm ahead of the bumper of the nearest thing in the path */
    uint8_t ahead_who;
    uint8_t diag_run[2]; /* readings in a row a diagonal sensor saw something in the path within DIAG_AHEAD */
    uint32_t now;   /* this sample's time stamp */
    uint32_t clock; /* KRNLGetTicksL() at this sample */
    uint32_t dt;    /* this step's duration, ms */
    bool stamped;   /* a sample has been taken */
    uint8_t slope_n; /* samples in the last slope */
} IrLog;

static IrLog ir;

void ai_ir_init(void)
{
    memset(&ir, 0, sizeof ir);
    for (uint8_t s = 0; s < IR_SIDES; s++) {
        ir.side[s].logged = IR_NONE; /* no contact yet: the first wall is a change */
    }
    ir.front = IR_NONE;
    memset(ir.reading, IR_NONE, sizeof ir.reading);
}

static int16_t median_of(const uint8_t *hist, uint8_t n)
{
    uint8_t v[MEDIAN_N];
    for (uint8_t i = 0; i < n; i++) {
        uint8_t x = hist[i];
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
        memmove(s->stamp, s->stamp + 1, (SERIES_N - 1) * sizeof s->stamp[0]);
        s->nseries--;
    }
    /* each sample is its step's duration after the one before: a step
     * that came late counts for the time it took; a step whose reading
     * the gap filter let pass (nothing seen, contact kept) adds nothing,
     * as it added no sample to the count-based fit this replaced, so at
     * 35 ms a step the two agree to the last digit */
    s->stamp[s->nseries] = s->nseries ? s->stamp[s->nseries - 1] + ir.dt : ir.now;
    s->series[s->nseries] = d;
    s->nseries++;
}

/* The filtered value is the distance while in contact, IR_NONE without;
 * each change goes into the ring, the oldest entry giving way. */
static void log_change(Side *s)
{
    int16_t v = s->near.on ? s->dist : (int16_t)IR_NONE;
    if (v == s->logged) return;
    s->logged = v;
    s->log[s->log_head].t = ir.now;
    s->log[s->log_head].d = v;
    s->log_head = (uint8_t)((s->log_head + 1) % IR_LOG_N);
    if (s->nlog < IR_LOG_N) s->nlog++;
}

static uint8_t run_on(uint8_t n) { return n < 255 ? (uint8_t)(n + 1) : 255; }

/* One reading into a gap filter, `seen` saying whether it counts; true
 * when it is the one that gains contact. */
static bool gap_sample(Gap *g, uint8_t raw, bool seen)
{
    if (!seen) {
        g->none_run = run_on(g->none_run);
        g->seen_run = 0;
        if (g->none_run >= ai_param(P_LOSS_N)) {
            g->on = false;
            g->nhist = 0; /* old readings say nothing about the next wall */
            g->hhist = 0;
        }
        return false;
    }
    g->seen_run = run_on(g->seen_run);
    g->none_run = 0;
    g->hist[g->hhist] = raw;
    g->hhist = (uint8_t)((g->hhist + 1) % MEDIAN_N);
    if (g->nhist < MEDIAN_N) g->nhist++;
    if (g->on || g->seen_run < ai_param(P_GAIN_N)) return false;
    g->on = true;
    return true;
}

static void sample_side(Side *s, uint8_t raw)
{
    gap_sample(&s->far, raw, raw != IR_NONE);
    bool seen = raw != IR_NONE && raw <= (uint8_t)ai_param(P_CONTACT_MAX);
    bool gained = gap_sample(&s->near, raw, seen);
    if (seen) {
        s->dist = median_of(s->near.hist, s->near.nhist);
        if (gained) s->nseries = 0;
        if (s->near.on) push_series(s, s->dist);
    }
    log_change(s);
}

/* This sample's time: the clock's advance since the last sample.  A
 * clock that has not moved (a body without KRNLGetTicksL, which returns
 * 0, or a test stepping the AI without its world) counts the sample one
 * nominal step later, so the slope still has a time axis. */
static void stamp_now(void)
{
    uint32_t t = KRNLGetTicksL();
    ir.dt = ir.stamped && t != ir.clock ? t - ir.clock : (uint32_t)ROBOT_STEP_MS;
    ir.now = ir.stamped ? ir.now + ir.dt : t;
    ir.clock = t;
    ir.stamped = true;
}

void ai_ir_update(void)
{
    stamp_now();
    ir.reading[AI_IR_RIGHT] = IRGetRightD();
    ir.reading[AI_IR_LEFT] = IRGetLeftD();
    sample_side(&ir.side[ROBOT_SIDE_RIGHT], ir.reading[AI_IR_RIGHT]);
    sample_side(&ir.side[ROBOT_SIDE_LEFT], ir.reading[AI_IR_LEFT]);
    uint8_t f = IRGetFrontD(), l = IRGetLFrontD(), r = IRGetRFrontD();
    ir.reading[AI_IR_FRONT] = f;
    ir.reading[AI_IR_LFRONT] = l;
    ir.reading[AI_IR_RFRONT] = r;
    uint8_t m = f < l ? f : l;
    m = m < r ? m : r;
    ir.front = m;
    /* each reading as a point ahead of the robot: only one in its path
     * (the body's width and a margin) can block it */
    uint8_t rd[3] = { f, l, r };
    ir.ahead = 1000;
    ir.ahead_who = 0;
    for (uint8_t k = 0; k < 3; k++) {
        if (rd[k] == IR_NONE) continue;
        int32_t xw = k == 0 ? IR_FRONT_X + (int32_t)rd[k] : IR_FRONT_X + (int32_t)rd[k] * 15826 / 16384;
        int32_t yw = k == 0 ? 0 : IR_DIAG_Y + (int32_t)rd[k] * 4240 / 16384; /* sin, cos 15 deg, Q14 */
        int16_t x = (int16_t)xw, y = (int16_t)yw;
        if (y >= AI_CORRIDOR) continue;
        int16_t a = (int16_t)(x - AI_NOSE);
        if (a < ir.ahead) ir.ahead = a;
        ir.ahead_who = (uint8_t)(ir.ahead_who | (1u << k));
    }
    /* a diagonal sensor sees what stands out of the wall on its side
     * early: while its point is still in the path, further off than a
     * blockage (past that its beam has gone by the thing's edge) */
    for (uint8_t k = 1; k < 3; k++) {
        uint8_t *run = &ir.diag_run[k == 1 ? ROBOT_SIDE_LEFT : ROBOT_SIDE_RIGHT];
        bool in = false;
        if (rd[k] != IR_NONE) {
            int16_t x = (int16_t)(IR_FRONT_X + (int32_t)rd[k] * 15826 / 16384);
            int16_t y = (int16_t)(IR_DIAG_Y + (int32_t)rd[k] * 4240 / 16384);
            in = y < AI_CORRIDOR && x - AI_NOSE < DIAG_AHEAD;
        }
        *run = in ? (uint8_t)(*run < 255 ? *run + 1 : 255) : 0;
    }
    if (ir.ahead < ai_ir_stop_cm()) {
        if (ir.blocked_run == 0) ir.blocked_who = 0;
        if (ir.blocked_run < 255) ir.blocked_run++;
        ir.blocked_who = (uint8_t)(ir.blocked_who | ir.ahead_who);
    } else {
        ir.blocked_run = 0;
    }
}

bool ai_ir_wall(uint8_t side) { return ir.side[side & 1].near.on; }
uint8_t ai_ir_reading(uint8_t which) { return which < AI_IR_N ? ir.reading[which] : IR_NONE; }
int16_t ai_ir_dist(uint8_t side) { return ir.side[side & 1].dist; }
int16_t ai_ir_raw(uint8_t side) { return ir.reading[(side & 1) == ROBOT_SIDE_LEFT ? AI_IR_LEFT : AI_IR_RIGHT]; }
int16_t ai_ir_seen(uint8_t side)
{
    const Gap *g = &ir.side[side & 1].far;
    return g->on ? median_of(g->hist, g->nhist) : (int16_t)IR_NONE;
}
uint8_t ai_ir_front(void) { return ir.front; }
/* What stands nearer than this beyond the nose blocks the way: the
 * front stop less 10 cm for the readings' lag. */
int16_t ai_ir_stop_cm(void) { return (int16_t)(ai_param(P_FRONT_STOP) - 10); }
bool ai_ir_front_blocked(void) { return ir.blocked_run >= 2; }
bool ai_ir_diag_blocked(uint8_t side)
{
    /* not if the front sensor sees a wall across not far beyond: that is
     * a wall ahead (a corner), not something standing out of the wall */
    uint8_t f = IRGetFrontD();
    if (f != IR_NONE && IR_FRONT_X + f - AI_NOSE < DIAG_AHEAD + 40) return false;
    return ir.diag_run[side & 1] >= 2;
}
uint8_t ai_ir_blocked_who(void) { return ir.blocked_who; }
int16_t ai_ir_ahead(uint8_t *who)
{
    if (who) *who = ir.ahead_who;
    return ir.ahead;
}
void ai_ir_front_clear(void)
{
    ir.blocked_run = 0;
    ir.diag_run[0] = ir.diag_run[1] = 0;
}

uint8_t ai_ir_slope_n(void) { return ir.slope_n; }

uint8_t ai_ir_changes(uint8_t side) { return ir.side[side & 1].nlog; }

bool ai_ir_change(uint8_t side, uint8_t back, IrChange *out)
{
    const Side *s = &ir.side[side & 1];
    if (back >= s->nlog) return false;
    *out = s->log[(uint8_t)(((unsigned)s->log_head + IR_LOG_N - 1u - back) % IR_LOG_N)];
    return true;
}

void ai_ir_forget(uint8_t side)
{
    Side *s = &ir.side[side & 1];
    s->nseries = 0;
    s->near.nhist = 0;
    s->near.hhist = 0;
    if (s->near.on) {
        int16_t raw = ai_ir_raw(side);
        s->near.hist[0] = (uint8_t)(raw != IR_NONE ? raw : s->dist);
        s->near.nhist = 1;
        s->near.hhist = 1;
    }
}

/* q = a * f / den and its remainder, given q, r = a / den, a % den so far:
 * one factor of a long multiplication that never holds a * f whole. */
static void times(uint32_t *q, uint32_t *r, uint32_t f, uint32_t den)
{
    uint32_t rf = *r * f;
    *q = *q * f + rf / den;
    *r = rf % den;
}

bool ai_ir_slope(uint8_t side, int16_t *cm_s_x10, int16_t *scatter_x10)
{
    const Side *s = &ir.side[side & 1];
    uint8_t last = s->nseries, first = 0;
    if (last == 0) return false;
    uint32_t t_end = s->stamp[last - 1];
    while (first < last && t_end - s->stamp[first] > SLOPE_SPAN_MS) first++;
    int32_t n = (int32_t)(last - first);
    ir.slope_n = (uint8_t)n;
    if (n < SLOPE_MIN) return false;
    /* least squares over x = ms since the window's first sample:
     * slope = (n Sxy - Sx Sy) / (n Sxx - Sx^2) */
    uint32_t t0 = s->stamp[first];
    int32_t sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (uint8_t i = first; i < last; i++) {
        int32_t x = (int32_t)(s->stamp[i] - t0);
        int32_t y = s->series[i];
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
        syy += y * y;
    }
    int32_t den = n * sxx - sx * sx;
    int32_t num = n * sxy - sx * sy; /* cm per ms, times den */
    if (den <= 0) return false;
    /* in hundredths of a cm per nominal 35 ms step: num * 3500 / den,
     * truncated towards zero, by long multiplication (num * 3500 would
     * not fit).  With steps exactly 35 ms apart this is, to the last
     * digit, the fit over step numbers it replaced. */
    uint32_t an = (uint32_t)(num < 0 ? -num : num), q = an / (uint32_t)den, r = an % (uint32_t)den;
    times(&q, &r, 5u, (uint32_t)den); /* 3500 = 5 * 7 * 10 * 10, each r * f < 2^32 */
    times(&q, &r, 7u, (uint32_t)den);
    times(&q, &r, 10u, (uint32_t)den);
    times(&q, &r, 10u, (uint32_t)den);
    int32_t per_step_x100 = num < 0 ? -(int32_t)q : (int32_t)q;
    /* then cm/s x 10: x 1000 / 35 x 10 / 100 = x 20 / 7 */
    *cm_s_x10 = (int16_t)(per_step_x100 * 20 / 7);
    /* the scatter about the line: n SSE = (n Syy - Sy^2) - num^2 / den;
     * num^2 / den is (num / 35) times the slope per step (num is a
     * multiple of 35 when the steps are) */
    int32_t syy_n = n * syy - sy * sy;
    int32_t sse_n2 = syy_n - num / ROBOT_STEP_MS * per_step_x100 / 100; /* n^2 times the mean square residual */
    if (sse_n2 < 0) sse_n2 = 0;
    /* sqrt(sse_n2) / n, in tenths of a cm */
    *scatter_x10 = (int16_t)(ai_isqrt32((uint32_t)sse_n2 * 100u) / (uint32_t)n);
    return true;
}
