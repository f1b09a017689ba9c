/*
 * os_mouse.c - the PS/2 start sequence and the stream decoder.
 *
 * Host-to-device frames: the host holds the clock low for over 100 us,
 * pulls data low (the start bit) and lets the clock go; the mouse then
 * clocks 11 times, reading on each rising edge, so the host changes data
 * after each falling edge: 8 data bits, odd parity, a released line (stop),
 * and on the 11th clock the mouse pulls data low to acknowledge.
 * Device-to-host frames are read on the falling edges.  Everything is
 * sampled from the CC2 interrupt; no code ever waits in a loop.
 *
 * In stream mode the SSC counts the mouse's clock edges itself, 11 to a
 * word, across frames.  A clock edge lost to noise would leave every later
 * word one bit out, so a frame error asks for a resynchronisation: at the
 * next idle gap between packets (no word for PACKET_GAP_MS) a kernel
 * block takes the SSC out of operation for a millisecond, which clears
 * its bit count, and the next packet is received whole.
 */
#include "os/os_mouse.h"

#include "os/os_krnl.h"
#include "os/os_monitor.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"
#include "os/os_queue.h"

#define POLLS_PER_MS (1000u / OS_MOUSE_POLL_US)
#define T0_PER_POLL ((uint16_t)(OS_MOUSE_POLL_US * 5u / 2u)) /* 400 ns counts */
#define INHIBIT_POLLS 6u                        /* 120 us clock low */
#define CLOCK_WAIT_POLLS (20u * POLLS_PER_MS)   /* mouse must start clocking */
#define RETRY_GAP_POLLS (10u * POLLS_PER_MS)

/* Sequencer phases inside the STARTING state */
#define PH_DELAY 0u
#define PH_INHIBIT 1u
#define PH_SEND 2u
#define PH_REPLY 3u

typedef struct Ps2Step {
    uint8_t cmd;
    uint8_t nreply;
    uint8_t reply[3];
    uint16_t wait_ms;
} Ps2Step;

static const Ps2Step ps2_script[] = {
    {0xFFu, 3u, {0xFAu, 0xAAu, 0x00u}, OS_MOUSE_RESET_WAIT_MS},
    {0xEAu, 1u, {0xFAu, 0u, 0u}, OS_MOUSE_REPLY_WAIT_MS},
    {0xF4u, 1u, {0xFAu, 0u, 0u}, OS_MOUSE_REPLY_WAIT_MS},
};
#define PS2_STEPS ((uint8_t)(sizeof ps2_script / sizeof ps2_script[0]))

#define PACKET_GAP_MS 3u /* a longer silence starts a new packet */

static uint8_t mouse_qbuf[128];

static struct {
    volatile uint8_t state;
    /* start sequence (CC2 interrupt) */
    uint8_t phase;
    uint8_t step;
    uint8_t tries;
    uint8_t bit;     /* frame bit being sent or received */
    uint8_t rx;      /* byte being received */
    uint8_t nrx;     /* replies received for this step */
    uint8_t rx_ones;
    bool prev_clk;
    uint32_t wait;   /* polls left before giving up / moving on */
    /* stream */
    OsQueue q;
    uint8_t pkt[3];
    uint8_t npkt;
    uint8_t last_ms; /* arrival tick of the previous byte */
    bool skip;       /* after a bad frame: drop bytes until a gap */
    volatile bool resync;          /* main loop -> kernel block: realign the SSC */
    volatile uint8_t resync_phase; /* 0 idle, 1 SSC off for this tick */
    volatile uint8_t last_word_ms; /* tick (low byte) of the last SSC word */
    uint16_t resyncs;
    int32_t x, y, turn_y;
    volatile int16_t turn_deg10;
    uint16_t packets, overflows, frame_errors;
} ms;

static uint8_t ps2_ones(uint8_t b)
{
    uint8_t n = 0;
    while (b) {
        n = (uint8_t)(n + (b & 1u));
        b = (uint8_t)(b >> 1);
    }
    return n;
}

static void ps2_lines_free(void)
{
    SFR(P8) &= (uint16_t)~(OS_P8_PS2_CLK_DRV | OS_P8_PS2_DAT_DRV);
}

static void ps2_data_bit(bool one)
{
    if (one) {
        SFR(P8) &= (uint16_t)~OS_P8_PS2_DAT_DRV;
    } else {
        SFR(P8) |= OS_P8_PS2_DAT_DRV;
    }
}

static void ps2_begin_step(void)
{
    SFR(P8) |= OS_P8_PS2_CLK_DRV; /* inhibit: clock low */
    ms.phase = PH_INHIBIT;
    ms.wait = INHIBIT_POLLS;
}

static void ps2_stop_polling(void)
{
    SFR(CC2IC) = 0;
    SFR(CCM0) = (uint16_t)(SFR(CCM0) & ~C167_CCM_FIELD(2, 0xFu));
    ps2_lines_free();
}

static void ps2_fail_or_retry(void)
{
    ps2_lines_free();
    if (++ms.tries >= OS_MOUSE_TRIES) {
        ps2_stop_polling();
        ms.state = OS_MOUSE_FAILED;
        os_mon_flag(OS_MON_F_MOUSE_FAIL);
        return;
    }
    ms.phase = PH_DELAY;
    ms.wait = RETRY_GAP_POLLS;
}

/* Each frame is queued with the low byte of the kernel tick it arrived
 * in: the bytes of one packet come about 1 ms apart and packets 10 ms
 * apart, and that gap is the only reliable packet boundary PS/2 has. */
C167_ISR(os_mouse_ssc_isr, C167_TRAP_SSCR)
{
    uint16_t w = SFR(SSCRB);
    uint8_t rec[3];
    rec[0] = (uint8_t)(w & 0xFFu);
    rec[1] = (uint8_t)(w >> 8);
    rec[2] = (uint8_t)(os_krnl_ticks() & 0xFFu);
    ms.last_word_ms = rec[2];
    os_queue_write(&ms.q, rec, 3u); /* whole record or nothing */
}

/* Kernel block, every tick while streaming: realign the SSC in an idle
 * gap once the main loop has seen a frame error.  The SSC stays disabled
 * for one whole tick, so any edges counted into a broken word are gone;
 * the gap between packets (about 7 ms) has room for it. */
static void ps2_resync_tick(void)
{
    uint8_t now;
    if (ms.state != OS_MOUSE_STREAMING) return;
    if (ms.resync_phase == 1u) {
        SFR(SSCCON) |= C167_SSCCON_EN;
        ms.resync_phase = 0;
        return;
    }
    if (!ms.resync) return;
    now = (uint8_t)(os_krnl_ticks() & 0xFFu);
    if ((uint8_t)(now - ms.last_word_ms) < PACKET_GAP_MS) return;
    SFR(SSCCON) &= (uint16_t)~C167_SSCCON_EN;
    ms.resync_phase = 1;
    ms.resync = false;
    ms.resyncs++;
}

/* Receive-only SSC slave, 11-bit LSB-first frames latched on the falling
 * clock edge: idle-high clock (PO), latch on the leading edge (PH). */
static void ps2_start_stream(void)
{
    ps2_stop_polling();
    SFR(SSCCON) = 0;
    SFR(DP3) &= (uint16_t)~(OS_P3_MTSR | OS_P3_SCLK);
    SFR(SSCCON) = (uint16_t)(C167_SSCCON_BM(11u) | C167_SSCCON_PO | C167_SSCCON_PH);
    SFR(SSCCON) |= C167_SSCCON_EN;
    c167_vector_set(C167_TRAP_SSCR, os_mouse_ssc_isr);
    SFR(SSCRIC) = C167_IC(13, 0);
    ms.state = OS_MOUSE_STREAMING;
}

static void ps2_step_done(void)
{
    ms.step++;
    ms.tries = 0;
    if (ms.step >= PS2_STEPS) {
        ps2_start_stream();
        return;
    }
    ps2_begin_step();
}

static void ps2_send_edge(bool dat)
{
    uint8_t cmd = ps2_script[ms.step].cmd;
    if (ms.bit < 8u) {
        ps2_data_bit((((unsigned)cmd >> ms.bit) & 1u) != 0u);
    } else if (ms.bit == 8u) {
        ps2_data_bit((ps2_ones(cmd) & 1u) == 0u); /* odd parity */
    } else if (ms.bit == 9u) {
        ps2_data_bit(true); /* release: the stop bit */
    } else {
        if (dat) { /* no acknowledge */
            ps2_fail_or_retry();
            return;
        }
        ms.phase = PH_REPLY;
        ms.bit = 0;
        ms.nrx = 0;
        ms.wait = (uint32_t)ps2_script[ms.step].wait_ms * POLLS_PER_MS;
        return;
    }
    ms.bit++;
    ms.wait = CLOCK_WAIT_POLLS;
}

static void ps2_reply_edge(bool dat)
{
    const Ps2Step *s = &ps2_script[ms.step];
    if (ms.bit == 0u) {
        if (!dat) ms.bit = 1; /* start bit */
        return;
    }
    if (ms.bit <= 8u) {
        ms.rx = (uint8_t)((ms.rx >> 1) | (dat ? 0x80u : 0u));
        ms.bit++;
        return;
    }
    if (ms.bit == 9u) { /* parity */
        ms.rx_ones = (uint8_t)(ps2_ones(ms.rx) + (dat ? 1u : 0u));
        ms.bit++;
        return;
    }
    ms.bit = 0; /* stop bit */
    if (!dat || (ms.rx_ones & 1u) == 0u || ms.rx != s->reply[ms.nrx]) {
        ps2_fail_or_retry();
        return;
    }
    if (++ms.nrx >= s->nreply) ps2_step_done();
}

static void ps2_poll(void)
{
    uint16_t p8 = SFR(P8);
    bool clk = (p8 & OS_P8_PS2_CLK_IN) != 0u;
    bool dat = (p8 & OS_P8_PS2_DAT_IN) != 0u;
    bool fall = ms.prev_clk && !clk;
    ms.prev_clk = clk;
    switch (ms.phase) {
    case PH_DELAY:
        if (--ms.wait == 0u) ps2_begin_step();
        return;
    case PH_INHIBIT:
        if (--ms.wait == 0u) {
            ps2_data_bit(false);                   /* start bit */
            SFR(P8) &= (uint16_t)~OS_P8_PS2_CLK_DRV; /* let the mouse clock */
            ms.phase = PH_SEND;
            ms.bit = 0;
            ms.wait = CLOCK_WAIT_POLLS;
        }
        return;
    default:
        break;
    }
    if (fall) {
        if (ms.phase == PH_SEND) {
            ps2_send_edge(dat);
        } else {
            ps2_reply_edge(dat);
        }
    } else if (--ms.wait == 0u) {
        ps2_fail_or_retry();
    }
}

C167_ISR(os_mouse_cc2_isr, C167_TRAP_CC2)
{
    SFR(CC2) = (uint16_t)(SFR(CC2) + T0_PER_POLL);
    if (ms.state == OS_MOUSE_STARTING) ps2_poll();
}

void os_mouse_init(void)
{
    ms.state = OS_MOUSE_STARTING;
    ms.phase = PH_DELAY;
    ms.step = 0;
    ms.tries = 0;
    ms.bit = 0;
    ms.rx = 0;
    ms.nrx = 0;
    ms.rx_ones = 0;
    ms.prev_clk = true;
    ms.wait = (uint32_t)OS_MOUSE_START_MS * POLLS_PER_MS;
    os_queue_init(&ms.q, mouse_qbuf, (uint16_t)sizeof mouse_qbuf);
    ms.npkt = 0;
    ms.last_ms = 0;
    ms.skip = false;
    ms.resync = false;
    ms.resync_phase = 0;
    ms.last_word_ms = 0;
    ms.resyncs = 0;
    ms.x = ms.y = ms.turn_y = 0;
    ms.turn_deg10 = 0;
    ms.packets = ms.overflows = ms.frame_errors = 0;

    SFR(SSCCON) = 0;
    ps2_lines_free();
    SFR(DP8) = (uint16_t)((SFR(DP8) | OS_P8_PS2_CLK_DRV | OS_P8_PS2_DAT_DRV) &
                          ~(OS_P8_PS2_CLK_IN | OS_P8_PS2_DAT_IN));
    /* CC2: compare mode 0 on T0 (running for the kernel), every 20 us */
    SFR(CCM0) = (uint16_t)((SFR(CCM0) & ~C167_CCM_FIELD(2, 0xFu)) |
                           C167_CCM_FIELD(2, C167_CCMOD_CMP0));
    SFR(CC2) = (uint16_t)(SFR(T0) + T0_PER_POLL);
    c167_vector_set(C167_TRAP_CC2, os_mouse_cc2_isr);
    SFR(CC2IC) = C167_IC(11, 0);
    os_mon_watch_queue(&ms.q, OS_MON_F_AUXQ_FLUSHED);
    os_krnl_add(ps2_resync_tick, 1, 1);
}

bool os_mouse_decode(const uint8_t p[3], OsMouseMotion *m)
{
    if ((p[0] & 0x08u) == 0u) return false;
    m->dx = (int16_t)((p[0] & 0x10u) ? (int16_t)p[1] - 256 : (int16_t)p[1]);
    m->dy = (int16_t)((p[0] & 0x20u) ? (int16_t)p[2] - 256 : (int16_t)p[2]);
    m->buttons = (uint8_t)(p[0] & 0x07u);
    m->overflow = (p[0] & 0xC0u) != 0u;
    return true;
}

/* Frame check of one 11-bit SSC word; the data byte, or -1. */
static int16_t ps2_frame(uint16_t w)
{
    uint8_t b = (uint8_t)((w >> 1) & 0xFFu);
    uint8_t par = (uint8_t)((w >> 9) & 1u);
    if ((w & 1u) != 0u || (w & 0x0400u) == 0u) return -1;
    if ((((unsigned)ps2_ones(b) + par) & 1u) == 0u) return -1;
    return (int16_t)b;
}

/* Counts along Y -> tenths of a degree turned: arc (mm) over the radius,
 * pi as 355/113; the arc is taken in 1/100 mm first so that the products
 * stay inside 32 bits for a whole turn and more. */
static int16_t ps2_deg10(int32_t counts)
{
    int32_t arc100 = counts * 1000 / OS_MOUSE_COUNTS_PER_CM; /* 1/100 mm */
    int32_t a = arc100 * 18 * 113 / ((int32_t)355 * OS_MOUSE_RADIUS_MM);
    return (int16_t)(a > 32767 ? 32767 : (a < -32767 ? -32767 : a));
}

static void ps2_take_byte(uint8_t b)
{
    OsMouseMotion m;
    if (ms.npkt == 0u && (b & 0x08u) == 0u) return; /* resynchronise */
    ms.pkt[ms.npkt++] = b;
    if (ms.npkt < 3u) return;
    ms.npkt = 0;
    if (!os_mouse_decode(ms.pkt, &m)) return;
    ms.packets++;
    if (m.overflow) { /* the counts are meaningless: drop them */
        ms.overflows++;
        return;
    }
    ms.x += m.dx;
    ms.y += m.dy;
    ms.turn_y += m.dy;
    ms.turn_deg10 = ps2_deg10(ms.turn_y);
}

void os_mouse_process(void)
{
    uint8_t lo;
    uint8_t hi;
    uint8_t at;
    while (os_queue_count(&ms.q) >= 3u && os_queue_get(&ms.q, &lo) && os_queue_get(&ms.q, &hi) &&
           os_queue_get(&ms.q, &at)) {
        int16_t b = ps2_frame((uint16_t)(lo | ((uint16_t)hi << 8)));
        uint8_t gap = (uint8_t)(at - ms.last_ms); /* modulo 256 ms */
        ms.last_ms = at;
        if (gap >= PACKET_GAP_MS) {
            ms.npkt = 0;
            ms.skip = false;
        }
        if (b < 0) {
            ms.frame_errors++;
            ms.npkt = 0;
            ms.skip = true;
            ms.resync = true;
            continue;
        }
        if (!ms.skip) ps2_take_byte((uint8_t)b);
    }
}

uint8_t os_mouse_state(void) { return ms.state; }
bool os_mouse_streaming(void) { return ms.state == OS_MOUSE_STREAMING; }
int32_t os_mouse_x(void) { return ms.x; }
int32_t os_mouse_y(void) { return ms.y; }
int16_t os_mouse_turn_deg10(void) { return ms.turn_deg10; }

void os_mouse_turn_reset(void)
{
    ms.turn_y = 0;
    ms.turn_deg10 = 0;
}

uint16_t os_mouse_packets(void) { return ms.packets; }
uint16_t os_mouse_overflows(void) { return ms.overflows; }
uint16_t os_mouse_frame_errors(void) { return ms.frame_errors; }
uint16_t os_mouse_resyncs(void) { return ms.resyncs; }
