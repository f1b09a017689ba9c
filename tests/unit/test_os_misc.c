/* The bump switches into the Table 2-2 byte, the piezo's beep sequencing,
 * and the LCD framebuffer and text. */
#include "os_test.h"

#include "robot_api.h"
#include <string.h>

#include "os/os.h"
#include "os/os_lcd.h"

static void test_bump_byte(void **state)
{
    unsigned bit;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    assert_int_equal(BMPGetByte(), 0);
    for (bit = 0; bit < 8; bit++) {
        board_in()->bumps = (uint8_t)(1u << bit);
        board_tick();
        assert_int_equal(BMPGetByte(), 1u << bit);
    }
    board_in()->bumps = BMP_FRONTLEFT | BMP_REARRIGHT;
    board_tick();
    assert_int_equal(BMPGetByte(), BMP_FRONTLEFT | BMP_REARRIGHT);
}

static void test_beeps(void **state)
{
    int on_ms = 0;
    int edges = 0;
    bool was = false;
    int t;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    Beep(3, 40);
    for (t = 0; t < 400; t++) {
        board_tick();
        if (board_out()->piezo) on_ms++;
        if (board_out()->piezo && !was) edges++;
        was = board_out()->piezo;
    }
    assert_int_equal(edges, 3);
    assert_in_range(on_ms, 3 * 40 - 1, 3 * 40 + 1);
    assert_false(board_out()->piezo);
    Beep(100, 10); /* a new Beep replaces the old */
    board_run_ms(15);
    Beep(0, 10);
    board_tick();
    assert_false(board_out()->piezo);
}

static void test_lcd_text(void **state)
{
    uint8_t x;
    uint8_t y;
    int lit = 0;
    (void)state;
    os_test_boot(NULL);
    os_lcd_clear();
    assert_int_equal(os_lcd_text(0, 0, "T"), 1);
    /* 'T': the top row lit across, then the middle column down */
    for (x = 0; x < 5; x++) assert_true(os_lcd_get(x, 0));
    for (y = 1; y < 7; y++) {
        assert_true(os_lcd_get(2, y));
        assert_false(os_lcd_get(0, y));
    }
    assert_false(os_lcd_get(5, 0)); /* the gap column */
    /* lower case is drawn as upper case; text clips at the edge */
    os_lcd_text(0, 1, "t");
    for (x = 0; x < 6; x++) assert_int_equal(os_lcd_get(x, 8), os_lcd_get(x, 0));
    assert_int_equal(os_lcd_text(19, 7, "ABCDEF"), OS_LCD_COLS);
    os_lcd_clear();
    os_lcd_number(0, 3, 42, 4); /* "  42" */
    for (x = 0; x < 12; x++) {
        for (y = 24; y < 32; y++) lit += os_lcd_get(x, y);
    }
    assert_int_equal(lit, 0);
    for (x = 12; x < 24; x++) {
        for (y = 24; y < 32; y++) lit += os_lcd_get(x, y);
    }
    assert_true(lit > 10);
    os_lcd_pixel(127, 63, true);
    assert_true(os_lcd_framebuffer()[OS_LCD_BYTES - 1] & 0x80);
    /* the panel shows it only once flushed */
    assert_false(board_out()->lcd[OS_LCD_BYTES - 1] & 0x80);
    os_lcd_flush();
    assert_true(board_out()->lcd[OS_LCD_BYTES - 1] & 0x80);
    os_lcd_pixel(128, 0, true); /* off the screen: ignored */
}

static void test_status_page_is_flushed(void **state)
{
    (void)state;
    os_test_boot(NULL);
    board_run_ms(1000);
    assert_int_equal(board_out()->lcd_flushes, 1000 / OS_LCD_REFRESH_MS);
    assert_true(board_out()->backlight);
    /* "NAVBOT" on the first row: 'N' has its left column full */
    {
        uint8_t y;
        for (y = 0; y < 7; y++) assert_true(os_lcd_get(0, y));
    }
}

/* The page's rows as os_lcd_text would draw them alone, so the test
 * reads text, not pixel positions. */
static void expect_row(const uint8_t *shown, uint8_t row, uint8_t col, const char *text)
{
    uint8_t saved[OS_LCD_BYTES];
    uint8_t end;
    uint16_t i;
    memcpy(saved, os_lcd_framebuffer(), sizeof saved);
    end = os_lcd_text(col, row, text);
    for (i = (uint16_t)(row * OS_LCD_WIDTH + col * 6u); i < row * OS_LCD_WIDTH + end * 6u; i++) {
        if (shown[i] != os_lcd_framebuffer()[i]) fail_msg("row %u: \"%s\" not shown at column %u", row, text, col);
    }
    memcpy((uint8_t *)os_lcd_framebuffer(), saved, sizeof saved);
}

static void test_status_page_content(void **state)
{
    RobotCommand cmd = {ROBOT_CMD_GOTO, 0, 0, 0, 17, 0};
    RobotNode n;
    (void)state;
    os_test_boot(NULL);
    robot_platform_set(board_platform());
    SendStatus(ROBOT_STATUS_NAVIGATING, 17);
    os_main_command(&cmd);
    memset(&n, 0, sizeof n);
    n.id = 3;
    n.type = ROBOT_NODE_LANDMARK;
    SendNode(&n);
    board_in()->temp_mv = 315; /* 31.5 C, 31.2 after the 4.9 mV A/D steps */
    board_run_ms(2000);
    expect_row(board_out()->lcd, 1, 0, "AI GOING TO    17");
    expect_row(board_out()->lcd, 2, 0, "CMD GOTO       17");
    /* no master polls here: the node has not gone out, and waits */
    expect_row(board_out()->lcd, 3, 0, "NODES     0 WAIT    1");
    expect_row(board_out()->lcd, 5, 10, "TEMP   31C");
    expect_row(board_out()->lcd, 4, 0, "I --- --- --- --- ---");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bump_byte),
        cmocka_unit_test(test_beeps),
        cmocka_unit_test(test_lcd_text),
        cmocka_unit_test(test_status_page_is_flushed),
        cmocka_unit_test(test_status_page_content),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
