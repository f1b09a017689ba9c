/*
 * botsim - the tick-stepped robot simulator's command line.
 *
 * botsim MAP [options]: load the world (.map or .qt) and the robot model,
 * make a simulator and a session (src/sim/run/session.h), run it, and write
 * what was asked for.  This file is only option parsing and wiring; the
 * AI is found and loaded by src/sim/run/aiload.h, the built-in one as a
 * user's own.  Options are checked before
 * anything runs, every error is one line naming what is wrong, and every
 * number goes through the one number rule (src/api/host/num.h).  Inputs
 * are read through the bounded reader and outputs written through the one
 * output writer (infile.h, outfile.h; docs/files.md): an output that is an
 * input is refused, every output is replaced whole or not at all.  SIGINT
 * ends the run at its next millisecond with complete outputs that say so
 * (exit 1); SIGTERM and SIGHUP abandon it, leaving the old files.  Exit
 * status: 0 a finished run, 1 a failure while running (an interrupted run,
 * a command the AI refused), 2 a usage error.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "api/host/graph_io.h"
#include "api/host/infile.h"
#include "api/host/num.h"
#include "api/host/outfile.h"
#include "sim/run/radio.h"
#include "sim/world/map.h"
#include "sim/world/qt.h"
#include "sim/run/live.h"
#include "sim/run/session.h"
#include "sim/run/plugin.h"
#include "sim/sim.h"

static const char usage[] =
    "usage: botsim MAP [options]\n"
    "  MAP                  a .map or .qt world with a robot placement\n"
    "  --robot FILE         robot model (default: robot.map beside MAP, else the maps/robot.map\n"
    "                       of botsim's source tree (../../maps from build/bin), else ./maps/robot.map)\n"
    "  --ai AI              the AI to run (docs/your-ai.md): topo (default: the topological\n"
    "                       mapper and navigator of src/ai), another built-in by name (the\n"
    "                       examples: wallfollow, bounce), FILE.so, FILE.c or DIR (your own,\n"
    "                       compiled with the system's cc and cached), or none (the script\n"
    "                       drives the robot)\n"
    "  --ai-hang SECONDS    stop an AI step that has not returned after this long (default 10)\n"
    "  --ai-count           count each AI step's instructions, where the host allows it\n"
    "  --ai-strict          an AI step longer than the robot's 35 ms step ends the run (without\n"
    "                       it, overruns are counted in the report and warned of)\n"
    "  --commands FILE|-    the script: AI commands and robot commands (docs/simulator.md)\n"
    "  --seed N             random seed (default 1)\n"
    "  --noise LEVEL        0 exact, 1 realistic (default), higher harsher\n"
    "  --until SECONDS      end the script after this much simulated time (default 3600, at most\n"
    "                       1e6); the run then settles: 3 s more of AI steps, and up to 30 s for\n"
    "                       the radio to deliver (sim_seconds includes them; 'end' skips them)\n"
    "  --report FILE.json   the run's report\n"
    "  --graph FILE         the robot's graph as it last sent it, with truth\n"
    "  --graph-png FILE     a picture of the graph over the map (.png, .svg, .pdf)\n"
    "  --graph-in FILE      load this graph into the AI first (then say 'at NODE DIR')\n"
    "  --log FILE           events as JSON lines\n"
    "  --truth FILE         score the graph in the report against ground truth (maps/*.truth)\n"
    "  --frames DIR         2D frames, one every --every MS of simulated time (default 1000)\n"
    "  --every MS           (needs --frames)\n"
    "  --3d                 also 3D frames (OSMesa; needs --frames)\n"
    "  --3d-camera follow|overview   the 3D frames' camera: behind the robot (default) or\n"
    "                       over the whole floor (needs --3d)\n"
    "  --realtime [FACTOR]  pace the run at FACTOR x real time (default 1), the settling too;\n"
    "                       max: as fast as possible (the default without --serve)\n"
    "  --serve [ADDR:]PORT  the live view: serve a page to watch and steer the run in a browser\n"
    "                       (127.0.0.1 unless ADDR names another; PORT 0: any free one); runs at\n"
    "                       real time unless --realtime says otherwise; without --commands the\n"
    "                       run goes on after its 'map right' until 'end', --until or Ctrl-C\n"
    "  --serve-paused       with --serve: start paused (resume from the page)\n"
    "  --video FILE         the 2D view (with --3d the 3D view beside it) as a video, .mp4\n"
    "                       (H.264) or .webm (VP9), 25 frames a second\n"
    "  --video-rate S       simulated seconds a second of video (default 10)\n"
    "  --video-size WxH     the video's size (default the 2D frames', twice as wide with --3d)\n"
    "  --start X,Y,DEG      start here instead of the map's placement\n"
    "  --start-jitter CM,DEG  displace the start at random by up to CM and DEG (seeded)\n"
    "  --ai-period MS       AI step period (default 35)\n"
    "  --firmware           hardware in the loop: run the AI on the C167 firmware (src/os)\n"
    "                       on its simulated chip, the world driving its pins (docs/firmware.md)\n"
    "  --lcd FILE.png       with --firmware: the robot's LCD as the run ends (256x128)\n"
    "  --radio-log FILE     record the radio's packets both ways\n"
    "  --radio-pty          let a live botmon be the master on a pseudo-terminal\n"
    "  --loss P --corrupt P --bandwidth B --latency MS --turnaround MS   radio channel\n"
    "  --ir-noise K --dark P --slip K --sonar-loss P   fault knobs (docs/faults.md)\n"
    "  --robot-scale F      the robot's tracks go F times the model's cm an encoder tick (0.5..2, default 1)\n"
    "  --gaps P [--gap-width CM]   cut CM-wide gaps (default 3) into the walls, P per metre\n"
    "  --quiet              no summary on stdout\n";

static int bad(const char *msg, const char *what)
{
    fprintf(stderr, "botsim: %s%s%s (see botsim --help)\n", msg, what ? ": " : "", what ? what : "");
    return 2;
}

/* "OPTION: why", as a usage error. */
static int bad_num(const char *opt, const char *msg)
{
    fprintf(stderr, "botsim: %s: %s (see botsim --help)\n", opt, msg);
    return 2;
}

/* --video's file: a name whose codec the video plugin has (the plugin,
 * FFmpeg's libraries, loaded for it now).  0, or 2 said. */
static int video_codec(const char *path)
{
    char why[MAP_ERR_MAX];
    const VideoPlugin *vp = plugin_video(why, sizeof why);
    if (vp == NULL) {
        fprintf(stderr, "botsim: %s\n", why);
        return 2;
    }
    return vp->codec_for(path) ? 0 : bad("--video needs a .mp4 or .webm file name", path);
}

#define WORLD_CM ((NumRange){ 0, MAP_WORLD_CM, true, false })

typedef struct Args {
    const char *map, *robot, *ai, *commands, *report, *graph, *graph_png, *graph_in, *truth, *lcd, *serve;
    bool quiet, have_start, have_period, have_every, have_camera, have_realtime, serve_paused, have_video_opt;
    AiloadOptions ai_opt;
    SimPose start;
    SimOptions sim;
    SessionOptions ses;
    char radio_buf[16][128];
} Args;

/* A numeric option: the next argument within r. */
static int range_opt(int argc, char **argv, int *i, NumRange r, double *out)
{
    if (*i + 1 >= argc) return bad("missing value for", argv[*i]);
    char msg[200];
    if (num_parse(argv[*i + 1], r, out, msg, sizeof msg) != 0) return bad_num(argv[*i], msg);
    (*i)++;
    return 0;
}

static int num_opt(int argc, char **argv, int *i, double lo, double hi, double *out)
{
    return range_opt(argc, argv, i, (NumRange){ lo, hi, false, false }, out);
}

/* A whole-number option: as num_opt, and refusing a fraction. */
static int int_opt(int argc, char **argv, int *i, double lo, double hi, double *out)
{
    return range_opt(argc, argv, i, (NumRange){ lo, hi, false, true }, out);
}

/* A radio option, checked now by the radio's own rules (a usage error),
 * kept whole (never cut to fit). */
static int radio_opt(Args *a, const char *name, const char *value)
{
    if (a->ses.nradio_opts >= 16) return bad("too many radio options", NULL);
    RadioConfig scratch = radio_config_default();
    char msg[200];
    if (radio_config_set(&scratch, name, value, msg, sizeof msg) != 0) return bad(msg, NULL);
    int k = a->ses.nradio_opts++;
    int n = snprintf(a->radio_buf[k], sizeof a->radio_buf[k], "%s=%s", name, value);
    if (n < 0 || (size_t)n >= sizeof a->radio_buf[k]) return bad("radio option value too long", value);
    a->ses.radio_opts[k] = a->radio_buf[k];
    return 0;
}

static int parse(int argc, char **argv, Args *a)
{
    memset(a, 0, sizeof *a);
    a->sim = sim_options_default();
    a->ses = session_options_default();
    a->ai = "topo";
    a->ai_opt = aiload_options_default();
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        double v;
        int rc = 0;
        bool has_next = i + 1 < argc;
#define STR_OPT(name, field)                                                   \
    if (strcmp(o, name) == 0) {                                                \
        if (!has_next) return bad("missing value for", o);                     \
        a->field = argv[++i];                                                  \
        continue;                                                              \
    }
        STR_OPT("--robot", robot)
        STR_OPT("--ai", ai)
        STR_OPT("--commands", commands)
        STR_OPT("--report", report)
        STR_OPT("--graph", graph)
        STR_OPT("--graph-png", graph_png)
        STR_OPT("--graph-in", graph_in)
        STR_OPT("--truth", truth)
        STR_OPT("--lcd", lcd)
        STR_OPT("--log", ses.log_path)
        STR_OPT("--frames", ses.frames_dir)
        STR_OPT("--radio-log", ses.radio_log)
        STR_OPT("--serve", serve)
        STR_OPT("--video", ses.video_path)
#undef STR_OPT
        if (strcmp(o, "--seed") == 0) {
            rc = int_opt(argc, argv, &i, 0, 1e15, &v);
            a->sim.seed = (uint64_t)v;
        } else if (strcmp(o, "--noise") == 0) {
            rc = num_opt(argc, argv, &i, 0, 10, &a->sim.noise);
        } else if (strcmp(o, "--until") == 0) {
            rc = num_opt(argc, argv, &i, 0.001, 1e6, &a->ses.until_s);
        } else if (strcmp(o, "--every") == 0) {
            rc = int_opt(argc, argv, &i, 1, 1e9, &v);
            a->ses.frame_every_ms = (uint32_t)v;
            a->have_every = true;
        } else if (strcmp(o, "--ai-hang") == 0) {
            rc = num_opt(argc, argv, &i, 0.01, 3600, &a->ai_opt.hang_s);
        } else if (strcmp(o, "--ai-count") == 0) {
            a->ai_opt.count_instr = true;
        } else if (strcmp(o, "--ai-strict") == 0) {
            a->ai_opt.strict = true;
        } else if (strcmp(o, "--ai-period") == 0) {
            rc = int_opt(argc, argv, &i, 1, 10000, &v);
            a->ses.ai_period_ms = (uint32_t)v;
            a->have_period = true;
        } else if (strcmp(o, "--3d") == 0) {
            a->ses.frames_3d = true;
        } else if (strcmp(o, "--3d-camera") == 0) {
            if (!has_next) return bad("missing value for", o);
            if (strcmp(argv[i + 1], "follow") != 0 && strcmp(argv[i + 1], "overview") != 0)
                return bad("--3d-camera needs follow or overview, not", argv[i + 1]);
            a->ses.overview_3d = strcmp(argv[++i], "overview") == 0;
            a->have_camera = true;
        } else if (strcmp(o, "--video-rate") == 0) {
            rc = num_opt(argc, argv, &i, 0.04, 1e5, &a->ses.video_rate);
            a->have_video_opt = true;
        } else if (strcmp(o, "--video-size") == 0) {
            /* WxH, even sides: what the encoders take */
            const NumRange r[2] = { { 16, 8192, false, true }, { 16, 8192, false, true } };
            double p[2];
            char msg[200], list[64];
            if (!has_next) return bad("missing value for", o);
            snprintf(list, sizeof list, "%.60s", argv[i + 1]);
            char *x = strchr(list, 'x');
            if (x) *x = ',';
            if (x == NULL || num_list(list, 2, r, p, msg, sizeof msg) != 0) return bad("--video-size needs WxH (16..8192 each)", argv[i + 1]);
            if ((int)p[0] % 2 || (int)p[1] % 2) return bad("--video-size needs even sides", argv[i + 1]);
            a->ses.video_width = (int)p[0];
            a->ses.video_height = (int)p[1];
            a->have_video_opt = true;
            i++;
        } else if (strcmp(o, "--serve-paused") == 0) {
            a->serve_paused = true;
        } else if (strcmp(o, "--realtime") == 0) {
            a->ses.realtime = 1;
            a->have_realtime = true;
            if (has_next && strcmp(argv[i + 1], "max") == 0) {
                a->ses.realtime = 0;
                i++;
            } else if (has_next && num_is_decimal(argv[i + 1])) {
                rc = num_opt(argc, argv, &i, 1e-6, 1e6, &a->ses.realtime);
            }
        } else if (strcmp(o, "--start") == 0) {
            /* a world pose: inside the world, any finite heading */
            const NumRange r[3] = { WORLD_CM, WORLD_CM, { -36000, 36000, false, false } };
            double p[3];
            char msg[200];
            if (!has_next) return bad("missing value for", o);
            if (num_list(argv[i + 1], 3, r, p, msg, sizeof msg) != 0) return bad_num("--start X,Y,DEG", msg);
            a->start = (SimPose){ p[0], p[1], p[2] };
            a->have_start = true;
            i++;
        } else if (strcmp(o, "--firmware") == 0) {
            a->ses.firmware = true;
        } else if (strcmp(o, "--start-jitter") == 0) {
            const NumRange r[2] = { { 0, 1000, false, false }, { 0, 180, false, false } };
            double p[2];
            char msg[200];
            if (!has_next) return bad("missing value for", o);
            if (num_list(argv[i + 1], 2, r, p, msg, sizeof msg) != 0) return bad_num("--start-jitter CM,DEG", msg);
            a->sim.jitter_cm = p[0];
            a->sim.jitter_deg = p[1];
            i++;
        } else if (strcmp(o, "--gaps") == 0) {
            rc = num_opt(argc, argv, &i, 0, 1, &a->sim.gaps);
        } else if (strcmp(o, "--gap-width") == 0) {
            rc = num_opt(argc, argv, &i, 0.1, 100, &a->sim.gap_cm);
        } else if (strcmp(o, "--radio-pty") == 0) {
            a->ses.radio_pty = true;
        } else if (strcmp(o, "--loss") == 0 || strcmp(o, "--corrupt") == 0 || strcmp(o, "--bandwidth") == 0 ||
                   strcmp(o, "--latency") == 0 || strcmp(o, "--turnaround") == 0) {
            if (!has_next) return bad("missing value for", o);
            rc = radio_opt(a, o + 2, argv[++i]);
        } else if (strcmp(o, "--ir-noise") == 0) {
            rc = num_opt(argc, argv, &i, 0, 100, &a->sim.ir_noise);
        } else if (strcmp(o, "--dark") == 0) {
            rc = num_opt(argc, argv, &i, 0, 1, &a->sim.dark);
        } else if (strcmp(o, "--slip") == 0) {
            rc = num_opt(argc, argv, &i, 0, 100, &a->sim.slip);
        } else if (strcmp(o, "--robot-scale") == 0) {
            rc = num_opt(argc, argv, &i, 0.5, 2, &a->sim.robot_scale);
        } else if (strcmp(o, "--sonar-loss") == 0) {
            rc = num_opt(argc, argv, &i, 0, 1, &a->sim.sonar_loss);
        } else if (strcmp(o, "--quiet") == 0) {
            a->quiet = true;
        } else if (strcmp(o, "--help") == 0 || strcmp(o, "-h") == 0) {
            fputs(usage, stdout);
            exit(0);
        } else if (o[0] == '-' && o[1] != '\0') {
            return bad("unknown option", o);
        } else if (a->map == NULL) {
            a->map = o;
        } else {
            return bad("more than one MAP", o);
        }
        if (rc != 0) return rc;
    }
    if (a->map == NULL) return bad("missing MAP", NULL);
    if (a->graph_in && strcmp(a->ai, "none") == 0) return bad("--graph-in needs an AI", NULL);
    /* options that would otherwise do nothing */
    if (a->ses.frames_3d && a->ses.frames_dir == NULL && a->ses.video_path == NULL)
        return bad("--3d needs --frames DIR or --video FILE", NULL);
    if (a->have_video_opt && a->ses.video_path == NULL) return bad("--video-rate and --video-size need --video FILE", NULL);
    if (a->ses.video_path && video_codec(a->ses.video_path) != 0) return 2;
    if (a->have_every && a->ses.frames_dir == NULL) return bad("--every needs --frames DIR", NULL);
    if (a->have_camera && !a->ses.frames_3d) return bad("--3d-camera needs --3d", NULL);
    if (a->ses.firmware && a->have_period)
        return bad("--ai-period does not apply with --firmware (the firmware steps the AI every 35 ms)", NULL);
    if (a->lcd && !a->ses.firmware) return bad("--lcd needs --firmware (the LCD is the firmware's)", NULL);
    if (a->serve_paused && a->serve == NULL) return bad("--serve-paused needs --serve", NULL);
    if (a->serve) {
        uint32_t addr;
        uint16_t port;
        char why[MAP_ERR_MAX];
        const ViewPlugin *vp = plugin_view(why, sizeof why); /* libmicrohttpd, loaded for --serve */
        if (vp == NULL) {
            fprintf(stderr, "botsim: %s\n", why);
            return 2;
        }
        if (vp->parse_listen(a->serve, &addr, &port, why, sizeof why) != 0) return bad("--serve", why);
        if (!a->have_realtime) a->ses.realtime = 1; /* a run to watch goes at the pace of the watcher */
        a->ses.hold = a->commands == NULL;          /* no script: the page is the operator */
    }
    a->ses.progress = isatty(2);
    a->ses.report_path = a->report;
    a->ses.graph_path = a->graph;
    a->ses.graph_png_path = a->graph_png;
    a->ses.lcd_path = a->lcd;
    return 0;
}

/* robot.map beside the MAP; else the installed one (PREFIX/bin/botsim:
 * ../share/navbot/maps/robot.map) or the source tree's, found from where
 * this executable lies (build/bin/botsim: ../../maps/robot.map; the
 * sanitizer build's build/san/bin/botsim: ../../../maps), so that botsim
 * runs from any directory; else ./maps/robot.map. */
static const char *default_robot(const char *map, char *buf, size_t n)
{
    const char *slash = strrchr(map, '/');
    if (slash) {
        snprintf(buf, n, "%.*s/robot.map", (int)(slash - map), map);
        if (access(buf, R_OK) == 0) return buf;
    }
    char exe[4096];
    ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len > 0) {
        exe[len] = '\0';
        char *end = strrchr(exe, '/');
        if (end) {
            *end = '\0';
            static const char *const rel[] = { "../share/navbot", "../..", "../../.." };
            for (size_t k = 0; k < sizeof rel / sizeof rel[0]; k++) {
                int w = snprintf(buf, n, "%s/%s/maps/robot.map", exe, rel[k]);
                if (w > 0 && (size_t)w < n && access(buf, R_OK) == 0) return buf;
            }
        }
    }
    return "maps/robot.map";
}

/* A text input read whole and bounded (infile.h), as a stream for the
 * parsers that read lines. */
static FILE *text_input(const char *path, const char *role, InfileKind kind, char **text, char *err, size_t errlen)
{
    size_t len;
    if (infile_read(path, role, kind, 0, text, &len, err, errlen) != 0) return NULL;
    static char empty[] = "\n"; /* an empty input reads as one blank line (fmemopen wants a byte) */
    FILE *f = len ? fmemopen(*text, len, "r") : fmemopen(empty, 1, "r");
    if (f == NULL) snprintf(err, errlen, "%s: cannot read", path);
    return f;
}

static int load_graph(const char *path, RobotNode **nodes, GraphTruth **truth, size_t *n, GraphTruth *origin,
                      char *err, size_t errlen)
{
    char *text = NULL;
    FILE *f = text_input(path, "--graph-in", INFILE_GRAPH, &text, err, errlen);
    if (f == NULL) {
        free(text);
        return -1;
    }
    size_t cap = 65536;
    *nodes = calloc(cap, sizeof **nodes);
    *truth = calloc(cap, sizeof **truth);
    int rc = (*nodes && *truth) ? graph_io_read(f, path, *nodes, cap, n, *truth, origin, err, errlen) : -1;
    fclose(f);
    free(text);
    return rc;
}

/* After the run: 0, or 1 with one line for a run that was interrupted or
 * in which the AI refused a command (the summary and report say more). */
static int run_status(Session *ses)
{
    const SessionResult *r = session_result(ses);
    if (r->ai_fault[0]) {
        fprintf(stderr, "botsim: %s at %.3f s simulated (the outputs are written, up to there)\n", r->ai_fault,
                r->ai_fault_s);
        return 1;
    }
    if (r->interrupted) {
        fprintf(stderr, "botsim: interrupted by %s at %.3f s simulated (outputs written, marked interrupted)\n",
                outfile_signal_name(r->interrupted), r->interrupted_s);
        return 1;
    }
    if (r->refused) {
        fprintf(stderr, "botsim: the AI refused %u command(s) (the summary and report name the first)\n", r->refused);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    outfile_signals("botsim", OUTFILE_SIGINT_STOPS);
    Args a;
    int rc = parse(argc, argv, &a);
    if (rc != 0) return rc;
    char err[MAP_ERR_MAX], rbuf[4096];
    MapWorld world;
    Qt *tree = NULL;
    if (map_load_tree(a.map, &world, &tree, err, sizeof err) != 0) {
        fprintf(stderr, "botsim: %s\n", err);
        return 2; /* an input error: nothing ran */
    }
    if (a.sim.gaps > 0) {
        /* the gaps are geometry: cut them, then build the tree again */
        double extent = qt_extent(tree);
        int depth = qt_depth(tree);
        qt_free(tree);
        tree = NULL;
        if (map_cut_gaps(&world, a.sim.gaps, a.sim.gap_cm, a.sim.seed) < 0) {
            snprintf(err, sizeof err, "out of memory");
        } else {
            tree = qt_build(&world, extent, depth, err, sizeof err);
        }
        if (tree == NULL) {
            fprintf(stderr, "botsim: %s\n", err);
            map_world_free(&world);
            return 1;
        }
    }
    const char *robot_path = a.robot ? a.robot : default_robot(a.map, rbuf, sizeof rbuf);
    SimRobot *robot = sim_robot_load(robot_path, err, sizeof err);
    RobotNode *gin = NULL;
    GraphTruth *tin = NULL;
    size_t ngin = 0;
    Sim *sim = NULL;
    Session *ses = NULL;
    Live *live = NULL;
    FILE *script = NULL;
    AiloadInfo ai_info;
    char *script_text = NULL;
    rc = 2; /* until the run starts, what fails is the command line or a file it names */
    if (robot == NULL) goto out;
    a.ai_opt.quiet = a.quiet;
    if (aiload_open(a.ai, &a.ai_opt, &ai_info, err, sizeof err) != 0) goto out;
    a.ses.ai = aiload_table();
    a.ses.ai_info = &ai_info;
    if (a.graph_in && load_graph(a.graph_in, &gin, &tin, &ngin, &a.ses.frame, err, sizeof err) != 0) goto out;
    sim = sim_create(&world, tree, robot, a.have_start ? &a.start : NULL, &a.sim, err, sizeof err);
    if (sim == NULL) goto out;
    if (a.commands) {
        script = text_input(a.commands, "--commands", INFILE_SCRIPT, &script_text, err, sizeof err);
        if (script == NULL) goto out;
    }
    if (a.serve) {
        LiveOptions lo = { .listen = a.serve, .step_ms = a.ses.ai_period_ms, .paused = a.serve_paused };
        live = live_new(&lo, &world, robot, err, sizeof err);
        if (live == NULL) goto out;
        a.ses.watch = live_watch(live);
        fprintf(stderr, "botsim: view: %s\n", live_url(live));
    }
    ses = session_create(sim, robot, &world, &a.ses, script, a.commands ? a.commands : "", gin, ngin, tin, err, sizeof err);
    if (ses == NULL) goto out;
    if (a.truth && session_load_truth(ses, a.truth, err, sizeof err) != 0) goto out;
    rc = 1; /* from here on, a failure while running */
    if (session_run(ses, err, sizeof err) != 0) goto out; /* it writes the report, graph and picture */
    if (!a.quiet) session_print_summary(ses, stdout);
    AiloadStats st = aiload_stats();
    if (st.overruns && !session_result(ses)->ai_fault[0])
        fprintf(stderr, "botsim: warning: %llu of the AI's %llu steps took longer than the robot's %d ms step (the worst %.1f ms)\n",
                (unsigned long long)st.overruns, (unsigned long long)st.steps, ROBOT_STEP_MS, st.max_us / 1000.0);
    rc = run_status(ses);
    goto done;
out:
    fprintf(stderr, "botsim: %s\n", err);
    if (outfile_refused()) rc = 2;
done:
    if (script) fclose(script);
    free(script_text);
    live_free(live); /* the pages see the run's end before its outputs are freed */
    session_free(ses);
    sim_free(sim);
    sim_robot_free(robot);
    free(gin);
    free(tin);
    qt_free(tree);
    map_world_free(&world);
    aiload_close();
    return rc;
}
