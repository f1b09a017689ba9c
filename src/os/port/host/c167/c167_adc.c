/*
 * c167_adc.c - model of the 10-bit A/D converter in fixed-channel single
 * conversion mode (ADM = 00), the mode the firmware uses.
 *
 * Setting ADST starts a conversion of channel ADCH: ADST clears, ADBSY
 * sets, and after the conversion time ADDAT receives the channel number
 * and result and ADCIR is requested.  The conversion time is about 10 us
 * at the reset timing (ADCTC = ADSTC = 0) and grows with the timing
 * fields; the exact figures of the manual are not modelled [R].  The input
 * is the millivolt level the board last set, through C167_ADC_COUNTS.
 */
#include "os/port/host/c167/c167_host.h"

#include "os/port/os_port.h"

#define ADC_CHANNELS 16u
#define ADC_BASE_CLOCKS 194u /* ~9.7 us at 20 MHz */

static struct {
    uint16_t mv[ADC_CHANNELS];
    uint32_t done[ADC_CHANNELS];
    bool busy;
    uint8_t channel;
    uint32_t left; /* clocks until the result */
} adc;

void c167_adc_reset(void)
{
    uint8_t i;
    for (i = 0; i < ADC_CHANNELS; i++) {
        adc.mv[i] = 0;
        adc.done[i] = 0;
    }
    adc.busy = false;
    adc.channel = 0;
    adc.left = 0;
}

void c167_adc_set_mv(uint8_t ch, uint16_t mv)
{
    if (ch < ADC_CHANNELS) adc.mv[ch] = mv;
}

uint32_t c167_adc_conversions(uint8_t ch) { return ch < ADC_CHANNELS ? adc.done[ch] : 0u; }

static uint32_t adc_time(uint16_t adcon)
{
    uint32_t ctc = (uint32_t)((adcon >> 14) & 3u);
    uint32_t stc = (uint32_t)((adcon >> 12) & 3u);
    return ADC_BASE_CLOCKS * (1u + ctc) + 16u * stc;
}

void c167_adc_step(uint32_t clocks)
{
    uint16_t adcon = SFR(ADCON);
    if (adcon & C167_ADCON_ADST) { /* a (re)start, busy or not */
        adc.busy = true;
        adc.channel = (uint8_t)(adcon & C167_ADCON_ADCH_MASK);
        adc.left = adc_time(adcon);
        SFR(ADCON) = (uint16_t)((adcon & ~C167_ADCON_ADST) | C167_ADCON_ADBSY);
    }
    if (!adc.busy) return;
    if (adc.left > clocks) {
        adc.left -= clocks;
        return;
    }
    adc.busy = false;
    SFR(ADDAT) = (uint16_t)(((uint16_t)adc.channel << C167_ADDAT_CHNR_SHIFT) |
                            C167_ADC_COUNTS(adc.mv[adc.channel]));
    SFR(ADCON) &= (uint16_t)~C167_ADCON_ADBSY;
    SFR(ADCIC) |= C167_IC_IR;
    adc.done[adc.channel]++;
}
