/*
 * board_devices.h - models of the devices on the robot's board that talk to
 * the chip in protocol rather than in levels: the PS/2 mouse and the
 * Polaroid ranging module with its stepper.  Used by board.c only.
 * Time is counted in board steps of C167_HOST_STEP_CLOCKS (10 us).
 */
#ifndef BOARD_DEVICES_H
#define BOARD_DEVICES_H

#include <stdbool.h>
#include <stdint.h>

/* PS/2 mouse (device side of the protocol). */
void board_mouse_reset(void);
/* One 10 us step, given what the host pulls low; afterwards the device's
 * own drive is in board_mouse_clk_low()/board_mouse_dat_low(). */
void board_mouse_step(bool host_clk_low, bool host_dat_low, bool present);
bool board_mouse_clk_low(void);
bool board_mouse_dat_low(void);
/* Once per millisecond: motion from the world; reports every 10 ms. */
void board_mouse_ms(int16_t dx, int16_t dy, uint8_t buttons);
/* (board_mouse_commands, _reporting and _corrupt: board.h) */

/* Ranging module: INIT and BINH levels at the start of a step, the echo
 * delay the world offers; returns true when ECHO rose during the step,
 * with the offset in clocks into the step in *offset. */
void board_sonar_reset(void);
bool board_sonar_step(bool init, bool binh, uint32_t echo_us, uint32_t *offset);
bool board_sonar_echo(void);
uint32_t board_sonar_pings(void);
/* Stepper: the coil pattern on P2.4..P2.7 (bit 0 = coil A). */
void board_sonar_coils(uint8_t coils);
int16_t board_sonar_steps(void);

#endif /* BOARD_DEVICES_H */
