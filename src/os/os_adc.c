/*
 * os_adc.c - A/D scheduling with interrupt chaining.
 *
 * The converter runs in single-conversion mode on one fixed channel at a
 * time; the auto-scan modes would convert every channel up to the highest
 * one in use (the temperature chip sits on P5.8) at the IR rate, which is
 * exactly the waste the scheduler exists to avoid.
 */
#include "os/os_adc.h"

#include <stddef.h>

#include "os/os_krnl.h"
#include "os/os_monitor.h"
#include "os/port/os_port.h"

typedef struct AdcEntry {
    uint8_t channel;
    uint16_t period;
    uint16_t countdown;
    OsAdcSink sink;
} AdcEntry;

static struct {
    AdcEntry entry[OS_ADC_MAX_CHANNELS];
    uint8_t count;
    volatile uint16_t pending; /* bit i: entry i is due */
    volatile uint8_t current;  /* entry being converted */
    volatile uint8_t busy;
    volatile uint32_t conversions;
    volatile uint16_t idle_ms;
} adc;

/* Start the lowest-numbered due entry; called with the converter idle. */
static void adc_start_next(void)
{
    uint8_t i;
    for (i = 0; i < adc.count; i++) {
        if (adc.pending & (uint16_t)(1u << i)) {
            adc.pending &= (uint16_t)~(1u << i);
            adc.current = i;
            adc.busy = 1;
            SFR(ADCON) = (uint16_t)(C167_ADCON_ADM_SINGLE |
                                    (adc.entry[i].channel & C167_ADCON_ADCH_MASK) |
                                    C167_ADCON_ADST);
            return;
        }
    }
    adc.busy = 0;
}

C167_ISR(os_adc_isr, C167_TRAP_ADC)
{
    uint16_t v = SFR(ADDAT);
    const AdcEntry *e = &adc.entry[adc.current];
    adc.conversions++;
    adc.idle_ms = 0;
    os_mon_alive(OS_MON_MOD_ADC);
    e->sink((uint8_t)(v >> C167_ADDAT_CHNR_SHIFT), (uint16_t)(v & C167_ADDAT_RESULT_MASK));
    adc_start_next();
}

/* Kernel block, every tick: mark what is due and, if idle, start. */
static void adc_tick(void)
{
    uint8_t i;
    if (adc.idle_ms != 0xFFFFu) adc.idle_ms++;
    for (i = 0; i < adc.count; i++) {
        AdcEntry *e = &adc.entry[i];
        if (--e->countdown == 0u) {
            e->countdown = e->period;
            adc.pending |= (uint16_t)(1u << i);
        }
    }
    if (!adc.busy) adc_start_next();
}

void os_adc_init(void)
{
    adc.count = 0;
    adc.pending = 0;
    adc.current = 0;
    adc.busy = 0;
    adc.conversions = 0;
    adc.idle_ms = 0;
    SFR(ADCON) = 0; /* reset timing: the fastest sample and conversion */
    c167_vector_set(C167_TRAP_ADC, os_adc_isr);
    SFR(ADCIC) = C167_IC(9, 0);
    os_krnl_add(adc_tick, 1, 1);
}

bool os_adc_add(uint8_t channel, uint16_t period_ms, OsAdcSink sink)
{
    uint16_t irq;
    AdcEntry *e;
    if (sink == NULL || period_ms == 0u || adc.count >= OS_ADC_MAX_CHANNELS) return false;
    OS_IRQ_SAVE(irq);
    e = &adc.entry[adc.count];
    e->channel = channel;
    e->period = period_ms;
    e->countdown = 1;
    e->sink = sink;
    adc.count++;
    OS_IRQ_RESTORE(irq);
    return true;
}

void os_adc_restart(void)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    SFR(ADCIC) &= (uint16_t)~C167_IC_IR;
    adc.busy = 0;
    adc.idle_ms = 0;
    adc_start_next();
    OS_IRQ_RESTORE(irq);
}

uint32_t os_adc_conversions(void)
{
    uint16_t irq;
    uint32_t n;
    OS_IRQ_SAVE(irq);
    n = adc.conversions;
    OS_IRQ_RESTORE(irq);
    return n;
}

uint16_t os_adc_idle_ms(void) { return adc.idle_ms; }
