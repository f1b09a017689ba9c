/*
 * os_lcd.c - framebuffer drawing and text.
 */
#include "os/os_lcd.h"

#include <string.h>

#include "os/os_pins.h"
#include "os/port/os_port.h"

static struct {
    uint8_t fb[OS_LCD_BYTES];
    uint32_t flushes;
} lcd;

void os_lcd_clear(void) { memset(lcd.fb, 0, sizeof lcd.fb); }

void os_lcd_init(void)
{
    lcd.flushes = 0;
    os_lcd_clear();
    SFR(DP8) |= OS_P8_BACKLIGHT;
    SFR(P8) |= OS_P8_BACKLIGHT;
}

void os_lcd_pixel(uint8_t x, uint8_t y, bool on)
{
    uint16_t i;
    uint8_t m;
    if (x >= OS_LCD_WIDTH || y >= OS_LCD_HEIGHT) return;
    i = (uint16_t)((uint16_t)(y >> 3) * OS_LCD_WIDTH + x);
    m = (uint8_t)(1u << (y & 7u));
    if (on) {
        lcd.fb[i] |= m;
    } else {
        lcd.fb[i] &= (uint8_t)~m;
    }
}

bool os_lcd_get(uint8_t x, uint8_t y)
{
    if (x >= OS_LCD_WIDTH || y >= OS_LCD_HEIGHT) return false;
    return (lcd.fb[(uint16_t)(y >> 3) * OS_LCD_WIDTH + x] & (uint8_t)(1u << (y & 7u))) != 0u;
}

static void lcd_glyph(uint8_t col, uint8_t row, char c)
{
    uint8_t g = (uint8_t)c;
    uint16_t base;
    uint8_t k;
    if (g >= 'a' && g <= 'z') g = (uint8_t)(g - 'a' + 'A');
    if (g < OS_FONT_FIRST || g >= OS_FONT_FIRST + OS_FONT_GLYPHS) g = '?';
    g = (uint8_t)(g - OS_FONT_FIRST);
    base = (uint16_t)((uint16_t)row * OS_LCD_WIDTH + (uint16_t)col * 6u);
    for (k = 0; k < 5u; k++) lcd.fb[base + k] = os_font5x7[g][k];
    lcd.fb[base + 5u] = 0; /* the gap column */
}

uint8_t os_lcd_text(uint8_t col, uint8_t row, const char *s)
{
    if (row >= OS_LCD_ROWS) return col;
    while (*s != '\0' && col < OS_LCD_COLS) lcd_glyph(col++, row, *s++);
    return col;
}

void os_lcd_number(uint8_t col, uint8_t row, uint32_t v, uint8_t width)
{
    char buf[11];
    uint8_t i = (uint8_t)(width > 10u ? 10u : width);
    buf[i] = '\0';
    while (i > 0u) {
        buf[--i] = (char)('0' + (char)(v % 10u));
        v /= 10u;
        if (v == 0u) break;
    }
    while (i > 0u) buf[--i] = ' ';
    os_lcd_text(col, row, buf);
}

void os_lcd_flush(void)
{
    c167_lcd_flush(lcd.fb);
    lcd.flushes++;
}

const uint8_t *os_lcd_framebuffer(void) { return lcd.fb; }
uint32_t os_lcd_flushes(void) { return lcd.flushes; }
