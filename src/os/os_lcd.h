/*
 * os_lcd.h - the 128x64 LCD as a framebuffer with text (thesis 3.4.2.5).
 *
 * The thesis's LCD routine came from Vansco Electronics and is not
 * described; navbot keeps the useful part, a framebuffer in C167 RAM that
 * the main loop draws into and the port copies to the display
 * (c167_lcd_flush).  The simulator shows the same framebuffer.
 *
 * Layout: 8 pages of 128 bytes; byte fb[page * 128 + x] holds pixels
 * (x, 8*page .. 8*page+7), bit 0 on top - the native layout of the common
 * page-addressed LCD controllers, so a flush is a straight copy.
 */
#ifndef OS_LCD_H
#define OS_LCD_H

#include <stdbool.h>
#include <stdint.h>

#define OS_LCD_WIDTH 128u
#define OS_LCD_HEIGHT 64u
#define OS_LCD_BYTES (OS_LCD_WIDTH * OS_LCD_HEIGHT / 8u)
#define OS_LCD_COLS 21u /* 6-pixel cells */
#define OS_LCD_ROWS 8u
#define OS_LCD_REFRESH_MS 250u

#define OS_FONT_FIRST 0x20u
#define OS_FONT_GLYPHS 64u
extern const uint8_t os_font5x7[OS_FONT_GLYPHS][5];

void os_lcd_init(void);
void os_lcd_clear(void);
void os_lcd_pixel(uint8_t x, uint8_t y, bool on);
bool os_lcd_get(uint8_t x, uint8_t y);

/* Text at character cell (col, row); clipped at the right edge.  Returns
 * the column after the last character drawn. */
uint8_t os_lcd_text(uint8_t col, uint8_t row, const char *s);

/* An unsigned number, right-aligned in `width` cells. */
void os_lcd_number(uint8_t col, uint8_t row, uint32_t v, uint8_t width);

/* Copy the framebuffer to the display (through the port). */
void os_lcd_flush(void);

const uint8_t *os_lcd_framebuffer(void);
uint32_t os_lcd_flushes(void);

#endif /* OS_LCD_H */
