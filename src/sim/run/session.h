/*
 * session.h - one botsim run: a simulator, an AI, a script, and records.
 *
 * A session ties the simulator to the AI through robot_api.h, steps the AI
 * at its period (never inside an API call), feeds it the commands of a
 * script, carries what the robot sends over the simulated radio, and keeps
 * the records a user asks for: the graph as the robot last sent it (with
 * the true pose of each node's first sending), a JSON-lines event log, a
 * JSON report, and frames.  botsim is option parsing around it; tests and
 * sweeps use it directly.
 *
 * The AI is reached through its table (robot_ai.h), so the simulator
 * library does not depend on any particular AI; botsim loads the one asked
 * for.
 */
#ifndef SESSION_H
#define SESSION_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

#include "api/host/graph_io.h"
#include "robot_ai.h"
#include "robot_api.h"
#include "sim/run/aiload.h"
#include "sim/sim.h"

/* ---- the script (--commands) ------------------------------------------ */

typedef enum {
    SESSION_AI,      /* an AI command (robot_api.h RobotCommand) */
    SESSION_GO,      /* MVGoFowardWA(speed, angle) */
    SESSION_FORWARD, /* MVGoFowardT(speed, ticks) */
    SESSION_TURN,    /* MVTurn(ticks) */
    SESSION_HALT,    /* MVAllStop() */
    SESSION_RESET,   /* MVReset() */
    SESSION_SONAR,   /* a = 0 forward, 1 three-point scan, 2 reset */
    SESSION_BEEP,    /* Beep(a, b) */
    SESSION_WAIT,    /* wait `seconds` of simulated time */
    SESSION_IDLE,    /* wait until the robot is idle (moves and scans done) */
    SESSION_END,     /* end the run */
} SessionCmdKind;

typedef struct SessionCmd {
    SessionCmdKind kind;
    double at;           /* >= 0: issue at this simulated time (s); < 0: in turn */
    int a, b;
    double seconds;
    RobotCommand ai;
    bool near;           /* the node is "the decision node nearest to (x, y)" */
    double x, y;         /* robot frame, cm */
    int line;
} SessionCmd;

/* The largest time a script line may give (@SECONDS, wait SECONDS): the
 * --until maximum. */
#define SESSION_MAX_SECONDS 1e6

/* Parse one script line.  Returns 1 with *out, 0 for blank/comment, -1
 * with a message (no file:line) in err. */
int session_cmd_parse(const char *line, SessionCmd *out, char *err, size_t errlen);

/* ---- the session ----------------------------------------------------------- */

typedef struct Session Session;

/* Someone watching the run as it goes (the live view, src/sim/run/live.h).
 * `event` gets every event of the log, formatted once: the JSON object
 * --log writes as a line (without its newline), even when there is no
 * log.  `tick` is called from the run loop after a simulated millisecond,
 * the first one and then whenever the simulated time reaches what its
 * last call returned (so that a watch costs the loop one comparison a
 * millisecond): it may issue commands (session_command), change the pace
 * (session_set_realtime), or hold the run (a pause) by not returning. */
typedef struct SessionWatch {
    void *ctx;
    void (*event)(void *ctx, const char *json, size_t len);
    uint32_t (*tick)(void *ctx, Session *s); /* returns the simulated ms to be called again at */
} SessionWatch;

typedef struct SessionOptions {
    const RobotAi *ai;             /* NULL: drive by script only */
    const AiloadInfo *ai_info;     /* how aiload found it (the report names it, gives its
                                    * step cost, and a fault ends the run); NULL for an AI
                                    * linked in */
    uint32_t ai_period_ms;     /* default ROBOT_STEP_MS (35) */
    double until_s;            /* stop after this much simulated time (0: 3600) */
    const char *log_path;      /* JSON lines, or NULL */
    const char *frames_dir;    /* PNG frames, or NULL */
    uint32_t frame_every_ms;
    bool frames_3d;
    bool overview_3d;          /* 3D frames from the overview camera, not the follow camera */
    double realtime;           /* 0: as fast as possible; else pace at this factor */
    bool progress;             /* progress on stderr */
    const char *radio_log;     /* radio log path, or NULL */
    bool radio_pty;
    const char *radio_opts[16]; /* "name=value" pairs for radio_config_set */
    int nradio_opts;
    GraphTruth frame;          /* valid: the world pose of the robot's frame (a loaded
                                * graph's origin); else the start pose */
    bool firmware;             /* run the AI on the C167 firmware (src/sim/run/hil.h) */
    const SessionWatch *watch; /* or NULL */
    const char *video_path;    /* --video: the 2D view (and, with frames_3d, the 3D view beside it) as
                                * .mp4 or .webm (src/sim/video/video.h), or NULL */
    double video_rate;         /* simulated seconds a second of video (0: 10) */
    int video_width, video_height; /* the video's size (0: the 2D frames', twice as wide with 3D) */
    bool hold;                 /* the end of the script does not end the run (live commands may follow):
                                * only `end`, --until or a failure do */
    /* Outputs written at the end of session_run (each may be NULL).  session_create
     * creates a temporary for each (and for the logs) in its directory, and
     * checks the picture's type, so that a bad path fails before the run;
     * they are renamed into place only once all have been written, and a
     * failure removes every one. */
    const char *report_path;   /* the report (as session_write_report) */
    const char *graph_path;    /* the graph (as session_write_graph) */
    const char *graph_png_path; /* the picture (as session_write_graph_png) */
    const char *lcd_path;       /* under --firmware, the LCD (as session_write_lcd_png) */
} SessionOptions;

SessionOptions session_options_default(void);

/* A session over a simulator the caller made (and frees after).  The
 * script is read from `script` (NULL: none; the AI then gets "map right").
 * `graph_in`: nodes to load into the AI first (with truth, if known). */
Session *session_create(Sim *sim, const SimRobot *robot, const MapWorld *world, const SessionOptions *opt,
                    FILE *script, const char *script_name, const RobotNode *graph_in, size_t ngraph_in,
                    const GraphTruth *truth_in, char *err, size_t errlen);
void session_free(Session *s);

/* Run to the end: the script (up to until_s), then the settling tail (3 s
 * of AI steps, and up to 30 s for the radio to deliver), then the outputs.
 * A SIGINT (src/api/host/outfile.h, OUTFILE_SIGINT_STOPS) ends the run at
 * the next millisecond instead; the outputs are still written, whole, and
 * the report and result say the run was interrupted and when.
 * Returns 0, or -1 with a message (a failed write, a bad script line, a
 * radio fault, no memory for the collision cache); a failed run leaves no
 * output but the frames written before the failure.  An AI that crashes
 * or hangs (aiload's guard) ends the run where it did, with every output
 * written and saying so: session_run returns 0 and the result's ai_fault
 * says what happened. */
int session_run(Session *s, char *err, size_t errlen);

/* Outputs, after the run, one at a time (each under a temporary name
 * renamed into place; session_run's outputs are all or nothing). */
int session_write_report(Session *s, const char *path, char *err, size_t errlen);
int session_write_graph(Session *s, const char *path, char *err, size_t errlen);
int session_write_graph_png(Session *s, const char *path, char *err, size_t errlen);
/* Under --firmware: the robot's LCD as it ends the run (hil_write_lcd_png). */
int session_write_lcd_png(Session *s, const char *path, char *err, size_t errlen);
void session_print_summary(Session *s, FILE *f);

/* Ground truth to score the graph against (maps/NAME.truth): the
 * junctions, each wanting a decision node within 100 cm, and the cubicle
 * openings, each wanting an unknown node within 120 cm.  Read by the
 * session only - never by the AI.  Returns 0, or -1 with "FILE:LINE: ...". */
int session_load_truth(Session *s, const char *path, char *err, size_t errlen);

/* What tests look at. */
typedef struct SessionResult {
    double sim_s, wall_s;
    uint32_t nodes[4];     /* by ROBOT_NODE_* type */
    uint32_t loops_closed;
    double loop_gap_cm;
    double node_err_mean, node_err_max;
    int goal;              /* last goal node, -1 if none */
    bool goal_reached;
    double goal_err_cm;
    uint32_t navigations, navigations_ok;
    uint32_t collisions;
    uint8_t last_status;
    double decision_err_mean, decision_err_max; /* decision nodes against their truth */
    int junctions, junctions_found;             /* with session_load_truth */
    int openings, openings_found;
    char ai_fault[256];                         /* what the AI did wrong, ending the run ("": nothing) */
    double ai_fault_s;                          /* ... at this simulated time */
    uint32_t refused;      /* AI commands the AI refused (ROBOT_STATUS_BAD_COMMAND) */
    int refused_line;      /* the first one's script line (0: the default command or the radio) */
    int interrupted;       /* the signal that ended the run early (SIGINT), or 0 */
    double interrupted_s;  /* ... at this simulated time */
} SessionResult;
const SessionResult *session_result(Session *s);

/* The graph as last sent, and each node's truth (parallel arrays). */
size_t session_graph(const Session *s, const RobotNode **nodes, const GraphTruth **truth);

/* ---- while it runs (from a SessionWatch's tick) --------------------------------- */

/* One line of a commands file, issued now (logged as a "command" event
 * from `from`).  A time (@SECONDS) is refused: a live line is issued when
 * it comes.  Returns 0, or -1 with a message. */
int session_command(Session *s, const char *line, const char *from, char *err, size_t errlen);
/* Pace the run at `factor` times real time from now on (0: as fast as
 * possible); also what a watch calls after holding the run, so that the
 * pause is not made up for. */
void session_set_realtime(Session *s, double factor);
double session_realtime(const Session *s);
Sim *session_sim(Session *s);
/* The world pose of the robot's frame (where the graph is drawn). */
SimPose session_frame(const Session *s);
uint32_t session_loops(const Session *s);
/* True once the run is ending: `end` was issued, or it failed. */
bool session_ending(const Session *s);
/* The pose the robot last reported over the radio (robot frame: x, y cm,
 * heading degrees), as the internal monitor received it; false if none
 * yet (or a live botmon is the monitor). */
bool session_reported_pose(const Session *s, double pose[3]);

#endif
