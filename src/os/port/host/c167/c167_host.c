/*
 * c167_host.c - the simulated C167's register file and interrupt
 * controller.
 *
 * The controller follows the C167's rules as far as the firmware can see
 * them: a request (xxIR) is taken when its source is enabled (xxIE), PSW.IEN
 * is set and its ILVL is above the CPU's current level; among those, the
 * highest ILVL wins, then the highest GLVL.  Taking it clears xxIR and
 * raises the CPU level for the duration of the ISR.  ISRs run to completion
 * in zero simulated time, so nesting never shows and is not modelled.
 */
#include "os/port/host/c167/c167_host.h"

#include <string.h>

#include "os/port/os_port.h"

#define SFR_WORDS 0x800u /* 0xF000..0xFFFF */

static struct {
    uint16_t reg[SFR_WORDS];
    uint16_t dummy;
    c167_isr_fn vector[C167_TRAPS];
    uint32_t taken[C167_TRAPS];
    uint64_t clocks;
    uint16_t errors;
} chip;

/* Every interrupt source the models can raise, with its trap. */
static const struct {
    uint16_t ic;
    uint8_t trap;
} sources[] = {
    {C167_ADDR_T0IC, C167_TRAP_T0},     {C167_ADDR_T1IC, C167_TRAP_T1},
    {C167_ADDR_T2IC, C167_TRAP_T2},     {C167_ADDR_T3IC, C167_TRAP_T3},
    {C167_ADDR_T4IC, C167_TRAP_T4},     {C167_ADDR_T5IC, C167_TRAP_T5},
    {C167_ADDR_T6IC, C167_TRAP_T6},     {C167_ADDR_CRIC, C167_TRAP_CR},
    {C167_ADDR_ADCIC, C167_TRAP_ADC},   {C167_ADDR_ADEIC, C167_TRAP_ADE},
    {C167_ADDR_S0TIC, C167_TRAP_S0T},   {C167_ADDR_S0RIC, C167_TRAP_S0R},
    {C167_ADDR_S0EIC, C167_TRAP_S0E},   {C167_ADDR_SSCTIC, C167_TRAP_SSCT},
    {C167_ADDR_SSCRIC, C167_TRAP_SSCR}, {C167_ADDR_SSCEIC, C167_TRAP_SSCE},
#define CC(n) {(uint16_t)(C167_ADDR_CC0IC + 2u * (n)), (uint8_t)C167_TRAP_CCN(n)}
    CC(0), CC(1), CC(2), CC(3), CC(4), CC(5), CC(6), CC(7),
    CC(8), CC(9), CC(10), CC(11), CC(12), CC(13), CC(14), CC(15),
#undef CC
};
#define NSOURCES (sizeof sources / sizeof sources[0])

volatile uint16_t *c167_host_sfr(uint16_t addr)
{
    if (addr < 0xF000u || (addr & 1u) != 0u) {
        chip.errors |= C167_HOST_E_BAD_ADDR;
        return &chip.dummy;
    }
    return &chip.reg[(uint16_t)(addr - 0xF000u) >> 1];
}

void c167_vector_set(int trap, c167_isr_fn fn)
{
    if (trap >= 0 && trap < C167_TRAPS) chip.vector[trap] = fn;
}

void c167_host_reset(void)
{
    memset(&chip, 0, sizeof chip);
    SFR(S0TBUF) = C167_HOST_TBUF_EMPTY;
    c167_capcom_reset();
    c167_adc_reset();
    c167_asc_reset();
    c167_ssc_reset();
}

uint64_t c167_host_clocks(void) { return chip.clocks; }
uint16_t c167_host_errors(void) { return chip.errors; }

uint32_t c167_host_isr_count(int trap)
{
    return (trap >= 0 && trap < C167_TRAPS) ? chip.taken[trap] : 0u;
}

/* The winning pending source above `level`, or -1. */
static int ic_pick(uint16_t level)
{
    int best = -1;
    uint16_t best_prio = 0;
    size_t i;
    for (i = 0; i < NSOURCES; i++) {
        uint16_t ic = SFR_AT(sources[i].ic);
        uint16_t prio = (uint16_t)(ic & (C167_IC_ILVL_MASK | C167_IC_GLVL_MASK));
        if ((ic & C167_IC_IE) == 0u) continue;
        if ((ic & C167_IC_IR) == 0u) continue;
        if ((uint16_t)(prio >> C167_IC_ILVL_SHIFT) <= level) continue;
        if (best < 0 || prio > best_prio) {
            best = (int)i;
            best_prio = prio;
        }
    }
    return best;
}

/* Two enabled sources at one ILVL/GLVL pair is a programming error on the
 * real chip (the arbitration result is undefined); flag it. */
static void ic_check_levels(void)
{
    uint32_t used[4] = {0, 0, 0, 0}; /* [glvl] bit ilvl */
    size_t i;
    for (i = 0; i < NSOURCES; i++) {
        uint16_t ic = SFR_AT(sources[i].ic);
        uint16_t ilvl = (uint16_t)((ic & C167_IC_ILVL_MASK) >> C167_IC_ILVL_SHIFT);
        uint16_t glvl = (uint16_t)(ic & C167_IC_GLVL_MASK);
        if ((ic & C167_IC_IE) == 0u || ilvl == 0u) continue;
        if (used[glvl] & (1ul << ilvl)) chip.errors |= C167_HOST_E_SAME_LEVEL;
        used[glvl] |= 1ul << ilvl;
    }
}

void c167_host_dispatch(void)
{
    unsigned guard;
    ic_check_levels();
    for (guard = 0; guard < 256u; guard++) {
        uint16_t psw = SFR(PSW);
        uint16_t level = (uint16_t)((psw & C167_PSW_ILVL_MASK) >> C167_PSW_ILVL_SHIFT);
        int s;
        uint16_t ic;
        uint8_t trap;
        if ((psw & C167_PSW_IEN) == 0u) return;
        s = ic_pick(level);
        if (s < 0) return;
        ic = SFR_AT(sources[s].ic);
        trap = sources[s].trap;
        SFR_AT(sources[s].ic) = (uint16_t)(ic & ~C167_IC_IR);
        SFR(PSW) = (uint16_t)((psw & ~C167_PSW_ILVL_MASK) |
                              ((ic & C167_IC_ILVL_MASK) << (C167_PSW_ILVL_SHIFT - C167_IC_ILVL_SHIFT)));
        chip.taken[trap]++;
        if (chip.vector[trap] != NULL) {
            chip.vector[trap]();
        } else {
            chip.errors |= C167_HOST_E_NO_VECTOR;
        }
        /* RETI: the old level comes back; IEN as the ISR left it */
        SFR(PSW) = (uint16_t)((SFR(PSW) & ~C167_PSW_ILVL_MASK) | (psw & C167_PSW_ILVL_MASK));
    }
    chip.errors |= C167_HOST_E_STORM;
}

void c167_host_step(uint32_t clocks)
{
    c167_capcom_step(clocks);
    c167_adc_step(clocks);
    c167_asc_step(clocks);
    chip.clocks += clocks;
    c167_host_dispatch();
}
