/*
 * pathway.c - the 3-point sonar scan classifier (see pathway.h).
 *
 * One direction's eleven readings cover +-18 degrees.
 *   - HALLWAY  four readings in a row hear nothing nearer than PATHWAY_HALL_CM
 *              (or nothing at all): somewhere in the arc the way goes on
 *              (down a hallway the side walls answer only where the beam's
 *              edge grazes them, from about 4.8 m in a 1.3 m hallway, and
 *              a step off the axis they are mirrors and give no echo).  A
 *              run, not only the centre, so that a robot that stopped just
 *              past a corner, its arc half on the wall it left, still sees
 *              the hallway opening beside it.
 *              Or the centre five's median is that far: down a hallway lined
 *              with open cubicles the arc's edges catch furniture inside
 *              them, which can break the run though the way goes on;
 *   - WALL     the centre five's median (+-7.2 degrees, about the beam's own
 *              width; "no echo" counting as farthest) is short, or most of
 *              the arc is: something blocks the way close by;
 *   - UNKNOWN  otherwise: an enclosed area, a room or a cubicle, whose back
 *              or furniture answers from a few metres.
 * The thresholds are set for an office of 1.3 m hallways and 2.5 x 3 m
 * cubicles (docs/ai.md gives the figures they came from).  Integer-only C99
 * for the C167.
 */
#include "api/pathway.h"

#include "robot_api.h"

#define PATHWAY_FAR 10000        /* stands for "no echo" */
#define PATHWAY_WALL_CM 140      /* median at or below: a wall */
#define PATHWAY_HALL_CM 420      /* a reading this far or more hears the way go on */
#define PATHWAY_CENTRE 2         /* readings either side of the centre that vote */
#define PATHWAY_HALL_RUN 4       /* far readings in a row that make a hallway */

int16_t pathway_classify_one(const int16_t readings[PATHWAY_STEPS])
{
    /* the longest run of readings that hear nothing near: a way out */
    int run = 0, best = 0, near = 0;
    for (int i = 0; i < PATHWAY_STEPS; i++) {
        int16_t r = readings[i];
        bool far = r <= PATHWAY_NO_ECHO || r >= PATHWAY_HALL_CM;
        run = far ? run + 1 : 0;
        if (run > best) best = run;
        if (!far && r <= PATHWAY_WALL_CM) near++;
    }
    if (best >= PATHWAY_HALL_RUN) return SNR_HALLWAY;
    /* the centre's median, "no echo" counting as farthest */
    int16_t v[2 * PATHWAY_CENTRE + 1];
    int n = 0;
    for (int i = PATHWAY_HALF_SPAN - PATHWAY_CENTRE; i <= PATHWAY_HALF_SPAN + PATHWAY_CENTRE; i++) {
        int16_t r = readings[i] <= PATHWAY_NO_ECHO ? PATHWAY_FAR : readings[i];
        int j = n++;
        while (j > 0 && v[j - 1] > r) {
            v[j] = v[j - 1];
            j--;
        }
        v[j] = r;
    }
    if (v[PATHWAY_CENTRE] >= PATHWAY_HALL_CM) return SNR_HALLWAY;
    if (v[PATHWAY_CENTRE] <= PATHWAY_WALL_CM || near > PATHWAY_STEPS / 2) return SNR_WALL;
    return SNR_UNKNOWN;
}

void pathway_classify(const int16_t readings[3][PATHWAY_STEPS], int16_t kinds[3])
{
    for (int d = 0; d < 3; d++) kinds[d] = pathway_classify_one(readings[d]);
}
