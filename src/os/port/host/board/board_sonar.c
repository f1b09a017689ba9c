/*
 * board_sonar.c - the Polaroid 6500 ranging module and the stepper, as the
 * chip's pins see them.
 *
 * Ranging: when INIT rises the module transmits; if the world reports an
 * echo for that moment, ECHO rises that many microseconds later and stays
 * high until INIT falls, as on the real module.  The world's delay is
 * latched at the rising edge of INIT, the moment the burst leaves.  The
 * receiver is blanked for BLANK_US after the burst unless BINH is raised
 * earlier; an echo that comes back while it is blanked is lost.
 * Stepper: the position follows the full-step coil sequence A+B, B+C, C+D,
 * D+A; a step forward through it is one 3.6 degree step counter-clockwise.
 */
#include "os/port/host/board/board_devices.h"

#include "os/port/host/c167/c167_host.h"

#define BLANK_US 2380u /* the module's own blanking [R]: about 41 cm */

static struct {
    bool init;
    bool echo;
    bool armed;
    uint64_t echo_at; /* clock of the echo */
    uint64_t blank_end;
    uint64_t now;     /* clock at the start of the current step */
    uint32_t pings;
    int8_t phase;     /* -1: unknown yet */
    int16_t steps;
} snr;

void board_sonar_reset(void)
{
    snr.init = false;
    snr.echo = false;
    snr.armed = false;
    snr.echo_at = 0;
    snr.blank_end = 0;
    snr.now = 0;
    snr.pings = 0;
    snr.phase = -1;
    snr.steps = 0;
}

bool board_sonar_step(bool init, bool binh, uint32_t echo_us, uint32_t *offset)
{
    bool rose = false;
    uint64_t end = snr.now + C167_HOST_STEP_CLOCKS;
    if (init && !snr.init) {
        snr.pings++;
        snr.armed = echo_us != 0u;
        snr.echo_at = snr.now + (uint64_t)echo_us * (C167_FCPU_HZ / 1000000u);
        snr.blank_end = snr.now + (uint64_t)BLANK_US * (C167_FCPU_HZ / 1000000u);
    }
    if (snr.armed && snr.echo_at < end && !binh && snr.echo_at < snr.blank_end) {
        snr.armed = false; /* came back while the receiver was blanked */
    }
    if (!init) {
        snr.armed = false;
        snr.echo = false;
    }
    snr.init = init;
    if (snr.armed && snr.echo_at < end) {
        snr.armed = false;
        snr.echo = true;
        rose = true;
        *offset = (uint32_t)(snr.echo_at > snr.now ? snr.echo_at - snr.now : 0u);
    }
    snr.now = end;
    return rose;
}

bool board_sonar_echo(void) { return snr.echo; }
uint32_t board_sonar_pings(void) { return snr.pings; }

void board_sonar_coils(uint8_t coils)
{
    int8_t ph;
    switch (coils & 0xFu) {
    case 0x3u: ph = 0; break;
    case 0x6u: ph = 1; break;
    case 0xCu: ph = 2; break;
    case 0x9u: ph = 3; break;
    default: return; /* not a full-step pattern: the rotor holds */
    }
    if (snr.phase >= 0) {
        int8_t d = (int8_t)((ph - snr.phase + 4) % 4);
        if (d == 1) snr.steps++;
        if (d == 3) snr.steps--;
    }
    snr.phase = ph;
}

int16_t board_sonar_steps(void) { return snr.steps; }
