/*
 * os_api.c - robot_api.h implemented by the firmware.
 *
 * One source for both places the firmware runs.  On the C167 these are
 * the API functions themselves, under their own names.  On the host the
 * API names belong to the dispatcher in src/api/host/robot_platform.c, so
 * os_api.h renames every function to os_<name> first; the host board
 * (src/os/port/host/board/board_api.c) adapts them to a RobotPlatform.
 */
#include "os/os_api.h" /* first: the API takes its firmware names before robot_api.h is read */

#include "os/os_bump.h"
#include "os/os_enc.h"
#include "os/os_ir.h"
#include "os/os_krnl.h"
#include "os/os_link.h"
#include "os/os_monitor.h"
#include "os/os_mouse.h"
#include "os/os_move.h"
#include "os/os_piezo.h"
#include "os/os_sonar.h"

uint16_t KRNLGetTicks(void) { return os_krnl_ms(); }
uint32_t KRNLGetTicksL(void) { return os_krnl_ticks(); }

void MVGoFoward(int8_t speed) { os_mv_go(speed, 0); }
void MVGoFowardWA(int8_t speed, int8_t angle) { os_mv_go(speed, angle); }
void MVGoFowardT(int8_t speed, int16_t ticks) { os_mv_go_ticks(speed, ticks); }
void MVAllStop(void) { os_mv_all_stop(); }
void MVTurn(int16_t ticks) { os_mv_turn(ticks); }
bool MVIsBlocking(void) { return os_mv_blocking(); }
void MVReset(void) { os_mv_reset(); }

/* The IR channels are wired in the API's order (os_pins.h). */
uint8_t IRGetFrontD(void) { return os_ir_cm(0); }
uint8_t IRGetRFrontD(void) { return os_ir_cm(1); }
uint8_t IRGetLFrontD(void) { return os_ir_cm(2); }
uint8_t IRGetLeftD(void) { return os_ir_cm(3); }
uint8_t IRGetRightD(void) { return os_ir_cm(4); }

uint8_t BMPGetByte(void) { return os_bump_byte(); }

int16_t SEGetTick1(void) { return os_enc_get(1); }
void SEResetTick1(void) { os_enc_reset(1); }
int16_t SEGetTick2(void) { return os_enc_get(2); }
void SEResetTick2(void) { os_enc_reset(2); }

bool SNRIsBlocking(void) { return os_snr_blocking(); }
void SNRReset(void) { os_snr_reset(); }
void SNRSetFowardScan(void) { os_snr_forward(); }
bool SNRGetFowardDistance(int16_t *distance) { return os_snr_distance(distance); }
void SNRSet3PointScan(void) { os_snr_3point(); }
void SNRGet3PointDistance(int16_t distance[3]) { os_snr_kinds(distance); }

void Beep(int16_t numofbeeps, int16_t duration) { os_piezo_beep(numofbeeps, duration); }

int16_t MSGetX(void) { return (int16_t)(uint16_t)(uint32_t)os_mouse_x(); }
int16_t MSGetY(void) { return (int16_t)(uint16_t)(uint32_t)os_mouse_y(); }

void SendNode(const RobotNode *node) { os_link_send_node(node); }
void SendStatus(uint8_t status, uint16_t arg) { os_mon_set_ai_status(status, arg); }
void SendText(const char *text) { os_link_send_text(text); }
void SendValue(const char *key, int32_t value) { os_link_send_value(key, value); }
