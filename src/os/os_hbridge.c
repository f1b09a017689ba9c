/*
 * os_hbridge.c - PWM set-up and the mode truth table.
 *
 * The C167 PWM output in standard (edge-aligned) mode is high while the
 * channel timer PTx is at or above the pulse-width register PWx, so the
 * high time is (PPx + 1 - PWx) counts: PWx = 0 is 100 % and PWx = PPx + 1
 * is 0 % [R - see c167_regs.h].  Writing PWx takes effect at the next
 * period, so a mode change never produces a runt pulse.
 */
#include "os/os_hbridge.h"

#include "os/os_pins.h"
#include "os/port/os_port.h"

static struct {
    uint8_t mode[2];
    uint16_t duty[2];
    int8_t dir[2];
    bool inhibit;
} hb;

static void hb_pwm(uint8_t ch, uint16_t permille)
{
    uint16_t on = (uint16_t)((uint32_t)permille * OS_HB_PWM_PERIOD / OS_HB_DUTY_MAX);
    SFR_AT(C167_ADDR_PWN(ch)) = (uint16_t)(OS_HB_PWM_PERIOD - on);
}

static void hb_apply(uint8_t m)
{
    uint8_t fwd = m == OS_HB_LEFT ? OS_PWM_LEFT_FWD : OS_PWM_RIGHT_FWD;
    uint8_t rev = m == OS_HB_LEFT ? OS_PWM_LEFT_REV : OS_PWM_RIGHT_REV;
    uint16_t a = 0;
    uint16_t b = 0;
    switch (hb.mode[m]) {
    case OS_HB_FORWARD: a = hb.duty[m]; break;
    case OS_HB_REVERSE: b = hb.duty[m]; break;
    case OS_HB_BRAKE: a = b = OS_HB_DUTY_MAX; break;
    default: break;
    }
    hb_pwm(fwd, a);
    hb_pwm(rev, b);
}

void os_hb_init(void)
{
    uint8_t ch;
    hb.inhibit = false;
    for (ch = 0; ch < 2u; ch++) {
        hb.mode[ch] = OS_HB_FREEWHEEL;
        hb.duty[ch] = 0;
        hb.dir[ch] = 1;
    }
    for (ch = 0; ch < 4u; ch++) {
        SFR_AT(C167_ADDR_PPN(ch)) = (uint16_t)(OS_HB_PWM_PERIOD - 1u);
        hb_pwm(ch, 0);
    }
    /* The PWM outputs are XORed with the port latch: keep it 0. */
    SFR(P7) &= (uint16_t)~OS_P7_PWM_MASK;
    SFR(DP7) = (uint16_t)((SFR(DP7) | OS_P7_PWM_MASK) & ~OS_P7_BUMP_MASK);
    SFR(DP8) &= (uint16_t)~(OS_P8_HB_STAT_L | OS_P8_HB_STAT_R);
    SFR(PWMCON1) = (uint16_t)(C167_PWMCON1_PEN(0) | C167_PWMCON1_PEN(1) |
                              C167_PWMCON1_PEN(2) | C167_PWMCON1_PEN(3));
    SFR(PWMCON0) = (uint16_t)(C167_PWMCON0_PTR(0) | C167_PWMCON0_PTR(1) |
                              C167_PWMCON0_PTR(2) | C167_PWMCON0_PTR(3));
}

void os_hb_set(uint8_t motor, uint8_t mode, uint16_t duty)
{
    if (motor > OS_HB_RIGHT) return;
    if (hb.inhibit) mode = OS_HB_FREEWHEEL;
    if (duty > OS_HB_DUTY_MAX) duty = OS_HB_DUTY_MAX;
    if (mode == OS_HB_FORWARD) hb.dir[motor] = 1;
    if (mode == OS_HB_REVERSE) hb.dir[motor] = -1;
    hb.mode[motor] = mode;
    hb.duty[motor] = (mode == OS_HB_FORWARD || mode == OS_HB_REVERSE) ? duty
                     : (mode == OS_HB_BRAKE ? OS_HB_DUTY_MAX : 0u);
    hb_apply(motor);
}

void os_hb_inhibit(bool on)
{
    hb.inhibit = on;
    if (on) {
        os_hb_set(OS_HB_LEFT, OS_HB_FREEWHEEL, 0);
        os_hb_set(OS_HB_RIGHT, OS_HB_FREEWHEEL, 0);
    }
}

bool os_hb_inhibited(void) { return hb.inhibit; }
uint8_t os_hb_mode(uint8_t motor) { return motor <= OS_HB_RIGHT ? hb.mode[motor] : OS_HB_FREEWHEEL; }
uint16_t os_hb_duty(uint8_t motor) { return motor <= OS_HB_RIGHT ? hb.duty[motor] : 0u; }
int8_t os_hb_direction(uint8_t motor) { return motor <= OS_HB_RIGHT ? hb.dir[motor] : 1; }

uint8_t os_hb_faults(void)
{
    uint16_t p8 = SFR(P8);
    uint8_t f = 0;
    if (!(p8 & OS_P8_HB_STAT_L)) f |= 1u;
    if (!(p8 & OS_P8_HB_STAT_R)) f |= 2u;
    return f;
}
