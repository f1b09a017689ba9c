/*
 * pathway.c - the 3-point sonar scan classifier (see pathway.h).
 *
 * One direction's eleven readings cover +-18 degrees.  The centre five
 * (+-7.2 degrees, about the beam's own width) decide: their median range,
 * with "no echo" counting as farther than anything.
 *   - WALL     the median is short: something blocks the way close by;
 *   - HALLWAY  the median is long, or most of the centre heard nothing: the
 *              way goes on (down a hallway the side walls are parallel to
 *              the beam, act as mirrors and give no echo);
 *   - UNKNOWN  in between: an enclosed area, a room or a cubicle, whose back
 *              or furniture answers from a few metres.
 * The thresholds are set for an office of 1.3 m hallways and 2.5 x 3 m
 * cubicles (docs/ai.md gives the figures they came from).  Integer-only C99
 * for the C167.
 */
#include "api/pathway.h"

#include "robot_api.h"

#define PW_FAR 10000        /* stands for "no echo" */
#define PW_WALL_CM 140      /* median at or below: a wall */
#define PW_HALL_CM 420      /* median at or above: a hallway */
#define PW_CENTRE 2         /* readings either side of the centre that vote */

int16_t pw_classify_one(const int16_t readings[PW_STEPS])
{
    int16_t v[2 * PW_CENTRE + 1];
    int n = 0, silent = 0;
    for (int i = PW_HALF_SPAN - PW_CENTRE; i <= PW_HALF_SPAN + PW_CENTRE; i++) {
        int16_t r = readings[i];
        if (r <= PW_NO_ECHO) {
            r = PW_FAR;
            silent++;
        }
        /* insertion sort: five values */
        int j = n++;
        while (j > 0 && v[j - 1] > r) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = r;
    }
    int16_t median = v[PW_CENTRE];
    if (silent > PW_CENTRE) return SNR_HALLWAY;
    if (median <= PW_WALL_CM) return SNR_WALL;
    if (median >= PW_HALL_CM) return SNR_HALLWAY;
    return SNR_UNKNOWN;
}

void pw_classify(const int16_t readings[3][PW_STEPS], int16_t kinds[3])
{
    for (int d = 0; d < 3; d++) kinds[d] = pw_classify_one(readings[d]);
}
