/*
 * os_mouse.h - the PS/2 optical mouse (thesis 3.4.4.4).
 *
 * PS/2 is half duplex on one clock and one data line, with the mouse
 * driving the clock.  Writing to the mouse needs the host to pull both
 * lines in a set order, which the SSC cannot do, so the start sequence is
 * bit-banged on four port 8 lines (two open-collector drivers, two
 * sensors) with CAPCOM register CC2 as a 20 us polling timer:
 *   reset (0xFF) -> ACK 0xFA, self-test passed 0xAA, device id 0x00
 *   stream mode (0xEA) -> ACK
 *   enable data reporting (0xF4) -> ACK
 * Each command is retried up to three times.  Then the SSC is switched on
 * as a receive-only slave clocked by the mouse, taking each 11-bit frame
 * (start, 8 data bits LSB first, odd parity, stop) as one word; its
 * interrupt queues the raw word and the main loop checks the framing,
 * assembles 3-byte movement packets and accumulates the motion.
 *
 * On the robot the mouse is mounted so that a turn on the spot moves it
 * along its Y axis only; the accumulated Y since os_mouse_turn_reset()
 * gives the angle turned, which can end a turn at 90 degrees even when
 * the tracks slip (os_move.h).
 */
#ifndef OS_MOUSE_H
#define OS_MOUSE_H

#include <stdbool.h>
#include <stdint.h>

#define OS_MOUSE_POLL_US 20u
#define OS_MOUSE_START_MS 100u     /* power-up delay before the reset */
#define OS_MOUSE_RESET_WAIT_MS 1000u /* the self-test may take ~500 ms */
#define OS_MOUSE_REPLY_WAIT_MS 50u
#define OS_MOUSE_TRIES 3u
/* Geometry and resolution, not given in the thesis; the figures of the
 * simulator's robot model (maps/robot.map): the mouse sits 14 cm ahead of
 * the turning centre and counts 157 per cm of floor (a 400 cpi sensor). */
#define OS_MOUSE_RADIUS_MM 140
#define OS_MOUSE_COUNTS_PER_CM 157

#define OS_MOUSE_OFF 0u
#define OS_MOUSE_STARTING 1u
#define OS_MOUSE_STREAMING 2u
#define OS_MOUSE_FAILED 3u

typedef struct OsMouseMotion {
    int16_t dx, dy;   /* -256..255 */
    uint8_t buttons;  /* bit 0 left, 1 right, 2 middle */
    bool overflow;    /* either axis overflowed: dx/dy are not the motion */
} OsMouseMotion;

void os_mouse_init(void);

/* Main loop: decode queued frames. */
void os_mouse_process(void);

uint8_t os_mouse_state(void);
bool os_mouse_streaming(void);

/* Decode one movement packet; false if it is not one (bit 3 of the first
 * byte clear). */
bool os_mouse_decode(const uint8_t pkt[3], OsMouseMotion *m);

/* Motion since boot, counts (overflowed packets are left out). */
int32_t os_mouse_x(void);
int32_t os_mouse_y(void);

/* Angle turned since the last reset, tenths of a degree, from Y. */
int16_t os_mouse_turn_deg10(void);
void os_mouse_turn_reset(void);

uint16_t os_mouse_packets(void);
uint16_t os_mouse_overflows(void);
/* SSC realignments after frame errors, since boot. */
uint16_t os_mouse_resyncs(void);
uint16_t os_mouse_frame_errors(void);

#endif /* OS_MOUSE_H */
