/* Unit tests for what the simulator keeps from one tick to the next
 * because its answer cannot have changed (src/sim/sim_ir.c): each kept
 * answer must be the answer worked out afresh.
 *   IR: each sensor keeps its last cast with the body pose it was cast
 *   from.  A robot standing on the thesis's floor is read, its pose moved
 *   by the smallest step (in x, in y, in heading) that changes a fresh
 *   simulator's readings, and read again: every sensor's value, voltage
 *   and ray must be the fresh simulator's at the moved pose, not the
 *   kept ones.  A kept cast that ignored any part of the pose would fail. */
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ir_cast_moved),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
