/*
 * os_queue.c - the single-producer, single-consumer byte ring of
 * os_queue.h.  The ring keeps one slot empty so that head == tail always
 * means empty, without a shared count that both sides would write.
 */
#include "os/os_queue.h"

#include <stddef.h>

void os_queue_init(OsQueue *q, uint8_t *buf, uint16_t size)
{
    q->buf = buf;
    q->mask = (uint16_t)(size - 1u);
    q->head = 0;
    q->tail = 0;
    q->dropped = 0;
    q->flush_req = 0;
    q->flushes = 0;
}

uint16_t os_queue_size(const OsQueue *q) { return (uint16_t)(q->mask + 1u); }

uint16_t os_queue_count(const OsQueue *q)
{
    return (uint16_t)((uint16_t)(q->head - q->tail) & q->mask);
}

uint16_t os_queue_space(const OsQueue *q)
{
    return (uint16_t)(q->mask - os_queue_count(q));
}

bool os_queue_put(OsQueue *q, uint8_t b)
{
    uint16_t next = (uint16_t)((q->head + 1u) & q->mask);
    if (next == q->tail) {
        q->dropped++;
        return false;
    }
    q->buf[q->head] = b;
    q->head = next;
    return true;
}

bool os_queue_write(OsQueue *q, const uint8_t *src, uint16_t n)
{
    uint16_t h = q->head;
    uint16_t i;
    if (os_queue_space(q) < n) {
        q->dropped = (uint16_t)(q->dropped + n);
        return false;
    }
    for (i = 0; i < n; i++) {
        q->buf[h] = src[i];
        h = (uint16_t)((h + 1u) & q->mask);
    }
    q->head = h; /* publish the whole block at once */
    return true;
}

static void queue_do_flush(OsQueue *q)
{
    if (q->flush_req) {
        q->flush_req = 0;
        q->tail = q->head;
        q->flushes++;
    }
}

bool os_queue_get(OsQueue *q, uint8_t *b)
{
    queue_do_flush(q);
    if (q->head == q->tail) return false;
    *b = q->buf[q->tail];
    q->tail = (uint16_t)((q->tail + 1u) & q->mask);
    return true;
}

bool os_queue_peek(OsQueue *q, uint16_t i, uint8_t *b)
{
    queue_do_flush(q);
    if (i >= os_queue_count(q)) return false;
    *b = q->buf[(uint16_t)((q->tail + i) & q->mask)];
    return true;
}

void os_queue_request_flush(OsQueue *q) { q->flush_req = 1; }
