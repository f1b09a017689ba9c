/*
 * os_enc.h - the shaft encoders (thesis 3.4.4.5).
 *
 * Each track's encoder (an IR emitter/detector over a striped disc,
 * squared up by Schmitt inverters) feeds a GPT2 timer in counter mode
 * counting both edges: T5 (P5.13) the left track, T6 (P5.12) the right.
 * One edge is one tick, about 1.2 cm of track.  A kernel block polls the
 * timers and moves two independent software counters by the change, with
 * the sign of the direction the H-bridge is driving that track in (the
 * encoders themselves cannot tell direction).
 */
#ifndef OS_ENC_H
#define OS_ENC_H

#include <stdint.h>

void os_enc_init(void);

/* Interrupt level (the motion block calls it every tick). */
void os_enc_poll(void);

/* API counters: 1 follows the left track, 2 the right; int16 wrap. */
int16_t os_enc_get(uint8_t counter);
void os_enc_reset(uint8_t counter);

/* Unsigned edges per track (0 left, 1 right) since os_enc_travel_reset(),
 * for blocking moves that must not be disturbed by the AI resetting its
 * counters. */
uint16_t os_enc_travel(uint8_t track);
void os_enc_travel_reset(void);

/* Signed ticks per track (0 left, 1 right) since boot, never reset: the
 * source for dead reckoning (os_odo.h). */
int32_t os_enc_odo(uint8_t track);

#endif /* OS_ENC_H */
