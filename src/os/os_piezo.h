/*
 * os_piezo.h - the piezo buzzer (thesis 3.4.2.6).
 *
 * Beep() only records how many beeps and how long; a kernel block toggles
 * the buzzer (P8.3, active low), so the caller never waits.  A new Beep
 * replaces one still sounding.
 */
#ifndef OS_PIEZO_H
#define OS_PIEZO_H

#include <stdbool.h>
#include <stdint.h>

void os_piezo_init(void);

/* `count` beeps, each `duration_ms` on then `duration_ms` off. */
void os_piezo_beep(int16_t count, int16_t duration_ms);

bool os_piezo_sounding(void);

#endif /* OS_PIEZO_H */
