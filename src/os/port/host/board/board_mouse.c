/*
 * board_mouse.c - a PS/2 mouse at the level of its clock and data lines.
 *
 * It does what the firmware needs a mouse to do and checks what a mouse
 * would check: it notices the host holding the clock low for 100 us with
 * data low (a request to send), clocks in 8 data bits, odd parity and a
 * stop bit reading on rising edges, acknowledges on the 11th clock, and
 * answers: 0xFF -> 0xFA, then after its self-test 0xAA 0x00; any other
 * command -> 0xFA (0xFE for a frame with bad parity).  Its own frames put
 * each bit on the data line while the clock is high and then pull the
 * clock low, 40 us per half cycle (12.5 kHz).  With reporting on it sends
 * a 3-byte movement packet every 10 ms when there is motion, with 9-bit
 * two's complement deltas and the overflow bits set when a delta does not
 * fit.  A host that pulls the clock low during a frame aborts it; the byte
 * is sent again later.
 */
#include "os/port/host/board/board.h"
#include "os/port/host/board/board_devices.h"

#define HALF 4u        /* steps per clock half cycle: 40 us */
#define INHIBIT_MIN 10u /* 100 us */
#define LEAD_IN 5u      /* steps of idle clock before clocking a command in */
#define TX_GAP 5u
#define BAT_MS 50u      /* self-test time after a reset (a real mouse: up to ~500 ms) */
#define OUTQ 32u
#define LOGQ 16u

#define M_IDLE 0u
#define M_INHIBITED 1u
#define M_RX 2u
#define M_TX 3u

static struct {
    uint8_t state;
    bool clk_low, dat_low;
    uint16_t q;      /* step within the current bit */
    uint8_t bit;
    uint16_t rx;
    uint16_t frame;
    uint16_t inhibit;
    uint16_t gap;
    uint8_t out[OUTQ];
    uint8_t out_head, out_n;
    uint8_t log[LOGQ];
    uint8_t log_n;
    bool reporting;
    bool expect_arg;
    uint16_t bat_ms; /* >0: self-test running */
    int32_t dx, dy;
    uint8_t buttons, sent_buttons;
    uint8_t report_ms;
    uint8_t corrupt;
} mouse;

static uint8_t ones(uint8_t b)
{
    uint8_t n = 0;
    while (b) {
        n = (uint8_t)(n + (b & 1u));
        b = (uint8_t)(b >> 1);
    }
    return n;
}

void board_mouse_reset(void)
{
    mouse.state = M_IDLE;
    mouse.clk_low = mouse.dat_low = false;
    mouse.q = 0;
    mouse.bit = 0;
    mouse.rx = 0;
    mouse.frame = 0;
    mouse.inhibit = 0;
    mouse.gap = 0;
    mouse.out_head = mouse.out_n = 0;
    mouse.log_n = 0;
    mouse.reporting = false;
    mouse.expect_arg = false;
    mouse.bat_ms = 0;
    mouse.dx = mouse.dy = 0;
    mouse.buttons = mouse.sent_buttons = 0;
    mouse.report_ms = 0;
    mouse.corrupt = 0;
}

static void out_push(uint8_t b)
{
    if (mouse.out_n >= OUTQ) return;
    mouse.out[(uint8_t)((mouse.out_head + mouse.out_n) % OUTQ)] = b;
    mouse.out_n++;
}

static void out_pop(void)
{
    if (mouse.out_n == 0u) return;
    mouse.out_head = (uint8_t)((mouse.out_head + 1u) % OUTQ);
    mouse.out_n--;
}

static void mouse_command(uint8_t cmd, bool good)
{
    if (mouse.log_n < LOGQ) mouse.log[mouse.log_n++] = cmd;
    mouse.out_n = 0; /* a command discards unsent output */
    if (!good) {
        out_push(0xFEu);
        return;
    }
    out_push(0xFAu);
    if (mouse.expect_arg) {
        mouse.expect_arg = false;
        return;
    }
    switch (cmd) {
    case 0xFFu:
        mouse.reporting = false;
        mouse.bat_ms = BAT_MS;
        break;
    case 0xF4u: mouse.reporting = true; break;
    case 0xF5u: mouse.reporting = false; break;
    case 0xF2u: out_push(0x00u); break;
    case 0xF3u:
    case 0xE8u: mouse.expect_arg = true; break;
    default: break;
    }
}

static void mouse_rx(bool bus_dat)
{
    mouse.q++;
    if (mouse.bit == 0u && mouse.q <= LEAD_IN) return; /* idle lead-in */
    {
        uint16_t q = (uint16_t)(mouse.bit == 0u ? mouse.q - LEAD_IN - 1u : mouse.q - 1u);
        uint16_t in_bit = (uint16_t)(q % (2u * HALF));
        if (in_bit == 0u) {
            mouse.clk_low = true;
            if (mouse.bit == 10u) mouse.dat_low = true; /* acknowledge */
        } else if (in_bit == HALF) {
            mouse.clk_low = false; /* rising edge: read */
            if (mouse.bit < 10u && bus_dat) mouse.rx |= (uint16_t)(1u << mouse.bit);
        } else if (in_bit == 2u * HALF - 1u) {
            if (mouse.bit == 10u) {
                uint8_t cmd = (uint8_t)(mouse.rx & 0xFFu);
                bool par = ((mouse.rx >> 8) & 1u) != 0u;
                bool stop = ((mouse.rx >> 9) & 1u) != 0u;
                mouse.dat_low = false;
                mouse.state = M_IDLE;
                mouse.gap = TX_GAP;
                mouse_command(cmd, stop && ((ones(cmd) + (par ? 1u : 0u)) & 1u) != 0u);
                return;
            }
            mouse.bit++;
            mouse.q = 0;
        }
    }
}

static void mouse_tx(void)
{
    uint16_t in_bit = (uint16_t)(mouse.q % (2u * HALF));
    if (in_bit == 0u) {
        mouse.dat_low = ((mouse.frame >> mouse.bit) & 1u) == 0u;
    } else if (in_bit == HALF) {
        mouse.clk_low = true; /* falling edge: the host reads */
    } else if (in_bit == 2u * HALF - 1u) {
        mouse.clk_low = false;
        if (++mouse.bit >= 11u) {
            mouse.dat_low = false;
            out_pop();
            mouse.state = M_IDLE;
            mouse.gap = TX_GAP;
            return;
        }
    }
    mouse.q = (uint16_t)(in_bit == 2u * HALF - 1u ? 0u : mouse.q + 1u);
}

static void mouse_start_tx(void)
{
    uint8_t b = mouse.out[mouse.out_head];
    uint16_t par = (uint16_t)((ones(b) & 1u) ? 0u : 1u);
    if (mouse.corrupt > 0u) {
        mouse.corrupt--;
        par ^= 1u;
    }
    mouse.frame = (uint16_t)(((uint16_t)b << 1) | (par << 9) | (1u << 10));
    mouse.bit = 0;
    mouse.q = 0;
    mouse.state = M_TX;
}

void board_mouse_step(bool host_clk_low, bool host_dat_low, bool present)
{
    if (!present) {
        mouse.clk_low = mouse.dat_low = false;
        return;
    }
    if (host_clk_low) {
        if (mouse.state != M_INHIBITED) mouse.inhibit = 0;
        mouse.state = M_INHIBITED; /* aborts a frame in progress */
        mouse.clk_low = mouse.dat_low = false;
        if (mouse.inhibit < 0xFFFFu) mouse.inhibit++;
        return;
    }
    switch (mouse.state) {
    case M_INHIBITED:
        if (host_dat_low && mouse.inhibit >= INHIBIT_MIN) {
            mouse.state = M_RX;
            mouse.q = 0;
            mouse.bit = 0;
            mouse.rx = 0;
        } else {
            mouse.state = M_IDLE;
            mouse.gap = TX_GAP;
        }
        break;
    case M_RX: mouse_rx(!(host_dat_low || mouse.dat_low)); break;
    case M_TX: mouse_tx(); break;
    default:
        if (mouse.gap > 0u) {
            mouse.gap--;
        } else if (mouse.out_n > 0u) {
            mouse_start_tx();
        }
        break;
    }
}

bool board_mouse_clk_low(void) { return mouse.clk_low; }
bool board_mouse_dat_low(void) { return mouse.dat_low; }

static void mouse_report(void)
{
    int32_t dx = mouse.dx;
    int32_t dy = mouse.dy;
    uint8_t b0 = (uint8_t)(0x08u | (mouse.buttons & 7u));
    if (dx == 0 && dy == 0 && mouse.buttons == mouse.sent_buttons) return;
    if (mouse.out_n + 3u > OUTQ || mouse.state == M_RX) return;
    if (dx > 255) { dx = 255; b0 |= 0x40u; }
    if (dx < -256) { dx = -256; b0 |= 0x40u; }
    if (dy > 255) { dy = 255; b0 |= 0x80u; }
    if (dy < -256) { dy = -256; b0 |= 0x80u; }
    if (dx < 0) b0 |= 0x10u;
    if (dy < 0) b0 |= 0x20u;
    out_push(b0);
    out_push((uint8_t)(dx & 0xFF));
    out_push((uint8_t)(dy & 0xFF));
    mouse.dx = mouse.dy = 0;
    mouse.sent_buttons = mouse.buttons;
}

void board_mouse_ms(int16_t dx, int16_t dy, uint8_t buttons)
{
    if (mouse.bat_ms > 0u && --mouse.bat_ms == 0u) {
        out_push(0xAAu);
        out_push(0x00u);
    }
    if (!mouse.reporting) return;
    mouse.dx += dx;
    mouse.dy += dy;
    mouse.buttons = buttons;
    if (++mouse.report_ms >= 10u) {
        mouse.report_ms = 0;
        mouse_report();
    }
}

uint8_t board_mouse_commands(uint8_t *dst, uint8_t max)
{
    uint8_t i;
    for (i = 0; i < mouse.log_n && i < max; i++) dst[i] = mouse.log[i];
    return i;
}

bool board_mouse_reporting(void) { return mouse.reporting; }
void board_mouse_corrupt(uint8_t n) { mouse.corrupt = n; }
