/*
 * odo.c - dead reckoning from the tracks' encoder ticks (odo.h).
 */
#include "api/odo.h"

#include "robot_api.h"

/* 180000 / pi * SE_TICK_MM / ODO_TRACK_MM, pi as 355/113 */
#define ODO_MDEG_PER_TICK \
    ((int32_t)((uint32_t)SE_TICK_MM * 180000ul * 113ul / (355ul * ODO_TRACK_MM)))
#define ODO_FULL 360000L

/* sin(0..90 degrees) * 16384 */
static const int16_t odo_sine[91] = {
    0, 286, 572, 857, 1143, 1428, 1713, 1997, 2280, 2563,
    2845, 3126, 3406, 3686, 3964, 4240, 4516, 4790, 5063, 5334,
    5604, 5872, 6138, 6402, 6664, 6924, 7182, 7438, 7692, 7943,
    8192, 8438, 8682, 8923, 9162, 9397, 9630, 9860, 10087, 10311,
    10531, 10749, 10963, 11174, 11381, 11585, 11786, 11982, 12176, 12365,
    12551, 12733, 12911, 13085, 13255, 13421, 13583, 13741, 13894, 14044,
    14189, 14330, 14466, 14598, 14726, 14849, 14968, 15082, 15191, 15296,
    15396, 15491, 15582, 15668, 15749, 15826, 15897, 15964, 16026, 16083,
    16135, 16182, 16225, 16262, 16294, 16322, 16344, 16362, 16374, 16382,
    16384,
};

Odo odo_start(void)
{
    return (Odo){ .heading = 0 };
}

int16_t odo_sin(int16_t deg)
{
    int16_t d = (int16_t)(deg % 360);
    if (d < 0) d = (int16_t)(d + 360);
    if (d <= 90) return odo_sine[d];
    if (d <= 180) return odo_sine[180 - d];
    if (d <= 270) return (int16_t)-odo_sine[d - 180];
    return (int16_t)-odo_sine[360 - d];
}

/* sin of `mdeg` thousandths of a degree in Q14, between the table's whole
 * degrees along the chord: a whole-degree sine alone would steer every
 * step up to a degree off, centimetres over a few metres. */
static int32_t sin_mdeg(int32_t mdeg)
{
    int16_t d = (int16_t)(mdeg / 1000);
    int32_t f = mdeg % 1000;
    int32_t a = odo_sin(d), b = odo_sin((int16_t)(d + 1));
    return a + (b - a) * f / 1000;
}

void odo_update(Odo *o, int32_t left, int32_t right)
{
    int32_t dl = left - o->last[0];
    int32_t dr = right - o->last[1];
    int32_t half_mm; /* travel of the centre, in half millimetres */
    int32_t mid;     /* the heading at the middle of the step, mdeg */
    o->last[0] = left;
    o->last[1] = right;
    if (dl == 0 && dr == 0) return;
    /* move along the heading at the middle of the step */
    o->heading += (dr - dl) * ODO_MDEG_PER_TICK / 2;
    half_mm = (dl + dr) * SE_TICK_MM;
    mid = (int32_t)(((o->heading % ODO_FULL) + ODO_FULL) % ODO_FULL);
    o->x_q14 += half_mm * sin_mdeg(mid + (int32_t)90000L) / 2;
    o->y_q14 += half_mm * sin_mdeg(mid) / 2;
    o->heading += (dr - dl) * ODO_MDEG_PER_TICK - (dr - dl) * ODO_MDEG_PER_TICK / 2;
    o->heading = (int32_t)(((o->heading % ODO_FULL) + ODO_FULL) % ODO_FULL);
}

int16_t odo_x_cm(const Odo *o) { return (int16_t)(o->x_q14 / 16384 / 10); }
int16_t odo_y_cm(const Odo *o) { return (int16_t)(o->y_q14 / 16384 / 10); }
int16_t odo_heading10(const Odo *o) { return (int16_t)(o->heading / 100); }
