/*
 * c167_pwm.c - what the PWM module puts on P7.0..P7.3.
 *
 * No per-count simulation: the board only needs each output's duty.  In
 * standard and centre-aligned mode alike the output is high for
 * (PPx + 1 - PWx) of every PPx + 1 counts [R]; it is XORed with the port
 * latch, and a channel whose timer is stopped or whose output is disabled
 * shows the plain port latch instead.
 */
#include "os/port/host/c167/c167_host.h"

#include "os/port/os_port.h"

uint16_t c167_pwm_permille(uint8_t ch)
{
    uint16_t latch;
    uint32_t period;
    uint32_t pw;
    uint32_t high;
    uint16_t duty;
    if (ch > 3u) return 0;
    latch = (uint16_t)((SFR(P7) >> ch) & 1u);
    if ((SFR(PWMCON0) & C167_PWMCON0_PTR(ch)) == 0u || (SFR(PWMCON1) & C167_PWMCON1_PEN(ch)) == 0u) {
        return latch ? 1000u : 0u;
    }
    period = (uint32_t)SFR_AT(C167_ADDR_PPN(ch)) + 1u;
    pw = SFR_AT(C167_ADDR_PWN(ch));
    high = pw >= period ? 0u : period - pw;
    duty = (uint16_t)((high * 1000u + period / 2u) / period);
    return latch ? (uint16_t)(1000u - duty) : duty;
}
