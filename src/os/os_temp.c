/*
 * os_temp.c - temperature sampling, fan and over-temperature cut-off.
 */
#include "os/os_temp.h"

#include "os/os_adc.h"
#include "os/os_hbridge.h"
#include "os/os_krnl.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"

static struct {
    volatile uint16_t raw;
    volatile uint8_t have;
    bool fan;
} temp;

static void temp_sample(uint8_t channel, uint16_t counts)
{
    (void)channel;
    temp.raw = counts;
    temp.have = 1;
}

int16_t os_temp_dc(void)
{
    /* counts -> mV at the middle of the count's voltage band */
    if (!temp.have) return OS_TEMP_UNKNOWN;
    return (int16_t)(((uint32_t)temp.raw * C167_ADC_VAREF_MV + 512u) / 1024u);
}

bool os_temp_fan_on(void) { return temp.fan; }

static void temp_set_fan(bool on)
{
    temp.fan = on;
    if (on) {
        SFR(P2) &= (uint16_t)~OS_P2_FAN;
    } else {
        SFR(P2) |= OS_P2_FAN;
    }
}

static void temp_check(void)
{
    int16_t t = os_temp_dc();
    if (t == OS_TEMP_UNKNOWN) return;
    if (!temp.fan && t > OS_TEMP_FAN_ON_DC) temp_set_fan(true);
    if (temp.fan && t <= OS_TEMP_FAN_OFF_DC) temp_set_fan(false);
    if (!os_hb_inhibited() && t > OS_TEMP_HOT_DC) os_hb_inhibit(true);
    if (os_hb_inhibited() && t <= OS_TEMP_COOL_DC) os_hb_inhibit(false);
}

void os_temp_init(void)
{
    temp.raw = 0;
    temp.have = 0;
    SFR(DP2) |= OS_P2_FAN;
    temp_set_fan(false);
    os_adc_add(OS_ADC_TEMP, OS_TEMP_SAMPLE_MS, temp_sample);
    os_krnl_add(temp_check, OS_TEMP_CHECK_MS, OS_TEMP_CHECK_MS);
}
