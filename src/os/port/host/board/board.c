/*
 * board.c - the robot's board around the simulated C167 (board.h).
 *
 * Pins: each step the board writes the levels of every input pin into its
 * port register (leaving bits whose direction register makes them outputs
 * alone, as the port latch would) and reads output pins from the latch.
 * An output pin that the firmware has not made an output floats; the board
 * reads it at the level its pull-up or pull-down gives.
 */
#include "os/port/host/board/board.h"

#include <string.h>

#include "os/os_hbridge.h"
#include "os/os_lcd.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"
#include "os/port/host/c167/c167_host.h"
#include "os/port/host/board/board_devices.h"

#define STEPS_PER_MS (1000u / 10u)

static struct {
    OsBoardIn in;
    OsBoardOut out;
    uint32_t ms;
    bool bus_clk; /* PS/2 lines as last seen */
    bool bus_dat;
    uint32_t lcd_flushes;
    uint8_t display[OS_LCD_BYTES]; /* the panel's own memory: what the last flush sent */
    uint8_t drop_edges; /* falling PS/2 clock edges still to lose */
    bool init_seen; /* INIT as last seen, for the echo callback */
    OsBoardEchoFn echo_fn;
    void *echo_ctx;
} board;

void board_set_echo(OsBoardEchoFn fn, void *ctx)
{
    board.echo_fn = fn;
    board.echo_ctx = ctx;
}

void c167_lcd_flush(const uint8_t *fb)
{
    /* the panel shows what was flushed, not a page half redrawn */
    memcpy(board.display, fb, sizeof board.display);
    board.lcd_flushes++;
}

OsBoardIn *board_in(void) { return &board.in; }
const OsBoardOut *board_out(void) { return &board.out; }
uint32_t board_ms(void) { return board.ms; }

static void port_in(uint16_t p, uint16_t dp, uint16_t mask, uint16_t levels)
{
    uint16_t m = (uint16_t)(mask & ~SFR_AT(dp));
    SFR_AT(p) = (uint16_t)((SFR_AT(p) & ~m) | (levels & m));
}

static bool pin_out(uint16_t p, uint16_t dp, uint16_t bit, bool floating)
{
    return (SFR_AT(dp) & bit) ? (SFR_AT(p) & bit) != 0u : floating;
}

static void board_inputs(void)
{
    uint16_t p2 = (uint16_t)((uint16_t)(board.in.bumps >> 4) << OS_P2_BUMP_LO_SHIFT);
    uint16_t p7 = (uint16_t)((uint16_t)(board.in.bumps & 0x0Fu) << OS_P7_BUMP_SHIFT);
    uint16_t p8 = 0;
    uint16_t p3 = OS_P3_RXD0;
    if (board_sonar_echo()) p2 |= OS_P2_ECHO;
    if (!board.in.hb_fault[0]) p8 |= OS_P8_HB_STAT_L;
    if (!board.in.hb_fault[1]) p8 |= OS_P8_HB_STAT_R;
    if (board.bus_clk) {
        p8 |= OS_P8_PS2_CLK_IN;
        p3 |= OS_P3_SCLK;
    }
    if (board.bus_dat) {
        p8 |= OS_P8_PS2_DAT_IN;
        p3 |= OS_P3_MTSR;
    }
    port_in(C167_ADDR_P2, C167_ADDR_DP2, (uint16_t)(OS_P2_BUMP_MASK | OS_P2_ECHO), p2);
    port_in(C167_ADDR_P7, C167_ADDR_DP7, OS_P7_BUMP_MASK, p7);
    port_in(C167_ADDR_P8, C167_ADDR_DP8,
            (uint16_t)(OS_P8_HB_STAT_L | OS_P8_HB_STAT_R | OS_P8_PS2_CLK_IN | OS_P8_PS2_DAT_IN), p8);
    port_in(C167_ADDR_P3, C167_ADDR_DP3, (uint16_t)(OS_P3_RXD0 | OS_P3_SCLK | OS_P3_MTSR), p3);
}

/* The PS/2 lines are open collector: low when either side pulls. */
static void board_ps2(void)
{
    bool host_clk = pin_out(C167_ADDR_P8, C167_ADDR_DP8, OS_P8_PS2_CLK_DRV, false);
    bool host_dat = pin_out(C167_ADDR_P8, C167_ADDR_DP8, OS_P8_PS2_DAT_DRV, false);
    bool clk;
    bool dat;
    board_mouse_step(host_clk, host_dat, !board.in.mouse_absent);
    clk = !(host_clk || board_mouse_clk_low());
    dat = !(host_dat || board_mouse_dat_low());
    board.bus_dat = dat;
    c167_ssc_poll();
    if (clk != board.bus_clk) {
        board.bus_clk = clk;
        /* a falling edge lost on the way (board_ps2_drop_edge) never
         * reaches the SSC; its rising edge then changes nothing there */
        if (!clk && board.drop_edges > 0u && board_mouse_reporting()) {
            board.drop_edges--;
            return;
        }
        c167_ssc_clock(clk, dat);
    }
}

static void board_sonar(void)
{
    uint32_t offset = 0;
    bool init = pin_out(C167_ADDR_P2, C167_ADDR_DP2, OS_P2_INIT, false);
    bool binh = pin_out(C167_ADDR_P2, C167_ADDR_DP2, OS_P2_BINH, false);
    uint16_t coils = (uint16_t)((SFR(P2) & SFR(DP2) & OS_P2_STEP_MASK) >> OS_P2_STEP_SHIFT);
    uint32_t echo = board.in.echo_us;
    board_sonar_coils((uint8_t)coils);
    if (init && !board.init_seen && board.echo_fn != NULL) echo = board.echo_fn(board.echo_ctx, board_sonar_steps());
    board.init_seen = init;
    if (board_sonar_step(init, binh, echo, &offset)) {
        c167_capcom_edge(12, true, offset);
    }
}

static uint16_t share(uint16_t total, uint32_t k)
{
    /* edges falling into step k of 100, spread evenly over the tick */
    return (uint16_t)((uint32_t)total * (k + 1u) / STEPS_PER_MS - (uint32_t)total * k / STEPS_PER_MS);
}

static void board_motor_out(uint8_t m, uint8_t fwd_ch, uint8_t rev_ch)
{
    uint16_t f = c167_pwm_permille(fwd_ch);
    uint16_t r = c167_pwm_permille(rev_ch);
    uint8_t mode = OS_HB_FREEWHEEL;
    uint16_t duty = 0;
    if (f > 0u && r > 0u) {
        mode = OS_HB_BRAKE;
        duty = 1000u;
    } else if (f > 0u) {
        mode = OS_HB_FORWARD;
        duty = f;
    } else if (r > 0u) {
        mode = OS_HB_REVERSE;
        duty = r;
    }
    board.out.motor_mode[m] = mode;
    board.out.motor_duty[m] = duty;
}

static void board_outputs(void)
{
    board_motor_out(0, OS_PWM_LEFT_FWD, OS_PWM_LEFT_REV);
    board_motor_out(1, OS_PWM_RIGHT_FWD, OS_PWM_RIGHT_REV);
    board.out.stepper_steps = board_sonar_steps();
    board.out.sonar_pinging = pin_out(C167_ADDR_P2, C167_ADDR_DP2, OS_P2_INIT, false);
    board.out.sonar_pings = board_sonar_pings();
    board.out.led = pin_out(C167_ADDR_P2, C167_ADDR_DP2, OS_P2_LED, false);
    board.out.fan = !pin_out(C167_ADDR_P2, C167_ADDR_DP2, OS_P2_FAN, true);
    board.out.piezo = !pin_out(C167_ADDR_P8, C167_ADDR_DP8, OS_P8_PIEZO, true);
    board.out.backlight = pin_out(C167_ADDR_P8, C167_ADDR_DP8, OS_P8_BACKLIGHT, false);
    board.out.lcd = board.display;
    board.out.lcd_flushes = board.lcd_flushes;
}

void board_boot(const RobotAi *hooks)
{
    memset(&board, 0, sizeof board);
    board.bus_clk = true;
    board.bus_dat = true;
    c167_host_reset();
    board_mouse_reset();
    board_sonar_reset();
    board_inputs();
    os_boot(hooks);
    board_outputs();
}

static void board_chip_ms(void)
{
    uint32_t k;
    uint8_t ch;
    for (ch = 0; ch < 5u; ch++) c167_adc_set_mv((uint8_t)(OS_ADC_IR0 + ch), board.in.ir_mv[ch]);
    c167_adc_set_mv(OS_ADC_TEMP, board.in.temp_mv);
    board_mouse_ms(board.in.mouse_dx, board.in.mouse_dy, board.in.mouse_buttons);
    for (k = 0; k < STEPS_PER_MS; k++) {
        board_sonar();
        board_ps2();
        c167_gpt_edges(5, share(board.in.enc_edges[0], k));
        c167_gpt_edges(6, share(board.in.enc_edges[1], k));
        board_inputs();
        c167_host_step(C167_HOST_STEP_CLOCKS);
    }
}

void board_tick(void)
{
    board_chip_ms();
    os_main_loop_once();
    board.ms++;
    board_outputs();
}

void board_tick_chip(void)
{
    board_chip_ms();
    board.ms++;
    board_outputs();
}

void board_run_ms(uint32_t ms)
{
    while (ms-- > 0u) board_tick();
}

uint16_t board_radio_send(const uint8_t *src, uint16_t n) { return c167_asc_rx_push(src, n); }
uint16_t board_radio_recv(uint8_t *dst, uint16_t max) { return c167_asc_tx_pop(dst, max); }

void board_ps2_drop_edge(uint8_t n) { board.drop_edges = n; }
