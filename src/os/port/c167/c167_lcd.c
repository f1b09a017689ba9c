/*
 * c167_lcd.c - copying the framebuffer to the 128x64 LCD on the external
 * bus.
 *
 * The thesis's LCD driver and glue logic came from Vansco Electronics and
 * are not documented; it names only the signals (A1, A17, CLK, WR, AD0-7,
 * P8.1 for the backlight).  This flush assumes the common arrangement
 * those signals suggest: a page-addressed controller whose command and
 * data registers are selected by A1, in the external chip-select window
 * selected by A17, taking "set page" (0xB0 | page) and "set column"
 * (0x10 | high nibble, then low nibble) commands.  Check the controller
 * and the addresses before trusting this on the robot; only the
 * framebuffer layout (os_lcd.h) is fixed.
 *
 * The window lies above 64 KB, so the C166 compilers reach it through a
 * huge pointer.  avr-gcc (portcheck) has neither the keyword nor the
 * address range; there the same code is compiled against a 16-bit stand-in
 * address only to be measured.
 */
#include "os/os_lcd.h"
#include "os/port/os_port.h"

#if defined(__C166__) || defined(_C166)
#define C167_HUGE huge
#define LCD_CMD_ADDR 0x020000ul  /* A17 = 1, A1 = 0 */
#define LCD_DATA_ADDR 0x020002ul /* A17 = 1, A1 = 1 */
#else
#define C167_HUGE
#define LCD_CMD_ADDR 0x8000u
#define LCD_DATA_ADDR 0x8002u
#endif

#define LCD_REG(a) (*(volatile uint8_t C167_HUGE *)(a))

void c167_lcd_flush(const uint8_t *fb)
{
    uint8_t page;
    uint8_t x;
    for (page = 0; page < OS_LCD_HEIGHT / 8u; page++) {
        LCD_REG(LCD_CMD_ADDR) = (uint8_t)(0xB0u | page);
        LCD_REG(LCD_CMD_ADDR) = 0x10u;
        LCD_REG(LCD_CMD_ADDR) = 0x00u;
        for (x = 0; x < OS_LCD_WIDTH; x++) {
            LCD_REG(LCD_DATA_ADDR) = fb[(uint16_t)page * OS_LCD_WIDTH + x];
        }
    }
}
