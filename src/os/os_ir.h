/*
 * os_ir.h - the five Sharp GP2D12 rangefinders (thesis 3.4.4.3).
 *
 * A GP2D12 produces a new measurement about every 38 ms, and the line to
 * the C167 is noisy.  The A/D scheduler converts each sensor every 7 ms;
 * the interrupt only stores the raw count in a ring of the last ten
 * (70 ms).  Every fifth new sample (35 ms) the main loop averages the ring
 * and turns the average into centimetres through that sensor's own
 * lookup table, interpolating linearly between its points.
 */
#ifndef OS_IR_H
#define OS_IR_H

#include <stdint.h>

#define OS_IR_COUNT 5         /* in the order of RP_IR_* / the API */
#define OS_IR_SAMPLES 10      /* averaged */
#define OS_IR_SAMPLE_MS 7     /* 10 samples over 70 ms */
#define OS_IR_PUBLISH_EVERY 5 /* new samples per new reading: 35 ms */

/* One point of a sensor's curve: the A/D count it reads at `cm`.  A table
 * runs from the nearest point (highest count) to the furthest. */
typedef struct OsIrPoint {
    uint16_t counts;
    uint8_t cm;
} OsIrPoint;

/* The typical GP2D12 curve's range part, 10..120 cm (the points of
 * src/api/gp2d12.h, which the simulator's sensor model uses too), in
 * counts of the C167's converter. */
extern const OsIrPoint os_ir_typical[];
extern const uint8_t os_ir_typical_len;

void os_ir_init(void);

/* Give sensor `which` its own calibration table (kept by pointer). */
void os_ir_set_table(uint8_t which, const OsIrPoint *table, uint8_t len);

/* Main loop: publish new readings for sensors with enough new samples. */
void os_ir_process(void);

/* Latest reading of sensor `which` in cm (10..120), IR_NONE when nothing
 * is detected or no reading has been made yet. */
uint8_t os_ir_cm(uint8_t which);

/* Counts -> cm through a table (exposed for tests). */
uint8_t os_ir_lookup(const OsIrPoint *table, uint8_t len, uint16_t counts);

#endif /* OS_IR_H */
