/*
 * view_hub.c - the exchange between the run thread and the HTTP threads
 * (view_hub.h says how it is laid out).
 *
 * Every function takes the mutex for as long as a copy takes and no
 * longer; nothing here ever waits for a browser while holding it.  The
 * run thread's calls (view_hub_event, _world, _take, _reply) never wait
 * on a condition at all.
 */
#include "tools/view/view_hub.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define DEFAULT_RING (1u << 20)
#define SSE_HEAD "data: "
#define SSE_TAIL "\n\n"

int view_hub_init(ViewHub *h, size_t ring_bytes, char *err, size_t errlen)
{
    memset(h, 0, sizeof *h);
    h->ring_size = ring_bytes ? ring_bytes : DEFAULT_RING;
    h->ring = malloc(h->ring_size);
    h->nindex = 1024;
    h->index = calloc(h->nindex, sizeof *h->index);
    if (h->ring == NULL || h->index == NULL) {
        free(h->ring);
        free(h->index);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC); /* waits immune to the wall clock's jumps */
    pthread_mutex_init(&h->mu, NULL);
    pthread_cond_init(&h->data, &ca);
    pthread_cond_init(&h->request, &ca);
    pthread_cond_init(&h->replied, &ca);
    pthread_condattr_destroy(&ca);
    h->next_id = 1;
    atomic_init(&h->streams, 0);
    atomic_init(&h->pending, 0);
    return 0;
}

void view_hub_destroy(ViewHub *h)
{
    for (size_t i = 0; i < h->nkept; i++) free(h->kept[i].json);
    free(h->kept);
    free(h->index);
    free(h->ring);
    free(h->world);
    pthread_cond_destroy(&h->data);
    pthread_cond_destroy(&h->request);
    pthread_cond_destroy(&h->replied);
    pthread_mutex_destroy(&h->mu);
}

/* An absolute CLOCK_MONOTONIC deadline wait_ms from now. */
static struct timespec deadline(int wait_ms)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    t.tv_sec += wait_ms / 1000;
    t.tv_nsec += (long)(wait_ms % 1000) * 1000000L;
    if (t.tv_nsec >= 1000000000L) t.tv_sec++, t.tv_nsec -= 1000000000L;
    return t;
}

/* ---- kept state --------------------------------------------------------------- */

static uint32_t hash(const char *key)
{
    uint32_t x = 2166136261u; /* FNV-1a */
    for (const unsigned char *p = (const unsigned char *)key; *p; p++) x = (x ^ *p) * 16777619u;
    return x;
}

/* The slot of key in the index: its entry's, or the empty one it would take. */
static size_t slot_of(const ViewHub *h, const char *key)
{
    size_t i = hash(key) & (h->nindex - 1);
    while (h->index[i] != 0 && strcmp(h->kept[h->index[i] - 1].key, key) != 0) i = (i + 1) & (h->nindex - 1);
    return i;
}

/* Keep the index at most half full (so a probe ends soon). */
static int grow_index(ViewHub *h)
{
    if (2 * (h->nkept + 1) <= h->nindex) return 0;
    size_t n = h->nindex * 2;
    uint32_t *ni = calloc(n, sizeof *ni);
    if (ni == NULL) return -1;
    free(h->index);
    h->index = ni;
    h->nindex = n;
    for (size_t k = 0; k < h->nkept; k++) h->index[slot_of(h, h->kept[k].key)] = (uint32_t)(k + 1);
    return 0;
}

/* The entry for key, made if need be; NULL when out of memory. */
static ViewKept *kept_entry(ViewHub *h, const char *key)
{
    size_t i = slot_of(h, key);
    if (h->index[i] != 0) return &h->kept[h->index[i] - 1];
    if (grow_index(h) != 0) return NULL;
    if (h->nkept == h->capkept) {
        size_t cap = h->capkept ? h->capkept * 2 : 64;
        ViewKept *nk = realloc(h->kept, cap * sizeof *nk);
        if (nk == NULL) return NULL;
        h->kept = nk;
        h->capkept = cap;
    }
    ViewKept *e = &h->kept[h->nkept];
    memset(e, 0, sizeof *e);
    snprintf(e->key, sizeof e->key, "%s", key);
    h->nkept++;
    h->index[slot_of(h, e->key)] = (uint32_t)h->nkept;
    return e;
}

static void keep(ViewHub *h, const char *key, const char *json, size_t len)
{
    ViewKept *e = kept_entry(h, key);
    if (e == NULL) return; /* out of memory: a late page misses this one state */
    if (len + 1 > e->cap) {
        char *nj = realloc(e->json, len + 1);
        if (nj == NULL) return;
        e->json = nj;
        e->cap = len + 1;
    }
    memcpy(e->json, json, len);
    e->json[len] = '\0';
    e->len = len;
}

void view_hub_forget(ViewHub *h, const char *key)
{
    pthread_mutex_lock(&h->mu);
    size_t i = slot_of(h, key);
    if (h->index[i] != 0) h->kept[h->index[i] - 1].len = 0; /* the entry stays, empty, so the order holds */
    pthread_mutex_unlock(&h->mu);
}

/* ---- the ring ----------------------------------------------------------------- */

static void ring_put(ViewHub *h, const char *p, size_t n)
{
    size_t at = (size_t)(h->head % h->ring_size);
    size_t first = n < h->ring_size - at ? n : h->ring_size - at;
    memcpy(h->ring + at, p, first);
    memcpy(h->ring, p + first, n - first);
    h->head += n;
}

static void ring_event(ViewHub *h, const char *json, size_t len)
{
    if (len + 8 > h->ring_size) return; /* would overwrite itself */
    ring_put(h, SSE_HEAD, sizeof SSE_HEAD - 1);
    ring_put(h, json, len);
    ring_put(h, SSE_TAIL, sizeof SSE_TAIL - 1);
    pthread_cond_broadcast(&h->data);
}

void view_hub_event(ViewHub *h, const char *key, const char *json, size_t len)
{
    if (len > VIEW_EVENT_MAX || memchr(json, '\n', len) != NULL) return; /* an event is one line */
    pthread_mutex_lock(&h->mu);
    if (key) keep(h, key, json, len);
    if (atomic_load_explicit(&h->streams, memory_order_relaxed) > 0) ring_event(h, json, len);
    pthread_mutex_unlock(&h->mu);
}

void view_hub_world(ViewHub *h, const char *json, size_t len)
{
    char *copy = malloc(len + 1);
    if (copy == NULL) return;
    memcpy(copy, json, len);
    copy[len] = '\0';
    char ev[64];
    pthread_mutex_lock(&h->mu);
    free(h->world);
    h->world = copy;
    h->world_len = len;
    int n = snprintf(ev, sizeof ev, "{\"event\":\"world\",\"version\":%u}", ++h->world_version);
    keep(h, "world", ev, (size_t)n);
    if (atomic_load_explicit(&h->streams, memory_order_relaxed) > 0) ring_event(h, ev, (size_t)n);
    pthread_mutex_unlock(&h->mu);
}

char *view_hub_world_copy(ViewHub *h, size_t *len)
{
    pthread_mutex_lock(&h->mu);
    char *copy = h->world ? malloc(h->world_len + 1) : NULL;
    if (copy) {
        memcpy(copy, h->world, h->world_len + 1);
        *len = h->world_len;
    }
    pthread_mutex_unlock(&h->mu);
    return copy;
}

/* Under the mutex: the kept state, each event framed for SSE or as a line,
 * after a {"event":"snapshot"} that tells the page to start over. */
static char *snapshot_locked(ViewHub *h, bool sse, size_t *len)
{
    static const char mark[] = "{\"event\":\"snapshot\"}";
    size_t frame = sse ? sizeof SSE_HEAD - 1 + sizeof SSE_TAIL - 1 : 1;
    size_t total = sizeof mark - 1 + frame + 1;
    for (size_t i = 0; i < h->nkept; i++) total += h->kept[i].len ? h->kept[i].len + frame : 0;
    char *out = malloc(total), *p = out;
    if (out == NULL) return NULL;
    for (size_t i = 0; i <= h->nkept; i++) {
        const char *j = i == 0 ? mark : h->kept[i - 1].json;
        size_t n = i == 0 ? sizeof mark - 1 : h->kept[i - 1].len;
        if (n == 0) continue;
        if (sse) memcpy(p, SSE_HEAD, sizeof SSE_HEAD - 1), p += sizeof SSE_HEAD - 1;
        memcpy(p, j, n), p += n;
        if (sse) memcpy(p, SSE_TAIL, sizeof SSE_TAIL - 1), p += sizeof SSE_TAIL - 1;
        else *p++ = '\n';
    }
    *p = '\0';
    *len = (size_t)(p - out);
    return out;
}

char *view_hub_snapshot(ViewHub *h, bool sse, size_t *len)
{
    pthread_mutex_lock(&h->mu);
    char *s = snapshot_locked(h, sse, len);
    pthread_mutex_unlock(&h->mu);
    return s;
}

/* ---- readers ------------------------------------------------------------------ */

bool view_hub_open(ViewHub *h, ViewCursor *c, int max_streams)
{
    memset(c, 0, sizeof *c);
    bool ok = false;
    pthread_mutex_lock(&h->mu);
    if (!h->closing && atomic_load(&h->streams) < max_streams) {
        for (size_t i = 0; i < VIEW_READERS && !ok; i++) {
            if (h->readers[i] == NULL) h->readers[i] = c, ok = true;
        }
    }
    if (ok) atomic_fetch_add(&h->streams, 1);
    pthread_mutex_unlock(&h->mu);
    return ok;
}

void view_hub_cursor_free(ViewHub *h, ViewCursor *c)
{
    pthread_mutex_lock(&h->mu);
    for (size_t i = 0; i < VIEW_READERS; i++) {
        if (h->readers[i] == c) {
            h->readers[i] = NULL;
            atomic_fetch_sub(&h->streams, 1);
        }
    }
    pthread_cond_broadcast(&h->data); /* a drain may be waiting for this reader */
    pthread_mutex_unlock(&h->mu);
    free(c->pend);
    c->pend = NULL;
}

/* Under the mutex: start (again) from the kept state at the current head. */
static void restart(ViewHub *h, ViewCursor *c)
{
    free(c->pend);
    c->off = 0;
    c->pend = snapshot_locked(h, true, &c->npend);
    if (c->pend == NULL) c->npend = 0;
    if (c->started) c->restarts++;
    c->started = true;
    c->at = h->head;
}

/* Under the mutex: copy what this reader has waiting (snapshot, then ring). */
static size_t copy_out(ViewHub *h, ViewCursor *c, char *buf, size_t cap)
{
    if (!c->started || h->head - c->at > h->ring_size) restart(h, c);
    if (c->pend) {
        size_t n = c->npend - c->off < cap ? c->npend - c->off : cap;
        memcpy(buf, c->pend + c->off, n);
        c->off += n;
        if (c->off == c->npend) free(c->pend), c->pend = NULL;
        return n;
    }
    size_t n = (size_t)(h->head - c->at) < cap ? (size_t)(h->head - c->at) : cap;
    size_t at = (size_t)(c->at % h->ring_size);
    size_t first = n < h->ring_size - at ? n : h->ring_size - at;
    memcpy(buf, h->ring + at, first);
    memcpy(buf + first, h->ring, n - first);
    c->at += n;
    return n;
}

long view_hub_read(ViewHub *h, ViewCursor *c, char *buf, size_t cap, int wait_ms)
{
    struct timespec until = deadline(wait_ms);
    pthread_mutex_lock(&h->mu);
    size_t n = 0;
    int rc = 0;
    while ((n = copy_out(h, c, buf, cap)) == 0 && !h->closing && rc != ETIMEDOUT)
        rc = pthread_cond_timedwait(&h->data, &h->mu, &until);
    bool closed = h->closing;
    pthread_mutex_unlock(&h->mu);
    return n > 0 ? (long)n : closed ? -1 : 0;
}

/* ---- requests ----------------------------------------------------------------- */

uint32_t view_hub_request(ViewHub *h, ViewRequestKind kind, const char *text)
{
    uint32_t id = 0;
    pthread_mutex_lock(&h->mu);
    if (!h->closing && h->qlen < VIEW_QUEUE) {
        ViewRequest *r = &h->queue[(h->qhead + h->qlen) % VIEW_QUEUE];
        id = h->next_id++;
        if (h->next_id == 0) h->next_id = 1;
        r->id = id;
        r->kind = kind;
        snprintf(r->text, sizeof r->text, "%s", text);
        h->qlen++;
        atomic_fetch_add(&h->pending, 1);
        pthread_cond_broadcast(&h->request);
    }
    pthread_mutex_unlock(&h->mu);
    return id;
}

bool view_hub_take(ViewHub *h, ViewRequest *out)
{
    if (atomic_load_explicit(&h->pending, memory_order_relaxed) == 0) return false;
    pthread_mutex_lock(&h->mu);
    bool got = h->qlen > 0;
    if (got) {
        *out = h->queue[h->qhead];
        h->qhead = (h->qhead + 1) % VIEW_QUEUE;
        h->qlen--;
        atomic_fetch_sub(&h->pending, 1);
    }
    pthread_mutex_unlock(&h->mu);
    return got;
}

void view_hub_reply(ViewHub *h, uint32_t id, bool ok, const char *msg)
{
    pthread_mutex_lock(&h->mu);
    ViewReply *r = &h->replies[h->next_reply];
    h->next_reply = (h->next_reply + 1) % VIEW_REPLIES; /* the oldest answer goes: its waiter has long given up */
    r->id = id;
    r->ok = ok;
    snprintf(r->msg, sizeof r->msg, "%s", msg ? msg : "");
    pthread_cond_broadcast(&h->replied);
    pthread_mutex_unlock(&h->mu);
}

int view_hub_await(ViewHub *h, uint32_t id, int wait_ms, bool *ok, char *msg, size_t msglen)
{
    struct timespec until = deadline(wait_ms);
    int found = 0, rc = 0;
    pthread_mutex_lock(&h->mu);
    for (;;) {
        /* an answer given before the hub closed still counts */
        for (size_t i = 0; i < VIEW_REPLIES && !found; i++) {
            ViewReply *r = &h->replies[i];
            if (r->id != id) continue;
            found = 1;
            *ok = r->ok;
            snprintf(msg, msglen, "%s", r->msg);
            r->id = 0;
        }
        if (found || rc == ETIMEDOUT || h->closing) break;
        rc = pthread_cond_timedwait(&h->replied, &h->mu, &until);
    }
    pthread_mutex_unlock(&h->mu);
    return found;
}

bool view_hub_wait_request(ViewHub *h, int wait_ms)
{
    struct timespec until = deadline(wait_ms);
    int rc = 0;
    pthread_mutex_lock(&h->mu);
    while (h->qlen == 0 && !h->closing && rc != ETIMEDOUT) rc = pthread_cond_timedwait(&h->request, &h->mu, &until);
    bool got = h->qlen > 0;
    pthread_mutex_unlock(&h->mu);
    return got;
}

/* ---- the end ------------------------------------------------------------------ */

void view_hub_close(ViewHub *h)
{
    pthread_mutex_lock(&h->mu);
    h->closing = true;
    pthread_cond_broadcast(&h->data);
    pthread_cond_broadcast(&h->request);
    pthread_cond_broadcast(&h->replied);
    pthread_mutex_unlock(&h->mu);
}

static bool all_read(const ViewHub *h)
{
    for (size_t i = 0; i < VIEW_READERS; i++) {
        const ViewCursor *c = h->readers[i];
        if (c && (!c->started || c->pend || c->at < h->head)) return false;
    }
    return true;
}

void view_hub_drain(ViewHub *h, int wait_ms)
{
    /* readers do not signal as they read: look again every 20 ms */
    for (int waited = 0; waited < wait_ms; waited += 20) {
        pthread_mutex_lock(&h->mu);
        bool done = all_read(h);
        pthread_mutex_unlock(&h->mu);
        if (done) return;
        struct timespec t = { 0, 20000000L };
        nanosleep(&t, NULL);
    }
}
