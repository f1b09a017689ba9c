/*
 * os_hbridge.h - the two MC33186 H-bridges on the four PWM channels
 * (thesis 3.4.3.1).
 *
 * Each motor has a forward input and a reverse input, each on its own PWM
 * channel, which gives all four modes of a DC motor without glue logic:
 *
 *   mode       forward PWM   reverse PWM
 *   FORWARD    duty          0 %
 *   REVERSE    0 %           duty
 *   FREEWHEEL  0 %           0 %      (bridge outputs off)
 *   BRAKE      100 %         100 %    (both outputs high: motor shorted)
 *
 * Each chip's status flag (P8.0 left, P8.2 right, low = fault) goes to the
 * PC monitor through the system monitor.
 */
#ifndef OS_HBRIDGE_H
#define OS_HBRIDGE_H

#include <stdbool.h>
#include <stdint.h>

#define OS_HB_LEFT 0u
#define OS_HB_RIGHT 1u

#define OS_HB_FREEWHEEL 0u
#define OS_HB_FORWARD 1u
#define OS_HB_REVERSE 2u
#define OS_HB_BRAKE 3u

/* PWM period: PPx = 999 at fCPU gives 20 kHz and 0.1 % steps. */
#define OS_HB_PWM_PERIOD 1000u
#define OS_HB_DUTY_MAX 1000u /* duty cycles are in permille */

void os_hb_init(void);

/* Drive `motor` in `mode`; `duty` (permille) matters for FORWARD and
 * REVERSE.  While inhibited every request becomes FREEWHEEL. */
void os_hb_set(uint8_t motor, uint8_t mode, uint16_t duty);

/* Force both motors off and keep them off (over-temperature). */
void os_hb_inhibit(bool on);
bool os_hb_inhibited(void);

/* What the motor is being driven as now. */
uint8_t os_hb_mode(uint8_t motor);
uint16_t os_hb_duty(uint8_t motor);

/* +1 or -1: the way the motor was last driven.  Kept through FREEWHEEL
 * and BRAKE, since a coasting track still moves the way it was going;
 * the shaft encoders take their sign from it. */
int8_t os_hb_direction(uint8_t motor);

/* Status flags of the two chips: bit 0 left, bit 1 right; set = fault. */
uint8_t os_hb_faults(void);

#endif /* OS_HBRIDGE_H */
