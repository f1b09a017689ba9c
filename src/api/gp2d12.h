/*
 * gp2d12.h - the Sharp GP2D12's output curve, one table for every body.
 *
 * The sensor's analog output (mV) against the distance of a white target
 * (cm), typical.  The datasheet's points run from 10 to 80 cm (the source
 * table's "28 cm" entry read as 25, which fits the curve's slope); navbot
 * extends them to 120 cm (380, 350, 325, 305 mV at 90..120 cm) and beyond
 * for the simulator, and below 10 cm the output falls again (the curve
 * folds back), which a sensor mounted 10 cm inside the bumper never sees.
 *
 * Two users, neither with a copy:
 *   - the simulator's IR model (src/sim/sim_ir.c) turns a distance into a
 *     voltage on the whole curve, adds noise to the voltage, and turns it
 *     back into centimetres on the range part, as the firmware does;
 *   - the firmware's default IR lookup table (src/os/os_ir.c) is built at
 *     compile time from GP2D12_RANGE, in A/D counts, and stays in ROM.
 * Under botsim --firmware the simulator hands the firmware the voltage, so
 * both sides read the same distance from the same voltage by construction.
 *
 * The points are X-macros, P(cm, mV), so that a table of any element type
 * can be built from them; gp2d12_curve[] is the whole curve as an array.
 * Portable C99: integers only, no allocation.
 */
#ifndef GP2D12_H
#define GP2D12_H

#include <stdint.h>

/* Nearer than the sensor's range: the fold. */
#define GP2D12_NEAR(P) P(0, 300) P(2, 700) P(4, 1450) P(6, 2150) P(8, 2550)

/* The range the sensor reports, 10..120 cm: monotonic, falling. */
#define GP2D12_RANGE(P)                                                                        \
    P(10, 2450) P(12, 2125) P(14, 1860) P(16, 1660) P(18, 1520) P(20, 1380) P(25, 1140)         \
    P(30, 975) P(35, 850) P(40, 760) P(45, 680) P(50, 620) P(55, 580) P(60, 540) P(65, 510)      \
    P(70, 480) P(75, 450) P(80, 420) P(90, 380) P(100, 350) P(110, 325) P(120, 305)

/* Beyond it: what the output settles to with the target further away. */
#define GP2D12_FAR(P) P(150, 260) P(200, 220)

typedef struct Gp2d12Point {
    uint8_t cm;
    uint16_t mv;
} Gp2d12Point;

/* The whole curve, nearest first: GP2D12_NEAR, GP2D12_RANGE, GP2D12_FAR. */
extern const Gp2d12Point gp2d12_curve[];
extern const uint8_t gp2d12_curve_len;
/* Indices of the range part in gp2d12_curve (10 cm and 120 cm). */
extern const uint8_t gp2d12_range_first;
extern const uint8_t gp2d12_range_last;

/* The output at `mm` millimetres, linear between points (the fold below
 * 10 cm included; beyond 200 cm the 200 cm value). */
uint16_t gp2d12_mv(uint16_t mm);

/* The distance in mm that an output of `mv` means on the range part: 100
 * above the 10 cm point, GP2D12_NONE below the 120 cm point. */
#define GP2D12_NONE 0xFFFFu
uint16_t gp2d12_mm(uint16_t mv);

#endif /* GP2D12_H */
