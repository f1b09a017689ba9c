/* Unit tests for what the simulator keeps from one tick to the next
 * because its answer cannot have changed (src/sim/sim_ir.c,
 * sim_drive.c): each kept answer must be the answer worked out afresh.
 *   IR: each sensor keeps its last cast with the body pose it was cast
 *   from.  A robot standing on the thesis's floor is read, its pose moved
 *   by the smallest step (in x, in y, in heading) that changes a fresh
 *   simulator's readings, and read again: every sensor's value, voltage
 *   and ray must be the fresh simulator's at the moved pose, not the
 *   kept ones.  A kept cast that ignored any part of the pose would fail.
 *   Drive: a tick's motion is kept while the tracks' speeds and the slip
 *   deviations stay as they are, and the ramp is skipped while both
 *   tracks are at their targets.  Through ramps, turns, stops, moves by
 *   ticks and outside drive (one command every few ms, at noise 1, so the
 *   deviations move every 10 ms), each tick's speeds, encoders and body
 *   motion in open floor must be what the drive's formulas give from that
 *   tick's targets, speeds and deviations, worked out afresh.  A motion
 *   kept across a speed's change or a deviations' update, or a ramp
 *   skipped with a track off its target, would fail. */
#include "sim_test.h"

#include "sim/sim_internal.h"

/* ---- IR: the kept cast ---------------------------------------------------------- */

#define IR_MS 40 /* every sensor reads within any 35 ms */

typedef struct IrSnap {
    uint8_t value[RP_IR_COUNT];
    bool hit[RP_IR_COUNT];
    double mv[RP_IR_COUNT], ray[RP_IR_COUNT][4];
} IrSnap;

static IrSnap ir_snap(const Sim *s)
{
    IrSnap o;
    memset(&o, 0, sizeof o); /* so that memcmp sees no padding */
    for (int k = 0; k < RP_IR_COUNT; k++) {
        o.value[k] = sim_ir_value(s, k);
        o.mv[k] = sim_ir_mv(s, k);
        o.hit[k] = sim_ir_ray(s, k, &o.ray[k][0], &o.ray[k][1], &o.ray[k][2], &o.ray[k][3]);
    }
    return o;
}

static bool ir_same(const IrSnap *a, const IrSnap *b) { return memcmp(a, b, sizeof *a) == 0; }

typedef struct World {
    MapWorld w;
    Qt *qt;
    SimRobot *r;
} World;

static void world_load(World *f, const char *path)
{
    char err[MAP_ERR_MAX] = "";
    if (map_load(path, &f->w, err, sizeof err) != 0) fail_msg("%s: %s", path, err);
    f->qt = qt_build(&f->w, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, sizeof err);
    if (f->qt == NULL) fail_msg("tree: %s", err);
    f->r = trobot();
}

static void world_free(World *f)
{
    sim_robot_free(f->r);
    qt_free(f->qt);
    map_world_free(&f->w);
}

static Sim *standing(const World *f, SimPose p)
{
    char err[MAP_ERR_MAX] = "";
    SimOptions o = sim_options_default(); /* noise 1: the draws after the cast count too */
    Sim *s = sim_create(&f->w, f->qt, f->r, &p, &o, err, sizeof err);
    if (s == NULL) fail_msg("sim: %s", err);
    return s;
}

/* A fresh simulator standing at p, read twice over. */
static IrSnap fresh_ir(const World *f, SimPose p)
{
    Sim *s = standing(f, p);
    run_ms(s, 2 * IR_MS);
    IrSnap o = ir_snap(s);
    sim_free(s);
    return o;
}

static double *component(SimPose *p, int c) { return c == 0 ? &p->x : c == 1 ? &p->y : &p->heading; }

/* Component c (0 x, 1 y, 2 heading) of p moved up by d. */
static SimPose moved(SimPose p, int c, double d)
{
    *component(&p, c) += d;
    return p;
}

/* The smallest step of component c (its last place, doubled until a
 * whole cm or degree) that changes what a fresh simulator reads; then the
 * same step taken by a simulator that has read at p already. */
static void ir_step(const World *f, SimPose p, int c)
{
    IrSnap at_p = fresh_ir(f, p);
    for (double d = nextafter(*component(&p, c), INFINITY) - *component(&p, c); d <= 1; d *= 2) {
        IrSnap want = fresh_ir(f, moved(p, c, d));
        if (ir_same(&want, &at_p)) continue;
        Sim *s = standing(f, p);
        run_ms(s, IR_MS);
        s->pose = moved(p, c, d); /* at rest the drive never touches the pose */
        run_ms(s, IR_MS);
        IrSnap got = ir_snap(s);
        sim_free(s);
        if (!ir_same(&got, &want)) fail_msg("pose component %d moved by %g: the kept cast was used", c, d);
        return;
    }
    fail_msg("pose component %d: no step up to 1 changes a reading", c);
}

static void test_ir_cast_moved(void **state)
{
    (void)state;
    World f;
    world_load(&f, NAVBOT_MAPS "/vansco.map");
    assert_true(f.w.has_robot);
    const SimPose poses[] = {
        { f.w.robot_x, f.w.robot_y, f.w.robot_heading },
        { f.w.robot_x, f.w.robot_y, f.w.robot_heading + 33.3 },
        { f.w.robot_x + 0.37, f.w.robot_y - 0.21, f.w.robot_heading - 61.7 },
    };
    for (size_t i = 0; i < sizeof poses / sizeof *poses; i++)
        for (int c = 0; c < 3; c++) ir_step(&f, poses[i], c);
    world_free(&f);
}

/* ---- drive: the kept motion ---------------------------------------------------- */

/* A track's travel and ticks after one tick's step, as the drive counts them. */
static void count(double *travel, int32_t *ticks, double step, double tick)
{
    *travel += step;
    while (*travel >= tick) *travel -= tick, ++*ticks;
    while (*travel <= -tick) *travel += tick, --*ticks;
}

/* A track's speed a ramp's step towards its target. */
static double ramped(double v, double target, double step)
{
    if (v < target) return v + step < target ? v + step : target;
    return v - step > target ? v - step : target;
}

/* One tick checked against the drive's formulas worked out afresh from
 * the speeds and deviations the tick used (the drive's state after it:
 * the deviations move, and the speeds ramp, before the motion). */
static void check_tick(Sim *s, uint32_t ms)
{
    const Drive *d = &s->drive;
    SimPose p = s->pose;
    double vl = ramped(d->vl, d->target_l, d->ramp * 0.001), vr = ramped(d->vr, d->target_r, d->ramp * 0.001);
    double tl = d->travel_l, tr = d->travel_r;
    int32_t kl = d->ticks_l, kr = d->ticks_r;
    sim_step(s);
    if (memcmp(&vl, &d->vl, sizeof vl) != 0 || memcmp(&vr, &d->vr, sizeof vr) != 0)
        fail_msg("ms %u: the tracks' speeds (%.17g, %.17g) are not their ramps' (%.17g, %.17g)", ms, d->vl, d->vr, vl, vr);
    if (d->vl == 0 && d->vr == 0) {
        assert_memory_equal(&p, &s->pose, sizeof p);
        return;
    }
    const double dt = 0.001;
    double l = d->vl * (1 + d->asym), r = d->vr * (1 - d->asym);
    double slip = d->slip_base + d->slip_dev;
    if (slip < 0) slip = 0;
    double v = (l + r) / 2 * (1 - slip), w = (r - l) * d->inv_track_eff, dth = w * dt, c, sn;
    SimTrig trig = { 0 };
    sim_trig(&trig, p.heading * SIM_RAD + dth / 2, &c, &sn);
    SimPose want = { p.x + v * dt * c, p.y + v * dt * sn, p.heading + dth * SIM_DEG };
    count(&tl, &kl, d->vl * dt, d->tick_cm);
    count(&tr, &kr, d->vr * dt, d->tick_cm);
    if (memcmp(&want, &s->pose, sizeof want) != 0 || tl != d->travel_l || tr != d->travel_r || kl != d->ticks_l || kr != d->ticks_r)
        fail_msg("ms %u: the tick's motion is not the one its speeds (%.17g, %.17g) and deviations give", ms, d->vl, d->vr);
}

static void command(Sim *s, int k)
{
    switch (k % 9) {
    case 0: sim_drive_go(s, 5, 0); break;
    case 1: sim_drive_go(s, 3, 4); break;
    case 2: sim_drive_turn(s, 19); break;
    case 3: sim_drive_all_stop(s); break;
    case 4: sim_drive_go_ticks(s, -4, 30); break;
    case 5: sim_drive_turn(s, -7); break;
    case 6: sim_drive_targets(s, 12.5, -3.25); break;
    case 7: sim_drive_brake(s, 1); break;
    default: sim_drive_go(s, 9, -9); break;
    }
}

static void test_drive_motion_kept(void **state)
{
    (void)state;
    World f;
    char err[MAP_ERR_MAX] = "";
    if (map_parse_string("line 0 0 10 0\n", "far.map", &f.w, err, sizeof err) != 0) fail_msg("world: %s", err);
    f.qt = qt_build(&f.w, MAP_WORLD_CM, QT_DEFAULT_DEPTH, err, sizeof err);
    if (f.qt == NULL) fail_msg("tree: %s", err);
    f.r = trobot();
    Sim *s = standing(&f, (SimPose){ 5000, 5000, 17 });
    uint64_t x = 7;
    for (uint32_t ms = 0, next = 0, k = 0; ms < 6000; ms++) {
        if (ms == next) {
            tlcg(&x);
            command(s, (int)(k++ + (x >> 60)));
            next = ms + 3 + (uint32_t)(x >> 58); /* 3 to 66 ms: ramps cut short, speeds held */
        }
        check_tick(s, ms);
    }
    sim_free(s);
    world_free(&f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ir_cast_moved),
        cmocka_unit_test(test_drive_motion_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
