/*
 * pathway.h - the 3-point sonar scan classifier, shared by every body.
 *
 * SNRGet3PointDistance() reports, for right, forward and left, whether the
 * way is a hallway, a wall or an unknown (enclosed) area.  The thesis did
 * this inside the API because its simulator's sonar and the real sonar
 * differed; navbot keeps one classifier here, used by the simulator and by
 * the firmware alike, so the AI sees the same judgement from both.
 *
 * Input: the raw ranges of one 3-point scan, PATHWAY_STEPS readings per
 * direction taken at -18, -14.4, ... +18 degrees around the direction's
 * centre (3.6 degree stepper steps), in cm; PATHWAY_NO_ECHO where no echo came
 * back.  Portable C99, integers only (the firmware runs it on the C167).
 */
#ifndef PATHWAY_H
#define PATHWAY_H

#include <stdint.h>

#define PATHWAY_STEPS 11        /* readings per direction */
#define PATHWAY_STEP_DEG_X10 36 /* 3.6 degrees between readings */
#define PATHWAY_HALF_SPAN 5     /* readings either side of the centre one */
#define PATHWAY_NO_ECHO 0

/* Directions in the order of SNRGet3PointDistance. */
#define PATHWAY_RIGHT 0
#define PATHWAY_FORWARD 1
#define PATHWAY_LEFT 2

/* Classify one scan: kinds[d] becomes SNR_HALLWAY, SNR_WALL or SNR_UNKNOWN
 * for d = PATHWAY_RIGHT, PATHWAY_FORWARD, PATHWAY_LEFT. */
void pathway_classify(const int16_t readings[3][PATHWAY_STEPS], int16_t kinds[3]);

/* The same for one direction's readings. */
int16_t pathway_classify_one(const int16_t readings[PATHWAY_STEPS]);

#endif
