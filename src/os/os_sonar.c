/*
 * os_sonar.c - stepper, ping timing and the two scan modes.
 *
 * State at interrupt level (CC4/CC12/CC13) is the sequencer: where the
 * transducer is, where it is going, and whether a ping is listening.  The
 * main loop owns the readings.  Between them runs a small ring of raw
 * results, each tagged with the scan point it belongs to, so a forward
 * ping still in flight when a 3-point scan starts can never land in the
 * scan.
 *
 * The ring can fill if the main loop stalls.  A result that does not fit
 * is counted and dropped, but the end of a 3-point scan is never lost
 * with it: the sequencer also records which scan it has finished
 * (`done_gen`), and the main loop ends that scan with the readings it
 * has.  A scan timeout covers a sequencer that stops altogether.
 */
#include "os/os_sonar.h"

#include "robot_api.h"
#include "api/pathway.h"
#include "os/os_krnl.h"
#include "os/os_monitor.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"

#define SNR_NO_ECHO 0xFFFFu
#define SNR_TAG_FORWARD 0xFFu
#define SNR_RING 8u /* power of two */

/* Sequencer states */
#define SQ_IDLE 0u
#define SQ_MOVE 1u   /* stepping towards `target` */
#define SQ_SETTLE 2u /* waiting before a ping */
#define SQ_LISTEN 3u /* INIT high, waiting for ECHO or timeout */
#define SQ_WAIT 4u   /* forward scan: waiting for the next ping slot */

/* Full-step sequence on coils A..D (two coils on at a time). */
static const uint8_t snr_coils[4] = {0x3u, 0x6u, 0xCu, 0x9u};

typedef struct SnrResult {
    uint8_t tag;     /* scan point 0..32, or SNR_TAG_FORWARD */
    uint8_t gen;     /* the scan it belongs to */
    uint16_t counts; /* T1 counts from INIT to ECHO, or SNR_NO_ECHO */
} SnrResult;

static struct {
    /* interrupt level */
    volatile uint8_t state;
    volatile uint8_t scan3; /* running a 3-point scan */
    volatile uint8_t point; /* next 3-point scan point */
    volatile int16_t pos;
    volatile int16_t target;
    uint16_t ping_start; /* T1 at INIT */
    uint8_t ping_tag;
    uint8_t ping_gen;
    volatile uint8_t gen; /* bumped by every new scan and reset */
    volatile uint32_t pings;
    SnrResult ring[SNR_RING];
    volatile uint8_t head;
    volatile uint8_t tail;
    volatile uint16_t dropped;
    volatile uint8_t done_gen; /* the last 3-point scan the sequencer finished */
    volatile bool done;        /* done_gen is valid */
    /* main loop */
    volatile bool blocking;
    uint32_t scan_start;
    uint16_t dropped_seen;
    uint16_t scan_timeouts;
    bool fwd_valid;
    int16_t fwd_cm;
    int16_t readings[3][PATHWAY_STEPS];
    int16_t kinds[3];
} snr;

int16_t os_snr_counts_to_cm(uint16_t counts)
{
    /* one T1 count is 3.2 us; 58.3 us of round trip per cm */
    uint32_t cm;
    if (counts == SNR_NO_ECHO) return 0;
    cm = ((uint32_t)counts * 32u + 291u) / 583u;
    if (cm < SNR_MIN_CM || cm > SNR_MAX_CM) return 0;
    return (int16_t)cm;
}

/* Step `i` of the 3-point plan: right sweep, forward sweep, left sweep,
 * each from its clockwise end. */
static int16_t snr_point_step(uint8_t i)
{
    static const int8_t centre[3] = {-OS_SNR_SIDE_STEPS, 0, OS_SNR_SIDE_STEPS};
    uint8_t d = (uint8_t)(i / PATHWAY_STEPS);
    int8_t k = (int8_t)((int8_t)(i % PATHWAY_STEPS) - PATHWAY_HALF_SPAN);
    return (int16_t)(centre[d] + k);
}

static void snr_coils_out(void)
{
    uint16_t c = (uint16_t)((unsigned)snr_coils[(uint16_t)snr.pos & 3u] << OS_P2_STEP_SHIFT);
    SFR(P2) = (uint16_t)((SFR(P2) & ~OS_P2_STEP_MASK) | c);
}

static void snr_cc4_in(uint16_t ms)
{
    SFR(CC4) = (uint16_t)(SFR(T1) + OS_SNR_US_TO_T1((uint32_t)ms * 1000u));
}

static void snr_listen_off(void)
{
    SFR(P2) &= (uint16_t)~(OS_P2_INIT | OS_P2_BINH);
    SFR(CCM3) = (uint16_t)(SFR(CCM3) & ~(C167_CCM_FIELD(12, 0xFu) | C167_CCM_FIELD(13, 0xFu)));
    SFR(CC12IC) &= (uint16_t)~C167_IC_IR;
    SFR(CC13IC) &= (uint16_t)~C167_IC_IR;
}

static void snr_ping(void)
{
    snr.ping_tag = snr.scan3 ? snr.point : SNR_TAG_FORWARD;
    snr.ping_gen = snr.gen;
    snr.ping_start = SFR(T1);
    SFR(CC13) = (uint16_t)(snr.ping_start + OS_SNR_US_TO_T1((uint32_t)OS_SNR_LISTEN_MS * 1000u));
    SFR(CC12IC) &= (uint16_t)~C167_IC_IR;
    SFR(CC13IC) &= (uint16_t)~C167_IC_IR;
    SFR(CCM3) = (uint16_t)((SFR(CCM3) & ~(C167_CCM_FIELD(12, 0xFu) | C167_CCM_FIELD(13, 0xFu))) |
                           C167_CCM_FIELD(12, C167_CCMOD_CAP_RISE | C167_CCM_ACC) |
                           C167_CCM_FIELD(13, C167_CCMOD_CMP0 | C167_CCM_ACC));
    SFR(P2) |= OS_P2_INIT;
    SFR(CC4) = (uint16_t)(snr.ping_start + OS_SNR_US_TO_T1(OS_SNR_BLANK_US));
    snr.state = SQ_LISTEN;
}

/* Go to `step` and ping there once it has settled. */
static void snr_go(int16_t step)
{
    snr.target = step;
    if (snr.pos == step) {
        snr.state = SQ_SETTLE;
        snr_cc4_in(OS_SNR_SETTLE_MS);
    } else {
        snr.state = SQ_MOVE;
        snr_cc4_in(OS_SNR_STEP_MS);
    }
}

static void snr_push(uint16_t counts)
{
    uint8_t next = (uint8_t)((snr.head + 1u) & (SNR_RING - 1u));
    if (next == snr.tail) { /* main loop far behind: count the drop */
        snr.dropped++;
        return;
    }
    snr.ring[snr.head].tag = snr.ping_tag;
    snr.ring[snr.head].gen = snr.ping_gen;
    snr.ring[snr.head].counts = counts;
    snr.head = next;
}

/* A ping has ended: queue it and decide what comes next. */
static void snr_ping_done(uint16_t counts)
{
    snr_listen_off();
    snr.pings++;
    os_mon_alive(OS_MON_MOD_SONAR);
    snr_push(counts);
    if (snr.scan3) {
        /* a ping of an older scan (restarted meanwhile) does not advance
         * this one */
        if (snr.ping_tag == snr.point && snr.ping_gen == snr.gen) snr.point++;
        if (snr.point < OS_SNR_POINTS) {
            snr_go(snr_point_step(snr.point));
            return;
        }
        snr.scan3 = 0;
        /* after its last result was queued (or dropped): the main loop
         * ends this scan even if that result never reaches it */
        snr.done_gen = snr.gen;
        snr.done = true;
        snr_go(0); /* home, then the forward scan resumes */
        return;
    }
    /* next forward ping one period after this one started */
    SFR(CC4) = (uint16_t)(snr.ping_start + OS_SNR_US_TO_T1((uint32_t)OS_SNR_PERIOD_MS * 1000u));
    snr.state = SQ_WAIT;
}

C167_ISR(os_snr_cc4_isr, C167_TRAP_CC4)
{
    switch (snr.state) {
    case SQ_MOVE:
        snr.pos = (int16_t)(snr.pos + (snr.target > snr.pos ? 1 : -1));
        snr_coils_out();
        if (snr.pos == snr.target) {
            snr.state = SQ_SETTLE;
            snr_cc4_in(OS_SNR_SETTLE_MS);
        } else {
            snr_cc4_in(OS_SNR_STEP_MS);
        }
        break;
    case SQ_LISTEN: /* end of blanking */
        SFR(P2) |= OS_P2_BINH;
        break;
    case SQ_SETTLE:
    case SQ_WAIT:
        if (snr.scan3 || snr.pos == 0) {
            snr_ping();
        } else {
            snr_go(0);
        }
        break;
    default:
        break;
    }
}

C167_ISR(os_snr_echo_isr, C167_TRAP_CC12)
{
    if (snr.state == SQ_LISTEN) snr_ping_done((uint16_t)(SFR(CC12) - snr.ping_start));
}

C167_ISR(os_snr_timeout_isr, C167_TRAP_CC13)
{
    if (snr.state == SQ_LISTEN) snr_ping_done(SNR_NO_ECHO);
}

static void snr_clear_results(void)
{
    uint8_t d;
    uint8_t i;
    snr.fwd_valid = false;
    snr.fwd_cm = 0;
    for (d = 0; d < 3u; d++) {
        snr.kinds[d] = SNR_NONE;
        for (i = 0; i < PATHWAY_STEPS; i++) snr.readings[d][i] = PATHWAY_NO_ECHO;
    }
}

void os_snr_init(void)
{
    snr.state = SQ_IDLE;
    snr.scan3 = 0;
    snr.point = 0;
    snr.pos = 0;
    snr.target = 0;
    snr.pings = 0;
    snr.gen = 0;
    snr.ping_gen = 0;
    snr.head = snr.tail = 0;
    snr.dropped = 0;
    snr.dropped_seen = 0;
    snr.done = false;
    snr.done_gen = 0;
    snr.scan_start = 0;
    snr.scan_timeouts = 0;
    snr.blocking = false;
    snr_clear_results();

    SFR(P2) &= (uint16_t)~(OS_P2_INIT | OS_P2_BINH);
    SFR(DP2) = (uint16_t)((SFR(DP2) | OS_P2_STEP_MASK | OS_P2_INIT | OS_P2_BINH) & (uint16_t)~OS_P2_ECHO);
    snr_coils_out();

    /* T1: timer mode, fCPU/64, full range */
    SFR(T01CON) = (uint16_t)((SFR(T01CON) & 0x00FFu) | C167_T01CON_T1I(3));
    SFR(T1REL) = 0;
    SFR(T1) = 0;
    SFR(CCM1) = (uint16_t)((SFR(CCM1) & ~C167_CCM_FIELD(4, 0xFu)) |
                           C167_CCM_FIELD(4, C167_CCMOD_CMP0 | C167_CCM_ACC));
    c167_vector_set(C167_TRAP_CC4, os_snr_cc4_isr);
    c167_vector_set(C167_TRAP_CC12, os_snr_echo_isr);
    c167_vector_set(C167_TRAP_CC13, os_snr_timeout_isr);
    SFR(CC12IC) = C167_IC(10, 0);
    SFR(CC13IC) = C167_IC(10, 1);
    SFR(CC4IC) = C167_IC(10, 2);
    SFR(T01CON) |= C167_T01CON_T1R;

    snr.state = SQ_WAIT;
    snr_cc4_in(OS_SNR_STEP_MS);
    os_mon_watch(OS_MON_MOD_SONAR, 500u, OS_MON_F_SONAR_STALL, os_snr_restart);
}

static void snr_take(const SnrResult *r)
{
    int16_t cm = os_snr_counts_to_cm(r->counts);
    if (r->tag == SNR_TAG_FORWARD) {
        snr.fwd_valid = cm != 0;
        if (cm != 0) snr.fwd_cm = cm;
        return;
    }
    if (r->tag >= OS_SNR_POINTS || !snr.blocking || r->gen != snr.gen) return;
    snr.readings[r->tag / PATHWAY_STEPS][r->tag % PATHWAY_STEPS] = cm != 0 ? cm : PATHWAY_NO_ECHO;
    if (r->tag == OS_SNR_POINTS - 1) {
        pathway_classify((const int16_t(*)[PATHWAY_STEPS])snr.readings, snr.kinds);
        snr.blocking = false;
    }
}

void os_snr_process(void)
{
    uint16_t irq;
    uint16_t dropped;
    bool ended;
    /* read the end mark before draining: the sequencer queues a scan's
     * last result before it marks the scan done, so every result of a
     * scan seen as done is already in the ring (or was dropped) */
    OS_IRQ_SAVE(irq);
    ended = snr.done && snr.done_gen == snr.gen;
    dropped = snr.dropped;
    OS_IRQ_RESTORE(irq);
    while (snr.tail != snr.head) {
        SnrResult r = snr.ring[snr.tail];
        snr.tail = (uint8_t)((snr.tail + 1u) & (SNR_RING - 1u));
        snr_take(&r);
    }
    if (dropped != snr.dropped_seen) {
        snr.dropped_seen = dropped;
        os_mon_flag(OS_MON_F_AUXQ_FLUSHED);
    }
    if (!snr.blocking) return;
    if (ended) {
        /* the last point was dropped: classify with what arrived */
        pathway_classify((const int16_t(*)[PATHWAY_STEPS])snr.readings, snr.kinds);
        snr.blocking = false;
    } else if (os_krnl_ticks() - snr.scan_start >= OS_SNR_SCAN_TIMEOUT_MS) {
        snr.scan_timeouts++;
        os_mon_flag(OS_MON_F_AUXQ_FLUSHED);
        os_snr_forward(); /* stop the sequencer's scan, go home */
        pathway_classify((const int16_t(*)[PATHWAY_STEPS])snr.readings, snr.kinds);
        snr.blocking = false;
    }
}

uint16_t os_snr_dropped(void) { return snr.dropped; }
uint16_t os_snr_scan_timeouts(void) { return snr.scan_timeouts; }

bool os_snr_blocking(void) { return snr.blocking; }

void os_snr_forward(void)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    if (snr.scan3) {
        snr.scan3 = 0;
        snr.blocking = false;
        if (snr.state != SQ_LISTEN) snr_go(0);
    }
    OS_IRQ_RESTORE(irq);
}

void os_snr_3point(void)
{
    uint16_t irq;
    uint8_t d;
    uint8_t i;
    for (d = 0; d < 3u; d++) {
        for (i = 0; i < PATHWAY_STEPS; i++) snr.readings[d][i] = PATHWAY_NO_ECHO;
    }
    snr.scan_start = os_krnl_ticks();
    OS_IRQ_SAVE(irq);
    snr.gen++;
    snr.done = false;
    snr.blocking = true;
    snr.scan3 = 1;
    snr.point = 0;
    /* a ping in flight finishes first and then follows the plan */
    if (snr.state != SQ_LISTEN) snr_go(snr_point_step(0));
    OS_IRQ_RESTORE(irq);
}

void os_snr_reset(void)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    snr_listen_off();
    snr.gen++; /* results still queued or in flight are void */
    snr.scan3 = 0;
    snr.blocking = false;
    snr_clear_results();
    snr_go(0);
    OS_IRQ_RESTORE(irq);
}

void os_snr_restart(void)
{
    /* the sequencer lost its interrupt chain: re-arm it where it stands */
    snr_listen_off();
    if (snr.scan3) {
        snr_go(snr_point_step(snr.point));
    } else {
        snr_go(0);
    }
}

bool os_snr_distance(int16_t *cm)
{
    if (!snr.fwd_valid) return false;
    *cm = snr.fwd_cm;
    return true;
}

void os_snr_kinds(int16_t kinds[3])
{
    kinds[0] = snr.kinds[0];
    kinds[1] = snr.kinds[1];
    kinds[2] = snr.kinds[2];
}

int16_t os_snr_position(void) { return snr.pos; }

uint32_t os_snr_pings(void)
{
    uint16_t irq;
    uint32_t n;
    OS_IRQ_SAVE(irq);
    n = snr.pings;
    OS_IRQ_RESTORE(irq);
    return n;
}
