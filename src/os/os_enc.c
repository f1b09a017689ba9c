/*
 * os_enc.c - GPT2 edge counting into signed software counters.
 *
 * Differences of the free-running 16-bit timers are taken modulo 2^16, so
 * the hardware counters may wrap freely; the poll runs every millisecond,
 * far more often than 65536 edges could arrive.
 */
#include "os/os_enc.h"

#include "os/os_hbridge.h"
#include "os/port/os_port.h"

static struct {
    uint16_t last[2];
    volatile uint16_t count[2]; /* int16 counters kept unsigned: wrap is defined */
    volatile uint16_t travel[2];
    volatile int32_t odo[2];
} enc;

void os_enc_init(void)
{
    const uint16_t con = (uint16_t)(C167_TCON_TM(C167_TM_COUNTER) |
                                    C167_TCON_TI(C167_TI_EDGE_BOTH) | C167_TCON_TR);
    uint8_t i;
    SFR(T5) = 0;
    SFR(T6) = 0;
    SFR(T5CON) = con;
    SFR(T6CON) = con;
    for (i = 0; i < 2u; i++) {
        enc.last[i] = 0;
        enc.count[i] = 0;
        enc.travel[i] = 0;
        enc.odo[i] = 0;
    }
}

static void enc_track(uint8_t track, uint16_t now)
{
    uint16_t d = (uint16_t)(now - enc.last[track]);
    enc.last[track] = now;
    if (d == 0u) return;
    enc.travel[track] = (uint16_t)(enc.travel[track] + d);
    if (os_hb_direction(track) < 0) {
        enc.count[track] = (uint16_t)(enc.count[track] - d);
        enc.odo[track] -= d;
    } else {
        enc.count[track] = (uint16_t)(enc.count[track] + d);
        enc.odo[track] += d;
    }
}

void os_enc_poll(void)
{
    enc_track(OS_HB_LEFT, SFR(T5));
    enc_track(OS_HB_RIGHT, SFR(T6));
}

int16_t os_enc_get(uint8_t counter)
{
    uint16_t irq;
    uint16_t v = 0;
    if (counter < 1u || counter > 2u) return 0;
    OS_IRQ_SAVE(irq);
    v = enc.count[counter - 1u];
    OS_IRQ_RESTORE(irq);
    return (int16_t)v;
}

void os_enc_reset(uint8_t counter)
{
    uint16_t irq;
    if (counter < 1u || counter > 2u) return;
    OS_IRQ_SAVE(irq);
    enc.count[counter - 1u] = 0;
    OS_IRQ_RESTORE(irq);
}

uint16_t os_enc_travel(uint8_t track)
{
    uint16_t irq;
    uint16_t v;
    if (track > 1u) return 0;
    OS_IRQ_SAVE(irq);
    v = enc.travel[track];
    OS_IRQ_RESTORE(irq);
    return v;
}

void os_enc_travel_reset(void)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    enc.travel[0] = 0;
    enc.travel[1] = 0;
    OS_IRQ_RESTORE(irq);
}

int32_t os_enc_odo(uint8_t track)
{
    uint16_t irq;
    int32_t v;
    if (track > 1u) return 0;
    OS_IRQ_SAVE(irq);
    v = enc.odo[track];
    OS_IRQ_RESTORE(irq);
    return v;
}
