/*
 * os_odo.c - the firmware's dead reckoning: the shared integer odometry
 * (src/api/odo.h) over the encoder driver's cumulative counts, folded in
 * every ODO_PERIOD_MS by the main loop.
 */
#include "os/os_odo.h"

#include "api/odo.h"
#include "os/os_enc.h"

static Odo odo;

void os_odo_init(void) { odo = odo_start(); }
void os_odo_update(void) { odo_update(&odo, os_enc_odo(0), os_enc_odo(1)); }
int16_t os_odo_x_cm(void) { return odo_x_cm(&odo); }
int16_t os_odo_y_cm(void) { return odo_y_cm(&odo); }
int16_t os_odo_heading10(void) { return odo_heading10(&odo); }
