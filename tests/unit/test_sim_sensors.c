/* Unit tests for the simulated rangefinders and sonar (src/sim/sim_ir.c,
 * sim_sonar.c) against geometry, in small worlds written here.
 *   IR (GP2D12): each of the five sensors reads its wall's distance at
 *   noise 0; the curve's noise grows with distance at noise 1 and with
 *   --ir-noise; nothing (0xFF) beyond 120 cm; the fold-back nearer than
 *   10 cm reads farther; the beam's width against a gap and a thin post
 *   (the centre ray); a dark surface is
 *   lost beyond ~47 cm and misread at noise 1; --dark darkens the world.
 *   Sonar (Polaroid 6500, beam.map): the range of a square-on wall; a
 *   target at the edge of the beam is heard and one just outside it is
 *   not; steep incidence loses the echo; hallways read where the beam's
 *   edge grazes their side walls (three widths, and off centre, against
 *   the cone's geometry), fabric ones not; an absorbing or steep nearer wall
 *   hides the face behind it (line of sight), a gap in it does not; the
 *   specular late echo; blanking and the 10 m limit; the forward mode's
 *   rate; --sonar-loss. */
#include "sim_test.h"

/* ---- IR --------------------------------------------------------------------- */

#define RX 1000.0
#define RY 1000.0

/* Wait for fresh readings of every sensor (35 ms period). */
static void settle(Sim *s) { run_ms(s, 80); }

/* A wall across the front sensor's axis, `d` cm from it (the sensor sits
 * 8 cm ahead of the centre), with the given surface. */
static TWorld *front_wall(double d, const char *surface)
{
    char text[512];
    snprintf(text, sizeof text,
             "surface dark ir=0.1 sonar=1\nsurface white ir=1 sonar=1\n"
             "line %.4f %.4f %.4f %.4f surface=%s\n",
             RX + 8 + d, RY - 200, RX + 8 + d, RY + 200, surface);
    return tworld(text);
}

static uint8_t front_reading(SimRobot *r, double d, const char *surface, double noise)
{
    TWorld *t = front_wall(d, surface);
    Sim *s = tsim(t, r, (SimPose){ RX, RY, 0 }, noise);
    settle(s);
    uint8_t v = IRGetFrontD();
    tsim_free(s);
    tworld_free(t);
    return v;
}

/* At noise 0 the reading is the distance, rounded, over the whole range. */
static void test_ir_distance(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    const double d[] = { 10.3, 12, 15.4, 20, 27.7, 30, 44.2, 60, 80.6, 99, 110, 119.4 };
    for (size_t i = 0; i < sizeof d / sizeof *d; i++) {
        uint8_t v = front_reading(r, d[i], "white", 0);
        if (fabs(v - d[i]) > 0.5 + 1e-9) fail_msg("wall at %.1f cm reads %u", d[i], v);
    }
    sim_robot_free(r);
}

/* Each of the five sensors from its mounting (robot.map) along its
 * direction, in a box around a robot turned 30 degrees. */
static void test_ir_five_sensors(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    /* In the robot's frame: front wall at x = 48, left wall at y = 28,
     * right wall at y = -38; the box is drawn in the world rotated 30
     * degrees about the robot. */
    const double h = 30 * M_PI / 180, c = cos(h), sn = sin(h);
    const double box[4][4] = { { 48, -300, 48, 300 }, { -300, 28, 48, 28 }, { -300, -38, 48, -38 }, { -300, -300, -300, 300 } };
    char text[1024] = "", line[160];
    for (int i = 0; i < 4; i++) {
        snprintf(line, sizeof line, "line %.6f %.6f %.6f %.6f\n", RX + c * box[i][0] - sn * box[i][1],
                 RY + sn * box[i][0] + c * box[i][1], RX + c * box[i][2] - sn * box[i][3], RY + sn * box[i][2] + c * box[i][3]);
        strcat(text, line);
    }
    TWorld *t = tworld(text);
    Sim *s = tsim(t, r, (SimPose){ RX, RY, 30 }, 0);
    settle(s);
    assert_int_equal(IRGetFrontD(), 40);                             /* from x = 8 */
    assert_int_equal(IRGetLFrontD(), (int)round(40 / cos(M_PI / 12))); /* (8, 3) at +15: 41.4 */
    assert_int_equal(IRGetRFrontD(), (int)round(40 / cos(M_PI / 12))); /* (8, -3) at -15 */
    assert_int_equal(IRGetLeftD(), 25);                              /* from y = 3 */
    assert_int_equal(IRGetRightD(), 35);                             /* from y = -3 */
    /* and where the beams hit, for frames */
    double x0, y0, x1, y1;
    assert_true(sim_ir_ray(s, RP_IR_FRONT, &x0, &y0, &x1, &y1));
    assert_near(x0, RX + c * 8, 1e-9);
    assert_near(y0, RY + sn * 8, 1e-9);
    assert_near(hypot(x1 - x0, y1 - y0), 40, 1e-6);
    tsim_free(s);
    tworld_free(t);
    sim_robot_free(r);
}

/* Nothing seen, or seen beyond 120 cm: IR_NONE. */
static void test_ir_beyond_range(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    assert_int_equal(front_reading(r, 119.4, "white", 0), 119);
    assert_int_equal(front_reading(r, 121, "white", 0), IR_NONE);
    assert_int_equal(front_reading(r, 140, "white", 0), IR_NONE);
    assert_int_equal(front_reading(r, 400, "white", 0), IR_NONE);
    /* noise does not bring a far wall into range */
    for (int i = 0; i < 5; i++) assert_int_equal(front_reading(r, 135, "white", 1), IR_NONE);
    sim_robot_free(r);
}

/* Nearer than 10 cm the GP2D12's output falls again, and the firmware's
 * table (the monotonic part) reads it as a farther wall: from the curve,
 * 8 cm reads 10, 5 cm reads 15 and 3 cm reads 27.  robot.map mounts every
 * sensor 10 cm inside the bumper so this cannot happen; a sensor mounted
 * 2 cm behind the bumper shows it. */
static void test_ir_fold_back(void **state)
{
    (void)state;
    const char *edit[] = { "ir front ", "ir front 16 0 0 min=10 max=120 period=35 width=1 noise=12" };
    SimRobot *r = trobot_edit(edit, 1);
    const struct {
        double d;
        int reads;
    } cases[] = { { 3, 27 }, { 5, 15 }, { 8, 10 }, { 10, 10 }, { 12, 12 } };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        uint8_t v = front_reading(r, cases[i].d + 8, "white", 0); /* front_reading measures from x = 8 */
        if (v != cases[i].reads) fail_msg("wall %.0f cm from the sensor reads %u, not %d", cases[i].d, v, cases[i].reads);
    }
    sim_robot_free(r);
}

/* Statistics of n readings of the front sensor. */
static void ir_stats(SimRobot *r, double d, const char *surface, const SimOptions *o, int n, double *mean, double *sd,
                     double *wrong)
{
    TWorld *t = front_wall(d, surface);
    Sim *s = tsim_opt(t, r, (SimPose){ RX, RY, 0 }, o);
    double sum = 0, sum2 = 0;
    int bad = 0, got = 0;
    for (int i = 0; i < n; i++) {
        run_ms(s, 35);
        uint8_t v = IRGetFrontD();
        if (v == IR_NONE || fabs(v - d) > 5) {
            bad++;
            continue;
        }
        sum += v, sum2 += v * (double)v, got++;
    }
    *mean = got ? sum / got : 0;
    *sd = got > 1 ? sqrt(fmax(0, (sum2 - sum * sum / got) / (got - 1))) : 0;
    *wrong = (double)bad / n;
    tsim_free(s);
    tworld_free(t);
}

/* At noise 1 the noise is on the voltage, so it grows with distance as the
 * curve flattens; --ir-noise scales it (0: exact).  At 80 cm about 3.7% of
 * the readings are more than 5 cm off (the mean over 80 seeds): 1000 of
 * them put the share's standard error at 0.6 points, clear of the 5% bound
 * (200 left it at 1.3, and one seed in five over the bound). */
static void test_ir_noise(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    SimOptions o = sim_options_default();
    double m30, sd30, w30, m80, sd80, w80;
    ir_stats(r, 30, "white", &o, 200, &m30, &sd30, &w30);
    ir_stats(r, 80, "white", &o, 1000, &m80, &sd80, &w80);
    assert_near(m30, 30, 0.5);
    assert_near(m80, 80, 1.0);
    assert_true(w30 == 0);
    assert_true(w80 < 0.05);
    assert_true(sd30 < 1.0);
    assert_true(sd80 > 1.0 && sd80 < 4.0);
    assert_true(sd80 > 2.5 * sd30);
    double m, sd, w;
    o.ir_noise = 0;
    ir_stats(r, 80.2, "white", &o, 50, &m, &sd, &w);
    assert_near(m, 80, 1e-9);
    assert_near(sd, 0, 1e-9);
    o.ir_noise = 2;
    ir_stats(r, 80, "white", &o, 200, &m, &sd, &w);
    assert_true(sd > 1.5 * sd80 || w > w80 + 0.05);
    sim_robot_free(r);
}

/* The beam is 1 cm wide: a gap wider than it shows the wall behind, a
 * narrower one does not. */
static void test_ir_beam_width(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    const double gaps[] = { 2.0, 0.6 };
    const int reads[] = { 80, 30 };
    for (int i = 0; i < 2; i++) {
        char text[512];
        double x = RX + 8 + 30, g = gaps[i] / 2;
        snprintf(text, sizeof text, "line %g %g %g %g\nline %g %g %g %g\nline %g %g %g %g\n", x, RY - 100, x, RY - g, x, RY + g,
                 x, RY + 100, RX + 88, RY - 100, RX + 88, RY + 100);
        TWorld *t = tworld(text);
        Sim *s = tsim(t, r, (SimPose){ RX, RY, 0 }, 0);
        settle(s);
        assert_int_equal(IRGetFrontD(), reads[i]);
        tsim_free(s);
        tworld_free(t);
    }
    sim_robot_free(r);
}

/* A post thinner than the beam (0.6 cm) 30 cm ahead, a wall at 80: on
 * the axis (between the two edges) it is seen by the centre ray; 0.75 cm
 * off the axis it still overlaps the beam's edge and is seen; 1.5 cm off
 * it lies outside the beam and the wall behind is read. */
static void test_ir_thin_post(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    const double off[] = { 0, 0.75, -0.75, 1.5 };
    const int reads[] = { 30, 30, 30, 80 };
    for (int i = 0; i < 4; i++) {
        char text[512];
        double x = RX + 8 + 30, y = RY + off[i];
        snprintf(text, sizeof text, "rect %g %g %g %g\nline %g %g %g %g\n", x, y - 0.3, 0.6, 0.6, RX + 88, RY - 100,
                 RX + 88, RY + 100);
        TWorld *t = tworld(text);
        Sim *s = tsim(t, r, (SimPose){ RX, RY, 0 }, 0);
        settle(s);
        if (IRGetFrontD() != reads[i]) fail_msg("post %.2f cm off the axis: %u, want %d", off[i], IRGetFrontD(), reads[i]);
        tsim_free(s);
        tworld_free(t);
    }
    sim_robot_free(r);
}

/* A dark surface (ir=0.1, the thesis's black cabinets) is seen only to
 * 150 x sqrt(0.1) = 47 cm; at noise 1 a share of its readings are wrong
 * (anywhere in 10..80 cm) where a white wall's never are. */
static void test_ir_dark(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    assert_int_equal(front_reading(r, 30, "dark", 0), 30);
    assert_int_equal(front_reading(r, 45, "dark", 0), 45);
    assert_int_equal(front_reading(r, 50, "dark", 0), IR_NONE);
    assert_int_equal(front_reading(r, 60, "dark", 0), IR_NONE);
    assert_int_equal(front_reading(r, 60, "white", 0), 60);
    SimOptions o = sim_options_default();
    double m, sd, wrong_dark, wrong_white;
    ir_stats(r, 30, "dark", &o, 400, &m, &sd, &wrong_dark);
    ir_stats(r, 30, "white", &o, 400, &m, &sd, &wrong_white);
    /* 0.25 x (0.3 - 0.1) / 0.3 = 1/6 of the readings are random, and 84% of
     * those land more than 5 cm off */
    assert_true(wrong_dark > 0.07 && wrong_dark < 0.25);
    assert_true(wrong_white == 0);
    /* --dark 1 makes every surface dark: the white wall at 60 cm is lost */
    TWorld *t = front_wall(60, "white");
    o.noise = 0;
    o.dark = 1;
    Sim *s = tsim_opt(t, r, (SimPose){ RX, RY, 0 }, &o);
    settle(s);
    assert_int_equal(IRGetFrontD(), IR_NONE);
    tsim_free(s);
    tworld_free(t);
    sim_robot_free(r);
}

/* Every sensor reads every 35 ms. */
static void test_ir_period(void **state)
{
    (void)state;
    SimRobot *r = trobot();
    TWorld *t = front_wall(50, "white");
    Sim *s = tsim(t, r, (SimPose){ RX, RY, 0 }, 0);
    run_ms(s, 3500);
    assert_int_equal(sim_stats(s)->ir_readings, 5 * 100);
    tsim_free(s);
    tworld_free(t);
    sim_robot_free(r);
}

/* ---- sonar ------------------------------------------------------------------- */

/* The sonar tests probe from (SX, SY) along +x, with the robot parked out
 * of the way.  beam.map: the beam is 4 cm wide at the transducer and
 * widens to +-133.6 cm at 10 m. */
#define SX 3000.0
#define SY 3000.0
static double beam_half_width(double x) { return 2 + x * (133.6 - 2) / 1000; }

/* One noise-free ping from (SX, SY) along `dir` in the world `text`. */
static double probe(TRobotFix *f, const char *text, double dir)
{
    char all[4096];
    snprintf(all, sizeof all, "surface curtain ir=1 sonar=0\n%s", text);
    TWorld *t = tworld(all);
    Sim *s = tsim(t, f->r, (SimPose){ 200, 200, 0 }, 0);
    double r = sim_sonar_probe(s, SX, SY, dir);
    tsim_free(s);
    tworld_free(t);
    return r;
}

/* A wall square-on reads its distance, rounded; in every direction. */
static void test_sonar_square_on(void **state)
{
    TRobotFix *f = *state;
    const double d[] = { 20, 57.4, 150, 400, 930 };
    for (size_t i = 0; i < sizeof d / sizeof *d; i++) {
        for (int a = 0; a < 360; a += 45) {
            double c = cos(a * M_PI / 180), sn = sin(a * M_PI / 180);
            char text[256];
            double wx = SX + c * d[i], wy = SY + sn * d[i];
            snprintf(text, sizeof text, "line %.6f %.6f %.6f %.6f\n", wx + sn * 300, wy - c * 300, wx - sn * 300, wy + c * 300);
            double r = probe(f, text, a);
            if (fabs(r - round(d[i])) > 1e-9) fail_msg("wall at %.1f in direction %d reads %.1f", d[i], a, r);
        }
    }
}

/* A 20 cm face across the axis, with its outer end 0.5 cm inside the
 * beam's edge, is heard; moved so that its inner end is 0.5 cm outside,
 * it is not; on either side, near and far. */
static void test_sonar_beam_edge(void **state)
{
    TRobotFix *f = *state;
    const double ranges[] = { 100, 400, 700 };
    for (size_t i = 0; i < 3; i++) {
        double x = SX + ranges[i], e = beam_half_width(ranges[i]);
        for (int side = -1; side <= 1; side += 2) {
            char in[256], out[256];
            snprintf(in, sizeof in, "line %.6f %.6f %.6f %.6f\n", x, SY + side * (e - 20.5), x, SY + side * (e - 0.5));
            snprintf(out, sizeof out, "line %.6f %.6f %.6f %.6f\n", x, SY + side * (e + 0.5), x, SY + side * (e + 20.5));
            double r_in = probe(f, in, 0), r_out = probe(f, out, 0);
            double want = hypot(ranges[i], e - 20.5);
            if (fabs(r_in - want) > 1) fail_msg("face inside the edge at %.0f cm: %.1f, want %.1f", ranges[i], r_in, want);
            if (r_out != 0) fail_msg("face outside the edge at %.0f cm heard at %.1f", ranges[i], r_out);
        }
    }
    /* the same face turned with the beam: heard when the beam turns to it,
     * not when the beam is turned away by more than its half angle */
    char text[256];
    snprintf(text, sizeof text, "line %.6f %.6f %.6f %.6f\n", SX + 400, SY - 10, SX + 400, SY + 10);
    assert_near(probe(f, text, 0), 400, 1e-9);
    assert_true(probe(f, text, 6) > 0);
    assert_near(probe(f, text, 12), 0, 0);
    assert_near(probe(f, text, -12), 0, 0);
}

/* A long wall 200 cm ahead tilted by `tilt` degrees: near square-on it
 * echoes from the nearest point the beam covers, steep it is a mirror. */
static void test_sonar_incidence(void **state)
{
    TRobotFix *f = *state;
    const double echo[] = { 0, 5, -5, 10, 15, -15 }, mirror[] = { 35, -35, 45, 60, 75 };
    for (size_t i = 0; i < sizeof echo / sizeof *echo + sizeof mirror / sizeof *mirror; i++) {
        bool heard = i < sizeof echo / sizeof *echo;
        double tilt = heard ? echo[i] : mirror[i - sizeof echo / sizeof *echo];
        double a = tilt * M_PI / 180, dx = -sin(a), dy = cos(a);
        char text[256];
        snprintf(text, sizeof text, "line %.6f %.6f %.6f %.6f\n", SX + 200 - 700 * dx, SY - 700 * dy, SX + 200 + 700 * dx,
                 SY + 700 * dy);
        double r = probe(f, text, 0), perp = 200 * cos(a);
        if (heard && !(r >= round(perp) && r <= 200 / cos(a) + 1))
            fail_msg("tilt %.0f: %.1f, want %.1f..%.1f", tilt, r, perp, 200 / cos(a));
        if (!heard && r != 0) fail_msg("tilt %.0f: heard at %.1f", tilt, r);
    }
}

/* Down a hallway the side walls run along the beam, and its edge meets
 * them at grazing incidence (7.5 degrees for a wall parallel to the axis):
 * they echo weakly from where the cone meets them, so a 30 m hallway
 * reads that distance, not nothing.  The beam's half-width is
 * 2 + 0.1316 x cm (beam.map), so a hallway of width W, probed from its
 * middle, reads hypot(x, W/2) with x = (W/2 - 2) / 0.1316: 368 cm for
 * 1 m, 483 for 1.3 m (vansco's), 600 for 1.6 m; 35 cm from one wall of
 * the 1.3 m one, the near wall's 253.  Fabric walls (sonar 0.5) are too
 * weak to answer so; and a wall converging on the axis by 12 degrees, met
 * by the edge at 19.5, is a mirror again, while one converging by 2
 * degrees (9.5 at the edge) is heard. */
static void test_sonar_hallway(void **state)
{
    TRobotFix *f = *state;
    const double widths[] = { 100, 130, 160 };
    const double slope = (133.6 - 2) / 1000;
    for (size_t i = 0; i < 3; i++) {
        double h = widths[i] / 2, x = (h - 2) / slope, want = hypot(x, h);
        char text[256];
        snprintf(text, sizeof text, "line %g %g %g %g\nline %g %g %g %g\n", SX - 100, SY - h, SX + 3000, SY - h, SX - 100,
                 SY + h, SX + 3000, SY + h);
        double r = probe(f, text, 0);
        if (fabs(r - want) > 1.5) fail_msg("%.0f cm hallway reads %.1f, want %.1f", widths[i], r, want);
    }
    char text[512];
    /* off centre: 35 cm from the right wall, 95 from the left */
    snprintf(text, sizeof text, "line %g %g %g %g\nline %g %g %g %g\n", SX - 100, SY - 35, SX + 3000, SY - 35, SX - 100,
             SY + 95, SX + 3000, SY + 95);
    double r = probe(f, text, 0), want = hypot(33 / slope, 35);
    if (fabs(r - want) > 1.5) fail_msg("35 cm off the wall reads %.1f, want %.1f", r, want);
    /* the same hallway lined with fabric: nothing */
    snprintf(text, sizeof text, "surface fabric sonar=0.5\nline %g %g %g %g surface=fabric\nline %g %g %g %g surface=fabric\n",
             SX - 100, SY - 65, SX + 3000, SY - 65, SX - 100, SY + 65, SX + 3000, SY + 65);
    assert_near(probe(f, text, 0), 0, 0);
    /* a single wall converging on the axis from 80 cm to the left */
    const struct {
        double deg;
        bool heard;
    } conv[] = { { 2, true }, { 12, false } };
    for (size_t i = 0; i < 2; i++) {
        double a = conv[i].deg * M_PI / 180;
        snprintf(text, sizeof text, "line %g %g %g %g\n", SX, SY + 80, SX + 2000 * cos(a), SY + 80 - 2000 * sin(a));
        r = probe(f, text, 0);
        if (conv[i].heard != (r > 0)) fail_msg("wall converging by %.0f degrees reads %.1f", conv[i].deg, r);
        if (conv[i].heard) {
            /* where the edge ray at 7.5 degrees meets it */
            double e = 7.5 * M_PI / 180, t = (80 - 2) / (sin(e) + cos(e) * tan(a));
            if (fabs(r - t) > 15) fail_msg("wall converging by %.0f degrees reads %.1f, want about %.1f", conv[i].deg, r, t);
        }
    }
}

/* Line of sight: a face behind a nearer wall that returns nothing itself
 * (an absorbing curtain square-on, or a steep mirror) is hidden; a gap in
 * the curtain lets it be heard. */
static void test_sonar_line_of_sight(void **state)
{
    TRobotFix *f = *state;
    char face[128], text[512];
    snprintf(face, sizeof face, "line %g %g %g %g\n", SX + 300, SY - 100, SX + 300, SY + 100);
    assert_near(probe(f, face, 0), 300, 1e-9);
    /* the curtain alone is silent */
    snprintf(text, sizeof text, "line %g %g %g %g surface=curtain\n", SX + 150, SY - 150, SX + 150, SY + 150);
    assert_near(probe(f, text, 0), 0, 0);
    /* in front of the face it hides it */
    snprintf(text, sizeof text, "%sline %g %g %g %g surface=curtain\n", face, SX + 150, SY - 150, SX + 150, SY + 150);
    assert_near(probe(f, text, 0), 0, 0);
    /* with a 60 cm gap on the axis it does not */
    snprintf(text, sizeof text, "%sline %g %g %g %g surface=curtain\nline %g %g %g %g surface=curtain\n", face, SX + 150,
             SY - 150, SX + 150, SY - 30, SX + 150, SY + 30, SX + 150, SY + 150);
    assert_near(probe(f, text, 0), 300, 1e-9);
    /* a steep wall (45 degrees, a mirror) in front hides it too; its
     * reflection goes sideways into nothing */
    snprintf(text, sizeof text, "%sline %g %g %g %g\n", face, SX + 150 - 400, SY - 400, SX + 150 + 120, SY + 120);
    assert_near(probe(f, text, 0), 0, 0);
}

/* A mirror-like wall on the axis bounces the sound to a wall that faces
 * it: a late echo at the length of both legs. */
static void test_sonar_late_echo(void **state)
{
    TRobotFix *f = *state;
    char text[512];
    /* the 45-degree mirror through (SX+200, SY) sends the sound north, to
     * a wall 100 cm above the bounce that the beam itself does not cover */
    snprintf(text, sizeof text, "line %g %g %g %g\nline %g %g %g %g\n", SX + 100, SY - 100, SX + 300, SY + 100, SX + 150,
             SY + 100, SX + 250, SY + 100);
    assert_near(probe(f, text, 0), 300, 1e-9);
    /* without the second wall: nothing */
    snprintf(text, sizeof text, "line %g %g %g %g\n", SX + 100, SY - 100, SX + 300, SY + 100);
    assert_near(probe(f, text, 0), 0, 0);
}

/* More echoes than the sonar decides at once (its chunk of 128): 70 short
 * posts near the beam's edge give 140 that might be strong enough (their
 * ends; their faces are too small) but are not, so far off the axis; the
 * wall behind them on the axis must still be the reading, whether its
 * echoes come before the posts' or after them. */
static void test_sonar_many_echoes(void **state)
{
    TRobotFix *f = *state;
    char posts[4096] = "", wall[128], text[4096];
    size_t n = 0;
    for (int i = 0; i < 70; i++) {
        double x = 200 + 2 * i, y = (i % 2 ? 0.8 : -0.8) * beam_half_width(x);
        n += (size_t)snprintf(posts + n, sizeof posts - n, "line %g %g %g %g\n", SX + x, SY + y, SX + x, SY + y + (y > 0 ? 1.5 : -1.5));
    }
    snprintf(wall, sizeof wall, "line %g %g %g %g\n", SX + 400, SY - 50, SX + 400, SY + 10);
    snprintf(text, sizeof text, "%s%s", posts, wall);
    assert_near(probe(f, text, 0), 400, 1e-9);
    snprintf(text, sizeof text, "%s%s", wall, posts);
    assert_near(probe(f, text, 0), 400, 1e-9);
    /* the posts alone are silent */
    assert_near(probe(f, posts, 0), 0, 0);
}

/* Blanking (nothing nearer than 15 cm is heard) and the 10 m limit. */
static void test_sonar_limits(void **state)
{
    TRobotFix *f = *state;
    const struct {
        double d, reads;
    } cases[] = { { 12, 0 }, { 16, 16 }, { 990, 990 }, { 1010, 0 } };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char text[256];
        snprintf(text, sizeof text, "line %g %g %g %g\n", SX + cases[i].d, SY - 500, SX + cases[i].d, SY + 500);
        double r = probe(f, text, 0);
        if (r != cases[i].reads) fail_msg("wall at %.0f cm reads %.1f, not %.0f", cases[i].d, r, cases[i].reads);
    }
}

/* Forward mode through the API: a reading at most 10 times a second, the
 * transducer 10 cm ahead of the centre; --sonar-loss 1 loses every echo. */
static void test_sonar_forward_api(void **state)
{
    TRobotFix *f = *state;
    char text[128];
    snprintf(text, sizeof text, "line %g %g %g %g\n", RX + 210, RY - 200, RX + 210, RY + 200);
    TWorld *t = tworld(text);
    Sim *s = tsim(t, f->r, (SimPose){ RX, RY, 0 }, 0);
    int16_t d = 0;
    assert_false(SNRIsBlocking());
    run_ms(s, 150);
    assert_true(SNRGetFowardDistance(&d));
    assert_int_equal(d, 200);
    run_ms(s, 850);
    assert_true(sim_stats(s)->sonar_pings >= 9 && sim_stats(s)->sonar_pings <= 10);
    double x, y, dir, range;
    assert_true(sim_sonar_last(s, &x, &y, &dir, &range));
    assert_near(x, RX + 10, 1e-9);
    assert_near(range, 200, 1e-9);
    tsim_free(s);
    SimOptions o = sim_options_default();
    o.noise = 0;
    o.sonar_loss = 1;
    s = tsim_opt(t, f->r, (SimPose){ RX, RY, 0 }, &o);
    run_ms(s, 1000);
    assert_false(SNRGetFowardDistance(&d));
    tsim_free(s);
    tworld_free(t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ir_distance),         cmocka_unit_test(test_ir_five_sensors),
        cmocka_unit_test(test_ir_beyond_range),     cmocka_unit_test(test_ir_fold_back),
        cmocka_unit_test(test_ir_noise),            cmocka_unit_test(test_ir_beam_width), cmocka_unit_test(test_ir_thin_post),
        cmocka_unit_test(test_ir_dark),             cmocka_unit_test(test_ir_period),
        cmocka_unit_test(test_sonar_square_on),     cmocka_unit_test(test_sonar_beam_edge),
        cmocka_unit_test(test_sonar_incidence),     cmocka_unit_test(test_sonar_line_of_sight),
        cmocka_unit_test(test_sonar_late_echo),     cmocka_unit_test(test_sonar_limits),
        cmocka_unit_test(test_sonar_many_echoes),
        cmocka_unit_test(test_sonar_forward_api),  cmocka_unit_test(test_sonar_hallway),
    };
    return cmocka_run_group_tests(tests, trobot_setup, trobot_teardown);
}
