/*
 * os_temp.h - H-bridge temperature regulation (thesis 3.4.3.2).
 *
 * The temperature chip on P5.8 is converted at a slow rate through the
 * A/D scheduler.  A kernel block turns the fan (P2.8, active low) on above
 * 40 C and forces the motors off above 100 C.  The thesis gives only the
 * two thresholds; the small hysteresis below each (fan off at 38 C, motors
 * allowed again at 95 C) keeps a reading that sits on a threshold from
 * switching the fan or the motors on and off every block.
 *
 * The chip is not named in the thesis.  The conversion assumes a linear
 * 10 mV per degree Celsius sensor with 0 V at 0 C (LM35 class), so the
 * reading in millivolts is the temperature in tenths of a degree.
 */
#ifndef OS_TEMP_H
#define OS_TEMP_H

#include <stdbool.h>
#include <stdint.h>

#define OS_TEMP_SAMPLE_MS 500u
#define OS_TEMP_CHECK_MS 100u
#define OS_TEMP_FAN_ON_DC 400   /* above 40.0 C */
#define OS_TEMP_FAN_OFF_DC 380
#define OS_TEMP_HOT_DC 1000     /* above 100.0 C */
#define OS_TEMP_COOL_DC 950
#define OS_TEMP_UNKNOWN (-32768)

void os_temp_init(void);

/* Latest temperature in tenths of a degree C, OS_TEMP_UNKNOWN before the
 * first conversion. */
int16_t os_temp_dc(void);
bool os_temp_fan_on(void);

#endif /* OS_TEMP_H */
