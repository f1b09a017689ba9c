/* The operator command words (src/api/host/command.c): every word, every
 * argument form, every refusal, and format/parse agreeing both ways. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>

#include "api/host/command.h"

static RobotCommand parse_ok(const char *line)
{
    RobotCommand c;
    char err[200] = "";
    int rc = command_parse(line, &c, err, sizeof err);
    if (rc != 1) fail_msg("'%s' not parsed: %d %s", line, rc, err);
    return c;
}

static void test_every_word(void **state)
{
    (void)state;
    RobotCommand c = parse_ok("map left");
    assert_int_equal(c.op, ROBOT_CMD_MAP);
    assert_int_equal(c.side, ROBOT_SIDE_LEFT);
    c = parse_ok("  explore 12 north right  # a comment");
    assert_int_equal(c.op, ROBOT_CMD_EXPLORE);
    assert_int_equal(c.node, 12);
    assert_int_equal(c.dir, ROBOT_DIR_N);
    assert_int_equal(c.side, ROBOT_SIDE_RIGHT);
    c = parse_ok("goto 65534");
    assert_int_equal(c.op, ROBOT_CMD_GOTO);
    assert_int_equal(c.node, 65534);
    c = parse_ok("at 3 w");
    assert_int_equal(c.op, ROBOT_CMD_AT);
    assert_int_equal(c.dir, ROBOT_DIR_W);
    c = parse_ok("AT 3 South");
    assert_int_equal(c.dir, ROBOT_DIR_S);
    c = parse_ok("stop");
    assert_int_equal(c.op, ROBOT_CMD_STOP);
    c = parse_ok("set 255 -32768");
    assert_int_equal(c.op, ROBOT_CMD_SET);
    assert_int_equal(c.param, 255);
    assert_int_equal(c.value, -32768);
    c = parse_ok("set\t0\t32767\n");
    assert_int_equal(c.value, 32767);
    c = parse_ok("explore 0 e left");
    assert_int_equal(c.dir, ROBOT_DIR_E);
    c = parse_ok("explore ALL");
    assert_int_equal(c.op, ROBOT_CMD_EXPLORE);
    assert_int_equal(c.node, ROBOT_NODE_NONE);
    assert_int_equal(c.side, ROBOT_SIDE_RIGHT);
}

static void test_blank_and_comment(void **state)
{
    (void)state;
    RobotCommand c;
    char err[100];
    assert_int_equal(command_parse("", &c, err, sizeof err), 0);
    assert_int_equal(command_parse("   \t\n", &c, err, sizeof err), 0);
    assert_int_equal(command_parse("# goto 3", &c, err, sizeof err), 0);
}

static void expect_error(const char *line, const char *want)
{
    RobotCommand c;
    memset(&c, 0x5A, sizeof c);
    RobotCommand before = c;
    char err[200] = "";
    assert_int_equal(command_parse(line, &c, err, sizeof err), -1);
    if (strstr(err, want) == NULL) fail_msg("'%s': wanted '%s', got '%s'", line, want, err);
    assert_memory_equal(&c, &before, sizeof c); /* nothing half-filled */
}

static void test_errors(void **state)
{
    (void)state;
    expect_error("fly 3", "unknown command 'fly'");
    expect_error("goto", "usage: goto NODE");
    expect_error("goto 1 2", "usage: goto NODE");
    expect_error("explore 1 north", "usage: explore NODE DIR SIDE");
    expect_error("stop now", "usage: stop");
    expect_error("map", "usage: map SIDE");
    expect_error("goto x", "bad NODE 'x'");
    expect_error("goto -1", "bad NODE '-1'");
    expect_error("goto 65535", "bad NODE '65535'");
    expect_error("goto 12abc", "bad NODE '12abc'");
    expect_error("goto 99999999999999999999", "bad NODE");
    expect_error("at 3 up", "bad direction 'up'");
    expect_error("map middle", "bad side 'middle'");
    expect_error("set 256 0", "bad PARAM '256'");
    expect_error("set 1 32768", "bad VALUE '32768'");
    expect_error("set 1 1.5", "bad VALUE '1.5'");
    expect_error("goto 1 2 3 4 5 6 7", "too many words");
    char longword[100];
    memset(longword, 'g', sizeof longword);
    longword[sizeof longword - 1] = '\0';
    expect_error(longword, "too long");
}

static void test_format_round_trip(void **state)
{
    (void)state;
    const char *lines[] = {"map right", "explore 3 north left", "explore all", "goto 12", "at 7 west", "stop", "set 4 -20"};
    for (size_t i = 0; i < sizeof lines / sizeof lines[0]; i++) {
        RobotCommand c = parse_ok(lines[i]);
        char buf[64];
        int n = command_format(&c, buf, sizeof buf);
        assert_int_equal(n, (int)strlen(lines[i]));
        assert_string_equal(buf, lines[i]);
    }
    RobotCommand bad = {99, 0, 0, 0, 0, 0};
    char buf[64], err[100];
    command_format(&bad, buf, sizeof buf);
    RobotCommand c;
    assert_int_equal(command_parse(buf, &c, err, sizeof err), -1);
    assert_string_equal(command_dir_name(1), "north");
    assert_string_equal(command_dir_name(4), "?");
    assert_string_equal(command_side_name(1), "left");
    assert_string_equal(command_side_name(2), "?");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_word),
        cmocka_unit_test(test_blank_and_comment),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_format_round_trip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
