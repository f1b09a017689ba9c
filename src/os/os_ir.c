/*
 * os_ir.c - IR sampling rings, averaging and curve lookup.
 *
 * The GP2D12's output rises again below 10 cm, so a reading above the
 * table's nearest point is reported as 10 cm: the sensors are mounted at
 * least 10 cm behind the bumpers (thesis 3.1.3), so the folded part of the
 * curve cannot be reached.  Below the furthest point nothing is in range.
 */
#include "os/os_ir.h"

#include <stddef.h>

#include "robot_api.h"
#include "api/gp2d12.h"
#include "os/os_adc.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"

#define IR_PT(cm, mv) { C167_ADC_COUNTS(mv), (cm) },

/* The typical curve's range part, from the one table the simulator's
 * sensor model reads too (src/api/gp2d12.h), in this converter's counts. */
const OsIrPoint os_ir_typical[] = { GP2D12_RANGE(IR_PT) };
const uint8_t os_ir_typical_len = (uint8_t)(sizeof os_ir_typical / sizeof os_ir_typical[0]);

static struct {
    volatile uint16_t ring[OS_IR_COUNT][OS_IR_SAMPLES];
    volatile uint8_t head[OS_IR_COUNT];
    volatile uint8_t filled[OS_IR_COUNT];
    volatile uint8_t fresh[OS_IR_COUNT];
    uint8_t cm[OS_IR_COUNT];
    const OsIrPoint *table[OS_IR_COUNT];
    uint8_t len[OS_IR_COUNT];
} ir;

/* ADC sink, interrupt level: keep the raw count, nothing more. */
static void ir_sample(uint8_t channel, uint16_t counts)
{
    uint8_t s = (uint8_t)(channel - OS_ADC_IR0);
    if (s >= OS_IR_COUNT) return;
    ir.ring[s][ir.head[s]] = counts;
    ir.head[s] = (uint8_t)(ir.head[s] + 1u >= OS_IR_SAMPLES ? 0u : ir.head[s] + 1u);
    if (ir.filled[s] < OS_IR_SAMPLES) ir.filled[s]++;
    if (ir.fresh[s] < 0xFFu) ir.fresh[s]++;
}

void os_ir_init(void)
{
    uint8_t s;
    for (s = 0; s < OS_IR_COUNT; s++) {
        ir.head[s] = 0;
        ir.filled[s] = 0;
        ir.fresh[s] = 0;
        ir.cm[s] = IR_NONE;
        ir.table[s] = os_ir_typical;
        ir.len[s] = os_ir_typical_len;
        os_adc_add((uint8_t)(OS_ADC_IR0 + s), OS_IR_SAMPLE_MS, ir_sample);
    }
}

void os_ir_set_table(uint8_t which, const OsIrPoint *table, uint8_t len)
{
    if (which >= OS_IR_COUNT || table == NULL || len < 2u) return;
    ir.table[which] = table;
    ir.len[which] = len;
}

uint8_t os_ir_lookup(const OsIrPoint *t, uint8_t len, uint16_t c)
{
    uint8_t i;
    if (c >= t[0].counts) return t[0].cm;
    if (c < t[len - 1u].counts) return IR_NONE;
    for (i = 1; i < len; i++) {
        if (c >= t[i].counts) {
            /* between t[i-1] (nearer) and t[i] (further) */
            uint16_t span = (uint16_t)(t[i - 1u].counts - t[i].counts);
            uint16_t into = (uint16_t)(t[i - 1u].counts - c);
            uint16_t dcm = (uint16_t)(t[i].cm - t[i - 1u].cm);
            return (uint8_t)(t[i - 1u].cm + ((uint32_t)dcm * into + span / 2u) / span);
        }
    }
    return t[len - 1u].cm;
}

/* Mean of the ring, copied with interrupts masked so the ADC sink cannot
 * write half way through. */
static uint16_t ir_average(uint8_t s)
{
    uint16_t irq;
    uint32_t sum = 0;
    uint8_t n;
    uint8_t i;
    OS_IRQ_SAVE(irq);
    n = ir.filled[s];
    for (i = 0; i < n; i++) sum += ir.ring[s][i];
    ir.fresh[s] = 0;
    OS_IRQ_RESTORE(irq);
    return (uint16_t)(n ? (sum + n / 2u) / n : 0u);
}

void os_ir_process(void)
{
    uint8_t s;
    for (s = 0; s < OS_IR_COUNT; s++) {
        if (ir.fresh[s] >= OS_IR_PUBLISH_EVERY) {
            ir.cm[s] = os_ir_lookup(ir.table[s], ir.len[s], ir_average(s));
        }
    }
}

uint8_t os_ir_cm(uint8_t which) { return which < OS_IR_COUNT ? ir.cm[which] : IR_NONE; }
