/*
 * view_http.c - the live view's HTTP side: libmicrohttpd with a thread per
 * connection (capped), the endpoints of view.h, and the token.
 *
 * A thread per connection because an /events stream blocks: its content
 * reader waits on the hub (view_hub_read) for up to 2 s and then sends a
 * comment line, which also tells it when the browser has gone.  A POST
 * waits up to 2 s for the run thread's answer.  Neither ever holds the
 * hub's mutex while it waits on the network, so a slow or stuck browser
 * costs its own thread only; beyond the connection cap libmicrohttpd
 * closes new connections at once, beyond the stream cap /events says 503.
 *
 * Request bodies are collected up to VIEW_TEXT_MAX - 1 bytes; more is 413.
 * Header space per connection is bounded by libmicrohttpd's memory limit
 * (16 KiB here), beyond which it answers 431 itself, and it answers
 * malformed requests with 400.  libmicrohttpd's own messages are kept off
 * standard error (its logger is a no-op): a bad request is the browser's
 * problem, not the run's.
 */
#include "tools/view/view_hub.h"

#include "api/host/num.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <microhttpd.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#define STREAM_WAIT_MS 2000 /* an idle stream sends a comment this often */
#define REPLY_WAIT_MS 2000
#define MEMORY_LIMIT (16 * 1024)

struct View {
    ViewHub hub;
    struct MHD_Daemon *mhd;
    char program[16];
    char url[96];
    char token[33];
    bool need_token;
    uint16_t port;
    int max_streams;
    atomic_int in_flight;     /* requests begun and not yet answered in full */
};

/* One request's state between libmicrohttpd's calls: its body so far. */
typedef struct Req {
    char body[VIEW_TEXT_MAX];
    size_t len;
    bool too_big;
} Req;

static void quiet(void *cls, const char *fmt, va_list ap)
{
    (void)cls, (void)fmt, (void)ap;
}

/* ---- the address ------------------------------------------------------------- */

int view_parse_listen(const char *s, uint32_t *addr_be, uint16_t *port, char *err, size_t errlen)
{
    char host[64] = "127.0.0.1";
    const char *colon = strrchr(s, ':'), *ps = s;
    if (colon) {
        if ((size_t)(colon - s) >= sizeof host || colon == s) {
            snprintf(err, errlen, "'%.80s': expected PORT or ADDR:PORT", s);
            return -1;
        }
        snprintf(host, sizeof host, "%.*s", (int)(colon - s), s);
        ps = colon + 1;
    }
    double p;
    char why[120];
    if (num_parse(ps, (NumRange){ 0, 65535, false, true }, &p, why, sizeof why) != 0) {
        snprintf(err, errlen, "'%.80s': the port must be 0..65535 (0: any free port): %s", s, why);
        return -1;
    }
    struct in_addr a;
    if (inet_pton(AF_INET, host, &a) != 1) {
        snprintf(err, errlen, "'%.80s': '%s' is not an IPv4 address", s, host);
        return -1;
    }
    *addr_be = a.s_addr;
    *port = (uint16_t)p;
    return 0;
}

static bool loopback(uint32_t addr_be) { return (ntohl(addr_be) >> 24) == 127; }

static int make_token(char *out, size_t n)
{
    unsigned char b[16];
    if (getrandom(b, sizeof b, 0) != (ssize_t)sizeof b) return -1;
    for (size_t i = 0; i < sizeof b && 2 * i + 2 < n; i++) snprintf(out + 2 * i, 3, "%02x", b[i]);
    return 0;
}

/* ---- responses ---------------------------------------------------------------- */

static enum MHD_Result send_buf(struct MHD_Connection *c, unsigned code, const char *type, const void *data,
                                size_t len, enum MHD_ResponseMemoryMode mode)
{
    struct MHD_Response *r = MHD_create_response_from_buffer(len, (void *)data, mode);
    if (r == NULL) return MHD_NO;
    MHD_add_response_header(r, "Content-Type", type);
    MHD_add_response_header(r, "Cache-Control", "no-store");
    MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
    if (code == MHD_HTTP_METHOD_NOT_ALLOWED) MHD_add_response_header(r, "Allow", "GET, HEAD, POST");
    enum MHD_Result rc = MHD_queue_response(c, code, r);
    MHD_destroy_response(r);
    return rc;
}

static enum MHD_Result send_text(struct MHD_Connection *c, unsigned code, const char *msg)
{
    char buf[VIEW_TEXT_MAX + 64];
    int n = snprintf(buf, sizeof buf, "%s\n", msg);
    return send_buf(c, code, "text/plain; charset=utf-8", buf, (size_t)n, MHD_RESPMEM_MUST_COPY);
}

static enum MHD_Result send_page(View *v, struct MHD_Connection *c)
{
    struct MHD_Response *r =
        MHD_create_response_from_buffer(view_page_html_len, (void *)view_page_html, MHD_RESPMEM_PERSISTENT);
    if (r == NULL) return MHD_NO;
    MHD_add_response_header(r, "Content-Type", "text/html; charset=utf-8");
    MHD_add_response_header(r, "Cache-Control", "no-store");
    MHD_add_response_header(r, "X-Content-Type-Options", "nosniff");
    /* the page loads nothing from anywhere else: no internet resource */
    MHD_add_response_header(r, "Content-Security-Policy",
                            "default-src 'self'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src 'self' data:");
    MHD_add_response_header(r, "X-View-Program", v->program);
    enum MHD_Result rc = MHD_queue_response(c, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return rc;
}

static enum MHD_Result send_world(View *v, struct MHD_Connection *c)
{
    size_t len = 0;
    char *w = view_hub_world_copy(&v->hub, &len);
    if (w == NULL) return send_buf(c, MHD_HTTP_OK, "application/json", "null", 4, MHD_RESPMEM_PERSISTENT);
    return send_buf(c, MHD_HTTP_OK, "application/json", w, len, MHD_RESPMEM_MUST_FREE);
}

static enum MHD_Result send_state(View *v, struct MHD_Connection *c)
{
    size_t len = 0;
    char *s = view_hub_snapshot(&v->hub, false, &len);
    if (s == NULL) return send_text(c, MHD_HTTP_SERVICE_UNAVAILABLE, "out of memory");
    return send_buf(c, MHD_HTTP_OK, "application/x-ndjson", s, len, MHD_RESPMEM_MUST_FREE);
}

/* ---- /events ---------------------------------------------------------------- */

typedef struct Stream {
    View *v;
    ViewCursor cur;
} Stream;

static ssize_t stream_read(void *cls, uint64_t pos, char *buf, size_t max)
{
    (void)pos;
    Stream *st = cls;
    long n = view_hub_read(&st->v->hub, &st->cur, buf, max, STREAM_WAIT_MS);
    if (n < 0) return MHD_CONTENT_READER_END_OF_STREAM;
    if (n > 0) return (ssize_t)n;
    /* nothing for a while: a comment keeps proxies from closing the line,
     * and writing it is how a browser that left is noticed */
    static const char ping[] = ": ping\n\n";
    if (max < sizeof ping - 1) return 0;
    memcpy(buf, ping, sizeof ping - 1);
    return (ssize_t)(sizeof ping - 1);
}

static void stream_free(void *cls)
{
    Stream *st = cls;
    view_hub_cursor_free(&st->v->hub, &st->cur);
    free(st);
}

static enum MHD_Result send_events(View *v, struct MHD_Connection *c)
{
    Stream *st = calloc(1, sizeof *st);
    if (st == NULL) return send_text(c, MHD_HTTP_SERVICE_UNAVAILABLE, "out of memory");
    st->v = v;
    if (!view_hub_open(&v->hub, &st->cur, v->max_streams)) {
        free(st);
        return send_text(c, MHD_HTTP_SERVICE_UNAVAILABLE, "too many viewers; close one and try again");
    }
    struct MHD_Response *r = MHD_create_response_from_callback(MHD_SIZE_UNKNOWN, 16 * 1024, stream_read, st, stream_free);
    if (r == NULL) {
        stream_free(st);
        return MHD_NO;
    }
    MHD_add_response_header(r, "Content-Type", "text/event-stream");
    MHD_add_response_header(r, "Cache-Control", "no-store");
    enum MHD_Result rc = MHD_queue_response(c, MHD_HTTP_OK, r);
    MHD_destroy_response(r);
    return rc;
}

/* ---- POST /control and /command ------------------------------------------------- */

/* The same length and bytes, in time independent of where they differ. */
static bool token_equal(const char *a, const char *b)
{
    size_t n = strlen(b);
    if (strlen(a) != n) return false;
    unsigned char d = 0;
    for (size_t i = 0; i < n; i++) d |= (unsigned char)(a[i] ^ b[i]);
    return d == 0;
}

/* The body without surrounding white space; false if it holds a control
 * character (one line of text is all a request may be). */
static bool clean_body(Req *q)
{
    q->body[q->len] = '\0';
    char *p = q->body, *e = q->body + q->len;
    while (p < e && (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n')) p++;
    while (e > p && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n')) e--;
    for (const char *k = p; k < e; k++) {
        if ((unsigned char)*k < 0x20 || *k == 0x7f) return false;
    }
    memmove(q->body, p, (size_t)(e - p));
    q->body[e - p] = '\0';
    return true;
}

static enum MHD_Result post(View *v, struct MHD_Connection *c, ViewRequestKind kind, Req *q)
{
    const char *tok = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "X-View-Token");
    if (tok == NULL) return send_text(c, MHD_HTTP_FORBIDDEN, "a request from the page needs the X-View-Token header");
    if (v->need_token && !token_equal(tok, v->token))
        return send_text(c, MHD_HTTP_FORBIDDEN, "wrong token: commands need the token botsim printed at start");
    if (q->too_big) return send_text(c, MHD_HTTP_CONTENT_TOO_LARGE, "the request is too long (one line of at most 511 bytes)");
    if (!clean_body(q)) return send_text(c, MHD_HTTP_BAD_REQUEST, "one line of text, please: no control characters");
    if (q->body[0] == '\0') return send_text(c, MHD_HTTP_BAD_REQUEST, "empty request");
    uint32_t id = view_hub_request(&v->hub, kind, q->body);
    if (id == 0) return send_text(c, MHD_HTTP_SERVICE_UNAVAILABLE, "too many requests waiting; try again");
    bool ok = false;
    char msg[VIEW_TEXT_MAX];
    if (!view_hub_await(&v->hub, id, REPLY_WAIT_MS, &ok, msg, sizeof msg)) return send_text(c, MHD_HTTP_ACCEPTED, "queued");
    return send_text(c, ok ? MHD_HTTP_OK : MHD_HTTP_UNPROCESSABLE_CONTENT, msg[0] ? msg : ok ? "ok" : "refused");
}

/* ---- the handler ---------------------------------------------------------------- */

/* Take a piece of the body (libmicrohttpd hands it over in pieces). */
static void take_body(Req *q, const char *data, size_t n)
{
    if (q->len + n >= sizeof q->body) {
        q->too_big = true; /* read on and drop, so the answer can be given */
        return;
    }
    memcpy(q->body + q->len, data, n);
    q->len += n;
}

static enum MHD_Result route(View *v, struct MHD_Connection *c, const char *url, const char *method, Req *q)
{
    bool get = strcmp(method, "GET") == 0 || strcmp(method, "HEAD") == 0, is_post = strcmp(method, "POST") == 0;
    static const char *const gets[] = { "/", "/world", "/events", "/state", NULL };
    int g = -1;
    for (int i = 0; gets[i]; i++) {
        if (strcmp(url, gets[i]) == 0) g = i;
    }
    int p = strcmp(url, "/control") == 0 ? 0 : strcmp(url, "/command") == 0 ? 1 : -1;
    if (g < 0 && p < 0) return send_text(c, MHD_HTTP_NOT_FOUND, "no such page (/, /world, /events, /state; POST /control, /command)");
    if ((g >= 0 && !get) || (p >= 0 && !is_post)) return send_text(c, MHD_HTTP_METHOD_NOT_ALLOWED, "method not allowed");
    if (g >= 0 && q->too_big) return send_text(c, MHD_HTTP_CONTENT_TOO_LARGE, "a GET takes no body");
    switch (g) {
    case 0: return send_page(v, c);
    case 1: return send_world(v, c);
    case 2: return send_events(v, c);
    case 3: return send_state(v, c);
    default: return post(v, c, p == 0 ? VIEW_CONTROL : VIEW_COMMAND, q);
    }
}

static enum MHD_Result handler(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                               const char *version, const char *data, size_t *size, void **req_cls)
{
    (void)version;
    View *v = cls;
    Req *q = *req_cls;
    if (q == NULL) {
        q = calloc(1, sizeof *q);
        if (q == NULL) return MHD_NO;
        *req_cls = q;
        atomic_fetch_add(&v->in_flight, 1);
        return MHD_YES;
    }
    if (*size > 0) {
        take_body(q, data, *size);
        *size = 0;
        return MHD_YES;
    }
    return route(v, c, url, method, q);
}

static void completed(void *cls, struct MHD_Connection *c, void **req_cls, enum MHD_RequestTerminationCode why)
{
    (void)c, (void)why;
    View *v = cls;
    if (*req_cls) atomic_fetch_sub(&v->in_flight, 1);
    free(*req_cls);
    *req_cls = NULL;
}

/* ---- life cycle ------------------------------------------------------------------ */

static struct MHD_Daemon *start_mhd(View *v, const ViewConfig *cfg, const struct sockaddr_in *sa)
{
    unsigned flags = MHD_USE_THREAD_PER_CONNECTION | MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_POLL | MHD_USE_ITC;
    if (sa == NULL) flags |= MHD_USE_NO_LISTEN_SOCKET;
    unsigned limit = cfg->max_connections > 0 ? (unsigned)cfg->max_connections : 64;
    if (sa == NULL) {
        return MHD_start_daemon(flags, 0, NULL, NULL, handler, v, MHD_OPTION_CONNECTION_LIMIT, limit,
                                MHD_OPTION_CONNECTION_TIMEOUT, 10u, MHD_OPTION_CONNECTION_MEMORY_LIMIT,
                                (size_t)MEMORY_LIMIT, MHD_OPTION_EXTERNAL_LOGGER, quiet, NULL,
                                MHD_OPTION_NOTIFY_COMPLETED, completed, v, MHD_OPTION_END);
    }
    return MHD_start_daemon(flags, ntohs(sa->sin_port), NULL, NULL, handler, v, MHD_OPTION_SOCK_ADDR, sa,
                            MHD_OPTION_CONNECTION_LIMIT, limit, MHD_OPTION_CONNECTION_TIMEOUT, 10u,
                            MHD_OPTION_CONNECTION_MEMORY_LIMIT, (size_t)MEMORY_LIMIT, MHD_OPTION_EXTERNAL_LOGGER,
                            quiet, NULL, MHD_OPTION_NOTIFY_COMPLETED, completed, v, MHD_OPTION_END);
}

static void set_url(View *v, uint32_t addr_be)
{
    char host[INET_ADDRSTRLEN] = "127.0.0.1";
    struct in_addr a = { addr_be };
    inet_ntop(AF_INET, &a, host, sizeof host);
    if (v->need_token) snprintf(v->url, sizeof v->url, "http://%s:%u/?token=%s", host, v->port, v->token);
    else snprintf(v->url, sizeof v->url, "http://%s:%u/", host, v->port);
}

View *view_start(const ViewConfig *cfg, char *err, size_t errlen)
{
    struct sockaddr_in sa;
    memset(&sa, 0, sizeof sa);
    sa.sin_family = AF_INET;
    uint16_t port = 0;
    if (cfg->listen && view_parse_listen(cfg->listen, &sa.sin_addr.s_addr, &port, err, errlen) != 0) return NULL;
    sa.sin_port = htons(port);
    View *v = calloc(1, sizeof *v);
    if (v == NULL || view_hub_init(&v->hub, cfg->ring_bytes, err, errlen) != 0) {
        if (v == NULL) snprintf(err, errlen, "out of memory");
        free(v);
        return NULL;
    }
    snprintf(v->program, sizeof v->program, "%s", cfg->program ? cfg->program : "view");
    v->max_streams = cfg->max_streams > 0 ? cfg->max_streams : 16;
    if (v->max_streams > VIEW_READERS) v->max_streams = VIEW_READERS;
    v->need_token = cfg->listen && !loopback(sa.sin_addr.s_addr);
    if (v->need_token && make_token(v->token, sizeof v->token) != 0) {
        snprintf(err, errlen, "cannot make a token: %s", strerror(errno));
        goto fail;
    }
    v->mhd = start_mhd(v, cfg, cfg->listen ? &sa : NULL);
    if (v->mhd == NULL) {
        snprintf(err, errlen, "cannot listen on %s: %s", cfg->listen ? cfg->listen : "(none)",
                 errno ? strerror(errno) : "libmicrohttpd refused");
        goto fail;
    }
    const union MHD_DaemonInfo *di = cfg->listen ? MHD_get_daemon_info(v->mhd, MHD_DAEMON_INFO_BIND_PORT) : NULL;
    v->port = di ? di->port : port;
    set_url(v, sa.sin_addr.s_addr);
    return v;
fail:
    view_hub_destroy(&v->hub);
    free(v);
    return NULL;
}

void view_stop(View *v)
{
    if (v == NULL) return;
    static const char end[] = "{\"event\":\"end\"}";
    view_hub_event(&v->hub, "end", end, sizeof end - 1);
    view_hub_drain(&v->hub, 1000);
    view_hub_close(&v->hub);
    /* the streams end now; an answer on its way (the `end` that ended
     * the run, say) is let out before the connections go */
    for (int waited = 0; atomic_load(&v->in_flight) > 0 && waited < 1000; waited += 10) {
        struct timespec t = { 0, 10000000L };
        nanosleep(&t, NULL);
    }
    MHD_stop_daemon(v->mhd);
    view_hub_destroy(&v->hub);
    free(v);
}

const char *view_url(const View *v) { return v->url; }
uint16_t view_port(const View *v) { return v->port; }
const char *view_token(const View *v) { return v->need_token ? v->token : NULL; }

void view_set_world(View *v, const char *json, size_t len) { view_hub_world(&v->hub, json, len); }
void view_event(View *v, const char *key, const char *json, size_t len) { view_hub_event(&v->hub, key, json, len); }
void view_forget(View *v, const char *key) { view_hub_forget(&v->hub, key); }
bool view_watched(const View *v) { return atomic_load_explicit(&v->hub.streams, memory_order_relaxed) > 0; }
bool view_pending(const View *v) { return atomic_load_explicit(&v->hub.pending, memory_order_relaxed) > 0; }
bool view_take(View *v, ViewRequest *out) { return view_hub_take(&v->hub, out); }
void view_reply(View *v, uint32_t id, bool ok, const char *msg) { view_hub_reply(&v->hub, id, ok, msg); }
bool view_wait(View *v, int timeout_ms) { return view_hub_wait_request(&v->hub, timeout_ms); }

int view_add_connection(View *v, int fd)
{
    struct sockaddr_in sa;
    memset(&sa, 0, sizeof sa);
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (MHD_add_connection(v->mhd, fd, (const struct sockaddr *)&sa, sizeof sa) != MHD_YES) {
        close(fd);
        return -1;
    }
    return 0;
}
