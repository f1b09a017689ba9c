/*
 * c167_capcom.c - model of CAPCOM1: timers T0 and T1 and the sixteen
 * capture/compare registers CC0..CC15.
 *
 * A timer in timer mode counts at fCPU / 2^(3+TxI); on passing 0xFFFF it
 * reloads TxREL and requests TxIR.  A register in a compare mode requests
 * CCxIR when its timer reaches its value (the modes differ only in what
 * they do to the CCxIO pin, which nothing on the robot uses); a register
 * in a capture mode latches its timer on the chosen edge of CCxIO and
 * requests CCxIR.  Counter mode (T0/T1 clocked by an input) is not used by
 * the firmware and not modelled.
 */
#include "os/port/host/c167/c167_host.h"

#include "os/port/os_port.h"

static struct {
    uint32_t residue[2]; /* CPU clocks not yet worth a count */
} cc;

void c167_capcom_reset(void)
{
    cc.residue[0] = 0;
    cc.residue[1] = 0;
}

static uint16_t t01_field(int t) { return (uint16_t)(SFR(T01CON) >> (t ? 8 : 0)); }
static bool timer_runs(int t) { return (t01_field(t) & (C167_T01CON_T0R | C167_T01CON_T0M)) == C167_T01CON_T0R; }
static uint32_t timer_div(int t) { return 8ul << (t01_field(t) & 7u); }
static uint16_t timer_addr(int t) { return t ? C167_ADDR_T1 : C167_ADDR_T0; }
static uint16_t reload_addr(int t) { return t ? C167_ADDR_T1REL : C167_ADDR_T0REL; }

static uint8_t cc_field(uint8_t ch)
{
    uint16_t ccm = SFR_AT(C167_ADDR_CCM0 + 2u * (ch >> 2));
    return (uint8_t)((ccm >> C167_CCM_SHIFT(ch)) & 0xFu);
}

/* Compare registers on timer t whose value is among the `n` values the
 * timer takes after `from` (no wrap within). */
static void compare_run(int t, uint16_t from, uint32_t n)
{
    uint8_t ch;
    for (ch = 0; ch < 16u; ch++) {
        uint8_t f = cc_field(ch);
        uint16_t v;
        if ((f & 7u) < C167_CCMOD_CMP0) continue;
        if (((f & C167_CCM_ACC) != 0u) != (t != 0)) continue;
        v = SFR_AT(C167_ADDR_CCN(ch));
        if ((uint32_t)(uint16_t)(v - from - 1u) < n) SFR_AT(C167_ADDR_CCNIC(ch)) |= C167_IC_IR;
    }
}

static void timer_advance(int t, uint32_t n)
{
    uint16_t ta = timer_addr(t);
    while (n > 0u) {
        uint16_t v = SFR_AT(ta);
        uint32_t room = 0x10000ul - v; /* counts until the reload */
        if (n < room) {
            compare_run(t, v, n);
            SFR_AT(ta) = (uint16_t)(v + n);
            return;
        }
        compare_run(t, v, room - 1u); /* up to 0xFFFF */
        v = SFR_AT(reload_addr(t));
        SFR_AT(ta) = v;
        SFR_AT(t ? C167_ADDR_T1IC : C167_ADDR_T0IC) |= C167_IC_IR;
        compare_run(t, (uint16_t)(v - 1u), 1u); /* the reload value itself */
        n -= room;
    }
}

void c167_capcom_step(uint32_t clocks)
{
    int t;
    for (t = 0; t < 2; t++) {
        uint32_t div;
        if (!timer_runs(t)) continue;
        div = timer_div(t);
        cc.residue[t] += clocks;
        if (cc.residue[t] >= div) {
            uint32_t n = cc.residue[t] / div;
            cc.residue[t] -= n * div;
            timer_advance(t, n);
        }
    }
}

/* Timer t's value `offset` clocks into the coming step. */
static uint16_t timer_at(int t, uint32_t offset)
{
    uint16_t v = SFR_AT(timer_addr(t));
    uint32_t n;
    if (!timer_runs(t)) return v;
    n = (cc.residue[t] + offset) / timer_div(t);
    if (n < 0x10000ul - v) return (uint16_t)(v + n);
    return (uint16_t)(SFR_AT(reload_addr(t)) + (n - (0x10000ul - v)));
}

void c167_capcom_edge(uint8_t ch, bool rising, uint32_t offset)
{
    uint8_t f;
    uint8_t mode;
    if (ch >= 16u) return;
    f = cc_field(ch);
    mode = (uint8_t)(f & 7u);
    if (mode == C167_CCMOD_CAP_BOTH || (mode == C167_CCMOD_CAP_RISE && rising) ||
        (mode == C167_CCMOD_CAP_FALL && !rising)) {
        SFR_AT(C167_ADDR_CCN(ch)) = timer_at((f & C167_CCM_ACC) ? 1 : 0, offset);
        SFR_AT(C167_ADDR_CCNIC(ch)) |= C167_IC_IR;
    }
}
