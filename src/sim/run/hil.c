/*
 * hil.c - the simulated world as the board around the firmware (hil.h).
 *
 * The world side of each board signal, and nothing else: the firmware and
 * its simulated chip are src/os unchanged, the world is the simulator
 * unchanged but for being driven from outside.  Conversions live here:
 * the IR sensor's voltage is rounded to the mV the board takes, encoder
 * ticks become edges (the encoder cannot tell direction; the firmware
 * signs them from the way it drives), mouse counts become per-millisecond
 * deltas for the board's PS/2 mouse, and a ping's range becomes its round
 * trip at the 343 m/s the firmware assumes.  The AI's sends are tapped on
 * their way into the firmware so the session sees them with the true pose.
 */
#include "sim/run/hil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "os/os_hbridge.h"
#include "os/os_link.h"
#include "os/os_monitor.h"
#include "os/os_mouse.h"
#include "os/os_move.h"
#include "os/port/host/c167/c167_host.h"
#include "os/port/host/board/board.h"
#include "sim/run/plugin.h"
#include "sim/sim_internal.h"

#define US_PER_CM 58.3  /* round trip at 343 m/s, as os_sonar.c converts */
#define STEP_DEG 3.6    /* one stepper step (board.h: stepper_steps) */
#define TEMP_MV 250     /* 25 C on the H-bridge's 10 mV/C sensor */
#define RX_HOLD 2048

struct Hil {
    Sim *sim;
    Radio *radio;
    RobotPlatform tap;
    SimMotorModel motors;
    int32_t enc_l, enc_r;  /* encoder ticks already handed over */
    int64_t mouse_x, mouse_y;
    uint16_t timeouts;
    uint32_t echoes;
    uint8_t rx[RX_HOLD];   /* radio bytes the board's receiver has not taken yet */
    uint16_t nrx;
};

static Hil *the_hil; /* the firmware is one per process, and so is this */

/* ---- the tap: the AI's sends go to the firmware and to the listener -------------- */

static void tap_beep(void *ctx, int16_t n, int16_t ms)
{
    board_platform()->beep(ctx, n, ms);
    sim_emit(the_hil->sim, SIM_EV_BEEP, n, ms, NULL, NULL);
}

static void tap_send_node(void *ctx, const RobotNode *n)
{
    board_platform()->send_node(ctx, n);
    sim_emit(the_hil->sim, SIM_EV_NODE, 0, 0, n, NULL);
}

static void tap_send_status(void *ctx, uint8_t st, uint16_t arg)
{
    board_platform()->send_status(ctx, st, arg);
    sim_emit(the_hil->sim, SIM_EV_STATUS, st, arg, NULL, NULL);
}

static void tap_send_text(void *ctx, const char *t)
{
    board_platform()->send_text(ctx, t);
    sim_emit(the_hil->sim, SIM_EV_TEXT, 0, 0, NULL, t);
}

static void tap_send_value(void *ctx, const char *k, int32_t v)
{
    board_platform()->send_value(ctx, k, v);
    sim_emit(the_hil->sim, SIM_EV_VALUE, v, 0, NULL, k);
}

/* ---- the sonar: a ping answered as it leaves -------------------------------------- */

static uint32_t echo(void *ctx, int16_t steps)
{
    Hil *h = ctx;
    double r = sim_sonar_ping_at(h->sim, steps * STEP_DEG);
    if (r <= 0) return 0;
    h->echoes++;
    return (uint32_t)lround(r * US_PER_CM);
}

/* ---- life cycle ----------------------------------------------------------------------- */

Hil *hil_new(Sim *sim, Radio *radio, const RobotAi *hooks, char *err, size_t errlen)
{
    if (the_hil != NULL) {
        snprintf(err, errlen, "the firmware is already running in this process");
        return NULL;
    }
    Hil *h = calloc(1, sizeof *h);
    if (h == NULL) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    the_hil = h;
    h->sim = sim;
    h->radio = radio;
    h->motors = sim_motor_model_default(sim);
    sim_external(sim);
    sim_encoders(sim, &h->enc_l, &h->enc_r);
    h->mouse_x = sim_stats(sim)->mouse_x;
    h->mouse_y = sim_stats(sim)->mouse_y;
    if (radio) radio_robot_use_uart(radio);
    h->tap = *board_platform();
    h->tap.beep = tap_beep;
    h->tap.send_node = tap_send_node;
    h->tap.send_status = tap_send_status;
    h->tap.send_text = tap_send_text;
    h->tap.send_value = tap_send_value;
    robot_platform_set(&h->tap); /* before the boot: the AI's init may use the API */
    board_boot(hooks);
    board_set_echo(echo, h);
    return h;
}

void hil_free(Hil *h)
{
    if (h == NULL) return;
    board_set_echo(NULL, NULL);
    if (robot_platform_get() == &h->tap) robot_platform_set(NULL);
    the_hil = NULL;
    free(h);
}

/* ---- one millisecond ---------------------------------------------------------------- */

static uint16_t clamp_u16(double v, double hi)
{
    return (uint16_t)(v <= 0 ? 0 : v >= hi ? hi : lround(v));
}

static int16_t clamp_i16(int64_t v) { return (int16_t)(v < -32768 ? -32768 : v > 32767 ? 32767 : v); }

static void world_in(Hil *h)
{
    OsBoardIn *in = board_in();
    const Sim *s = h->sim;
    for (int k = 0; k < RP_IR_COUNT; k++) in->ir_mv[k] = clamp_u16(sim_ir_mv(s, k), 5000);
    in->temp_mv = TEMP_MV;
    in->bumps = sim_bumps(s);
    int32_t l, r;
    sim_encoders(s, &l, &r);
    in->enc_edges[0] = (uint16_t)labs((long)(l - h->enc_l));
    in->enc_edges[1] = (uint16_t)labs((long)(r - h->enc_r));
    h->enc_l = l;
    h->enc_r = r;
    const SimStats *st = sim_stats(s);
    in->mouse_dx = clamp_i16(st->mouse_x - h->mouse_x);
    in->mouse_dy = clamp_i16(st->mouse_y - h->mouse_y);
    h->mouse_x += in->mouse_dx;
    h->mouse_y += in->mouse_dy;
    in->mouse_absent = !s->r->mouse.present;
}

static void radio_in(Hil *h)
{
    uint8_t b;
    while (h->nrx < RX_HOLD && radio_uart_to_robot(h->radio, &b)) h->rx[h->nrx++] = b;
    uint16_t took = board_radio_send(h->rx, h->nrx);
    memmove(h->rx, h->rx + took, (size_t)(h->nrx - took));
    h->nrx = (uint16_t)(h->nrx - took);
}

static void radio_out(Hil *h)
{
    uint8_t buf[256];
    uint16_t n;
    while ((n = board_radio_recv(buf, sizeof buf)) > 0)
        for (uint16_t i = 0; i < n; i++) radio_uart_from_robot(h->radio, buf[i]);
}

static uint8_t motor_mode(uint8_t hb)
{
    switch (hb) {
    case OS_HB_FORWARD: return SIM_MOTOR_FORWARD;
    case OS_HB_REVERSE: return SIM_MOTOR_REVERSE;
    case OS_HB_BRAKE: return SIM_MOTOR_BRAKE;
    default: return SIM_MOTOR_FREE;
    }
}

void hil_tick(Hil *h)
{
    world_in(h);
    if (h->radio) radio_in(h);
    board_tick();
    const OsBoardOut *out = board_out();
    uint8_t mode[2] = { motor_mode(out->motor_mode[0]), motor_mode(out->motor_mode[1]) };
    sim_drive_motors(h->sim, &h->motors, mode, out->motor_duty);
    if (h->radio) radio_out(h);
    uint16_t t = os_mv_timeouts();
    if (t != h->timeouts) {
        h->timeouts = t;
        sim_emit(h->sim, SIM_EV_TIMEOUT, 0, 0, NULL, NULL);
    }
}

void hil_command(Hil *h, const RobotCommand *cmd)
{
    (void)h;
    os_main_command(cmd);
}

bool hil_idle(const Hil *h)
{
    const LinkRobot *lr = os_link_robot();
    (void)h;
    return link_robot_nodes_pending(lr) == 0 && lr->txq_count == 0 && os_link_backlog() == 0;
}

const uint8_t *hil_lcd(const Hil *h)
{
    (void)h;
    return board_out()->lcd;
}

int hil_write_lcd_png(const Hil *h, const char *path, char *err, size_t errlen)
{
    const DrawPlugin *dp = plugin_draw(err, errlen); /* cairo, loaded only now */
    return dp ? dp->lcd_png(path, hil_lcd(h), HIL_LCD_SCALE, err, errlen) : -1;
}

void hil_stats(const Hil *h, HilStats *st)
{
    const LinkRobot *lr = os_link_robot();
    memset(st, 0, sizeof *st);
    st->ai_steps = os_main_steps();
    st->pings = board_out()->sonar_pings;
    st->echoes = h->echoes;
    st->mouse_packets = os_mouse_packets();
    st->mouse_overflows = os_mouse_overflows();
    st->mouse_frame_errors = os_mouse_frame_errors();
    st->mouse_x = os_mouse_x();
    st->mouse_y = os_mouse_y();
    st->mv_timeouts = os_mv_timeouts();
    st->monitor = os_mon_history();
    st->nodes_sent = lr->stats.nodes_sent;
    st->node_resends = lr->stats.node_resends;
    st->nodes_refused = lr->stats.nodes_refused;
    st->chip_errors = c167_host_errors();
}
