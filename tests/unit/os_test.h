/*
 * os_test.h - shared by the test_os_* suites: cmocka's includes, a quiet
 * world, and a stand-in for the pathway classifier.
 *
 * pw_classify() (src/api/pathway.c) is being written on main; until it is
 * there, each suite links this recording stand-in, which also lets the
 * sonar tests see exactly what the firmware passed it.  Include this file
 * from exactly one .c file per suite.
 */
#ifndef OS_TEST_H
#define OS_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "api/pathway.h"
#include "os/os.h"
#include "os/port/host/host_c167.h"
#include "os/port/host/os_board.h"

static int16_t pw_seen[3][PW_STEPS];
static int pw_calls;

/* Stand-in: remembers the readings and calls a direction a wall when its
 * centre reading is under 100 cm, a hallway when there was no echo, and
 * unknown otherwise. */
void pw_classify(const int16_t readings[3][PW_STEPS], int16_t kinds[3])
{
    int d;
    pw_calls++;
    memcpy(pw_seen, readings, sizeof pw_seen);
    for (d = 0; d < 3; d++) {
        int16_t c = readings[d][PW_HALF_SPAN];
        kinds[d] = c == PW_NO_ECHO ? SNR_HALLWAY : (c < 100 ? SNR_WALL : SNR_UNKNOWN);
    }
}

/* Boot with no application and a world where nothing is in range. */
static inline void os_test_boot(const OsAppHooks *hooks)
{
    pw_calls = 0;
    os_board_boot(hooks);
}

/* Run whole ticks until cond() holds or `max_ms` pass; ms taken or -1. */
static inline long os_test_run_until(int (*cond)(void), long max_ms)
{
    long t;
    for (t = 0; t < max_ms; t++) {
        if (cond()) return t;
        os_board_tick();
    }
    return cond() ? t : -1;
}

/* Run only the chip for `ms` (interrupts, the kernel and its blocks),
 * never the main loop: a main loop that has stalled, or one the test wants
 * to stand in for. */
static inline void os_test_chip_ms(long ms)
{
    long k;
    for (k = 0; k < ms * 100; k++) c167_host_step(C167_HOST_STEP_CLOCKS);
}

#endif /* OS_TEST_H */
