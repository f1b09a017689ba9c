/*
 * os_odo.h - dead reckoning from the shaft encoders, for the pose message
 * the PC monitor shows (the thesis's "current location").
 *
 * The arithmetic is the shared src/api/odo.h (the simulator's direct robot
 * reports with the same).  The heading follows the difference of the two
 * tracks' travel over the distance between them; on a skid-steer robot
 * that scrubs in turns this drifts, which is why the AI does not rely on
 * it.
 */
#ifndef OS_ODO_H
#define OS_ODO_H

#include <stdint.h>

#include "api/odo.h"

#define OS_ODO_PERIOD_MS ODO_PERIOD_MS

void os_odo_init(void);

/* Main loop: fold in the encoder ticks since the last update. */
void os_odo_update(void);

/* Position in cm from the start (robot frame: +x the start heading,
 * counter-clockwise positive), heading in tenths of a degree 0..3599. */
int16_t os_odo_x_cm(void);
int16_t os_odo_y_cm(void);
int16_t os_odo_heading10(void);

#endif /* OS_ODO_H */
