/*
 * view.h - the live view: one page in the browser that watches a running
 * program (botsim, botmon, mapedit), served by the program itself.
 *
 * A View is a small HTTP server (libmicrohttpd, a thread per connection,
 * capped) and the exchange between it and the program's run thread.  The
 * run thread never waits on a browser:
 *
 *   - it publishes events (JSON objects, the same objects botsim's --log
 *     writes a line each) with view_event(); an event may also be kept as
 *     the latest state under a key ("node:12", "status", "run"), and the
 *     kept events are what a browser gets first when it connects, or again
 *     when it falls so far behind that the bounded ring has overwritten
 *     what it had not read: the latest state, never an unbounded backlog;
 *   - with nobody watching, an event only updates the kept state (the ring
 *     is not written), and view_watched() lets the caller skip making the
 *     events only a watcher needs (the robot's pose many times a second);
 *   - requests from the page (POST /control: pause, resume, step, speed;
 *     POST /command: one line of a commands file) wait in a bounded queue
 *     that the run thread drains between its steps with view_take() and
 *     answers with view_reply(); view_pending() is one relaxed atomic load,
 *     cheap enough to ask every simulated millisecond.
 *
 * Each side holds the one mutex only to copy bytes in or out.
 *
 * Endpoints: GET / (the page, embedded at build time from view.html),
 * GET /world (the floor: whatever JSON the program set with
 * view_set_world), GET /events (Server-Sent Events: the kept state, then
 * the stream), GET /state (the kept state as JSON lines, for scripts),
 * POST /control and POST /command (a text body of at most VIEW_TEXT_MAX
 * bytes).  A POST must carry the header X-View-Token (so that no other
 * site's page can post to a loopback server through the user's browser);
 * when the server listens beyond loopback the header must hold the token
 * view_token() gives (printed at start), and viewing alone needs none.
 * Anything else gets a clean HTTP error (400, 403, 404, 405, 413, 503).
 * docs/live-view.md has the whole design.
 */
#ifndef VIEW_H
#define VIEW_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define VIEW_TEXT_MAX 512   /* a request's body, including the NUL */
#define VIEW_EVENT_MAX 65536 /* the largest event published (bytes of JSON) */

typedef struct View View;

typedef struct ViewConfig {
    /* "PORT" or "ADDR:PORT" (ADDR an IPv4 address; default 127.0.0.1;
     * PORT 0: any free port, view_port() says which).  NULL: no listening
     * socket at all (tests and the fuzzer hand connections over with
     * view_add_connection). */
    const char *listen;
    const char *program;   /* "botsim", "botmon", "mapedit": the page adapts its controls */
    size_t ring_bytes;     /* the event ring (0: 1 MiB) */
    int max_streams;       /* /events streams at once (0: 16); more get 503 */
    int max_connections;   /* connections at once (0: 64); more are closed at once */
} ViewConfig;

/* Parse "PORT" or "ADDR:PORT" (the --serve argument).  Returns 0, or -1
 * with a message. */
int view_parse_listen(const char *s, uint32_t *addr_be, uint16_t *port, char *err, size_t errlen);

/* Start the server (its threads run until view_stop).  NULL with a
 * message: a bad address, a port in use, no memory. */
View *view_start(const ViewConfig *cfg, char *err, size_t errlen);

/* Publish {"event":"end"}, give the open streams up to a second to take
 * what is left, stop the server and free everything. */
void view_stop(View *v);

/* "http://ADDR:PORT/", with "?token=..." when commands need one. */
const char *view_url(const View *v);
uint16_t view_port(const View *v);
/* The token commands need, or NULL (listening on loopback). */
const char *view_token(const View *v);

/* ---- the run thread's side ---------------------------------------------- */

/* The floor as JSON, served at /world; each call bumps its version and
 * publishes {"event":"world","version":N} (kept under "world"), so open
 * pages fetch it again. */
void view_set_world(View *v, const char *json, size_t len);

/* Publish one event (a JSON object, no newline).  key non-NULL: also keep
 * it as the latest state under that key (replacing the one before).  An
 * event longer than VIEW_EVENT_MAX is dropped. */
void view_event(View *v, const char *key, const char *json, size_t len);

/* Forget the state kept under key (a node the program dropped). */
void view_forget(View *v, const char *key);

/* True if a browser is streaming /events now (a relaxed atomic load). */
bool view_watched(const View *v);

typedef enum { VIEW_CONTROL, VIEW_COMMAND } ViewRequestKind;

typedef struct ViewRequest {
    uint32_t id;
    ViewRequestKind kind;
    char text[VIEW_TEXT_MAX];   /* the body, trimmed of surrounding white space */
} ViewRequest;

/* True if a request waits (a relaxed atomic load). */
bool view_pending(const View *v);
/* Take the oldest request; false if none. */
bool view_take(View *v, ViewRequest *out);
/* Answer request `id`: ok, and a message for the page (may be NULL).  The
 * HTTP side waits up to 2 s for it, then says 202 (queued). */
void view_reply(View *v, uint32_t id, bool ok, const char *msg);
/* Block until a request waits or timeout_ms passes (a paused run waits
 * here).  True if a request waits. */
bool view_wait(View *v, int timeout_ms);

/* ---- tests and the fuzzer -------------------------------------------------- */

/* Serve one connection on fd (a socket; the View owns it from now on).
 * Returns 0, or -1 if the server would not take it. */
int view_add_connection(View *v, int fd);

/* The page, as embedded (view_page.c, generated from view.html). */
extern const unsigned char view_page_html[];
extern const size_t view_page_html_len;

#endif
