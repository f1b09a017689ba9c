/*
 * sim.c - the simulator: one tick, the robot_api.h body, events.
 *
 * A tick is the robot kernel's millisecond: the tracks and body move (with
 * the collision sweep), then the sensors that are due take their readings.
 * The API functions the AI calls (through sim_platform()) never advance
 * time or compute anything expensive: they read the latest readings or
 * start an action the next ticks carry out.  So whatever the AI does, the
 * simulated world moves on in fixed steps, and the same inputs give the
 * same run.
 */
#include "sim/sim_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { STREAM_DRIVE = 1, STREAM_SONAR = 2, STREAM_WORLD = 3, STREAM_START = 4, STREAM_IR = 10 };

SimOptions sim_options_default(void)
{
    SimOptions o = { .seed = 1, .noise = 1.0, .ir_noise = 1.0, .slip = 1.0, .robot_scale = 1.0, .gap_cm = 3.0 };
    return o;
}

void sim_emit(Sim *s, SimEventKind kind, int32_t arg, int32_t arg2, const RobotNode *node, const char *text)
{
    if (s->listener == NULL) return;
    SimEvent ev = { .kind = kind, .time_ms = s->t, .pose = s->pose, .arg = arg, .arg2 = arg2, .node = node, .text = text };
    s->listener(s->lctx, &ev);
}

/* ---- the API body ---------------------------------------------------------- */

static uint32_t api_ticks(void *c) { return ((Sim *)c)->t; }
static void api_go(void *c, int8_t speed, int8_t angle) { sim_drive_go(c, speed, angle); }
static void api_go_ticks(void *c, int8_t speed, int16_t ticks) { sim_drive_go_ticks(c, speed, ticks); }
static void api_all_stop(void *c) { sim_drive_all_stop(c); }
static void api_turn(void *c, int16_t ticks) { sim_drive_turn(c, ticks); }
static bool api_mv_blocking(void *c) { return ((Sim *)c)->drive.blocking; }
static void api_mv_reset(void *c) { sim_drive_stop(c); }
static uint8_t api_ir(void *c, int which)
{
    return which >= 0 && which < RP_IR_COUNT ? ((Sim *)c)->ir[which].value : IR_NONE;
}
static uint8_t api_bumps(void *c) { return ((Sim *)c)->bumps; }
static int16_t api_se_get(void *c, int counter) { return sim_drive_counter(c, counter); }
static void api_se_reset(void *c, int counter) { sim_drive_reset_counter(c, counter); }
static bool api_snr_blocking(void *c) { return ((Sim *)c)->sonar.mode == SONAR_SCAN; }
static void api_snr_reset(void *c) { sim_sonar_reset(c); }
static void api_snr_forward(void *c) { sim_sonar_set_forward(c); }
static bool api_snr_distance(void *c, int16_t *d)
{
    Sim *s = c;
    if (!s->sonar.fwd_valid) return false;
    *d = s->sonar.fwd;
    return true;
}
static void api_snr_3point(void *c) { sim_sonar_start_scan(c); }
static void api_snr_kinds(void *c, int16_t kinds[3])
{
    Sim *s = c;
    for (int i = 0; i < 3; i++) kinds[i] = s->sonar.have_scan ? s->sonar.kinds[i] : SNR_NONE;
}
static int16_t api_mouse(void *c, int axis)
{
    const Sim *s = c;
    int64_t v = axis == 0 ? s->stats.mouse_x : s->stats.mouse_y;
    return (int16_t)(uint16_t)(uint64_t)v; /* wraps as the firmware's count does */
}
static void api_beep(void *c, int16_t n, int16_t ms) { sim_emit(c, SIM_EV_BEEP, n, ms, NULL, NULL); }
static void api_send_node(void *c, const RobotNode *n) { sim_emit(c, SIM_EV_NODE, 0, 0, n, NULL); }
static void api_send_status(void *c, uint8_t st, uint16_t arg) { sim_emit(c, SIM_EV_STATUS, st, arg, NULL, NULL); }
static void api_send_text(void *c, const char *t) { sim_emit(c, SIM_EV_TEXT, 0, 0, NULL, t); }
static void api_send_value(void *c, const char *k, int32_t v) { sim_emit(c, SIM_EV_VALUE, v, 0, NULL, k); }

static void platform_init(Sim *s)
{
    s->plat = (RobotPlatform){
        .ctx = s,
        .ticks = api_ticks,
        .go = api_go,
        .go_ticks = api_go_ticks,
        .all_stop = api_all_stop,
        .turn = api_turn,
        .mv_blocking = api_mv_blocking,
        .mv_reset = api_mv_reset,
        .ir = api_ir,
        .bumps = api_bumps,
        .se_get = api_se_get,
        .se_reset = api_se_reset,
        .snr_blocking = api_snr_blocking,
        .snr_reset = api_snr_reset,
        .snr_forward = api_snr_forward,
        .snr_distance = api_snr_distance,
        .snr_3point = api_snr_3point,
        .snr_kinds = api_snr_kinds,
        .beep = api_beep,
        .send_node = api_send_node,
        .send_status = api_send_status,
        .send_text = api_send_text,
        .send_value = api_send_value,
        .mouse = api_mouse,
    };
}

/* ---- life cycle -------------------------------------------------------------- */

static int surfaces_ir(Sim *s)
{
    s->seg_ir = malloc((s->w->nseg + 1) * sizeof *s->seg_ir);
    s->sonar_seen = calloc(s->w->nseg + 1, sizeof *s->sonar_seen);
    if (s->seg_ir == NULL || s->sonar_seen == NULL) return -1;
    SimRng rng;
    sim_rng_seed(&rng, s->opt.seed, STREAM_WORLD);
    for (size_t i = 0; i < s->w->nseg; i++) {
        s->seg_ir[i] = s->w->surfaces[s->w->segs[i].surface].ir;
        if (s->opt.dark > 0 && sim_rng_uniform(&rng) < s->opt.dark) s->seg_ir[i] = 0.1;
    }
    return 0;
}

Sim *sim_create(const MapWorld *world, Qt *tree, const SimRobot *robot, const SimPose *start,
                const SimOptions *opt, char *err, size_t errlen)
{
    Sim *s = calloc(1, sizeof *s);
    if (s == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    s->w = world;
    s->qt = tree;
    s->r = robot;
    s->opt = opt ? *opt : sim_options_default();
    if (start) {
        s->pose = *start;
    } else if (world->has_robot) {
        s->pose = (SimPose){ world->robot_x, world->robot_y, world->robot_heading };
    } else {
        snprintf(err, errlen, "%s: the map places no robot (add 'robot X Y HEADING')", world->source);
        free(s);
        return NULL;
    }
    if (surfaces_ir(s) != 0) {
        snprintf(err, errlen, "out of memory");
        sim_free(s);
        return NULL;
    }
    if (s->opt.jitter_cm > 0 || s->opt.jitter_deg > 0) {
        SimRng rng;
        sim_rng_seed(&rng, s->opt.seed, STREAM_START);
        SimPose base = s->pose;
        for (int tries = 0; tries < 100; tries++) {
            double r = s->opt.jitter_cm * sqrt(sim_rng_uniform(&rng)), a = 2 * M_PI * sim_rng_uniform(&rng);
            double dh = s->opt.jitter_deg * (2 * sim_rng_uniform(&rng) - 1);
            s->pose = (SimPose){ base.x + r * cos(a), base.y + r * sin(a), base.heading + dh };
            if (!sim_collide_intersects(s, s->pose)) break;
        }
    }
    s->start = s->pose;
    sim_rng_seed(&s->rng_drive, s->opt.seed, STREAM_DRIVE);
    sim_rng_seed(&s->rng_sonar, s->opt.seed, STREAM_SONAR);
    for (int k = 0; k < RP_IR_COUNT; k++) sim_rng_seed(&s->rng_ir[k], s->opt.seed, STREAM_IR + (uint64_t)k);
    if (sim_collide_intersects(s, s->pose)) {
        snprintf(err, errlen, "the robot's start (%g %g heading %g) overlaps a wall", s->pose.x, s->pose.y, s->pose.heading);
        sim_free(s);
        return NULL;
    }
    platform_init(s);
    sim_drive_init(s);
    sim_collide_init(s);
    if (sim_error(s)) {
        snprintf(err, errlen, "%s", sim_error(s));
        sim_free(s);
        return NULL;
    }
    sim_ir_init(s);
    sim_sonar_init(s);
    return s;
}

void sim_free(Sim *s)
{
    if (s == NULL) return;
    sim_collide_free(s);
    qt_list_free(&s->scratch);
    free(s->seg_ir);
    free(s->sonar_seen);
    free(s);
}

void sim_step(Sim *s)
{
    bool was = s->touching;
    sim_drive_tick(s);
    if (s->touching) {
        s->stats.contact_ms++;
        if (!was) {
            s->stats.collisions++;
            sim_emit(s, SIM_EV_COLLISION, s->bumps, 0, NULL, NULL);
        }
    }
    sim_ir_tick(s);
    sim_sonar_tick(s);
    s->t++;
}

/* ---- queries ------------------------------------------------------------------ */

uint32_t sim_time_ms(const Sim *s) { return s->t; }
SimPose sim_pose(const Sim *s) { return s->pose; }
SimPose sim_start(const Sim *s) { return s->start; }
const RobotPlatform *sim_platform(Sim *s) { return &s->plat; }
void sim_set_listener(Sim *s, SimListener fn, void *ctx)
{
    s->listener = fn;
    s->lctx = ctx;
}
const SimStats *sim_stats(const Sim *s) { return &s->stats; }
const char *sim_error(const Sim *s) { return s->cc.oom ? "out of memory for the collision cache" : NULL; }
bool sim_touching(const Sim *s) { return s->touching; }

uint8_t sim_ir_value(const Sim *s, int which) { return api_ir((void *)s, which); }

bool sim_ir_ray(const Sim *s, int which, double *x0, double *y0, double *x1, double *y1)
{
    if (which < 0 || which >= RP_IR_COUNT) return false;
    const IrState *st = &s->ir[which];
    *x0 = st->ox, *y0 = st->oy;
    *x1 = st->hx, *y1 = st->hy;
    return st->hit;
}

bool sim_sonar_last(const Sim *s, double *x, double *y, double *dir_deg, double *range)
{
    const SonarState *so = &s->sonar;
    if (!so->have_last) return false;
    *x = so->last_x, *y = so->last_y, *dir_deg = so->last_dir, *range = so->last_range;
    return true;
}

bool sim_sonar_scan(const Sim *s, int16_t readings[3][11])
{
    if (!s->sonar.have_scan) return false;
    memcpy(readings, s->sonar.readings, sizeof s->sonar.readings);
    return true;
}

double sim_sonar_probe(const Sim *s, double x, double y, double dir_deg)
{
    return sim_sonar_ping((Sim *)s, x, y, dir_deg, false);
}

bool sim_body_intersects(const Sim *s, SimPose pose) { return sim_collide_intersects(s, pose); }

double sim_clear_distance(const Sim *s, double x, double y, double dir_deg, double max)
{
    QtHit h;
    double a = dir_deg * SIM_RAD;
    return qt_ray(s->qt, x, y, cos(a), sin(a), max, &h) ? h.t : max;
}

/* ---- hardware in the loop -------------------------------------------------------- */

void sim_external(Sim *s)
{
    s->external = true;
    sim_sonar_reset(s);
    sim_drive_targets(s, 0, 0);
}

bool sim_is_external(const Sim *s) { return s->external; }
uint8_t sim_bumps(const Sim *s) { return s->bumps; }

double sim_ir_mv(const Sim *s, int which)
{
    return which >= 0 && which < RP_IR_COUNT ? s->ir[which].mv : 0;
}
