/*
 * os_odo.c - dead reckoning with a quarter-wave sine table.
 *
 * One encoder tick is SE_TICK_MM of track; a difference of one tick
 * between the tracks turns the robot by SE_TICK_MM / OS_MV_TRACK_MM rad
 * (3.125 degrees for 12 / 220).  The heading is kept in thousandths of a
 * degree and the position in Q14 fractions of a millimetre, so that small
 * steps do not vanish in rounding.
 */
#include "os/os_odo.h"

#include "robot_api.h"
#include "os/os_enc.h"
#include "os/os_move.h"

/* 180000 / pi * SE_TICK_MM / OS_MV_TRACK_MM, pi as 355/113 */
#define ODO_MDEG_PER_TICK \
    ((int32_t)((uint32_t)SE_TICK_MM * 180000ul * 113ul / (355ul * OS_MV_TRACK_MM)))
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

static struct {
    int32_t last[2];
    int32_t x_q14, y_q14; /* mm * 16384 */
    int32_t heading;      /* thousandths of a degree, 0..359999 */
} odo;

int16_t os_odo_sin(int16_t deg)
{
    int16_t d = (int16_t)(deg % 360);
    if (d < 0) d = (int16_t)(d + 360);
    if (d <= 90) return odo_sine[d];
    if (d <= 180) return odo_sine[180 - d];
    if (d <= 270) return (int16_t)-odo_sine[d - 180];
    return (int16_t)-odo_sine[360 - d];
}

void os_odo_init(void)
{
    odo.last[0] = odo.last[1] = 0;
    odo.x_q14 = odo.y_q14 = 0;
    odo.heading = 0;
}

void os_odo_update(void)
{
    int32_t l = os_enc_odo(0);
    int32_t r = os_enc_odo(1);
    int32_t dl = l - odo.last[0];
    int32_t dr = r - odo.last[1];
    int32_t half_mm; /* travel of the centre, in half millimetres */
    int16_t deg;
    odo.last[0] = l;
    odo.last[1] = r;
    if (dl == 0 && dr == 0) return;
    /* move along the heading at the middle of the step */
    odo.heading += (dr - dl) * ODO_MDEG_PER_TICK / 2;
    half_mm = (dl + dr) * SE_TICK_MM;
    deg = (int16_t)(((odo.heading % ODO_FULL) + ODO_FULL) % ODO_FULL / 1000);
    odo.x_q14 += half_mm * os_odo_sin((int16_t)(deg + 90)) / 2;
    odo.y_q14 += half_mm * os_odo_sin(deg) / 2;
    odo.heading += (dr - dl) * ODO_MDEG_PER_TICK - (dr - dl) * ODO_MDEG_PER_TICK / 2;
    odo.heading = (int32_t)(((odo.heading % ODO_FULL) + ODO_FULL) % ODO_FULL);
}

int16_t os_odo_x_cm(void) { return (int16_t)(odo.x_q14 / 16384 / 10); }
int16_t os_odo_y_cm(void) { return (int16_t)(odo.y_q14 / 16384 / 10); }
int16_t os_odo_heading10(void) { return (int16_t)(odo.heading / 100); }
