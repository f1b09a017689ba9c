/* Unit tests for hardware in the loop (botsim --firmware): the simulator
 * driven from outside (the motor model, track speeds, pings at a given
 * angle, the IR voltage), and the firmware on its simulated C167 with the
 * world playing its board (src/sim/run/hil.c): a small scripted AI on the
 * firmware's API drives down the test corridor, reads the IR and sonar
 * through the firmware, counts the mouse through PS/2, and its SendNode
 * reaches the simulated monitor over ASC0 and the radio.  The LCD picture
 * (draw_lcd_png) is read back pixel by pixel against a known pattern and
 * against the firmware's own display. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <cairo.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include <math.h>
#include <string.h>

#include "os/os_mouse.h"
#include "os/port/host/board/board.h"
#include "robot_api.h"
#include "sim/draw/draw.h"
#include "sim/run/hil.h"
#include "sim/world/map.h"
#include "sim/run/radio.h"
#include "sim/sim.h"

typedef struct World {
    MapWorld map;
    Qt *tree;
    SimRobot *robot;
    Sim *sim;
} World;

static void world_open(World *w, double noise)
{
    char err[512];
    memset(w, 0, sizeof *w);
    assert_int_equal(map_load_tree("maps/test/corridor.map", &w->map, &w->tree, err, sizeof err), 0);
    w->robot = sim_robot_load("maps/robot.map", err, sizeof err);
    assert_non_null(w->robot);
    SimOptions o = sim_options_default();
    o.noise = noise;
    w->sim = sim_create(&w->map, w->tree, w->robot, NULL, &o, err, sizeof err);
    assert_non_null(w->sim);
}

static void world_close(World *w)
{
    sim_free(w->sim);
    sim_robot_free(w->robot);
    qt_free(w->tree);
    map_world_free(&w->map);
}

/* ---- the simulator driven from outside ------------------------------- */

static void speeds(World *w, uint8_t ml, uint16_t dl, uint8_t mr, uint16_t dr, double v[2])
{
    SimMotorModel m = sim_motor_model_default(w->sim);
    uint8_t mode[2] = { ml, mr };
    uint16_t duty[2] = { dl, dr };
    sim_motor_speeds(w->sim, &m, mode, duty, v);
}

static void test_motor_model(void **state)
{
    (void)state;
    static World w;
    world_open(&w, 0);
    double v[2];
    /* the duty table's figures: 5 cm/s per speed step above the dead band */
    speeds(&w, SIM_MOTOR_FORWARD, 1000, SIM_MOTOR_FORWARD, 1000, v);
    assert_true(fabs(v[0] - 45) < 1e-9 && fabs(v[1] - 45) < 1e-9);
    speeds(&w, SIM_MOTOR_FORWARD, 100, SIM_MOTOR_FORWARD, 100, v);
    assert_true(v[0] == 0 && v[1] == 0);
    speeds(&w, SIM_MOTOR_REVERSE, 500, SIM_MOTOR_REVERSE, 500, v);
    assert_true(fabs(v[0] + 20) < 1e-9 && fabs(v[1] + 20) < 1e-9);
    /* a turn on the spot at 85 %: loaded down to robot.map's 15 cm/s */
    speeds(&w, SIM_MOTOR_REVERSE, 850, SIM_MOTOR_FORWARD, 850, v);
    assert_true(fabs(v[0] + 15) < 1e-9 && fabs(v[1] - 15) < 1e-9);
    /* a gentle correction (MVGoFowardWA(6, 9)) is hardly slowed */
    speeds(&w, SIM_MOTOR_FORWARD, 650, SIM_MOTOR_FORWARD, 750, v);
    assert_true(v[0] > 27.5 * 0.95 && v[0] < 27.5);
    assert_true(v[1] - v[0] > 4.5 && v[1] - v[0] < 5.0);
    /* brake and freewheel do not drive */
    speeds(&w, SIM_MOTOR_BRAKE, 1000, SIM_MOTOR_FREE, 0, v);
    assert_true(v[0] == 0 && v[1] == 0);
    world_close(&w);
}

static void test_external_body(void **state)
{
    (void)state;
    static World w;
    world_open(&w, 0);
    sim_external(w.sim);
    assert_true(sim_is_external(w.sim));
    SimMotorModel m = sim_motor_model_default(w.sim);
    uint8_t mode[2] = { SIM_MOTOR_FORWARD, SIM_MOTOR_FORWARD };
    uint16_t duty[2] = { 700, 700 }; /* speed factor 6: 30 cm/s */
    SimPose p0 = sim_pose(w.sim);
    for (int t = 0; t < 2000; t++) {
        sim_drive_motors(w.sim, &m, mode, duty);
        sim_step(w.sim);
    }
    SimPose p1 = sim_pose(w.sim);
    /* 2 s at 30 cm/s (no slip at noise 0), less the motors' few ms */
    assert_true(p1.x - p0.x > 58.5 && p1.x - p0.x < 60.0);
    int32_t l, r;
    sim_encoders(w.sim, &l, &r);
    assert_in_range(l, 49, 50); /* 60 cm of track in 1.2 cm ticks */
    assert_in_range(r, 49, 50);
    /* the sonar no longer scans on its own */
    assert_int_equal(sim_stats(w.sim)->sonar_pings, 0);
    /* braking stops dead */
    mode[0] = mode[1] = SIM_MOTOR_BRAKE;
    sim_drive_motors(w.sim, &m, mode, duty);
    sim_step(w.sim);
    SimPose p2 = sim_pose(w.sim);
    sim_step(w.sim);
    assert_true(sim_pose(w.sim).x == p2.x);
    /* pings where the caller points: the transducer is 10 cm ahead of the
     * centre, the corridor's walls 82 cm to the left and 48 cm to the right */
    double left = sim_sonar_ping_at(w.sim, 90), right = sim_sonar_ping_at(w.sim, -90);
    assert_true(fabs(left - 82) <= 1 && fabs(right - 48) <= 1);
    /* ahead, the corridor's end is 19 m off, beyond reach, but the beam's
     * edge grazes the right wall: hypot((48 - 2) / 0.1316, 48) = 353 cm
     * (beam.map's half-width is 2 + 0.1316 x) */
    assert_true(fabs(sim_sonar_ping_at(w.sim, 0) - 353) <= 1);
    assert_int_equal(sim_stats(w.sim)->sonar_pings, 3);
    double x, y, dir, range;
    assert_true(sim_sonar_last(w.sim, &x, &y, &dir, &range));
    assert_true(fabs(range - 353) <= 1 && fabs(dir - p2.heading) < 1e-9);
    /* the right IR sensor, 3 cm right of the centre: 45 cm, 680 mV */
    assert_true(fabs(sim_ir_mv(w.sim, RP_IR_RIGHT) - 680) < 1);
    assert_int_equal(sim_ir_value(w.sim, RP_IR_RIGHT), 45);
    world_close(&w);
}

/* ---- the firmware in the loop -------------------------------------------- */

static struct {
    int phase;
    uint8_t right;
    int16_t kinds[3];
    bool scanned;
    int16_t mx;
    int nodes_seen;      /* SendNode events the listener got */
    int nodes_delivered; /* node messages the simulated monitor got */
} fake;

static void fake_init(void) { fake.phase = 0; }

static void fake_step(void)
{
    switch (fake.phase) {
    case 0:
        if (KRNLGetTicksL() < 500) break;
        MVGoFoward(4); /* 20 cm/s: within what the mouse tracks */
        fake.phase = 1;
        break;
    case 1:
        if (KRNLGetTicksL() < 3500) break;
        MVAllStop();
        fake.right = IRGetRightD();
        SNRSet3PointScan();
        fake.phase = 2;
        break;
    case 2:
        if (SNRIsBlocking()) break;
        SNRGet3PointDistance(fake.kinds);
        fake.mx = MSGetX();
        RobotNode n;
        memset(&n, 0, sizeof n);
        n.id = 7;
        n.type = ROBOT_NODE_DECISION;
        n.x = 90;
        for (int d = 0; d < ROBOT_DIRS; d++) n.link[d] = ROBOT_NODE_NONE;
        n.loop = 1;
        n.parent = ROBOT_NODE_NONE;
        n.path[ROBOT_DIR_E] = ROBOT_PATH_HALLWAY;
        SendNode(&n);
        fake.scanned = true;
        fake.phase = 3;
        break;
    default:
        break;
    }
}

static const RobotAi fake_hooks = { .init = fake_init, .step = fake_step };

static void on_event(void *ctx, const SimEvent *ev)
{
    (void)ctx;
    if (ev->kind == SIM_EV_NODE && ev->node->id == 7) fake.nodes_seen++;
}

static void on_monitor(void *user, int event, const LinkMsg *m, uint32_t t)
{
    (void)user;
    (void)t;
    if (event == LINK_EV_MESSAGE && m->type == LINK_MSG_NODE && m->u.node.node.id == 7) fake.nodes_delivered++;
}

/* Read `path` back and compare every pixel with `fb` at `scale`: exactly
 * the dark colour where the bit is set, the panel where it is not.
 * Returns the number of lit LCD pixels. */
static int png_matches_lcd(const char *path, const uint8_t *fb, int scale)
{
    cairo_surface_t *img = cairo_image_surface_create_from_png(path);
    if (cairo_surface_status(img) != CAIRO_STATUS_SUCCESS) fail_msg("%s: %s", path, cairo_status_to_string(cairo_surface_status(img)));
    assert_int_equal(cairo_image_surface_get_width(img), DRAW_LCD_W * scale);
    assert_int_equal(cairo_image_surface_get_height(img), DRAW_LCD_H * scale);
    const unsigned char *data = cairo_image_surface_get_data(img);
    int stride = cairo_image_surface_get_stride(img), lit = 0;
    for (int y = 0; y < DRAW_LCD_H * scale; y++) {
        const uint32_t *row = (const uint32_t *)(const void *)(data + (size_t)y * (size_t)stride);
        for (int x = 0; x < DRAW_LCD_W * scale; x++) {
            int lx = x / scale, ly = y / scale;
            bool on = (fb[(ly / 8) * DRAW_LCD_W + lx] >> (ly % 8)) & 1;
            uint32_t want = on ? DRAW_LCD_DARK : DRAW_LCD_PANEL;
            if ((row[x] & 0xffffffu) != want)
                fail_msg("%s: pixel (%d, %d) is %06x, LCD pixel (%d, %d) wants %06x", path, x, y,
                         (unsigned)(row[x] & 0xffffffu), lx, ly, (unsigned)want);
            if (on && x % scale == 0 && y % scale == 0) lit++;
        }
    }
    cairo_surface_destroy(img);
    return lit;
}

static void test_lcd_png(void **state)
{
    (void)state;
    uint8_t fb[DRAW_LCD_W * DRAW_LCD_H / 8];
    char dir[] = "/tmp/simtest-lcd.XXXXXX", path[64], err[512];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/lcd.png", dir);
    /* a pattern no mistake in the layout survives: page 0 a checkerboard
     * (bit order), a diagonal across all 8 pages (page order), the corners
     * (edges and orientation), and one odd byte */
    memset(fb, 0, sizeof fb);
    for (int x = 0; x < DRAW_LCD_W; x++) fb[x] = (x & 1) ? 0xAA : 0x55;
    for (int i = 0; i < DRAW_LCD_H; i++) fb[(i / 8) * DRAW_LCD_W + 32 + i] |= (uint8_t)(1u << (i % 8));
    fb[7 * DRAW_LCD_W + 127] |= 0x80; /* bottom right */
    fb[7 * DRAW_LCD_W + 0] |= 0x80;   /* bottom left */
    fb[3 * DRAW_LCD_W + 100] = 0x81;
    int expect = 0;
    for (size_t i = 0; i < sizeof fb; i++) expect += __builtin_popcount(fb[i]);
    for (int scale = 1; scale <= 3; scale++) {
        assert_int_equal(draw_lcd_png(path, fb, scale, err, sizeof err), 0);
        assert_int_equal(png_matches_lcd(path, fb, scale), expect);
    }
    /* a blank LCD is all panel; a bad name leaves nothing */
    memset(fb, 0, sizeof fb);
    assert_int_equal(draw_lcd_png(path, fb, 2, err, sizeof err), 0);
    assert_int_equal(png_matches_lcd(path, fb, 2), 0);
    unlink(path);
    snprintf(path, sizeof path, "%s/lcd.svg", dir);
    assert_int_equal(draw_lcd_png(path, fb, 2, err, sizeof err), -1);
    assert_non_null(strstr(err, "lcd.svg"));
    assert_int_equal(access(path, F_OK), -1);
    assert_int_equal(rmdir(dir), 0);
}

static void test_firmware_in_the_loop(void **state)
{
    (void)state;
    static World w;
    char err[512];
    memset(&fake, 0, sizeof fake);
    world_open(&w, 0);
    sim_set_listener(w.sim, on_event, NULL);
    RadioConfig rc = radio_config_default();
    rc.uart_baud = HIL_UART_BAUD;
    Radio *radio = radio_new(&rc, err, sizeof err);
    assert_non_null(radio);
    radio_set_monitor(radio, on_monitor, NULL);
    Hil *h = hil_new(w.sim, radio, &fake_hooks, err, sizeof err);
    assert_non_null(h);
    assert_null(hil_new(w.sim, radio, &fake_hooks, err, sizeof err)); /* one firmware per process */
    SimPose p0 = sim_pose(w.sim);
    for (uint32_t t = 0; t < 12000 && !(fake.scanned && hil_idle(h) && fake.nodes_delivered); t++) {
        hil_tick(h);
        sim_step(w.sim);
        assert_int_equal(radio_step(radio, sim_time_ms(w.sim), err, sizeof err), 0);
    }
    assert_true(fake.scanned);
    /* 3 s of MVGoFoward(4) from the firmware's ramp: about 56 cm */
    double went = sim_pose(w.sim).x - p0.x;
    assert_true(went > 50 && went < 60);
    /* the right wall through GP2D12 voltage, A/D, averaging and the table */
    assert_in_range(fake.right, 44, 46);
    /* the 3-point scan stepped the simulated transducer: walls both sides
     * within a few metres, the corridor straight on */
    assert_int_equal(fake.kinds[SNR_RIGHT], SNR_WALL);
    assert_int_equal(fake.kinds[SNR_LEFT], SNR_WALL);
    assert_int_equal(fake.kinds[SNR_FORWARD], SNR_HALLWAY);
    HilStats hs;
    hil_stats(h, &hs);
    /* the forward pings while driving, then 33 for the scan.  The
     * corridor's end is out of reach, but its walls echo: the 22 of the
     * side directions, every forward ping while driving (the beam's edge
     * grazes the right wall 3.5 m ahead), and of the scan's forward
     * eleven the two whose edge still meets a wall within 10 degrees of
     * parallel near enough to be heard (0 and +3.6 degrees) */
    assert_true(hs.pings > 33 + 20);
    assert_int_equal(hs.echoes, 22 + (hs.pings - 33) + 2);
    /* the mouse through PS/2 packets: the firmware's count is the floor's */
    assert_true(hs.mouse_packets > 100);
    int64_t sim_x = sim_stats(w.sim)->mouse_x;
    assert_true(sim_x > 50 * 157);
    assert_true(fake.mx <= sim_x && fake.mx > sim_x - 200); /* a start-up's worth lost at most */
    /* SendNode went to the listener and over ASC0 and the radio */
    assert_int_equal(fake.nodes_seen, 1);
    assert_true(fake.nodes_delivered >= 1);
    assert_int_equal(hs.chip_errors, 0);
    assert_int_equal(hs.nodes_refused, 0);
    /* the LCD: the firmware's status page as a PNG, pixel for pixel; "N"
     * of NAVBOT has its left column lit */
    {
        char dir[] = "/tmp/simtest-hil.XXXXXX", path[64];
        assert_non_null(mkdtemp(dir));
        snprintf(path, sizeof path, "%s/lcd.png", dir);
        assert_int_equal(hil_write_lcd_png(h, path, err, sizeof err), 0);
        for (int y = 0; y < 7; y++) assert_true((hil_lcd(h)[0] >> y) & 1);
        assert_true(png_matches_lcd(path, hil_lcd(h), HIL_LCD_SCALE) > 200);
        unlink(path);
        rmdir(dir);
    }
    hil_free(h);
    assert_int_equal(radio_close(radio, err, sizeof err), 0);
    world_close(&w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_motor_model),
        cmocka_unit_test(test_external_body),
        cmocka_unit_test(test_lcd_png),
        cmocka_unit_test(test_firmware_in_the_loop),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
