/*
 * board.h - the robot's board around the simulated C167: the boundary
 * where a simulator (botsim --firmware) or a test plays the world.
 *
 * The firmware sees only its pins and registers.  Each simulated
 * millisecond the world sets OsBoardIn, calls board_tick() and reads
 * OsBoardOut.  The board turns the inputs into what the chip would see
 * (voltages into the A/D converter, edges into the GPT counters, switch
 * levels onto port pins, a PS/2 mouse on its two lines, an echo on the
 * sonar's capture pin, bytes on RXD0) and the chip's outputs back into
 * world terms (PWM duty and bridge mode per motor, stepper position, and
 * so on).  Inside a tick the chip runs in 10 us steps with its interrupts;
 * the firmware's main loop runs once at the end of the tick.
 *
 * The firmware is one instance per process (its state is static, as on
 * the robot); so is the board.
 *
 * Per-tick sequence for the lead's botsim:
 *
 *     board_boot(&hooks);                 // hooks wired to ai_*
 *     robot_platform_set(board_platform()); // the API -> the firmware
 *     for (;;) {
 *         OsBoardIn *in = board_in();
 *         in->ir_mv[...] = ...;   in->enc_edges[...] = ...;  (world -> board)
 *         board_radio_send(bytes_from_monitor, n);
 *         board_tick();                   // 1 ms of firmware time
 *         const OsBoardOut *out = board_out();
 *         ... out->motor_duty / motor_mode -> track speeds ...
 *         n = board_radio_recv(buf, sizeof buf);
 *     }
 */
#ifndef BOARD_H
#define BOARD_H

#include <stdbool.h>
#include <stdint.h>

#include "api/host/robot_platform.h"
#include "os/os.h"
#include "os/os_hbridge.h" /* OS_HB_* motor modes */

/* World -> board.  All-zero is a quiet world: no light on the IR sensors,
 * 0 C, no motion, no contact, no echo, a mouse that is plugged in. */
typedef struct OsBoardIn {
    uint16_t ir_mv[5];     /* GP2D12 outputs, mV, order RP_IR_* (front, rfront,
                              lfront, left, right) */
    uint16_t temp_mv;      /* temperature chip, mV (10 mV per degree C) */
    uint16_t enc_edges[2]; /* encoder edges during this tick: [0] left track
                              (T5), [1] right (T6); one edge = one 1.2 cm tick */
    uint8_t bumps;         /* BMP_* bits of the switches pressed */
    uint32_t echo_us;      /* round trip of a ping sent now in the
                              transducer's direction (out->stepper_steps);
                              0 = no echo.  Latched when the ping starts. */
    int16_t mouse_dx;      /* mouse counts moved this tick (157 per cm) */
    int16_t mouse_dy;      /* +y: counter-clockwise turn on the spot */
    uint8_t mouse_buttons;
    bool mouse_absent;     /* unplugged: the PS/2 lines stay idle */
    bool hb_fault[2];      /* MC33186 status flags [0] left, [1] right */
} OsBoardIn;

/* Board -> world. */
typedef struct OsBoardOut {
    uint8_t motor_mode[2];  /* OS_HB_FREEWHEEL/FORWARD/REVERSE/BRAKE, [0] left */
    uint16_t motor_duty[2]; /* permille of battery voltage when FORWARD or
                               REVERSE (BRAKE: 1000, FREEWHEEL: 0) */
    int16_t stepper_steps;  /* sonar direction, 3.6 degree steps, CCW + */
    bool sonar_pinging;     /* INIT high: a ping is in flight */
    uint32_t sonar_pings;   /* pings started since boot */
    bool led;               /* the blinking evaluation-board LED */
    bool piezo;
    bool fan;
    bool backlight;
    const uint8_t *lcd;     /* 1024 bytes, what the panel shows: the framebuffer as last flushed (os_lcd.h's layout) */
    uint32_t lcd_flushes;
} OsBoardOut;

/* Power the board up with the firmware: reset the chip, zero the inputs,
 * run os_boot(hooks). */
void board_boot(const RobotAi *hooks);

OsBoardIn *board_in(void);
const OsBoardOut *board_out(void);

/* One millisecond: 100 chip steps of 10 us, then one main-loop pass. */
void board_tick(void);
/* 1 ms of interrupt level only: the main loop does not run, as when it is
 * stuck in a long AI step (for tests of what the ISRs do meanwhile). */
void board_tick_chip(void);
void board_run_ms(uint32_t ms);
uint32_t board_ms(void);

/* The radio module's serial side: bytes it delivers to RXD0 (returns how
 * many were accepted), and bytes the firmware sent on TXD0. */
uint16_t board_radio_send(const uint8_t *src, uint16_t n);
uint16_t board_radio_recv(uint8_t *dst, uint16_t max);

/* The echo, answered by the world at the moment a ping leaves: when INIT
 * rises the board calls `fn` with the transducer's direction then (in
 * stepper steps, as out->stepper_steps) and uses the round trip it returns
 * (us, 0 for no echo) instead of in->echo_us.  So a simulator need not
 * work out an echo every millisecond in case a ping starts.  NULL goes
 * back to in->echo_us; board_boot() clears it, so set it after. */
typedef uint32_t (*OsBoardEchoFn)(void *ctx, int16_t stepper_steps);
void board_set_echo(OsBoardEchoFn fn, void *ctx);

/* The robot API as the firmware implements it (board_api.c). */
const RobotPlatform *board_platform(void);

/* The simulated PS/2 mouse: commands it has received (oldest first) and
 * whether data reporting is on. */
uint8_t board_mouse_commands(uint8_t *dst, uint8_t max);
bool board_mouse_reporting(void);
/* Ask the mouse to corrupt the parity of its next `n` bytes (tests). */
void board_mouse_corrupt(uint8_t n);
/* Lose the next `n` falling PS/2 clock edges between the mouse and the
 * SSC once the mouse is streaming (noise on the line; tests). */
void board_ps2_drop_edge(uint8_t n);

#endif /* BOARD_H */
