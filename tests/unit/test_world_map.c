/* Unit tests for the text line map language (src/sim/world/map_parse.c,
 * scene.c, depth.c, map_write.c): every statement, every error,
 * frames and copies, arcs, add-depth, snapping and the flatten round trip. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sim/world/map.h"

#ifndef NAVBOT_MAPS
#define NAVBOT_MAPS "maps" /* tests run from the repository root */
#endif

static MapWorld parse_ok(const char *text)
{
    MapWorld w;
    char err[MAP_ERR_MAX] = "";
    int rc = map_parse_string(text, "t.map", &w, err, sizeof err);
    if (rc != 0) fail_msg("unexpected error: %s", err);
    return w;
}

/* Parse expecting an error whose text contains `want`. */
static void parse_err(const char *text, const char *want)
{
    MapWorld w;
    char err[MAP_ERR_MAX] = "";
    int rc = map_parse_string(text, "t.map", &w, err, sizeof err);
    if (rc == 0) {
        map_world_free(&w);
        fail_msg("no error for: %s", text);
    }
    if (strstr(err, want) == NULL) fail_msg("error '%s' does not mention '%s'", err, want);
    assert_int_equal(w.nseg, 0);
    assert_null(w.segs);
}

/* Is there a segment from (a) to (b), in either direction, within 1e-9? */
static bool has_seg(const MapWorld *w, double x1, double y1, double x2, double y2)
{
    for (size_t i = 0; i < w->nseg; i++) {
        const MapSeg *s = &w->segs[i];
        double e = 1e-9;
        if (fabs(s->x1 - x1) < e && fabs(s->y1 - y1) < e && fabs(s->x2 - x2) < e && fabs(s->y2 - y2) < e)
            return true;
        if (fabs(s->x1 - x2) < e && fabs(s->y1 - y2) < e && fabs(s->x2 - x1) < e && fabs(s->y2 - y1) < e)
            return true;
    }
    return false;
}

static void test_line_poly_rect(void **state)
{
    (void)state;
    MapWorld w = parse_ok("# comment\n"
                          "line 10 20 30 40   # trailing comment\n"
                          "poly 0 0 10 0 10 10\n"
                          "poly 100 100 200 100 200 200 closed\n"
                          "rect 500 500 100 50\n");
    assert_int_equal(w.nseg, 1 + 2 + 3 + 4);
    assert_true(has_seg(&w, 10, 20, 30, 40));
    assert_true(has_seg(&w, 10, 0, 10, 10));
    assert_true(has_seg(&w, 200, 200, 100, 100)); /* the closing line */
    assert_true(has_seg(&w, 500, 550, 500, 500));
    assert_true(has_seg(&w, 600, 500, 600, 550));
    assert_int_equal(w.segs[0].line, 2);
    assert_int_equal(w.segs[0].surface, 0);
    assert_float_equal(w.segs[0].height, 100, 0);
    map_world_free(&w);
}

static void test_surfaces(void **state)
{
    (void)state;
    MapWorld w = parse_ok("surface black ir=0.08 sonar=0.9 color=#202020 height=70\n"
                          "surface default ir=0.5\n"
                          "line 0 0 10 0 surface=black\n"
                          "line 0 0 10 0 surface=black height=33\n"
                          "line 0 0 0 10\n");
    int b = map_surface_find(&w, "black");
    assert_true(b > 0);
    assert_float_equal(w.surfaces[b].ir, 0.08, 1e-12);
    assert_float_equal(w.surfaces[b].sonar, 0.9, 1e-12);
    assert_int_equal(w.surfaces[b].color, 0x202020);
    assert_int_equal(w.segs[0].surface, b);
    assert_float_equal(w.segs[0].height, 70, 0);  /* the surface's height */
    assert_float_equal(w.segs[1].height, 33, 0);  /* the line's own */
    assert_float_equal(w.surfaces[0].ir, 0.5, 0); /* default redefined */
    assert_int_equal(w.segs[2].surface, 0);
    map_world_free(&w);
}

static void test_arc(void **state)
{
    (void)state;
    MapWorld w = parse_ok("arc 1000 1000 100 0 90 segments=3\narc 2000 2000 50 0 0\narc 0 0 10 350 10\n");
    assert_int_equal(w.nseg, 3 + 36 + 2);
    assert_true(has_seg(&w, 1100, 1000, 1000 + 100 * cos(M_PI / 6), 1000 + 100 * sin(M_PI / 6)));
    /* every point on the arc's radius */
    for (size_t i = 0; i < 3; i++) {
        assert_float_equal(hypot(w.segs[i].x1 - 1000, w.segs[i].y1 - 1000), 100, 1e-9);
        assert_float_equal(hypot(w.segs[i].x2 - 1000, w.segs[i].y2 - 1000), 100, 1e-9);
    }
    /* the last piece ends at 90 degrees */
    assert_float_equal(w.segs[2].x2, 1000, 1e-9);
    assert_float_equal(w.segs[2].y2, 1100, 1e-9);
    /* 350 -> 10 crosses zero counter-clockwise: 20 degrees in 2 pieces */
    assert_float_equal(w.segs[40].y2, 10 * sin(10 * M_PI / 180), 1e-9);
    assert_int_equal(w.ngroup, 1); /* arcs are anonymous */
    map_world_free(&w);
}

static void test_group_frames(void **state)
{
    (void)state;
    MapWorld w = parse_ok("group g at 1000 500 rotate 90 {\n"
                          "  line 0 0 100 0\n"
                          "  group inner at 100 0 rotate 90 { line 0 0 10 0 }\n"
                          "}\n");
    assert_int_equal(w.nseg, 2);
    assert_true(has_seg(&w, 1000, 500, 1000, 600));
    /* inner: at (100,0) in g = (1000,600); rotated 180 in total */
    assert_true(has_seg(&w, 1000, 600, 990, 600));
    assert_int_equal(w.ngroup, 3);
    assert_string_equal(w.groups[w.segs[1].group], "inner");
    map_world_free(&w);
}

static void test_define_use(void **state)
{
    (void)state;
    MapWorld w = parse_ok("define desk { rect 0 0 80 40 }\n"
                          "use desk at 100 100\n"
                          "use desk as d2 at 500 100 rotate 90\n");
    assert_int_equal(w.nseg, 8); /* the template itself is placed nowhere */
    assert_true(has_seg(&w, 100, 100, 180, 100));
    assert_true(has_seg(&w, 500, 100, 500, 180));
    assert_true(has_seg(&w, 500, 180, 460, 180));
    map_world_free(&w);
}

static void test_copy_is_deep(void **state)
{
    (void)state;
    MapWorld w = parse_ok("group a at 1000 1000 { line 0 0 10 0  }\n"
                          "group b at 2000 2000 { group c { line 0 0 0 10 } }\n"
                          "use a as a2 at 3000 1000\n"
                          "use b as b2 at 3000 3000\n"
                          "move a 0 100\n"
                          "move b2.c 5 0\n");
    assert_true(has_seg(&w, 1000, 1100, 1010, 1100)); /* moved original */
    assert_true(has_seg(&w, 3000, 1000, 3010, 1000)); /* the copy stayed */
    assert_true(has_seg(&w, 2000, 2000, 2000, 2010)); /* b.c untouched */
    assert_true(has_seg(&w, 3005, 3000, 3005, 3010)); /* b2's child moved */
    map_world_free(&w);
}

static void test_use_defaults_and_autonames(void **state)
{
    (void)state;
    MapWorld w = parse_ok("group a at 1000 1000 rotate 90 { line 0 0 10 0 }\n"
                          "use a\nuse a\n"
                          "use a rotate 0\n");
    /* a copy without 'at' lands on the original, with its rotation */
    assert_int_equal(w.nseg, 4);
    assert_true(has_seg(&w, 1000, 1000, 1000, 1010));
    assert_true(has_seg(&w, 1000, 1000, 1010, 1000));
    bool seen1 = false, seen2 = false;
    for (size_t i = 0; i < w.ngroup; i++) {
        seen1 |= strcmp(w.groups[i], "a#1") == 0;
        seen2 |= strcmp(w.groups[i], "a#2") == 0;
    }
    assert_true(seen1 && seen2);
    map_world_free(&w);
}

static void test_move_rotate(void **state)
{
    (void)state;
    MapWorld w = parse_ok("group a at 1000 1000 { line 0 0 100 0 }\n"
                          "rotate a 90\n"
                          "group b { line 1000 2000 1100 2000 }\n"
                          "rotate b 180 about 1000 2000\n"
                          "group p at 5000 5000 rotate 90 { group q { line 0 0 10 0 } }\n"
                          "move q 100 0\n");
    assert_true(has_seg(&w, 1000, 1000, 1000, 1100));
    assert_true(has_seg(&w, 1000, 2000, 900, 2000));
    /* move is in world directions even inside a rotated parent */
    assert_true(has_seg(&w, 5100, 5000, 5100, 5010));
    map_world_free(&w);
}

static void test_ungroup_delete(void **state)
{
    (void)state;
    MapWorld w = parse_ok("group a at 1000 1000 rotate 90 {\nline 0 0 10 0\ngroup b { line 0 0 0 10 }\n}\n"
                          "ungroup a\n"
                          "move b 1 0\n"
                          "group gone { line 5 5 6 6 }\n"
                          "delete gone\n"
                          "group gone { line 7 7 8 8 }\n");
    assert_int_equal(w.nseg, 3);
    assert_true(has_seg(&w, 1000, 1000, 1000, 1010));
    assert_true(has_seg(&w, 1001, 1000, 991, 1000));
    assert_true(has_seg(&w, 7, 7, 8, 8));
    for (size_t i = 0; i < w.ngroup; i++) assert_string_not_equal(w.groups[i], "a");
    map_world_free(&w);
}

static void test_snap(void **state)
{
    (void)state;
    MapWorld w = parse_ok("snap grid 10\nline 12 17 33 48\nsnap off\nline 12 17 33 48\n"
                          "snap endpoint 3\nline 100 100 200 100\nline 201 102 300 300\n");
    assert_true(has_seg(&w, 10, 20, 30, 50));
    assert_true(has_seg(&w, 12, 17, 33, 48));
    assert_true(has_seg(&w, 200, 100, 300, 300)); /* joined onto the earlier end */
    map_world_free(&w);
}

static void test_depth_rect(void **state)
{
    (void)state;
    MapWorld w = parse_ok("group r { rect 1000 1000 100 100 }\ndepth r 10 out height=50\n");
    /* original square, offset square 120 wide, 8 roof triangles */
    assert_int_equal(w.nseg, 8);
    assert_int_equal(w.ntri, 8);
    assert_true(has_seg(&w, 1000, 1000, 1100, 1000));
    assert_true(has_seg(&w, 990, 990, 1110, 990));
    assert_true(has_seg(&w, 1110, 1110, 990, 1110));
    double area = 0;
    for (size_t i = 0; i < w.ntri; i++) {
        const MapTri *t = &w.tris[i];
        area += fabs((t->x[1] - t->x[0]) * (t->y[2] - t->y[0]) - (t->x[2] - t->x[0]) * (t->y[1] - t->y[0])) / 2;
        assert_float_equal(t->height, 50, 0);
    }
    assert_float_equal(area, 120.0 * 120 - 100.0 * 100, 1e-6); /* the roof covers the wall exactly */
    map_world_free(&w);

    w = parse_ok("group r { rect 1000 1000 100 100 }\ndepth r 10 in\n");
    assert_true(has_seg(&w, 1010, 1010, 1090, 1010));
    map_world_free(&w);
}

static void test_depth_open_chain(void **state)
{
    (void)state;
    /* an L drawn left to right then up: 'in' thickens to the left */
    MapWorld w = parse_ok("group l { poly 1000 1000 1100 1000 1100 1100 }\ndepth l 5 in\n");
    /* 2 originals + 2 offsets + 2 caps */
    assert_int_equal(w.nseg, 6);
    assert_true(has_seg(&w, 1000, 1005, 1095, 1005));
    assert_true(has_seg(&w, 1095, 1005, 1095, 1100));
    assert_true(has_seg(&w, 1000, 1000, 1000, 1005));
    assert_int_equal(w.ntri, 4);
    map_world_free(&w);
}

static void test_include(void **state)
{
    (void)state;
    char dir[] = "/tmp/navbot-mapXXXXXX";
    assert_non_null(mkdtemp(dir));
    char inc[256], top[256];
    snprintf(inc, sizeof inc, "%s/lib.map", dir);
    snprintf(top, sizeof top, "%s/top.map", dir);
    FILE *f = fopen(inc, "w");
    fputs("surface glass ir=0.2\ndefine box { rect 0 0 10 10 surface=glass }\n", f);
    fclose(f);
    f = fopen(top, "w");
    fputs("include lib.map\nuse box at 1000 1000\n", f);
    fclose(f);
    MapWorld w;
    char err[MAP_ERR_MAX];
    assert_int_equal(map_load(top, &w, err, sizeof err), 0);
    assert_int_equal(w.nseg, 4);
    assert_string_equal(w.surfaces[w.segs[0].surface].name, "glass");
    map_world_free(&w);
    f = fopen(inc, "w");
    fputs("line 0 0 1 1\nbogus 1 2\n", f);
    fclose(f);
    assert_int_equal(map_load(top, &w, err, sizeof err), -1);
    assert_non_null(strstr(err, "lib.map:2: unknown statement"));
    unlink(inc);
    unlink(top);
    rmdir(dir);
}

static void test_robot_statements(void **state)
{
    (void)state;
    MapWorld w = parse_ok("robot 300 400 90\n"
                          "drive track=20 tick=1.5\n"
                          "ir front 8 0 0 max=100\nir left 0 3 90\n"
                          "sonar 10 0 0 beam=beam.map rate=5\n"
                          "bump frontleft 18 13 18 0\nbump rearright -18 0 -18 -13\n"
                          "mouse 14 0 maxspeed=20\n");
    assert_true(w.has_robot);
    assert_float_equal(w.robot_heading, 90, 0);
    const MapRobotModel *m = &w.model;
    assert_true(m->present);
    assert_float_equal(m->drive.track, 20, 0);
    assert_float_equal(m->drive.tick, 1.5, 0);
    assert_float_equal(m->drive.turn_speed, map_drive_default().turn_speed, 0);
    assert_int_equal(m->nir, 2);
    assert_int_equal(m->ir[0].kind, MAP_IR_FRONT);
    assert_float_equal(m->ir[0].max, 100, 0);
    assert_int_equal(m->ir[1].kind, MAP_IR_LEFT);
    assert_float_equal(m->ir[1].angle, 90, 0);
    assert_true(m->sonar.present);
    assert_string_equal(m->sonar.beam, "beam.map");
    assert_float_equal(m->sonar.rate, 5, 0);
    assert_int_equal(m->nbump, 2);
    assert_int_equal(m->bump[0].bit, 0x80);
    assert_int_equal(m->bump[1].bit, 0x04);
    assert_true(m->mouse.present);
    assert_float_equal(m->mouse.max_speed, 20, 0);
    map_world_free(&w);
}

static void test_errors(void **state)
{
    (void)state;
    parse_err("frobnicate 1 2\n", "t.map:1: unknown statement 'frobnicate'");
    parse_err("\n\nline 1 2 3\n", "t.map:3: line: missing Y2");
    parse_err("line 1 2 3 x\n", "'x' is not a number");
    parse_err("line 1 2 3 4 surface=nope\n", "unknown surface 'nope'");
    parse_err("line 1 2 3 4 colour=red\n", "unknown option 'colour=red'");
    parse_err("line 1 2 3 4 height=-1\n", "height must be a positive number");
    parse_err("line 1 2 3 inf\n", "is not a number");
    parse_err("poly 1 2 3\n", "X Y pairs");
    parse_err("poly 1 2\n", "at least two points");
    parse_err("poly 1 2 3 4 closed\n", "at least three points");
    parse_err("rect 1 2 0 5\n", "must not be zero");
    parse_err("arc 1 2 -5 0 90\n", "radius must be positive");
    parse_err("arc 1 2 5 0 90 segments=0\n", "segments must be");
    parse_err("surface s ir=11\n", "ir must be 0..10");
    parse_err("surface s sonar=2\n", "sonar must be 0..1");
    parse_err("surface s color=red\n", "color must be #RRGGBB");
    parse_err("surface s color=#-51515\n", "color must be #RRGGBB"); /* found by fuzz_map */
    parse_err("surface s color=#+12345\n", "color must be #RRGGBB");
    parse_err("surface s color=#0x1234\n", "color must be #RRGGBB");
    parse_err("surface s\nsurface s\n", "t.map:2: surface 's' is already defined");
    parse_err("group a {\nline 0 0 1 1\n", "t.map:1: 'a' is never closed");
    parse_err("}\n", "without an open group");
    parse_err("group a { }\ngroup a { }\n", "already in use");
    parse_err("group a\n", "expected 'group NAME");
    parse_err("group a { define b { } }\n", "define must be at the top level");
    parse_err("use nothing\n", "no group or template called 'nothing'");
    parse_err("group a { use a }\n", "cannot copy 'a' into itself");
    parse_err("define t { line 0 0 1 1 }\nmove t 1 1\n", "cannot move the template");
    parse_err("move x 1 1\n", "no group or template called 'x'");
    parse_err("group a { }\nmove a 1\n", "missing DY");
    parse_err("group a { }\nrotate a 10 around 1 2\n", "unexpected 'around'");
    parse_err("group a { }\ndepth a 5\n", "has no lines");
    parse_err("group a { line 0 0 1 1 }\ndepth a 0\n", "thickness must be positive");
    parse_err("group a { line 0 0 1 1 }\ndepth a 5 sideways\n", "unexpected 'sideways'");
    parse_err("group a { ungroup a }\n", "still open");
    parse_err("snap polar 5\n", "unknown kind 'polar'");
    parse_err("robot 1 2 3\nrobot 1 2 3\n", "already placed");
    parse_err("group a { robot 1 2 3 }\n", "must be at the top level");
    parse_err("ir middle 0 0 0\n", "unknown sensor 'middle'");
    parse_err("ir left 0 0 0\nir left 0 0 0\n", "already defined");
    parse_err("ir left 0 0 0 min=50 max=40\n", "min must be below max");
    parse_err("bump sideways 0 0 1 1\n", "unknown switch 'sideways'");
    parse_err("drive track=0\n", "track must be a number in");
    parse_err("drive wheels=4\n", "unknown option 'wheels=4'");
    parse_err("include /nonexistent/x.map\n", "cannot open");
    parse_err("include a b\n", "include: expected 'include FILE'");
    parse_err("group a=b { }\n", "bad name 'a=b'");
    parse_err("group aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa { }\n", "name too long");
    parse_err("line 1 2 3 4 surface=\n", "line: option 'surface' needs a value");
    parse_err("poly 0 0 1 1 2 0 closed=yes\n", "poly: 'closed' takes no value");
    parse_err("group a { }\nuse a as\n", "use: 'as' needs a NAME");
    parse_err("define t {\n", "'t' is never closed");
    parse_err("define t\n", "define: expected 'define NAME {'");
    parse_err("group a { }\ndelete a x\n", "delete: unexpected 'x'");
    parse_err("group a { delete a }\n", "delete: 'a' is still open");
    parse_err("group a { depth a 5 }\n", "depth: 'a' is still open");
    parse_err("group a { line 0 0 1 1 }\ndepth a 5 height=0\n", "depth: height must be positive");
    parse_err("group a { }\nungroup a x\n", "ungroup: unexpected 'x'");
    parse_err("group a { }\nmove a 1 1 x\n", "move: unexpected 'x'");
    parse_err("group a at 1 2 sideways { }\n", "group: unexpected 'sideways'");
    parse_err("snap grid -1\n", "snap: size must not be negative");
    parse_err("snap\n", "snap: expected 'snap grid S', 'snap endpoint TOL' or 'snap off'");
    parse_err("robot 1 2 3 4\n", "robot: unexpected '4'");
    parse_err("robot 20000 -5 0\n", "robot: 20000 -5 lies outside the world");
    parse_err("robot 100 12800 0\n", "lies outside the world");
    parse_err("surface\n", "surface: missing NAME");
    parse_err("surface a=b\n", "surface: bad name 'a=b'");
    parse_err("surface s height=0\n", "surface: height must be positive");
    parse_err("surface s shiny=1\n", "surface: unknown option 'shiny=1'");
    parse_err("surface aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\n", "surface: name too long");
    parse_err("ir\n", "ir: missing NAME");
    parse_err("bump\n", "bump: missing NAME");
    parse_err("bump frontleft 0 0 1 1\nbump frontleft 0 0 1 1\n", "bump: switch 'frontleft' is already defined");
    parse_err("bump frontleft 0 0 1 1 x\n", "bump: unexpected 'x'");
    parse_err("sonar 0 0 0\nsonar 0 0 0\n", "sonar: already defined");
    parse_err("sonar 0 0 0 beam=\n", "sonar: bad beam file name");
    parse_err("sonar 0 0 0 min=500 max=100\n", "sonar: min must be below max");
    parse_err("mouse 0 0\nmouse 0 0\n", "mouse: already defined");
    parse_err("mouse 0 0 maxspeed=0\n", "maxspeed must be a number in");
    parse_err("arc 0 0 5 0 90 segments=2.5\n", "arc: segments must be a whole number");
    parse_err("ungroup a\n", "ungroup: no group or template called 'a'");
    parse_err("group a { }\nrotate a\n", "rotate: missing DEG");
    /* nesting limits */
    char deep[64 * 16 + 1] = "";
    for (int i = 0; i < 64; i++) snprintf(deep + strlen(deep), sizeof deep - strlen(deep), "group g%d {\n", i);
    parse_err(deep, "groups nested too deeply");
    char path[] = "/tmp/navbot-selfXXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    char self[96];
    int n = snprintf(self, sizeof self, "include %s\n", path);
    assert_int_equal(write(fd, self, (size_t)n), n);
    close(fd);
    parse_err(self, "include: nested too deeply (a loop?)");
    unlink(path);
}


/* A few lines of copies can double a scene again and again: the scene
 * stops at SCENE_MAX_ITEMS primitives with a message, not when memory ends
 * (tests/corpus/map/regress-doubling-copies.map is the same map). */
static void test_too_large(void **state)
{
    (void)state;
    char text[4096];
    size_t at = (size_t)snprintf(text, sizeof text, "group g0 { line 0 0 1 1 }\n");
    for (int i = 1; i < 30; i++)
        at += (size_t)snprintf(text + at, sizeof text - at, "group g%d {\nuse g%d as a%d\nuse g%d as b%d\n}\nungroup a%d\nungroup b%d\n",
                               i, i - 1, i, i - 1, i, i, i);
    parse_err(text, "map too large");
}

static void test_nul_byte(void **state)
{
    (void)state;
    char text[] = "line 0 0 1 1\nline 0 0\0 1 1\n";
    FILE *f = fmemopen(text, sizeof text - 1, "r");
    MapWorld w;
    char err[MAP_ERR_MAX];
    assert_int_equal(map_parse_file(f, "bin.map", &w, err, sizeof err), -1);
    assert_non_null(strstr(err, "bin.map:2: line contains a NUL byte"));
    fclose(f);
}

/* flatten, then parse the output: the same segments, bit for bit. */
static void test_flatten_round_trip(void **state)
{
    (void)state;
    const char *text = "surface s ir=0.3 color=#123456\n"
                       "define t {\narc 0 0 33.3 10 200 surface=s\nrect 1 2 3 4\n}\n"
                       "group g at 1234.5 678.9 rotate 17.25 {\nuse t at 10 20 rotate 33\npoly 0 0 1 2 3 5 closed\n}\n"
                       "group h { rect 3000 3000 100 50 }\ndepth h 7.5 out\n"
                       "use g as g2 at 4000 4000 rotate -10\nrobot 100 200 45\n";
    MapWorld a = parse_ok(text);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_int_equal(map_write_flat(f, &a), 0);
    fclose(f);
    MapWorld b = parse_ok(buf);
    assert_int_equal(a.nseg, b.nseg);
    for (size_t i = 0; i < a.nseg; i++) {
        assert_memory_equal(&a.segs[i].x1, &b.segs[i].x1, 4 * sizeof(double));
        assert_float_equal(a.segs[i].height, b.segs[i].height, 0);
        assert_string_equal(a.surfaces[a.segs[i].surface].name, b.surfaces[b.segs[i].surface].name);
    }
    assert_int_equal(a.ntri, b.ntri);
    for (size_t i = 0; i < a.ntri; i++) assert_memory_equal(a.tris[i].x, b.tris[i].x, 3 * sizeof(double));
    assert_true(b.has_robot);
    assert_float_equal(b.robot_heading, 45, 0);
    free(buf);
    map_world_free(&a);
    map_world_free(&b);
}

static void test_robot_model_round_trip(void **state)
{
    (void)state;
    MapWorld a;
    char err[MAP_ERR_MAX];
    assert_int_equal(map_load(NAVBOT_MAPS "/robot.map", &a, err, sizeof err), 0);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_int_equal(map_write_flat(f, &a), 0);
    fclose(f);
    MapWorld b = parse_ok(buf);
    /* field by field: the structs' padding bytes are not part of the model */
    assert_memory_equal(&a.model.drive, &b.model.drive, sizeof a.model.drive); /* doubles only */
    assert_int_equal(a.model.nir, b.model.nir);
    for (int i = 0; i < a.model.nir; i++) {
        const MapIr *p = &a.model.ir[i], *q = &b.model.ir[i];
        assert_int_equal(p->kind, q->kind);
        assert_true(p->x == q->x && p->y == q->y && p->angle == q->angle && p->min == q->min && p->max == q->max &&
                    p->period == q->period && p->width == q->width && p->noise == q->noise);
    }
    const MapSonar *so = &a.model.sonar, *sb = &b.model.sonar;
    assert_true(so->present == sb->present && so->x == sb->x && so->y == sb->y && so->angle == sb->angle &&
                so->min == sb->min && so->max == sb->max && so->rate == sb->rate && so->step == sb->step &&
                so->noise == sb->noise && so->critical == sb->critical && so->threshold == sb->threshold);
    assert_string_equal(so->beam, sb->beam);
    assert_int_equal(a.model.nbump, b.model.nbump);
    for (int i = 0; i < a.model.nbump; i++) {
        const MapBump *p = &a.model.bump[i], *q = &b.model.bump[i];
        assert_true(p->bit == q->bit && p->x1 == q->x1 && p->y1 == q->y1 && p->x2 == q->x2 && p->y2 == q->y2);
    }
    const MapMouse *ma = &a.model.mouse, *mb = &b.model.mouse;
    assert_true(ma->present == mb->present && ma->x == mb->x && ma->y == mb->y && ma->max_speed == mb->max_speed &&
                ma->counts_per_cm == mb->counts_per_cm);
    free(buf);
    map_world_free(&a);
    map_world_free(&b);
}

static void test_project_maps_parse(void **state)
{
    (void)state;
    static const char *maps[] = { "vansco.map", "loop.map", "robot.map", "beam.map" };
    for (size_t i = 0; i < sizeof maps / sizeof maps[0]; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", NAVBOT_MAPS, maps[i]);
        MapWorld w;
        char err[MAP_ERR_MAX];
        if (map_load(path, &w, err, sizeof err) != 0) fail_msg("%s", err);
        assert_true(w.nseg > 0);
        map_world_free(&w);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_line_poly_rect),   cmocka_unit_test(test_surfaces),
        cmocka_unit_test(test_arc),              cmocka_unit_test(test_group_frames),
        cmocka_unit_test(test_define_use),       cmocka_unit_test(test_copy_is_deep),
        cmocka_unit_test(test_use_defaults_and_autonames), cmocka_unit_test(test_move_rotate),
        cmocka_unit_test(test_ungroup_delete),   cmocka_unit_test(test_snap),
        cmocka_unit_test(test_depth_rect),       cmocka_unit_test(test_depth_open_chain),
        cmocka_unit_test(test_include),          cmocka_unit_test(test_robot_statements),
        cmocka_unit_test(test_errors),           cmocka_unit_test(test_nul_byte), cmocka_unit_test(test_too_large),
        cmocka_unit_test(test_flatten_round_trip), cmocka_unit_test(test_robot_model_round_trip),
        cmocka_unit_test(test_project_maps_parse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
