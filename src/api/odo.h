/*
 * odo.h - dead reckoning from the two tracks' encoder ticks, in integers.
 *
 * The pose a robot reports about itself (the link's pose message, the
 * thesis's "current location" on the monitor) comes from here, on both
 * bodies: the firmware's os_odo.c and botsim's direct robot
 * (src/sim/run/radio_telemetry.c) fold the same cumulative tick counts in
 * at the same period, so the two report the same pose bit for bit rather
 * than two implementations agreeing to a centimetre.
 *
 * Each update moves the robot along the heading at the middle of the step:
 * a difference of one tick between the tracks turns it by SE_TICK_MM /
 * ODO_TRACK_MM rad.  The heading is kept in thousandths of a degree and the
 * position in Q14 fractions of a millimetre, so that small steps do not
 * vanish in rounding; the sine is a quarter-wave table.  Portable C99, no
 * floating point: it runs on the C167.
 */
#ifndef ODO_H
#define ODO_H

#include <stdint.h>

#define ODO_TRACK_MM 220u   /* between the track centres */
#define ODO_PERIOD_MS 50u   /* how often a body folds the ticks in */

typedef struct Odo {
    int32_t last[2];      /* cumulative ticks at the last update: left, right */
    int32_t x_q14, y_q14; /* mm * 16384, robot frame */
    int32_t heading;      /* thousandths of a degree, 0..359999 */
} Odo;

/* At the origin, heading 0, with no ticks counted. */
Odo odo_start(void);

/* Fold in the tracks' cumulative ticks (each wraps as int32_t). */
void odo_update(Odo *o, int32_t left, int32_t right);

/* Position in cm from the start (+x the start heading, counter-clockwise
 * positive) and heading in tenths of a degree, 0..3599. */
int16_t odo_x_cm(const Odo *o);
int16_t odo_y_cm(const Odo *o);
int16_t odo_heading10(const Odo *o);

/* sin of `deg` degrees (any integer) in Q14. */
int16_t odo_sin(int16_t deg);

#endif /* ODO_H */
