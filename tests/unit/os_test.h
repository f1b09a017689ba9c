/*
 * os_test.h - shared by the test_os_* suites: cmocka's includes, booting
 * into a quiet world, and a recorder for the pathway classifier.
 *
 * A suite that defines OS_TEST_RECORD_PW before including this file, and
 * is linked with -Wl,--wrap=pathway_classify (WRAP_test_os_NAME in the
 * Makefile's firmware section), sees every call the sonar makes to
 * pathway_classify(): the readings are copied into pw_seen, and the real
 * classifier (src/api/pathway.c) then decides.  Include this file from
 * exactly one .c file per suite.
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
#include "os/port/host/c167/c167_host.h"
#include "os/port/host/board/board.h"

#ifdef OS_TEST_RECORD_PW
static int16_t pw_seen[3][PATHWAY_STEPS];
static int pw_calls;

void __real_pathway_classify(const int16_t readings[3][PATHWAY_STEPS], int16_t kinds[3]);
void __wrap_pathway_classify(const int16_t readings[3][PATHWAY_STEPS], int16_t kinds[3]);
void __wrap_pathway_classify(const int16_t readings[3][PATHWAY_STEPS], int16_t kinds[3])
{
    pw_calls++;
    memcpy(pw_seen, readings, sizeof pw_seen);
    __real_pathway_classify(readings, kinds);
}
#endif

/* Boot with no application and a world where nothing is in range. */
static inline void os_test_boot(const RobotAi *hooks)
{
#ifdef OS_TEST_RECORD_PW
    pw_calls = 0;
#endif
    board_boot(hooks);
}

/* Run whole ticks until cond() holds or `max_ms` pass; ms taken or -1. */
static inline long os_test_run_until(int (*cond)(void), long max_ms)
{
    long t;
    for (t = 0; t < max_ms; t++) {
        if (cond()) return t;
        board_tick();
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
