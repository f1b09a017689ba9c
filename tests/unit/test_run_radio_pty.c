/* A live botmon as the master over the simulated radio's pty: the real
 * botmon binary (from $NAVBOT_BIN, else build/bin) is started on the pty's
 * slave, sends a command, acknowledges the robot's nodes and writes the
 * graph; the robot must get the command exactly once and see every node
 * acknowledged, botmon's graph must be the robot's, and botmon must have
 * said nothing on stderr (a quiet line is no error).  Then the radio goes
 * away under a running botmon, which must keep running until then, say so
 * in exactly one line, write the graph it had and exit 1.  Runs in real
 * time (a few seconds). */
#define _XOPEN_SOURCE 700

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "api/host/graph_io.h"
#include "sim/run/radio.h"

static uint32_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}

static void botmon_path(char *buf, size_t len)
{
    const char *bin = getenv("NAVBOT_BIN");
    snprintf(buf, len, "%s/botmon", bin ? bin : "build/bin");
}

static const char *outfile = "/dev/null"; /* botmon's standard output */

/* Start botmon with `input` (may be NULL) on its standard input. */
static pid_t start_botmon(char *const argv[], const char *errfile, const char *input)
{
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    pid_t pid = fork();
    assert_true(pid >= 0);
    if (pid == 0) {
        close(fds[1]);
        dup2(fds[0], STDIN_FILENO);
        FILE *e = freopen(errfile, "w", stderr);
        (void)e;
        if (freopen(outfile, "w", stdout) == NULL) _exit(126);
        execv(argv[0], argv);
        _exit(127);
    }
    close(fds[0]);
    if (input != NULL) assert_int_equal(write(fds[1], input, strlen(input)), (ssize_t)strlen(input));
    close(fds[1]);
    return pid;
}

/* Step the radio in real time until `ms` pass or the child exits. */
static int run_until(Radio *radio, pid_t pid, uint32_t ms, bool *exited)
{
    char err[256];
    uint32_t t0 = now_ms();
    int status = 0;
    *exited = false;
    while (now_ms() - t0 < ms) {
        assert_int_equal(radio_step(radio, now_ms(), err, sizeof err), 0);
        if (waitpid(pid, &status, WNOHANG) == pid) {
            *exited = true;
            return status;
        }
        struct timespec d = {0, 500000};
        nanosleep(&d, NULL);
    }
    return status;
}

static RobotNode node(uint16_t id, int16_t x, uint16_t link0)
{
    RobotNode n;
    memset(&n, 0, sizeof n);
    n.id = id;
    n.type = ROBOT_NODE_DECISION;
    n.x = x;
    n.link[0] = link0;
    n.link[1] = n.link[2] = n.link[3] = ROBOT_NODE_NONE;
    n.path[0] = ROBOT_PATH_EXPLORED;
    n.parent = ROBOT_NODE_NONE;
    return n;
}

/* The lines of a file (-1 if it cannot be read). */
static int count_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    if (f == NULL) return -1;
    int n = 0, c;
    while ((c = fgetc(f)) != EOF)
        if (c == '\n') n++;
    fclose(f);
    return n;
}

static void test_live_botmon(void **state)
{
    (void)state;
    char err[256], pty[256], bin[512], graph[512], errfile[512];
    const char *tmp = getenv("NAVBOT_TMP") ? getenv("NAVBOT_TMP") : "/tmp";
    snprintf(graph, sizeof graph, "%s/live-%ld.graph", tmp, (long)getpid());
    snprintf(errfile, sizeof errfile, "%s/live-%ld.err", tmp, (long)getpid());
    botmon_path(bin, sizeof bin);
    if (access(bin, X_OK) != 0) fail_msg("%s not built", bin);

    RadioConfig rc = radio_config_default();
    rc.bandwidth = 4800;
    rc.loss = 0.1;
    rc.corrupt = 0.002;
    Radio *radio = radio_new(&rc, err, sizeof err);
    assert_int_equal(radio_open_pty(radio, pty, sizeof pty, err, sizeof err), 0);
    LinkRobot *robot = radio_robot(radio);
    RobotNode sent[12];
    for (int i = 0; i < 12; i++) {
        sent[i] = node((uint16_t)i, (int16_t)(100 * i), i ? (uint16_t)(i - 1) : ROBOT_NODE_NONE);
        assert_int_equal(link_robot_send_node(robot, &sent[i]), LINK_OK);
    }
    sent[4].x = -7; /* a newer version of node 4 replaces the first */
    link_robot_send_node(robot, &sent[4]);

    char *argv[] = {bin, pty, "--send", "goto 11", "--time", "3500", "--graph", graph, "-q", NULL};
    pid_t pid = start_botmon(argv, errfile, NULL);
    bool exited;
    int status = run_until(radio, pid, 8000, &exited);
    if (!exited) {
        kill(pid, SIGKILL);
        waitpid(pid, &status, 0);
        fail_msg("botmon did not stop after --time");
    }
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_int_equal(link_robot_nodes_pending(robot), 0);
    RobotCommand c;
    assert_true(link_robot_command(robot, &c));
    assert_int_equal(c.op, ROBOT_CMD_GOTO);
    assert_int_equal(c.node, 11);
    assert_false(link_robot_command(robot, &c)); /* exactly once */
    assert_int_equal(count_lines(errfile), 0);   /* 3.5 s of polling, not one complaint */

    FILE *g = fopen(graph, "r");
    assert_non_null(g);
    RobotNode got[32];
    size_t n;
    if (graph_io_read(g, graph, got, 32, &n, NULL, NULL, err, sizeof err) != 0) fail_msg("%s", err);
    fclose(g);
    assert_int_equal(n, 12);
    for (size_t i = 0; i < n; i++) assert_memory_equal(&got[i], &sent[got[i].id], sizeof(RobotNode));
    remove(graph);

    /* Commands from standard input; a bad line is reported and skipped. */
    char statsfile[512];
    snprintf(statsfile, sizeof statsfile, "%s/live-%ld.stats", tmp, (long)getpid());
    outfile = statsfile;
    char *argv3[] = {bin, pty, "-q", "--time", "1500", "--stats", "--json", NULL};
    pid = start_botmon(argv3, errfile, "# operator\nfly to the moon\nstop\n");
    status = run_until(radio, pid, 6000, &exited);
    outfile = "/dev/null";
    assert_true(exited && WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 0);
    assert_true(link_robot_command(robot, &c));
    assert_int_equal(c.op, ROBOT_CMD_STOP);
    assert_false(link_robot_command(robot, &c));
    FILE *e1 = fopen(errfile, "r");
    char l1[512] = "";
    assert_non_null(fgets(l1, sizeof l1, e1));
    fclose(e1);
    assert_non_null(strstr(l1, "botmon: stdin:2: unknown command 'fly'"));
    /* the serial line's own counters are in the stats of a live run */
    FILE *sf = fopen(statsfile, "r");
    char st[2048] = "";
    assert_non_null(sf);
    assert_non_null(fgets(st, sizeof st, sf));
    fclose(sf);
    remove(statsfile);
    unsigned frames = 0;
    const char *uf = strstr(st, "\"uart_frames\":");
    assert_non_null(uf);
    assert_int_equal(sscanf(uf, "\"uart_frames\":%u", &frames), 1);
    assert_true(frames >= 5); /* 1.5 s of answers */
    assert_non_null(strstr(st, "\"uart_errors\":0,"));
    assert_non_null(strstr(st, "\"complete\":true"));

    /* The device vanishes under a running botmon, which has a node by then. */
    RobotNode late = node(20, 55, ROBOT_NODE_NONE);
    assert_int_equal(link_robot_send_node(robot, &late), LINK_OK);
    char *argv2[] = {bin, pty, "-q", "--time", "20000", "--graph", graph, NULL};
    pid = start_botmon(argv2, errfile, NULL);
    run_until(radio, pid, 1500, &exited);
    assert_false(exited); /* alive while the device is */
    assert_int_equal(link_robot_nodes_pending(robot), 0);
    assert_int_equal(radio_close(radio, err, sizeof err), 0);
    uint32_t t0 = now_ms();
    while (waitpid(pid, &status, WNOHANG) != pid) {
        if (now_ms() - t0 > 5000) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            fail_msg("botmon did not notice the device going away");
        }
        struct timespec d = {0, 5000000};
        nanosleep(&d, NULL);
    }
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 1);
    FILE *e = fopen(errfile, "r");
    char line[512] = "";
    assert_non_null(fgets(line, sizeof line, e));
    fclose(e);
    assert_non_null(strstr(line, "went away"));
    assert_non_null(strstr(line, pty));
    assert_int_equal(count_lines(errfile), 1);
    g = fopen(graph, "r");
    assert_non_null(g); /* what was received before is still written */
    if (graph_io_read(g, graph, got, 32, &n, NULL, NULL, err, sizeof err) != 0) fail_msg("%s", err);
    fclose(g);
    assert_int_equal(n, 1);
    assert_memory_equal(&got[0], &late, sizeof late);
    remove(graph);
    remove(errfile);
}

/* --send to a radio nobody serves: botmon gives up after --give-up
 * seconds with one line and exit 1, instead of trying for ever. */
static void test_give_up(void **state)
{
    (void)state;
    char err[256], pty[256], bin[512], errfile[512];
    const char *tmp = getenv("NAVBOT_TMP") ? getenv("NAVBOT_TMP") : "/tmp";
    snprintf(errfile, sizeof errfile, "%s/giveup-%ld.err", tmp, (long)getpid());
    botmon_path(bin, sizeof bin);
    RadioConfig rc = radio_config_default();
    Radio *radio = radio_new(&rc, err, sizeof err);
    assert_int_equal(radio_open_pty(radio, pty, sizeof pty, err, sizeof err), 0);
    char *argv[] = {bin, pty, "-q", "--send", "stop", "--give-up", "1", NULL};
    uint32_t t0 = now_ms();
    pid_t pid = start_botmon(argv, errfile, NULL);
    int status;
    while (waitpid(pid, &status, WNOHANG) != pid) { /* the radio is never stepped */
        if (now_ms() - t0 > 5000) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            fail_msg("botmon did not give up");
        }
        struct timespec d = {0, 5000000};
        nanosleep(&d, NULL);
    }
    assert_true(now_ms() - t0 >= 1000);
    assert_true(WIFEXITED(status));
    assert_int_equal(WEXITSTATUS(status), 1);
    assert_int_equal(count_lines(errfile), 1);
    FILE *e = fopen(errfile, "r");
    char line[512] = "";
    assert_non_null(fgets(line, sizeof line, e));
    fclose(e);
    assert_non_null(strstr(line, pty));
    assert_non_null(strstr(line, "giving up after 1 s: 1 command(s) not acknowledged (no answer from the robot)"));
    remove(errfile);
    assert_int_equal(radio_close(radio, err, sizeof err), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_give_up),
        cmocka_unit_test(test_live_botmon),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
