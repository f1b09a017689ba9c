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
#include "os/os_port.h"
#include "os/os_serial.h"
#include "os/os_sonar.h"
#include "os/os_temp.h"

static struct {
    const OsAppHooks *hooks;
    uint32_t last_step;
    uint32_t last_lcd;
    uint32_t steps;
} app;

void os_boot(const OsAppHooks *hooks)
{
    SFR(PSW) &= (uint16_t)~C167_PSW_IEN;
    app.hooks = hooks;
    app.last_step = 0;
    app.last_lcd = 0;
    app.steps = 0;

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
    if (app.hooks != NULL && app.hooks->command != NULL) app.hooks->command(cmd);
}

uint32_t os_main_steps(void) { return app.steps; }

static void lcd_signed(uint8_t col, uint8_t row, int16_t v, uint8_t width)
{
    uint16_t mag = (uint16_t)(v < 0 ? -(int32_t)v : v);
    os_lcd_number(col, row, mag, width);
    if (v < 0) os_lcd_text(col, row, "-");
}

/* A page of what the robot senses, for whoever stands next to it. */
static void lcd_status_page(uint32_t now)
{
    static const char *const ir_names = "IR  F RF LF  L  R";
    int16_t d;
    uint8_t i;
    os_lcd_clear();
    os_lcd_text(0, 0, "NAVBOT T");
    os_lcd_number(9, 0, now / 1000u, 6);
    os_lcd_text(0, 1, ir_names);
    for (i = 0; i < 5u; i++) os_lcd_number((uint8_t)(2u + 3u * i), 2, os_ir_cm(i), 3);
    os_lcd_text(0, 3, "SONAR");
    if (os_snr_distance(&d)) {
        os_lcd_number(6, 3, (uint16_t)d, 5);
    } else {
        os_lcd_text(6, 3, "  ---");
    }
    os_lcd_text(0, 4, "ENC");
    lcd_signed(4, 4, os_enc_get(1), 7);
    lcd_signed(12, 4, os_enc_get(2), 7);
    os_lcd_text(0, 5, "TEMP");
    lcd_signed(5, 5, (int16_t)(os_temp_dc() / 10), 4);
    os_lcd_text(10, 5, os_temp_fan_on() ? "FAN" : "   ");
    os_lcd_text(14, 5, os_hb_inhibited() ? "HOT" : "   ");
    os_lcd_text(0, 6, "FLAGS");
    os_lcd_number(6, 6, os_mon_flags(), 6);
    os_lcd_text(0, 7, "BUMP");
    os_lcd_number(5, 7, os_bump_byte(), 4);
    os_lcd_text(10, 7, os_mouse_streaming() ? "MOUSE" : "     ");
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
    if (now - app.last_step >= OS_APP_STEP_MS) {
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
