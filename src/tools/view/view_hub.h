/*
 * view_hub.h - the exchange between a program's run thread and the live
 * view's HTTP threads (inside the view library; view.h is its face).
 *
 * One mutex guards it all.  The stream is a byte ring of Server-Sent
 * Events text ("data: JSON\n\n"), addressed by a 64-bit byte count that
 * only grows: a reader holds the count it has read up to, and copies what
 * lies between it and the head.  A reader whose count has fallen more
 * than the ring's size behind has lost events, so it starts again from
 * the kept state (the snapshot) at the current head.  The ring is written
 * only while a stream is open: a new reader starts from the snapshot
 * anyway.  Kept state is a table of key -> latest event, in the order the
 * keys first came, found by an open-addressing hash of the key.
 */
#ifndef VIEW_HUB_H
#define VIEW_HUB_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "tools/view/view.h"

#define VIEW_KEY_MAX 48       /* a state key, including the NUL */
#define VIEW_QUEUE 16         /* requests waiting at once */
#define VIEW_REPLIES 16       /* answers kept for the HTTP threads waiting on them */
#define VIEW_READERS 256      /* streams at once, at most (ViewConfig.max_streams is less) */

typedef struct ViewKept {
    char key[VIEW_KEY_MAX];
    char *json;               /* NULL: forgotten */
    size_t len, cap;
} ViewKept;

typedef struct ViewReply {
    uint32_t id;              /* 0: free */
    bool ok;
    char msg[VIEW_TEXT_MAX];
} ViewReply;

/* A reader of the stream: where it is, and the snapshot it is being sent. */
typedef struct ViewCursor {
    uint64_t at;              /* ring byte count read up to */
    bool started;             /* false: send a snapshot first */
    char *pend;               /* snapshot bytes not yet sent */
    size_t npend, off;
    uint32_t restarts;        /* snapshots sent after falling behind */
} ViewCursor;

typedef struct ViewHub {
    pthread_mutex_t mu;
    pthread_cond_t data;      /* the ring grew, or the hub closes */
    pthread_cond_t request;   /* a request came */
    pthread_cond_t replied;   /* an answer came */
    char *ring;
    size_t ring_size;
    uint64_t head;            /* bytes ever written into the ring */
    ViewKept *kept;
    size_t nkept, capkept;
    uint32_t *index;          /* hash slots: kept index + 1, 0 empty */
    size_t nindex;
    char *world;              /* /world's JSON */
    size_t world_len;
    uint32_t world_version;
    ViewRequest queue[VIEW_QUEUE];
    size_t qhead, qlen;
    uint32_t next_id;
    ViewReply replies[VIEW_REPLIES];
    size_t next_reply;
    bool closing;
    ViewCursor *readers[VIEW_READERS]; /* the open streams, for draining at the end */
    atomic_int streams;       /* open /events streams */
    atomic_int pending;       /* requests in the queue */
} ViewHub;

int view_hub_init(ViewHub *h, size_t ring_bytes, char *err, size_t errlen);
void view_hub_destroy(ViewHub *h);

void view_hub_event(ViewHub *h, const char *key, const char *json, size_t len);
void view_hub_forget(ViewHub *h, const char *key);
void view_hub_world(ViewHub *h, const char *json, size_t len);
/* A copy of /world's JSON (malloc'd; NULL if none or no memory). */
char *view_hub_world_copy(ViewHub *h, size_t *len);

/* The kept state as "data: JSON\n\n" events (sse) or JSON lines,
 * malloc'd; NULL if out of memory. */
char *view_hub_snapshot(ViewHub *h, bool sse, size_t *len);

/* Up to cap bytes of stream for this reader, waiting up to wait_ms for
 * some.  Returns the count, 0 when nothing came in time, -1 when the hub
 * closes (and everything has been read). */
long view_hub_read(ViewHub *h, ViewCursor *c, char *buf, size_t cap, int wait_ms);
/* Register a new reader (false: too many), and let it go. */
bool view_hub_open(ViewHub *h, ViewCursor *c, int max_streams);
void view_hub_cursor_free(ViewHub *h, ViewCursor *c);

/* Queue a request.  Returns its id, or 0 if the queue is full or the hub closes. */
uint32_t view_hub_request(ViewHub *h, ViewRequestKind kind, const char *text);
bool view_hub_take(ViewHub *h, ViewRequest *out);
void view_hub_reply(ViewHub *h, uint32_t id, bool ok, const char *msg);
/* Wait up to wait_ms for request id's answer: 1 with it, 0 on timeout. */
int view_hub_await(ViewHub *h, uint32_t id, int wait_ms, bool *ok, char *msg, size_t msglen);
bool view_hub_wait_request(ViewHub *h, int wait_ms);

/* Close: wake every waiter; readers end once they have read all. */
void view_hub_close(ViewHub *h);
/* Wait up to wait_ms for every stream to have read up to the head. */
void view_hub_drain(ViewHub *h, int wait_ms);

#endif
