/*
 * os_krnl.h - the kernel scheduler (thesis 3.4.2.1).
 *
 * A compare interrupt on CAPCOM register CC1 against timer T0 fires every
 * millisecond.  Each time it advances the tick counters and runs every
 * scheduling block whose period has come round.  Blocks run at interrupt
 * level, so they must be short: they sample hardware and queue raw data,
 * and leave processing to the main loop.
 */
#ifndef OS_KRNL_H
#define OS_KRNL_H

#include <stdbool.h>
#include <stdint.h>

#include "os/port/c167_regs.h"

#define OS_KRNL_MAX_TASKS 16
#define OS_KRNL_BLINK_MS 250 /* LED toggle: on and off twice a second */

/* T0 runs at fCPU/8 = 2.5 MHz (400 ns a count); 2500 counts are 1 ms. */
#define OS_KRNL_T0_HZ (C167_FCPU_HZ / 8u)
#define OS_KRNL_T0_PER_MS ((uint16_t)(OS_KRNL_T0_HZ / 1000u))

typedef void (*OsTaskFn)(void);

/* Set up T0/CC1 and the blink block; the interrupt runs once PSW.IEN is
 * set (os_boot does that last). */
void os_krnl_init(void);

/* Run `fn` every `period_ms` (1..65535) ticks, first at tick `first_ms`
 * (1..period_ms).  Blocks run in the order they were added, which later
 * blocks may rely on.  Returns false when the table is full. */
bool os_krnl_add(OsTaskFn fn, uint16_t period_ms, uint16_t first_ms);

/* Milliseconds since boot, and within the current second (0..999). */
uint32_t os_krnl_ticks(void);
uint16_t os_krnl_ms(void);

/* Interrupts taken so far, for the monitor and tests. */
uint32_t os_krnl_isr_count(void);

#endif /* OS_KRNL_H */
