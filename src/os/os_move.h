/*
 * os_move.h - the movement API on top of the H-bridge driver
 * (thesis 3.4.3.1 and 2.4.3).
 *
 * Speed factors map to PWM duty open loop, as on the thesis robot:
 * factor n (1..9) is 100 + 100 n permille (n = 9 is full power), so a
 * motor model with a 10 % dead band and a linear rise to 45 cm/s at full
 * duty gives the API's 5 cm/s per step.  Forward motion ramps up so the
 * tracks do not slip: from OS_MV_RAMP_FLOOR (the table's standstill, where
 * the tracks begin to move) a kernel block adds OS_MV_RAMP_STEP every
 * OS_MV_RAMP_MS - 60 cm/s^2 in that motor model's terms, the acceleration
 * of the simulator's robot (maps/robot.map).  Slowing down is immediate.
 * A turn on the spot starts at 85 %
 * duty at once, the power the robot needs to start turning on carpet.
 *
 * Blocking moves (MVGoFowardT, MVTurn) are checked every tick against the
 * shaft encoders; each carries a timeout (twice the expected time plus
 * three seconds), and a move that times out stops the robot and raises
 * OS_MON_F_MV_TIMEOUT in the status message.
 */
#ifndef OS_MOVE_H
#define OS_MOVE_H

#include <stdbool.h>
#include <stdint.h>

#include "api/odo.h"

#define OS_MV_RAMP_MS 20u
#define OS_MV_RAMP_FLOOR 100u    /* permille: the ramp starts here */
#define OS_MV_RAMP_STEP 24u      /* permille per ramp step: 1.2 cm/s per 20 ms */
#define OS_MV_TURN_DUTY 850u     /* 85 % */
/* MVGoFowardWA: each rotation step (10/9 degrees a second) offsets each
 * track by 10/9 * pi/180 * 11 cm * 1.3 = 0.277 cm/s - half the track
 * separation, and robot.map's 30 % of skid-steer scrub - which is 5.546
 * permille in the duty table's terms. */
#define OS_MV_WA_MILLIPERMILLE 5546
#define OS_MV_TIMEOUT_SLACK_MS 3000u
#define OS_MV_TURN_MS_PER_TICK 150u
/* Track centres 22 cm apart: not given in the thesis; the figure of the
 * simulator's robot model (maps/robot.map), which turns and dead reckoning
 * here must agree with. */
#define OS_MV_TRACK_MM ODO_TRACK_MM
/* On the spot the tracks travel 1.3 times the body's arc (robot.map's
 * turnslip, the same scrub as above). */
#define OS_MV_TURN_SCRUB_TENTHS 13u

/* Duty for a speed factor (sign ignored), permille. */
uint16_t os_mv_duty_for(int8_t speed);
/* Per-track duty offset for a rotation factor (sign kept), permille. */
int16_t os_mv_wa_offset(int8_t angle);

void os_mv_init(void);

void os_mv_go(int8_t speed, int8_t angle);
void os_mv_go_ticks(int8_t speed, int16_t ticks);
void os_mv_all_stop(void);
void os_mv_turn(int16_t ticks);
bool os_mv_blocking(void);
void os_mv_reset(void);

/* End turns by the optical mouse's angle when it follows the turn (see
 * mv_check_turn), by the encoders otherwise.  On from boot; off, turns
 * end on the encoders alone. */
void os_mv_set_mouse_turns(bool on);

/* Blocking moves that ended by timing out, since boot. */
uint16_t os_mv_timeouts(void);

#endif /* OS_MOVE_H */
