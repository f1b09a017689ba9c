/*
 * os_piezo.c - beep sequencing from the 1 ms kernel block.
 */
#include "os/os_piezo.h"

#include "os/os_krnl.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"

static struct {
    volatile uint16_t phases; /* on/off phases still to come, this one included */
    volatile uint16_t left;   /* ms left in this phase */
    uint16_t duration;
} pz;

static void piezo_out(bool on)
{
    if (on) {
        SFR(P8) &= (uint16_t)~OS_P8_PIEZO;
    } else {
        SFR(P8) |= OS_P8_PIEZO;
    }
}

static void piezo_tick(void)
{
    if (pz.phases == 0u) return;
    if (--pz.left != 0u) return;
    pz.phases--;
    pz.left = pz.duration;
    /* an odd count of phases left means an "on" phase is next */
    piezo_out(pz.phases != 0u && (pz.phases & 1u) != 0u);
    if (pz.phases == 0u) piezo_out(false);
}

void os_piezo_init(void)
{
    pz.phases = 0;
    pz.left = 0;
    pz.duration = 0;
    SFR(DP8) |= OS_P8_PIEZO;
    piezo_out(false);
    os_krnl_add(piezo_tick, 1, 1);
}

void os_piezo_beep(int16_t count, int16_t duration_ms)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    if (count <= 0 || duration_ms <= 0) {
        pz.phases = 0;
        piezo_out(false);
    } else {
        /* on + off per beep; the last "off" is left out */
        pz.phases = (uint16_t)(2u * (uint16_t)count - 1u);
        pz.duration = (uint16_t)duration_ms;
        pz.left = pz.duration;
        piezo_out(true);
    }
    OS_IRQ_RESTORE(irq);
}

bool os_piezo_sounding(void) { return (SFR(P8) & OS_P8_PIEZO) == 0u; }
