/*
 * botmon - the robot monitor: decode the radio link, rebuild the graph,
 * talk to the robot as the master.
 *
 *   botmon [options] FILE      a radio log (botsim --radio-log, botmon --record)
 *   botmon [options] -         a radio log on stdin
 *   botmon [options] DEVICE    a serial device or pty: live, botmon is the master
 *
 * docs/botmon.md is the manual.  The design is a thin shell around the
 * library: a recorded log is read record by record (radio_log.h) into a
 * trace (link_trace.h), which applies the endpoints' own rules and hands
 * out exactly the messages the master acted on; a live session runs a
 * LinkMaster over the device in the radio module's UART framing and feeds
 * the packets it sends and receives into the same trace.  So printing,
 * the rebuilt graph and the statistics are one code path for both.
 *
 * The rebuilt graph can also be drawn (--graph-png), with the simulator's
 * renderer (src/sim/draw/draw.h) that botsim's --graph-png uses, over a map if
 * one is given.
 *
 * --serve shows the same in the live view (src/tools/view): each message
 * the trace hands out becomes the event botsim's log would hold (nodes,
 * the AI's status when it changes, the reported pose, texts) or a value
 * to plot (the sensors, the tx queue); a replay can be paused, stepped
 * (a second of the recording) and sped up from the page, a live robot
 * commanded.
 *
 * Inputs and outputs go through the one reader and writer
 * (src/api/host/infile.h, outfile.h; docs/files.md): the outputs are
 * reserved before anything is read, so one that is the input or another
 * output is refused at once (exit 2), and each is replaced whole when
 * complete, so a reader never finds half a graph or half a log.  SIGINT
 * stops at the next record or poll: botmon writes what it received, says
 * it was interrupted, and exits 1; SIGTERM and SIGHUP abandon, leaving no
 * temporary and the old files.  Any bad input ends with one line naming
 * the place and a non-zero exit; garbage inside a stream is not bad input
 * but noise, and the decoders skip it.
 */
#define _XOPEN_SOURCE 700

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "api/host/command.h"
#include "api/host/graph_io.h"
#include "api/host/infile.h"
#include "api/host/link_text.h"
#include "api/host/link_trace.h"
#include "api/host/num.h"
#include "api/host/outfile.h"
#include "api/host/radio_log.h"
#include "api/link/link.h"
#include "sim/draw/draw.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "tools/view/view.h"

#define MAX_SENDS 64

typedef struct Options {
    const char *input;
    bool json, stats, quiet;
    const char *graph;
    const char *graph_png;
    const char *map;
    bool have_start;
    double start[3]; /* where the robot frame sits in the map: x, y, heading */
    const char *record;
    const char *sends[MAX_SENDS];
    int nsends;
    double replay; /* 0: as fast as possible */
    long baud;
    long timeout_ms;
    long time_ms; /* live: stop after this long; 0 never */
    long give_up_s; /* live --send: give up on unacknowledged commands after this long */
    const char *serve; /* the live view's [ADDR:]PORT, or NULL */
} Options;

typedef struct Monitor {
    const Options *opt;
    LinkTrace *trace;
    MapWorld world; /* --map */
    bool have_world;
    bool started;
    uint32_t t0;
    uint32_t cmds_done;
    bool live;
    LinkUartStats uart; /* live: the serial line's framing counters */
    bool keep_partial;  /* failed, but what was received is still worth writing */
    OutFile *graph_out, *png_out; /* reserved before the run (outfile.h) */
    View *view;         /* --serve */
    bool have_status;   /* the last AI status published, to publish changes only */
    uint8_t status;
    uint16_t status_arg;
    uint32_t t_ms;      /* the time of the last message */
    bool paused, stepping;
    bool paused_shown;  /* the page has been told it is paused */
    uint32_t step_end;
} Monitor;

/* SIGINT asked to stop (outfile.h), at a record or a poll. */
static bool stop_requested(void) { return outfile_interrupted() != 0; }

static void usage(FILE *f)
{
    fputs("usage: botmon [options] FILE|-|DEVICE\n"
          "  FILE or -       read a radio log (botsim --radio-log) from a file or stdin\n"
          "  DEVICE          a serial device or pty: live, as the master\n"
          "options:\n"
          "  --json          one JSON object per message instead of text\n"
          "  -q, --quiet     no per-message output\n"
          "  --stats         print link statistics at the end\n"
          "  --graph FILE    write the rebuilt graph (graph dump format)\n"
          "  --graph-png FILE  draw the rebuilt graph (.png, .svg or .pdf), as botsim does\n"
          "  --map FILE      draw it over this map (.map or .qt), placed at the map's robot\n"
          "  --start X,Y,DEG   ... or here: where the robot started mapping, in the map\n"
          "  --replay [F]    replay a log in real time, or F times faster\n"
          "  --serve [ADDR:]PORT  the live view in a browser (127.0.0.1 unless ADDR names\n"
          "                  another; PORT 0: any free one); a log is replayed at --replay's\n"
          "                  pace (default 1)\n"
          "live options:\n"
          "  --send 'CMD'    send a command (repeatable); without --time, exit when all are done\n"
          "                  (without --send, commands are read from stdin, one a line)\n"
          "  --time MS       stop after MS milliseconds\n"
          "  --timeout MS    answer timeout before a retransmission (default 250)\n"
          "  --give-up S     with --send: fail if the commands are not all acknowledged\n"
          "                  after S seconds (default 60)\n"
          "  --baud N        serial speed (default 9600; ignored on a pty)\n"
          "  --record FILE   write the session as a radio log\n",
          f);
}

static int fail_usage(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int fail_usage(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "botmon: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, " (try --help)\n");
    va_end(ap);
    return 2;
}

/* A number by the one rule (num.h); msg says why not. */
static bool parse_number(const char *s, NumRange r, double *out, char *msg, size_t msglen)
{
    return num_parse(s, r, out, msg, msglen) == 0;
}

#define REPLAY_RANGE ((NumRange){ 1e-3, 1e6, false, false })

static int parse_args(int argc, char **argv, Options *o)
{
    memset(o, 0, sizeof *o);
    o->baud = 9600;
    o->timeout_ms = 250;
    o->give_up_s = 60;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        double v;
        char msg[200];
        const char *next = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage(stdout);
            exit(0);
        } else if (strcmp(a, "--json") == 0) {
            o->json = true;
        } else if (strcmp(a, "-q") == 0 || strcmp(a, "--quiet") == 0) {
            o->quiet = true;
        } else if (strcmp(a, "--stats") == 0) {
            o->stats = true;
        } else if (strcmp(a, "--replay") == 0) {
            o->replay = 1.0;
            if (next && num_is_decimal(next)) {
                /* a number is the factor (not an input file called "0") */
                if (!parse_number(next, REPLAY_RANGE, &o->replay, msg, sizeof msg))
                    return fail_usage("--replay: the factor must be 0.001..1000000: %s", msg);
                i++;
            }
        } else if (strncmp(a, "--replay=", 9) == 0) {
            if (!parse_number(a + 9, REPLAY_RANGE, &o->replay, msg, sizeof msg))
                return fail_usage("--replay: the factor must be 0.001..1000000: %s", msg);
        } else if (strcmp(a, "--graph-png") == 0 || strcmp(a, "--map") == 0 || strcmp(a, "--start") == 0) {
            if (next == NULL) return fail_usage("%s needs an argument", a);
            i++;
            if (strcmp(a, "--graph-png") == 0) {
                o->graph_png = next;
            } else if (strcmp(a, "--map") == 0) {
                o->map = next;
            } else {
                const NumRange w = { 0, GRAPH_IO_WORLD_CM, true, false };
                const NumRange r[3] = { w, w, { -36000, 36000, false, false } };
                if (num_list(next, 3, r, o->start, msg, sizeof msg) != 0)
                    return fail_usage("--start X,Y,DEG: %s", msg);
                o->have_start = true;
            }
        } else if (strcmp(a, "--graph") == 0 || strcmp(a, "--record") == 0 || strcmp(a, "--send") == 0 ||
                   strcmp(a, "--time") == 0 || strcmp(a, "--timeout") == 0 || strcmp(a, "--baud") == 0 ||
                   strcmp(a, "--give-up") == 0 || strcmp(a, "--serve") == 0) {
            if (next == NULL) return fail_usage("%s needs an argument", a);
            i++;
            if (strcmp(a, "--graph") == 0) {
                o->graph = next;
            } else if (strcmp(a, "--serve") == 0) {
                uint32_t addr;
                uint16_t port;
                char why[200];
                if (view_parse_listen(next, &addr, &port, why, sizeof why) != 0) return fail_usage("--serve: %s", why);
                o->serve = next;
            } else if (strcmp(a, "--record") == 0) {
                o->record = next;
            } else if (strcmp(a, "--send") == 0) {
                if (o->nsends == MAX_SENDS) return fail_usage("too many --send (at most %d)", MAX_SENDS);
                o->sends[o->nsends++] = next;
            } else {
                NumRange r = { strcmp(a, "--baud") == 0 ? 50 : 1, 1e9, false, true };
                if (!parse_number(next, r, &v, msg, sizeof msg)) return fail_usage("%s: %s", a, msg);
                *(strcmp(a, "--time") == 0      ? &o->time_ms
                  : strcmp(a, "--timeout") == 0 ? &o->timeout_ms
                  : strcmp(a, "--give-up") == 0 ? &o->give_up_s
                                                : &o->baud) = (long)v;
            }
        } else if (a[0] == '-' && a[1] != '\0') {
            return fail_usage("unknown option '%s'", a);
        } else if (o->input != NULL) {
            return fail_usage("more than one input ('%s')", a);
        } else {
            o->input = a;
        }
    }
    if (o->input == NULL) return fail_usage("%s", "no input given");
    if (o->map && o->graph_png == NULL) return fail_usage("%s", "--map is for --graph-png");
    if (o->have_start && o->map == NULL) return fail_usage("%s", "--start places the graph in a --map");
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Output                                                                    */

/* ---- the live view ------------------------------------------------------------- */

static const char *node_type(uint8_t t)
{
    return t == ROBOT_NODE_LANDMARK ? "landmark" : t == ROBOT_NODE_DECISION ? "decision" : t == ROBOT_NODE_UNKNOWN ? "unknown" : "?";
}

/* A node as botsim's log writes it (without the true pose botmon never knows). */
static int node_event(char *b, size_t cap, double t, const RobotNode *n)
{
    int k = snprintf(b, cap, "{\"t\":%.3f,\"event\":\"node\",\"id\":%u,\"type\":\"%s\",\"x\":%d,\"y\":%d,\"loop\":%u,"
                             "\"heading\":%u,\"side\":%u,\"lm\":%u,\"size\":%d,\"links\":[",
                     t, n->id, node_type(n->type), n->x, n->y, n->loop, n->heading, n->side, n->event, n->size);
    for (int d = 0; d < ROBOT_DIRS; d++) {
        if (n->link[d] == ROBOT_NODE_NONE) k += snprintf(b + k, cap - (size_t)k, d ? ",null" : "null");
        else k += snprintf(b + k, cap - (size_t)k, d ? ",%u" : "%u", n->link[d]);
    }
    k += snprintf(b + k, cap - (size_t)k, "],\"path\":[%u,%u,%u,%u]}", n->path[0], n->path[1], n->path[2], n->path[3]);
    return k;
}

static void value_event(Monitor *mon, double t, const char *key, double v)
{
    char b[160];
    int k = snprintf(b, sizeof b, "{\"t\":%.3f,\"event\":\"value\",\"key\":\"%s\",\"value\":%g}", t, key, v);
    view_event(mon->view, NULL, b, (size_t)k);
}

/* A text as a JSON string (its bytes from the robot: escape what JSON
 * cannot hold as it is). */
static int json_text(char *b, size_t cap, const char *s)
{
    size_t k = 0;
    b[k++] = '"';
    for (const unsigned char *p = (const unsigned char *)s; *p && k + 8 < cap; p++) {
        if (*p == '"' || *p == '\\') k += (size_t)snprintf(b + k, cap - k, "\\%c", *p);
        else if (*p < 0x20 || *p >= 0x7f) k += (size_t)snprintf(b + k, cap - k, "\\u%04x", *p);
        else b[k++] = (char)*p;
    }
    b[k++] = '"';
    b[k] = '\0';
    return (int)k;
}

static void publish_message(Monitor *mon, uint32_t t_ms, const LinkMsg *m)
{
    char b[1024], key[24];
    double t = t_ms / 1000.0;
    int k = 0;
    static const char *const ir[5] = { "ir.front", "ir.rfront", "ir.lfront", "ir.left", "ir.right" };
    switch (m->type) {
    case LINK_MSG_NODE:
        k = node_event(b, sizeof b, t, &m->u.node.node);
        snprintf(key, sizeof key, "node:%u", m->u.node.node.id);
        view_event(mon->view, key, b, (size_t)k);
        break;
    case LINK_MSG_STATUS:
        value_event(mon, t, "txq", m->u.status.txq);
        if (mon->have_status && m->u.status.ai_status == mon->status && m->u.status.ai_arg == mon->status_arg) break;
        mon->have_status = true;
        mon->status = m->u.status.ai_status;
        mon->status_arg = m->u.status.ai_arg;
        k = snprintf(b, sizeof b, "{\"t\":%.3f,\"event\":\"status\",\"status\":%u,\"arg\":%u}", t, mon->status, mon->status_arg);
        view_event(mon->view, "status", b, (size_t)k);
        break;
    case LINK_MSG_POSE:
        k = snprintf(b, sizeof b, "{\"t\":%.3f,\"event\":\"pose\",\"x\":%d,\"y\":%d,\"heading\":%.1f}", t, m->u.pose.x,
                     m->u.pose.y, m->u.pose.heading / 10.0);
        view_event(mon->view, "pose", b, (size_t)k);
        break;
    case LINK_MSG_SENSORS:
        for (int i = 0; i < 5; i++) {
            if (m->u.sensors.ir[i] != IR_NONE) value_event(mon, t, ir[i], m->u.sensors.ir[i]);
        }
        value_event(mon, t, "sonar", m->u.sensors.sonar);
        break;
    case LINK_MSG_VALUE: {
        /* the AI's own series (SendValue), as botsim's log writes them */
        char name[8 * ROBOT_VALUE_KEY_MAX + 8];
        json_text(name, sizeof name, m->u.value.key);
        k = snprintf(b, sizeof b, "{\"t\":%.3f,\"event\":\"value\",\"key\":%s,\"value\":%ld}", t, name,
                     (long)m->u.value.value);
        view_event(mon->view, NULL, b, (size_t)k);
        break;
    }
    case LINK_MSG_TEXT:
        k = snprintf(b, sizeof b, "{\"t\":%.3f,\"event\":\"text\",\"text\":", t);
        k += json_text(b + k, sizeof b - (size_t)k - 2, m->u.text.text);
        b[k++] = '}';
        view_event(mon->view, NULL, b, (size_t)k);
        break;
    default:
        break;
    }
}

static void print_message(void *user, uint32_t t_ms, int dir, const LinkMsg *m)
{
    Monitor *mon = user;
    mon->t_ms = t_ms;
    if (mon->view && dir == RADIO_LOG_TO_PC) publish_message(mon, t_ms, m);
    if (mon->opt->quiet) return;
    const char *from = dir == RADIO_LOG_TO_PC ? "robot" : "pc";
    char buf[1024];
    if (mon->opt->json) {
        link_text_json(m, t_ms, from, buf, sizeof buf);
        printf("%s\n", buf);
    } else {
        link_text_format(m, buf, sizeof buf);
        printf("%9.3f %-5s %s\n", t_ms / 1000.0, from, buf);
    }
    fflush(stdout);
}

/* `failed`: the run ended in an error, so these are the counts up to it,
 * and the summary says so rather than look like a clean run's. */
static void print_stats(const Monitor *mon, bool failed)
{
    const LinkTraceStats *s = link_trace_stats(mon->trace);
    double secs = s->records ? (s->last_t - s->first_t) / 1000.0 : 0.0;
    double goodput = secs > 0 ? s->goodput_bytes / secs : 0.0;
    const LinkTraceDirStats *up = &s->to_pc, *dn = &s->to_robot;
    uint32_t crc = up->dec.crc_errors + dn->dec.crc_errors;
    uint32_t resync = up->dec.resyncs + dn->dec.resyncs;
    char corrupt[32];
    if (s->truth)
        snprintf(corrupt, sizeof corrupt, "%u", (unsigned)s->corrupt_accepted);
    else
        snprintf(corrupt, sizeof corrupt, "unknown");
    if (mon->opt->json) {
        printf("{\"type\":\"stats\",\"seconds\":%.3f,\"packets_to_robot\":%u,\"packets_to_pc\":%u,"
               "\"lost\":%u,\"corrupted_packets\":%u,\"messages_to_robot\":%u,\"messages_to_pc\":%u,"
               "\"crc_errors\":%u,\"resyncs\":%u,\"retransmissions\":%u,\"stale_answers\":%u,"
               "\"node_repeats\":%u,\"bad_messages\":%u,\"corrupted_accepted\":%s,"
               "\"goodput_bytes\":%llu,\"goodput_bps\":%.1f,",
               secs, dn->packets, up->packets, dn->lost + up->lost, dn->corrupted + up->corrupted,
               dn->messages, up->messages, crc, resync, s->retransmissions, up->ignored,
               s->node_repeats, up->bad_messages + dn->bad_messages, s->truth ? corrupt : "null",
               (unsigned long long)s->goodput_bytes, goodput);
        if (mon->live)
            printf("\"uart_frames\":%u,\"uart_errors\":%u,\"uart_garbage\":%u,", mon->uart.packets,
                   mon->uart.errors, mon->uart.garbage);
        else
            printf("\"uart_frames\":null,\"uart_errors\":null,\"uart_garbage\":null,");
        printf("\"complete\":%s}\n", failed ? "false" : "true");
        return;
    }
    if (failed) printf("INCOMPLETE       botmon failed (see the error); counts up to the failure\n");
    printf("duration         %.3f s\n", secs);
    printf("packets          %u to robot, %u to pc (%u lost, %u corrupted by the channel)\n", dn->packets,
           up->packets, dn->lost + up->lost, dn->corrupted + up->corrupted);
    printf("messages         %u to robot, %u to pc (%u with a good CRC but bad contents)\n", dn->messages,
           up->messages, up->bad_messages + dn->bad_messages);
    printf("  to pc          status %u, pose %u, sensors %u, node %u, text %u, cmdack %u, value %u\n",
           up->by_type[LINK_MSG_STATUS & 7], up->by_type[LINK_MSG_POSE & 7], up->by_type[LINK_MSG_SENSORS & 7],
           up->by_type[LINK_MSG_NODE & 7], up->by_type[LINK_MSG_TEXT & 7], up->by_type[LINK_MSG_CMDACK & 7],
           up->by_type[LINK_MSG_VALUE & 7]);
    printf("  to robot       ack %u, command %u\n", dn->by_type[LINK_MSG_ACK & 7], dn->by_type[LINK_MSG_COMMAND & 7]);
    printf("crc errors       %u (corrupted messages caught)\n", crc);
    printf("corrupted accepted %s\n", corrupt);
    printf("resyncs          %u\n", resync);
    printf("retransmissions  %u by the pc; %u node resends seen; %u stale answers ignored\n",
           s->retransmissions, s->node_repeats, up->ignored);
    printf("goodput          %llu bytes, %.1f B/s robot to pc\n", (unsigned long long)s->goodput_bytes, goodput);
    /* a log holds packets, not the serial line they came over */
    if (mon->live)
        printf("uart             %u frames, %u framing errors, %u garbage bytes\n", mon->uart.packets,
               mon->uart.errors, mon->uart.garbage);
    else
        printf("uart             not in a log\n");
}

/* The rebuilt graph's nodes (the caller frees), or NULL having said so. */
static RobotNode *graph_nodes(const Monitor *mon, size_t *n)
{
    *n = link_trace_graph(mon->trace, NULL, 0);
    RobotNode *nodes = malloc((*n ? *n : 1) * sizeof *nodes);
    if (nodes == NULL) fprintf(stderr, "botmon: out of memory\n");
    else link_trace_graph(mon->trace, nodes, *n);
    return nodes;
}

/* Write the rebuilt graph into its reserved output. */
static int write_graph(const Monitor *mon, OutFile *out)
{
    size_t n;
    RobotNode *nodes = graph_nodes(mon, &n);
    if (nodes == NULL) return -1;
    int rc = graph_io_write(outfile_stream(out), nodes, n, NULL, NULL);
    if (rc != 0) fprintf(stderr, "botmon: %s: cannot write the graph: %s\n", outfile_name(out), strerror(errno));
    free(nodes);
    return rc;
}

/* Draw the rebuilt graph, over the map if there is one, as botsim draws
 * its own (--graph-png). */
static int write_graph_png(const Monitor *mon, OutFile *out)
{
    const Options *o = mon->opt;
    size_t n;
    RobotNode *nodes = graph_nodes(mon, &n);
    if (nodes == NULL) return -1;
    DrawFrame f = { 0, 0, 0 };
    if (o->have_start) {
        f = (DrawFrame){ o->start[0], o->start[1], o->start[2] };
    } else if (mon->have_world) {
        f = (DrawFrame){ mon->world.robot_x, mon->world.robot_y, mon->world.robot_heading };
    }
    /* the map's view, grown to hold every node (or the nodes' own, at
     * least 4 m across, when there is no map) */
    DrawView v = { .x0 = f.x - 200, .y0 = f.y - 200, .x1 = f.x + 200, .y1 = f.y + 200, .scale = 100 };
    if (mon->have_world) v = draw_view_fit(&mon->world, 100, 80);
    double c = cos(f.heading * M_PI / 180), sn = sin(f.heading * M_PI / 180);
    for (size_t i = 0; i < n; i++) {
        double wx = f.x + c * nodes[i].x - sn * nodes[i].y, wy = f.y + sn * nodes[i].x + c * nodes[i].y;
        v.x0 = fmin(v.x0, wx - 80), v.y0 = fmin(v.y0, wy - 80);
        v.x1 = fmax(v.x1, wx + 80), v.y1 = fmax(v.y1, wy + 80);
    }
    char err[512];
    Draw *d = draw_begin_into(out, outfile_name(out), v, err, sizeof err);
    int rc = -1;
    if (d != NULL) {
        draw_grid(d, 100);
        if (mon->have_world) draw_world(d, &mon->world);
        draw_graph(d, nodes, n, f, true);
        rc = draw_end(d, err, sizeof err);
    }
    if (rc != 0) fprintf(stderr, "botmon: %s\n", err);
    free(nodes);
    return rc;
}

/* The outputs.  A failed run writes no graph, except one whose device
 * vanished: what arrived before is true, and it is all there will be. */
static int finish(Monitor *mon, int rc)
{
    bool write = rc == 0 || mon->keep_partial;
    bool ok = write && (mon->graph_out == NULL || write_graph(mon, mon->graph_out) == 0) &&
              (mon->png_out == NULL || write_graph_png(mon, mon->png_out) == 0);
    OutFile *outs[2] = { mon->graph_out, mon->png_out };
    mon->graph_out = mon->png_out = NULL;
    char err[512];
    if (ok && outfile_commit(outs, 2, err, sizeof err) != 0) {
        fprintf(stderr, "botmon: %s\n", err);
        rc = 1;
    } else if (!ok) {
        for (int k = 0; k < 2; k++) outfile_discard(outs[k]);
        if (write) rc = 1;
    }
    if (mon->opt->stats) print_stats(mon, rc != 0);
    if (fflush(stdout) != 0 && rc == 0) {
        fprintf(stderr, "botmon: write error on standard output\n");
        rc = 1;
    }
    return rc;
}

/* ------------------------------------------------------------------------ */
/* Time                                                                      */

static uint32_t now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u);
}

static void sleep_ms(uint32_t ms)
{
    struct timespec ts = {(time_t)(ms / 1000), (long)(ms % 1000) * 1000000L};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR && !stop_requested()) {
    }
}

/* ------------------------------------------------------------------------ */
/* The live view's controls                                                  */

#define STEP_MS 1000 /* a step of a replay: a second of the recording */

/* A replay's pace: this wall time was this recorded time. */
typedef struct Pace {
    double replay; /* 0: as fast as possible */
    bool anchored;
    uint32_t wall, rec;
} Pace;

static void publish_run(Monitor *mon, const Pace *p)
{
    char b[160];
    int k = snprintf(b, sizeof b, "{\"t\":%.3f,\"event\":\"run\",\"paused\":%s,\"speed\":%g,\"rt\":%g}",
                     mon->t_ms / 1000.0, mon->paused ? "true" : "false", p->replay, mon->paused ? 0.0 : p->replay);
    view_event(mon->view, "run", b, (size_t)k);
    mon->paused_shown = mon->paused;
}

static bool replay_control(Monitor *mon, Pace *p, const char *text, char *msg, size_t msglen)
{
    char word[16] = "", arg[64] = "";
    int n = sscanf(text, "%15s %63s", word, arg);
    double v = 0;
    if (strcmp(word, "pause") == 0 && n == 1) {
        mon->paused = true;
        mon->stepping = false;
        snprintf(msg, msglen, "paused at %.3f s of the recording", mon->t_ms / 1000.0);
    } else if (strcmp(word, "resume") == 0 && n == 1) {
        mon->paused = mon->stepping = false;
        snprintf(msg, msglen, "replaying");
    } else if (strcmp(word, "step") == 0 && (n == 1 || num_parse(arg, (NumRange){ 1, 3.6e6, false, true }, &v, msg, msglen) == 0)) {
        mon->paused = false;
        mon->stepping = true;
        mon->step_end = mon->t_ms + (n == 1 ? STEP_MS : (uint32_t)v);
        snprintf(msg, msglen, "stepping to %.3f s of the recording", mon->step_end / 1000.0);
    } else if (strcmp(word, "speed") == 0 && n == 2 && (strcmp(arg, "max") == 0 || num_parse(arg, (NumRange){ 1e-3, 1e6, false, false }, &v, msg, msglen) == 0)) {
        p->replay = v;
        snprintf(msg, msglen, v > 0 ? "replay at %gx" : "replay as fast as possible", v);
    } else {
        snprintf(msg, msglen, "unknown control '%.60s' (pause, resume, step [MS], speed FACTOR|max)", text);
        return false;
    }
    p->anchored = false; /* the pace starts again from here */
    publish_run(mon, p);
    return true;
}

/* The page's requests on a replay; a paused replay waits here. */
static void replay_serve(Monitor *mon, Pace *p)
{
    do {
        if (mon->paused && !mon->paused_shown) publish_run(mon, p);
        ViewRequest q;
        while (view_take(mon->view, &q)) {
            char msg[VIEW_TEXT_MAX];
            bool ok = q.kind == VIEW_CONTROL && replay_control(mon, p, q.text, msg, sizeof msg);
            if (q.kind == VIEW_COMMAND) snprintf(msg, sizeof msg, "a recording takes no commands");
            view_reply(mon->view, q.id, ok, msg);
        }
    } while (mon->paused && !stop_requested() && (view_wait(mon->view, 250), true));
}

/* ------------------------------------------------------------------------ */
/* Recorded logs                                                             */

static int run_log(Monitor *mon, FILE *f, const char *name)
{
    char err[512];
    RadioLogReader rd;
    if (radio_log_open(&rd, f, name, err, sizeof err) != 0) {
        fprintf(stderr, "botmon: %s\n", err);
        return 2; /* not a radio log: an input error */
    }
    /* Only the simulated radio knows what was sent as well as received. */
    bool truth = strncmp(rd.note, "sim ", 4) == 0;
    mon->trace = link_trace_new(truth, print_message, mon);
    if (mon->trace == NULL) {
        fprintf(stderr, "botmon: out of memory\n");
        return 1;
    }
    RadioLogRecord rec;
    int rc;
    /* a recording to watch plays at its own pace unless --replay says otherwise */
    Pace p = { .replay = mon->opt->replay > 0 ? mon->opt->replay : mon->view ? 1 : 0 };
    if (mon->view) publish_run(mon, &p);
    while ((rc = radio_log_read(&rd, &rec, err, sizeof err)) == 1 && !stop_requested()) {
        if (mon->stepping && rec.t_ms >= mon->step_end) mon->paused = true, mon->stepping = false;
        if (mon->view && (mon->paused || view_pending(mon->view))) replay_serve(mon, &p);
        if (!p.anchored) p = (Pace){ p.replay, true, now_ms(), rec.t_ms };
        while (p.replay > 0 && !stop_requested()) {
            uint32_t due = (uint32_t)((rec.t_ms - p.rec) / p.replay), elapsed = now_ms() - p.wall;
            if (due <= elapsed) break;
            uint32_t ms = due - elapsed > 100 ? 100 : due - elapsed; /* the page's requests meanwhile */
            if (mon->view == NULL) sleep_ms(due - elapsed);
            else if (view_wait(mon->view, (int)ms)) replay_serve(mon, &p);
            if (!p.anchored) p = (Pace){ p.replay, true, now_ms(), rec.t_ms };
        }
        link_trace_record(mon->trace, &rec);
    }
    if (rc < 0) {
        fprintf(stderr, "botmon: %s\n", err);
        return 2; /* a log cut or corrupt: an input error (what came before it was shown) */
    }
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Live                                                                      */

static speed_t baud_code(long baud)
{
    static const struct {
        long baud;
        speed_t code;
    } table[] = {{1200, B1200},   {2400, B2400},   {4800, B4800},   {9600, B9600},
                 {19200, B19200}, {38400, B38400}, {57600, B57600}, {115200, B115200}};
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (table[i].baud == baud) return table[i].code;
    return 0;
}

static int open_device(const Options *o, const char *path)
{
    int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
        fprintf(stderr, "botmon: %s: cannot open: %s\n", path, strerror(errno));
        return -1;
    }
    struct termios t;
    if (tcgetattr(fd, &t) != 0) {
        fprintf(stderr, "botmon: %s: not a serial device: %s\n", path, strerror(errno));
        close(fd);
        return -1;
    }
    speed_t sp = baud_code(o->baud);
    if (sp == 0) {
        fprintf(stderr, "botmon: --baud %ld: not a supported speed (1200..115200)\n", o->baud);
        close(fd);
        return -1;
    }
    /* Raw 8N1: the radio module's framing is binary. */
    t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON | IXOFF);
    t.c_oflag &= ~(tcflag_t)OPOST;
    t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB | CSTOPB);
    t.c_cflag |= CS8 | CREAD | CLOCAL;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    cfsetispeed(&t, sp);
    cfsetospeed(&t, sp);
    if (tcsetattr(fd, TCSANOW, &t) != 0) {
        fprintf(stderr, "botmon: %s: cannot set the line up: %s\n", path, strerror(errno));
        close(fd);
        return -1;
    }
    tcflush(fd, TCIOFLUSH);
    return fd;
}

typedef struct Live {
    Monitor *mon;
    LinkMaster master;
    RadioLogWriter rec;
    bool recording;
    uint32_t t0;
    unsigned stdin_line;
    char linebuf[512];
    size_t linelen;
    bool stdin_open;
    uint32_t silent_retx;
} Live;

static void on_master(void *user, int event, const LinkMsg *m, uint32_t t)
{
    Live *lv = user;
    if (event != LINK_EV_CMD_DONE) return; /* messages reach the trace from the packets */
    lv->mon->cmds_done++;
    if (!lv->mon->opt->quiet && !lv->mon->opt->json) {
        char words[96];
        command_format(&m->u.command.cmd, words, sizeof words);
        printf("%9.3f pc    command done: %s\n", t / 1000.0, words);
    }
}

static void note_packet(Live *lv, uint32_t t, int dir, const uint8_t *p, size_t n)
{
    RadioLogRecord r;
    r.t_ms = t;
    r.dir = (uint8_t)dir;
    r.flags = 0;
    r.len = (uint8_t)n;
    memcpy(r.data, p, n);
    memcpy(r.sent, p, n);
    link_trace_record(lv->mon->trace, &r);
    if (lv->recording) radio_log_write(&lv->rec, &r);
}

static int queue_command(Live *lv, const char *text, const char *where, unsigned line)
{
    RobotCommand c;
    char err[200];
    int rc = command_parse(text, &c, err, sizeof err);
    if (rc < 0) {
        fprintf(stderr, "botmon: %s:%u: %s\n", where, line, err);
        return -1;
    }
    if (rc == 1 && link_master_command(&lv->master, &c) != LINK_OK) {
        fprintf(stderr, "botmon: %s:%u: command queue full, '%s' dropped\n", where, line, text);
        return -1;
    }
    return 0;
}

static void read_stdin(Live *lv)
{
    char buf[256];
    ssize_t n = read(STDIN_FILENO, buf, sizeof buf);
    if (n <= 0) {
        if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
            lv->stdin_open = false;
            if (lv->linelen > 0) { /* a last line without its newline */
                lv->linebuf[lv->linelen] = '\0';
                queue_command(lv, lv->linebuf, "stdin", ++lv->stdin_line);
                lv->linelen = 0;
            }
        }
        return;
    }
    for (ssize_t i = 0; i < n; i++) {
        if (buf[i] == '\n' || lv->linelen + 1 >= sizeof lv->linebuf) {
            lv->linebuf[lv->linelen] = '\0';
            lv->stdin_line++;
            queue_command(lv, lv->linebuf, "stdin", lv->stdin_line);
            lv->linelen = 0;
            if (buf[i] == '\n') continue;
        }
        lv->linebuf[lv->linelen++] = buf[i];
    }
}

/* The page's requests on a live robot: commands go to it; a robot on the
 * radio cannot be paused. */
static void live_serve(Live *lv)
{
    ViewRequest q;
    while (view_take(lv->mon->view, &q)) {
        char msg[VIEW_TEXT_MAX] = "";
        RobotCommand c;
        bool ok = false;
        if (q.kind == VIEW_CONTROL) {
            snprintf(msg, sizeof msg, "a live robot cannot be paused, stepped or sped up");
        } else if (command_parse(q.text, &c, msg, sizeof msg) != 1) {
            if (msg[0] == '\0') snprintf(msg, sizeof msg, "nothing to send");
        } else if (link_master_command(&lv->master, &c) != LINK_OK) {
            snprintf(msg, sizeof msg, "the command queue is full; try again");
        } else {
            ok = true;
            snprintf(msg, sizeof msg, "sent: %.200s", q.text);
        }
        view_reply(lv->mon->view, q.id, ok, msg);
    }
}

static void take_packet(Live *lv, uint32_t t, const uint8_t *pkt, size_t k)
{
    note_packet(lv, t, RADIO_LOG_TO_PC, pkt, k);
    link_master_packet(&lv->master, t, pkt, k);
    lv->silent_retx = 0;
}

/* Read what the device has.  The line is set VMIN=0 VTIME=0, so a read
 * of 0 bytes means only that nothing is waiting: a vanished device shows
 * as POLLHUP/POLLERR (the caller's) or as EIO here.  Returns -1 (with the
 * one line said) when the device is gone, else 0. */
static int read_device(Live *lv, int fd, LinkUart *u, const char *path)
{
    uint8_t buf[512], pkt[LINK_PACKET_MAX];
    ssize_t n = read(fd, buf, sizeof buf);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return 0;
    if (n < 0) {
        fprintf(stderr, "botmon: %s: device went away (%s)\n", path, strerror(errno));
        return -1;
    }
    uint32_t t = now_ms() - lv->t0;
    size_t k;
    for (ssize_t i = 0; i < n; i++) {
        link_uart_put(u, buf[i]);
        while ((k = link_uart_pop(u, pkt)) > 0) take_packet(lv, t, pkt, k);
    }
    return 0;
}

static int write_device(int fd, const uint8_t *p, size_t n, const char *path)
{
    uint32_t t0 = now_ms();
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && (errno == EINTR || errno == EAGAIN)) {
            if (now_ms() - t0 > 2000) {
                fprintf(stderr, "botmon: %s: the device takes no data (2 s)\n", path);
                return -1;
            }
            struct pollfd pf = { .fd = fd, .events = POLLOUT };
            poll(&pf, 1, 10);
            continue;
        }
        if (w <= 0) {
            fprintf(stderr, "botmon: %s: write failed: %s\n", path, strerror(errno));
            return -1;
        }
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static int run_live(Monitor *mon, const char *path)
{
    const Options *o = mon->opt;
    static Live lv;
    memset(&lv, 0, sizeof lv);
    lv.mon = mon;
    char err[512];
    LinkMasterConfig mc = link_master_default();
    mc.timeout_ms = (uint32_t)o->timeout_ms;
    mc.first_seq = (uint8_t)getpid();
    mc.first_cmd_seq = (uint8_t)(now_ms() ^ (uint32_t)getpid());
    mc.fn = on_master;
    mc.user = &lv;
    link_master_init(&lv.master, &mc);
    for (int i = 0; i < o->nsends; i++)
        if (queue_command(&lv, o->sends[i], "--send", (unsigned)(i + 1)) != 0) return 2;
    mon->trace = link_trace_new(false, print_message, mon);
    if (mon->trace == NULL) return 1;
    int fd = open_device(o, path);
    if (fd < 0) return 1;
    if (o->record) {
        char note[300];
        snprintf(note, sizeof note, "botmon live %.200s", path);
        if (radio_log_create(&lv.rec, o->record, note, err, sizeof err) != 0) {
            fprintf(stderr, "botmon: %s\n", err);
            close(fd);
            return 1;
        }
        lv.recording = true;
    }
    /* stdin stays blocking (it may be the shell's terminal); it is only
     * read when poll() says a read will not block. */
    lv.stdin_open = o->nsends == 0;
    lv.t0 = now_ms();
    LinkUart u;
    link_uart_init(&u);
    int rc = 0;
    uint32_t last_retx = 0;
    bool warned = false;
    mon->live = true;
    while (!stop_requested()) {
        uint32_t t = now_ms() - lv.t0;
        if (o->time_ms > 0 && t >= (uint32_t)o->time_ms) break;
        if (o->nsends > 0 && o->time_ms == 0 && link_master_commands_pending(&lv.master) == 0) break;
        if (o->nsends > 0 && o->time_ms == 0 && (uint64_t)t >= (uint64_t)o->give_up_s * 1000u) {
            fprintf(stderr, "botmon: %s: giving up after %ld s: %u command(s) not acknowledged (%s)\n", path,
                    o->give_up_s, (unsigned)link_master_commands_pending(&lv.master),
                    lv.master.stats.answers ? "the robot answers but does not take them" : "no answer from the robot");
            rc = 1;
            break;
        }
        uint8_t pkt[LINK_PACKET_MAX], frame[LINK_UART_FRAME_MAX];
        size_t n = link_master_poll(&lv.master, t, pkt);
        if (n > 0) {
            note_packet(&lv, t, RADIO_LOG_TO_ROBOT, pkt, n);
            if (write_device(fd, frame, link_uart_encode(pkt, n, frame), path) != 0) {
                rc = 1;
                break;
            }
        }
        if (lv.master.stats.retransmissions != last_retx) {
            last_retx = lv.master.stats.retransmissions;
            if (++lv.silent_retx == 20 && !warned) {
                fprintf(stderr, "botmon: %s: no answer from the robot (20 timeouts in a row); still trying\n", path);
                warned = true;
            }
        }
        struct pollfd pf[2] = {{fd, POLLIN, 0}, {STDIN_FILENO, POLLIN, 0}};
        int np = lv.stdin_open ? 2 : 1;
        int ready = poll(pf, (nfds_t)np, 2);
        if (ready < 0 && errno != EINTR) {
            fprintf(stderr, "botmon: poll: %s\n", strerror(errno));
            rc = 1;
            break;
        }
        if (ready > 0 && (pf[0].revents & POLLIN) && read_device(&lv, fd, &u, path) != 0) {
            rc = 1;
            mon->keep_partial = true;
            break;
        }
        /* --send's work done: a robot that then goes (botsim ending after
         * `stop`) is no failure */
        if (o->nsends > 0 && o->time_ms == 0 && link_master_commands_pending(&lv.master) == 0) break;
        if (ready > 0 && (pf[0].revents & (POLLHUP | POLLERR | POLLNVAL))) {
            /* the other end closed (what it left was read above) */
            fprintf(stderr, "botmon: %s: device went away (hang-up)\n", path);
            rc = 1;
            mon->keep_partial = true;
            break;
        }
        if (ready == 0) { /* the line is quiet: release a frame a false sync held */
            size_t k;
            while ((k = link_uart_idle(&u, pkt)) > 0) take_packet(&lv, now_ms() - lv.t0, pkt, k);
        }
        if (np == 2 && (pf[1].revents & (POLLIN | POLLHUP))) read_stdin(&lv);
        if (mon->view && view_pending(mon->view)) live_serve(&lv);
    }
    close(fd);
    mon->uart = u.stats;
    if (lv.recording && radio_log_close(&lv.rec, err, sizeof err) != 0) {
        fprintf(stderr, "botmon: %s\n", err);
        rc = 1;
    }
    if (rc == 0 && link_master_commands_pending(&lv.master) > 0)
        fprintf(stderr, "botmon: %s: %u command(s) not acknowledged\n", path,
                (unsigned)link_master_commands_pending(&lv.master));
    return rc;
}

/* Read the input, whichever kind it is.  Returns the exit status so far;
 * mon->trace stays NULL when nothing could be read. */
static int run_input(Monitor *mon)
{
    const Options *o = mon->opt;
    struct stat st;
    int rc;
    char err[512];
    if (strcmp(o->input, "-") == 0) {
        if (o->nsends) return fail_usage("%s", "--send needs a device, not a log");
        FILE *in = infile_open("-", "the input", err, sizeof err);
        if (in == NULL) {
            fprintf(stderr, "botmon: %s\n", err);
            return 2; /* an input that cannot be read */
        }
        return run_log(mon, in, "stdin");
    }
    if (stat(o->input, &st) != 0) {
        fprintf(stderr, "botmon: %s: %s\n", o->input, strerror(errno));
        return 2;
    }
    if (S_ISCHR(st.st_mode)) {
        if (o->replay > 0) return fail_usage("%s", "--replay needs a log, not a device");
        return run_live(mon, o->input);
    }
    if (S_ISDIR(st.st_mode)) {
        fprintf(stderr, "botmon: %s: is a directory\n", o->input);
        return 2;
    }
    if (o->nsends) return fail_usage("%s", "--send needs a device, not a log");
    FILE *f = infile_open(o->input, "the input", err, sizeof err);
    if (f == NULL) {
        fprintf(stderr, "botmon: %s\n", err);
        return 2;
    }
    rc = run_log(mon, f, o->input);
    infile_close(f);
    return rc;
}

/* The outputs, reserved before any input is read: a path that cannot be
 * written, a picture type not known, or an output that is another output
 * or (once read) the input fails at once. */
static int reserve_outputs(Monitor *mon)
{
    const Options *o = mon->opt;
    char err[512];
    DrawView any = { 0, 0, 100, 100, 100 };
    if (o->graph_png && draw_check(o->graph_png, any, err, sizeof err) != 0) {
        fprintf(stderr, "botmon: %s\n", err);
        return 2;
    }
    if (o->graph && (mon->graph_out = outfile_open(o->graph, err, sizeof err)) == NULL) goto fail;
    if (o->graph_png && (mon->png_out = outfile_open(o->graph_png, err, sizeof err)) == NULL) goto fail;
    return 0;
fail:
    /* an output that is an input, or that cannot be made where the
     * command line names it: found before any work, a usage error */
    fprintf(stderr, "botmon: %s\n", err);
    return 2;
}

/* --map: read before any work, so that a bad map is found at once. */
static int load_map(Monitor *mon)
{
    const Options *o = mon->opt;
    char err[512];
    Qt *tree = NULL;
    if (map_load_tree(o->map, &mon->world, &tree, err, sizeof err) != 0) {
        fprintf(stderr, "botmon: %s\n", err);
        return 2; /* an input error */
    }
    qt_free(tree);
    mon->have_world = true;
    if (!mon->world.has_robot && !o->have_start) {
        fprintf(stderr, "botmon: %s: the map places no robot; give --start X,Y,DEG\n", o->map);
        return 2;
    }
    return 0;
}

/* The live view: the floor (the --map, or none), where the graph sits in
 * it, and what kind of input this is. */
static int start_view(Monitor *mon)
{
    const Options *o = mon->opt;
    char err[512], *json = NULL;
    size_t len = 0;
    ViewConfig cfg = { .listen = o->serve, .program = "botmon" };
    mon->view = view_start(&cfg, err, sizeof err);
    if (mon->view == NULL) {
        fprintf(stderr, "botmon: --serve: %s\n", err);
        return 1;
    }
    struct stat st;
    bool replay = strcmp(o->input, "-") == 0 || stat(o->input, &st) != 0 || !S_ISCHR(st.st_mode);
    char b[128];
    int k = snprintf(b, sizeof b, "{\"event\":\"hello\",\"program\":\"botmon\",\"replay\":%s}", replay ? "true" : "false");
    view_event(mon->view, "hello", b, (size_t)k);
    double f[3] = { 0, 0, 0 };
    if (o->have_start) memcpy(f, o->start, sizeof f);
    else if (mon->have_world) f[0] = mon->world.robot_x, f[1] = mon->world.robot_y, f[2] = mon->world.robot_heading;
    FILE *j = open_memstream(&json, &len);
    if (j == NULL) return 1;
    fputc('{', j);
    if (mon->have_world) map_json_world(j, &mon->world);
    else fputs("\"source\":\"\",\"bounds\":null,\"surfaces\":[],\"groups\":[],\"segments\":[],\"tris\":[],\"placement\":null", j);
    fprintf(j, ",\"model\":[],\"beam\":[],\"frame\":[%g,%g,%g],\"program\":\"botmon\"}", f[0], f[1], f[2]);
    if (fclose(j) == 0) view_set_world(mon->view, json, len);
    free(json);
    fprintf(stderr, "botmon: view: %s\n", view_url(mon->view));
    return 0;
}

int main(int argc, char **argv)
{
    Options o;
    int rc = parse_args(argc, argv, &o);
    if (rc != 0) return rc;
    outfile_signals("botmon", OUTFILE_SIGINT_STOPS);
    signal(SIGPIPE, SIG_IGN);
    Monitor mon;
    memset(&mon, 0, sizeof mon);
    mon.opt = &o;
    rc = reserve_outputs(&mon);
    if (rc == 0 && o.map) rc = load_map(&mon);
    if (rc == 0 && o.serve) rc = start_view(&mon);
    if (rc == 0) rc = run_input(&mon);
    if (outfile_interrupted()) {
        /* what arrived is true, and all there will be: written, and said */
        fprintf(stderr, "botmon: interrupted by %s: the outputs hold what was received until then\n",
                outfile_signal_name(outfile_interrupted()));
        mon.keep_partial = mon.trace != NULL;
        rc = 1;
    }
    if (mon.trace != NULL) {
        rc = finish(&mon, rc);
        link_trace_free(mon.trace);
    } else if (rc == 0) {
        rc = 1;
    }
    view_stop(mon.view);
    outfile_discard(mon.graph_out);
    outfile_discard(mon.png_out);
    if (mon.have_world) map_world_free(&mon.world);
    return rc;
}
