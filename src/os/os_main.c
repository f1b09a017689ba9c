/*
 * os_main.c - boot order, the main loop, and the LCD status page.
 *
 * Boot order matters only in two places: the kernel first (every module
 * registers kernel blocks), then the monitor (modules register deadlines
 * and queues with it).  Interrupts go on last, when every vector is bound
 * and every queue exists.
 */
#include "os/os.h"

#include <stddef.h>
#include <string.h>

#include "os/os_adc.h"
#include "os/os_bump.h"
#include "os/os_enc.h"
#include "os/os_hbridge.h"
#include "os/os_ir.h"
#include "os/os_krnl.h"
#include "os/os_lcd.h"
#include "os/os_link.h"
#include "os/os_monitor.h"
#include "os/os_mouse.h"
#include "os/os_move.h"
#include "os/os_piezo.h"
#include "os/port/os_port.h"
#include "os/os_serial.h"
#include "os/os_sonar.h"
#include "os/os_temp.h"

static struct {
    const RobotAi *hooks;
    uint32_t last_step;
    uint32_t last_lcd;
    uint32_t steps;
    RobotCommand last_cmd;
} app;

void os_boot(const RobotAi *hooks)
{
    SFR(PSW) &= (uint16_t)~C167_PSW_IEN;
    app.hooks = hooks;
    app.last_step = 0;
    app.last_lcd = 0;
    app.steps = 0;
    memset(&app.last_cmd, 0, sizeof app.last_cmd);

    os_krnl_init();
    os_mon_init();
    os_adc_init();
    os_ir_init();
    os_temp_init();
    os_hb_init();
    os_enc_init();
    os_mv_init();
    os_bump_init();
    os_piezo_init();
    os_lcd_init();
    os_ser_init();
    os_link_init();
    os_snr_init();
    os_mouse_init();
    os_mon_watch(OS_MON_MOD_MAIN, 200u, OS_MON_F_MAIN_STALL, NULL);
    os_mon_watch(OS_MON_MOD_ADC, 100u, OS_MON_F_ADC_STALL, os_adc_restart);

    SFR(PSW) |= C167_PSW_IEN;
    if (hooks != NULL && hooks->init != NULL) hooks->init();
}

void os_main_command(const RobotCommand *cmd)
{
    app.last_cmd = *cmd; /* for the LCD */
    if (app.hooks != NULL && app.hooks->command != NULL) app.hooks->command(cmd);
}

uint32_t os_main_steps(void) { return app.steps; }

static void lcd_signed(uint8_t col, uint8_t row, int16_t v, uint8_t width)
{
    uint16_t mag = (uint16_t)(v < 0 ? -(int32_t)v : v);
    uint8_t digits = 1;
    uint16_t m = mag;
    os_lcd_number(col, row, mag, width);
    while (m >= 10u) {
        m /= 10u;
        digits++;
    }
    /* the sign just left of the first digit */
    if (v < 0 && digits < width) os_lcd_text((uint8_t)((unsigned)col + width - digits - 1u), row, "-");
}

/* Names of at most 8 characters, so a name and its argument fit a row. */
static const char *lcd_status_name(uint8_t st)
{
    static const char *const names[] = {"IDLE", "MAPPING", "LOOP AT", "GOING TO", "AT GOAL", "POOLFULL",
                                        "LOST", "BAD CMD", "BUMPED", "GAVE UP", "STUCK", "EXPLORED"};
    return st < sizeof names / sizeof names[0] ? names[st] : "?";
}

static const char *lcd_command_name(uint8_t op)
{
    static const char *const names[] = {"NONE", "MAP", "EXPLORE", "GOTO", "AT", "STOP", "SET"};
    return op < sizeof names / sizeof names[0] ? names[op] : "?";
}

/* A page for whoever stands next to the robot, with no PC in reach: what
 * the AI is doing and was last told, how far the map has got to the PC,
 * then what the robot senses and anything wrong.  Row by row:
 *   NAVBOT T <seconds>        AI <status> <arg>
 *   CMD <op> <node/value> <side>   NODES <sent> WAIT <unacknowledged>
 *   I <five IR readings, F RF LF L R>
 *   SNR <cm>  TEMP <C>        ENC <left> <right>
 *   F<flags> B<bumps> M(ouse) FAN HOT */
static void lcd_status_page(uint32_t now)
{
    int16_t d;
    uint8_t i;
    uint8_t st;
    uint16_t arg;
    uint32_t sent;
    uint16_t waiting;
    os_lcd_clear();
    os_lcd_text(0, 0, "NAVBOT T");
    os_lcd_number(9, 0, now / 1000u, 6);
    os_mon_ai_status(&st, &arg);
    os_lcd_text(0, 1, "AI");
    os_lcd_text(3, 1, lcd_status_name(st));
    if (st == ROBOT_STATUS_LOOP_CLOSED || st == ROBOT_STATUS_NAVIGATING || st == ROBOT_STATUS_GOAL_REACHED ||
        st == ROBOT_STATUS_BAD_COMMAND) {
        os_lcd_number(12, 1, arg, 5);
    }
    os_lcd_text(0, 2, "CMD");
    os_lcd_text(4, 2, lcd_command_name(app.last_cmd.op));
    if (app.last_cmd.op == ROBOT_CMD_EXPLORE || app.last_cmd.op == ROBOT_CMD_GOTO || app.last_cmd.op == ROBOT_CMD_AT) {
        os_lcd_number(12, 2, app.last_cmd.node, 5);
    } else if (app.last_cmd.op == ROBOT_CMD_SET) {
        lcd_signed(12, 2, app.last_cmd.value, 6);
    }
    if (app.last_cmd.op == ROBOT_CMD_MAP || app.last_cmd.op == ROBOT_CMD_EXPLORE) {
        os_lcd_text(19, 2, app.last_cmd.side == ROBOT_SIDE_LEFT ? "L" : "R");
    }
    os_link_node_counts(&sent, &waiting);
    os_lcd_text(0, 3, "NODES");
    os_lcd_number(6, 3, sent, 5);
    os_lcd_text(12, 3, "WAIT");
    os_lcd_number(17, 3, waiting, 4);
    os_lcd_text(0, 4, "I");
    for (i = 0; i < 5u; i++) {
        uint8_t cm = os_ir_cm(i);
        if (cm == IR_NONE) {
            os_lcd_text((uint8_t)(2u + 4u * i), 4, "---");
        } else {
            os_lcd_number((uint8_t)(1u + 4u * i), 4, cm, 4);
        }
    }
    os_lcd_text(0, 5, "SNR");
    if (os_snr_distance(&d)) {
        os_lcd_number(4, 5, (uint16_t)d, 4);
    } else {
        os_lcd_text(5, 5, "---");
    }
    os_lcd_text(10, 5, "TEMP");
    lcd_signed(15, 5, (int16_t)(os_temp_dc() / 10), 4);
    os_lcd_text(19, 5, "C");
    os_lcd_text(0, 6, "ENC");
    lcd_signed(4, 6, os_enc_get(1), 7);
    lcd_signed(12, 6, os_enc_get(2), 7);
    os_lcd_text(0, 7, "F");
    os_lcd_number(1, 7, os_mon_flags(), 5);
    os_lcd_text(7, 7, "B");
    os_lcd_number(8, 7, os_bump_byte(), 3);
    os_lcd_text(12, 7, os_mouse_streaming() ? "M" : " ");
    os_lcd_text(14, 7, os_temp_fan_on() ? "FAN" : "   ");
    os_lcd_text(18, 7, os_hb_inhibited() ? "HOT" : "   ");
}

void os_main_loop_once(void)
{
    uint32_t now;
    os_mon_alive(OS_MON_MOD_MAIN);
    os_ir_process();
    os_snr_process();
    os_mouse_process();
    os_link_process();
    now = os_krnl_ticks();
    if (now - app.last_step >= (uint32_t)ROBOT_STEP_MS) {
        app.last_step = now;
        if (app.hooks != NULL && app.hooks->step != NULL) {
            app.steps++;
            app.hooks->step();
        }
    }
    if (now - app.last_lcd >= OS_LCD_REFRESH_MS) {
        app.last_lcd = now;
        lcd_status_page(now);
        os_lcd_flush();
    }
}
