/*
 * os_queue.h - byte rings between interrupt level and the main loop.
 *
 * One producer and one consumer, each on its own side of an interrupt:
 * the producer only writes `head`, the consumer only writes `tail`, so on
 * the C167 (whose 16-bit stores are atomic) neither side needs to mask
 * interrupts.  The system monitor may ask for a flush from interrupt
 * level; the consumer carries it out at its next get, so `tail` still has
 * a single writer.  Sizes are powers of two.
 */
#ifndef OS_QUEUE_H
#define OS_QUEUE_H

#include <stdbool.h>
#include <stdint.h>

typedef struct OsQueue {
    uint8_t *buf;
    uint16_t mask;
    volatile uint16_t head;     /* next slot to write (producer) */
    volatile uint16_t tail;     /* next slot to read (consumer) */
    volatile uint16_t dropped;  /* bytes refused because the ring was full */
    volatile uint8_t flush_req; /* set by the monitor, done by the consumer */
    volatile uint8_t flushes;   /* flushes carried out */
} OsQueue;

/* `size` must be a power of two, 2..32768. */
void os_queue_init(OsQueue *q, uint8_t *buf, uint16_t size);
uint16_t os_queue_size(const OsQueue *q);
uint16_t os_queue_count(const OsQueue *q);
uint16_t os_queue_space(const OsQueue *q);

/* Producer side.  A full ring refuses the byte and counts it dropped. */
bool os_queue_put(OsQueue *q, uint8_t b);
/* All `n` bytes or none. */
bool os_queue_write(OsQueue *q, const uint8_t *src, uint16_t n);

/* Consumer side.  Returns false when empty. */
bool os_queue_get(OsQueue *q, uint8_t *b);
/* Byte `i` (0 = oldest) without removing it; false past the end. */
bool os_queue_peek(OsQueue *q, uint16_t i, uint8_t *b);

/* Ask the consumer to discard everything queued so far. */
void os_queue_request_flush(OsQueue *q);

#endif /* OS_QUEUE_H */
