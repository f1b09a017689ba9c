/*
 * live.h - botsim's side of the live view (botsim --serve).
 *
 * A Live owns the view's server (src/tools/view/view.h) and is the run's
 * SessionWatch: every event of the log goes into the view's stream as it
 * is (node and status events also kept as the latest state, for a page
 * that comes late); while a page watches, the robot's true pose, its IR
 * rays, the sonar's last ping and the bumps are sampled at most 30 times
 * a second of wall time (the "tick" event), with the pose the robot
 * reported over the radio ("pose") and the run's state ("run": simulated
 * time, paused, speed, the measured real-time factor).  Between simulated
 * milliseconds it carries out what the page asked: pause (the run loop
 * waits inside the tick, on the view's request queue, so a paused run
 * costs nothing), resume, step (run MS more, then pause: by default one
 * AI period), speed (a real-time factor, or max), and commands-file lines
 * (session_command), looked for every 10 simulated ms.  With nobody
 * watching, the run loop pays one comparison a millisecond and a call
 * every ten: nothing is sampled and nothing formatted but the log's own
 * events (kept for a page that comes).
 */
#ifndef LIVE_H
#define LIVE_H

#include <stddef.h>
#include <stdint.h>

#include "sim/run/session.h"
#include "sim/world/map.h"

typedef struct Live Live;

typedef struct LiveOptions {
    const char *listen;   /* --serve's argument: PORT or ADDR:PORT */
    uint32_t step_ms;     /* a step's length (0: 35, the AI's period) */
    bool paused;          /* start paused */
} LiveOptions;

/* Start the server.  The world and robot are drawn from when the run
 * starts (they must outlive the Live).  NULL with a message. */
Live *live_new(const LiveOptions *o, const MapWorld *world, const SimRobot *robot, char *err, size_t errlen);

/* The watch to put into SessionOptions.watch. */
const SessionWatch *live_watch(Live *lv);

/* "http://127.0.0.1:PORT/" (with the token when one is needed). */
const char *live_url(const Live *lv);

/* Tell the pages the run has ended, let them take the last events (up to
 * a second), stop the server. */
void live_free(Live *lv);

#endif
