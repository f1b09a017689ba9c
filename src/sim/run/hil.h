/*
 * hil.h - hardware in the loop: the simulated world plays the board
 * around the C167 firmware (botsim --firmware).
 *
 * The AI runs on top of the firmware's API instead of the simulator's
 * direct one.  Each simulated millisecond the world drives the simulated
 * C167's inputs and reads back its outputs (src/os/port/host/board/board.h):
 *
 *   IR distance      -> GP2D12 voltage with its noise (sim_ir_mv) -> A/D
 *   sonar            <- the stepper position the coils give, a ping when
 *                       INIT rises -> the echo's round trip on ECHO
 *   track motion     -> encoder edges on T5/T6
 *   H-bridge duties  -> the motor model -> track speeds (sim_drive_motors)
 *   mouse motion     -> PS/2 packets (the board's mouse)
 *   contacts         -> the bump switch pins
 *   radio model      <-> ASC0 bytes in the radio module's UART framing
 *
 * The firmware calls the AI's hooks itself: init at boot, step from its
 * main loop every 35 ms, command for each operator command it receives.
 * What the AI sends (nodes, status, text, beeps) reaches the firmware as
 * on the robot, and is also reported to the simulator's listener with the
 * true pose, so the session keeps the same records as for the direct API.
 *
 * The firmware is one instance per process, so there is at most one Hil.
 */
#ifndef HIL_H
#define HIL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "os/os.h"
#include "sim/run/radio.h"
#include "sim/sim.h"

/* The C167's ASC0 rate (os_serial.h's OS_SER_BAUD): the radio's UART legs. */
#define HIL_UART_BAUD 9600u

typedef struct Hil Hil;

/* Take over `sim` (sim_external), install the firmware's API, boot the
 * firmware with `hooks` (which may be NULL: a script drives the API) and
 * switch `radio` (may be NULL) to the robot's UART.  Returns NULL with a
 * message if a Hil already exists. */
Hil *hil_new(Sim *sim, Radio *radio, const RobotAi *ai, char *err, size_t errlen);
void hil_free(Hil *h);

/* One millisecond of firmware against the world as it stands: inputs
 * from the simulator, the tick, outputs to the tracks, bytes both ways.
 * The caller then steps the simulator. */
void hil_tick(Hil *h);

/* Hand an operator command to the application through the firmware. */
void hil_command(Hil *h, const RobotCommand *cmd);

/* Nothing of value waits in the firmware's link: every node acknowledged
 * and its transmit queue empty. */
bool hil_idle(const Hil *h);

typedef struct HilStats {
    uint32_t ai_steps;        /* hooks->step calls */
    uint32_t pings, echoes;   /* pings the firmware made, and those that echoed */
    uint16_t mouse_packets, mouse_overflows, mouse_frame_errors;
    int32_t mouse_x, mouse_y; /* the firmware's mouse counts since boot */
    uint16_t mv_timeouts;     /* blocking moves that timed out */
    uint16_t monitor;         /* every monitor flag raised since boot (OS_MON_F_*) */
    uint32_t nodes_sent, node_resends, nodes_refused; /* the firmware's link endpoint */
    uint32_t chip_errors;     /* the chip model's complaints (must be 0) */
} HilStats;

void hil_stats(const Hil *h, HilStats *st);

/* What the robot's LCD shows now: the firmware's framebuffer as last
 * flushed, 1024 bytes in os_lcd.h's layout (see draw_lcd). */
const uint8_t *hil_lcd(const Hil *h);

/* The LCD as a PNG, each pixel 2x2 (DRAW_LCD_W*2 x DRAW_LCD_H*2 pixels). */
#define HIL_LCD_SCALE 2
int hil_write_lcd_png(const Hil *h, const char *path, char *err, size_t errlen);

#endif
