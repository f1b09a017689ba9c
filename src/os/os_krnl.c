/*
 * os_krnl.c - the 1 ms scheduler.
 *
 * T0 free-runs over its full 16-bit range (T0REL = 0), so CC1 can simply be
 * advanced by one millisecond's worth of counts in every interrupt: the
 * addition wraps exactly where T0 does and the period never drifts, however
 * late the interrupt was serviced.
 */
#include "os/os_krnl.h"

#include <stddef.h>

#include "os/os_pins.h"
#include "os/port/os_port.h"

typedef struct KrnlTask {
    OsTaskFn fn;
    uint16_t period;
    uint16_t countdown;
} KrnlTask;

static struct {
    KrnlTask tasks[OS_KRNL_MAX_TASKS];
    uint8_t count;
    volatile uint32_t ticks;
    volatile uint16_t ms;
    volatile uint32_t isrs;
} krnl;

static void krnl_blink(void) { SFR(P2) ^= OS_P2_LED; }

C167_ISR(os_krnl_cc1_isr, C167_TRAP_CC1)
{
    uint8_t i;
    SFR(CC1) = (uint16_t)(SFR(CC1) + OS_KRNL_T0_PER_MS);
    krnl.isrs++;
    krnl.ticks++;
    krnl.ms = (uint16_t)(krnl.ms >= 999u ? 0u : krnl.ms + 1u);
    for (i = 0; i < krnl.count; i++) {
        KrnlTask *t = &krnl.tasks[i];
        if (--t->countdown == 0u) {
            t->countdown = t->period;
            t->fn();
        }
    }
}

void os_krnl_init(void)
{
    krnl.count = 0;
    krnl.ticks = 0;
    krnl.ms = 0;
    krnl.isrs = 0;

    SFR(DP2) |= OS_P2_LED;
    SFR(P2) &= (uint16_t)~OS_P2_LED;

    /* T0: timer mode, fCPU/8, full range; CC1 compare mode 0 on T0. */
    SFR(T01CON) = (uint16_t)((SFR(T01CON) & 0xFF00u) | C167_T01CON_T0I(0));
    SFR(T0REL) = 0;
    SFR(T0) = 0;
    SFR(CCM0) = (uint16_t)((SFR(CCM0) & ~C167_CCM_FIELD(1, 0xFu)) |
                           C167_CCM_FIELD(1, C167_CCMOD_CMP0));
    SFR(CC1) = OS_KRNL_T0_PER_MS;
    c167_vector_set(C167_TRAP_CC1, os_krnl_cc1_isr);
    SFR(CC1IC) = C167_IC(8, 0);
    SFR(T01CON) |= C167_T01CON_T0R;

    os_krnl_add(krnl_blink, OS_KRNL_BLINK_MS, OS_KRNL_BLINK_MS);
}

bool os_krnl_add(OsTaskFn fn, uint16_t period_ms, uint16_t first_ms)
{
    uint16_t irq;
    KrnlTask *t;
    if (fn == NULL || period_ms == 0u || krnl.count >= OS_KRNL_MAX_TASKS) return false;
    if (first_ms == 0u || first_ms > period_ms) first_ms = period_ms;
    OS_IRQ_SAVE(irq);
    t = &krnl.tasks[krnl.count];
    t->fn = fn;
    t->period = period_ms;
    t->countdown = first_ms;
    krnl.count++;
    OS_IRQ_RESTORE(irq);
    return true;
}

uint32_t os_krnl_ticks(void)
{
    uint16_t irq;
    uint32_t t;
    OS_IRQ_SAVE(irq); /* two 16-bit reads on the C167 */
    t = krnl.ticks;
    OS_IRQ_RESTORE(irq);
    return t;
}

uint16_t os_krnl_ms(void) { return krnl.ms; }

uint32_t os_krnl_isr_count(void)
{
    uint16_t irq;
    uint32_t n;
    OS_IRQ_SAVE(irq);
    n = krnl.isrs;
    OS_IRQ_RESTORE(irq);
    return n;
}
