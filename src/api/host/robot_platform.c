/*
 * robot_platform.c - the host's definitions of the robot API functions.
 *
 * Each function forwards to the installed RobotPlatform (see
 * robot_platform.h for why the indirection exists).  With no body, or with
 * an entry missing, a call does nothing and returns the API's "nothing"
 * value, so an AI can never crash the host through a half-built body.
 */
#include "api/host/robot_platform.h"

#include <stddef.h>

static const RobotPlatform *current;

const RobotPlatform *robot_platform_set(const RobotPlatform *p)
{
    const RobotPlatform *old = current;
    current = p;
    return old;
}

const RobotPlatform *robot_platform_get(void) { return current; }

#define HAS(fn) (current != NULL && current->fn != NULL)
#define CTX (current->ctx)

uint16_t KRNLGetTicks(void) { return HAS(ticks) ? (uint16_t)(current->ticks(CTX) % 1000u) : 0; }
uint32_t KRNLGetTicksL(void) { return HAS(ticks) ? current->ticks(CTX) : 0; }

void MVGoFoward(int8_t speed) { if (HAS(go)) current->go(CTX, speed, 0); }
void MVGoFowardWA(int8_t speed, int8_t angle) { if (HAS(go)) current->go(CTX, speed, angle); }
void MVGoFowardT(int8_t speed, int16_t ticks) { if (HAS(go_ticks)) current->go_ticks(CTX, speed, ticks); }
void MVAllStop(void) { if (HAS(all_stop)) current->all_stop(CTX); }
void MVTurn(int16_t ticks) { if (HAS(turn)) current->turn(CTX, ticks); }
bool MVIsBlocking(void) { return HAS(mv_blocking) ? current->mv_blocking(CTX) : false; }
void MVReset(void) { if (HAS(mv_reset)) current->mv_reset(CTX); }

static uint8_t ir(int which) { return HAS(ir) ? current->ir(CTX, which) : IR_NONE; }
uint8_t IRGetFrontD(void) { return ir(RP_IR_FRONT); }
uint8_t IRGetRFrontD(void) { return ir(RP_IR_RFRONT); }
uint8_t IRGetLFrontD(void) { return ir(RP_IR_LFRONT); }
uint8_t IRGetLeftD(void) { return ir(RP_IR_LEFT); }
uint8_t IRGetRightD(void) { return ir(RP_IR_RIGHT); }

uint8_t BMPGetByte(void) { return HAS(bumps) ? current->bumps(CTX) : 0; }

int16_t SEGetTick1(void) { return HAS(se_get) ? current->se_get(CTX, 1) : 0; }
void SEResetTick1(void) { if (HAS(se_reset)) current->se_reset(CTX, 1); }
int16_t SEGetTick2(void) { return HAS(se_get) ? current->se_get(CTX, 2) : 0; }
void SEResetTick2(void) { if (HAS(se_reset)) current->se_reset(CTX, 2); }

bool SNRIsBlocking(void) { return HAS(snr_blocking) ? current->snr_blocking(CTX) : false; }
void SNRReset(void) { if (HAS(snr_reset)) current->snr_reset(CTX); }
void SNRSetFowardScan(void) { if (HAS(snr_forward)) current->snr_forward(CTX); }
bool SNRGetFowardDistance(int16_t *distance)
{
    return HAS(snr_distance) ? current->snr_distance(CTX, distance) : false;
}
void SNRSet3PointScan(void) { if (HAS(snr_3point)) current->snr_3point(CTX); }
void SNRGet3PointDistance(int16_t distance[3])
{
    if (HAS(snr_kinds)) {
        current->snr_kinds(CTX, distance);
    } else {
        distance[0] = distance[1] = distance[2] = SNR_NONE;
    }
}

int16_t MSGetX(void) { return HAS(mouse) ? current->mouse(CTX, 0) : 0; }
int16_t MSGetY(void) { return HAS(mouse) ? current->mouse(CTX, 1) : 0; }

void Beep(int16_t numofbeeps, int16_t duration)
{
    if (HAS(beep)) current->beep(CTX, numofbeeps, duration);
}
void SendNode(const RobotNode *node) { if (HAS(send_node)) current->send_node(CTX, node); }
void SendStatus(uint8_t status, uint16_t arg) { if (HAS(send_status)) current->send_status(CTX, status, arg); }
void SendText(const char *text) { if (HAS(send_text)) current->send_text(CTX, text); }
void SendValue(const char *key, int32_t value) { if (HAS(send_value)) current->send_value(CTX, key, value); }
