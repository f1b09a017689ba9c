/*
 * link_queue.h - the byte ring both endpoints queue framed messages in.
 *
 * Private to src/api/link*.c.  The ring's storage stays in the endpoint
 * struct (so the firmware allocates it statically); these helpers only
 * move bytes.  A message is pushed whole or not at all, so the ring never
 * holds half a frame unless link_robot_flush() cut one, and the receiver's
 * decoder resynchronises on the next start byte anyway.
 */
#ifndef LINK_QUEUE_H
#define LINK_QUEUE_H

#include <stddef.h>
#include <stdint.h>

static inline int lq_push(uint8_t *buf, uint16_t cap, uint16_t head, uint16_t *count,
                          const uint8_t *src, size_t n)
{
    if (n > (size_t)(cap - *count)) return -1;
    uint16_t at = (uint16_t)((head + *count) % cap);
    for (size_t i = 0; i < n; i++) {
        buf[at] = src[i];
        at = (uint16_t)(at + 1u == cap ? 0u : at + 1u);
    }
    *count = (uint16_t)(*count + n);
    return 0;
}

static inline size_t lq_pop(const uint8_t *buf, uint16_t cap, uint16_t *head, uint16_t *count,
                            uint8_t *dst, size_t n)
{
    if (n > *count) n = *count;
    for (size_t i = 0; i < n; i++) {
        dst[i] = buf[*head];
        *head = (uint16_t)(*head + 1u == cap ? 0u : *head + 1u);
    }
    *count = (uint16_t)(*count - n);
    return n;
}

#endif
