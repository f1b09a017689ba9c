/*
 * os_adc.h - the A/D scheduler (thesis 3.4.2.2).
 *
 * Devices on port 5 want conversions at different rates: the IR
 * rangefinders often, the temperature chip rarely.  Each device registers
 * its channel, period and a sink.  A kernel block marks the channels that
 * are due and starts the first conversion; the conversion-complete
 * interrupt (ADCIC) hands the result to the channel's sink and starts the
 * next due channel, so one tick's conversions run back to back without
 * the kernel waiting on the converter.
 */
#ifndef OS_ADC_H
#define OS_ADC_H

#include <stdbool.h>
#include <stdint.h>

#define OS_ADC_MAX_CHANNELS 8

/* Called at interrupt level with the 10-bit result; store it and return. */
typedef void (*OsAdcSink)(uint8_t channel, uint16_t counts);

void os_adc_init(void);

/* Convert `channel` (0..15) every `period_ms`; the first conversion comes
 * in the first tick.  Returns false when the table is full. */
bool os_adc_add(uint8_t channel, uint16_t period_ms, OsAdcSink sink);

/* Abandon a conversion that never completed and carry on with the next
 * due channel (the monitor's remedy for a stalled converter). */
void os_adc_restart(void);

/* Conversions completed since boot. */
uint32_t os_adc_conversions(void);

/* Ticks since the last conversion completed (saturates at 65535). */
uint16_t os_adc_idle_ms(void);

#endif /* OS_ADC_H */
