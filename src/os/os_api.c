/*
 * os_api.c - robot_api.h implemented by the firmware.
 *
 * One source for both places the firmware runs.  On the C167 these are
 * the API functions themselves, under their own names.  On the host the
 * API names belong to the dispatcher in src/api/host/robot_platform.c, so
 * the macros below rename every function to os_<name> before robot_api.h
 * is read (which also declares them under the new names), and the
 * os_platform table at the end adapts them to RobotPlatform.
 */
#if !defined(OS_PORT_C167) && !defined(NAVBOT_PORTCHECK)
#define OS_API_HOST 1
#define KRNLGetTicks os_KRNLGetTicks
#define KRNLGetTicksL os_KRNLGetTicksL
#define MVGoFoward os_MVGoFoward
#define MVGoFowardWA os_MVGoFowardWA
#define MVGoFowardT os_MVGoFowardT
#define MVAllStop os_MVAllStop
#define MVTurn os_MVTurn
#define MVIsBlocking os_MVIsBlocking
#define MVReset os_MVReset
#define IRGetFrontD os_IRGetFrontD
#define IRGetRFrontD os_IRGetRFrontD
#define IRGetLFrontD os_IRGetLFrontD
#define IRGetLeftD os_IRGetLeftD
#define IRGetRightD os_IRGetRightD
#define BMPGetByte os_BMPGetByte
#define SEGetTick1 os_SEGetTick1
#define SEResetTick1 os_SEResetTick1
#define SEGetTick2 os_SEGetTick2
#define SEResetTick2 os_SEResetTick2
#define SNRIsBlocking os_SNRIsBlocking
#define SNRReset os_SNRReset
#define SNRSetFowardScan os_SNRSetFowardScan
#define SNRGetFowardDistance os_SNRGetFowardDistance
#define SNRSet3PointScan os_SNRSet3PointScan
#define SNRGet3PointDistance os_SNRGet3PointDistance
#define Beep os_Beep
#define SendNode os_SendNode
#define SendStatus os_SendStatus
#define SendText os_SendText
#define MSGetX os_MSGetX
#define MSGetY os_MSGetY
#endif

#include "robot_api.h" /* first: no other header may declare the API before the renames */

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

#ifdef OS_API_HOST
#include "api/host/robot_platform.h"
#include "os/port/host/os_board.h"

static uint32_t plat_ticks(void *ctx) { (void)ctx; return os_KRNLGetTicksL(); }
static void plat_go(void *ctx, int8_t s, int8_t a) { (void)ctx; os_MVGoFowardWA(s, a); }
static void plat_go_ticks(void *ctx, int8_t s, int16_t t) { (void)ctx; os_MVGoFowardT(s, t); }
static void plat_all_stop(void *ctx) { (void)ctx; os_MVAllStop(); }
static void plat_turn(void *ctx, int16_t t) { (void)ctx; os_MVTurn(t); }
static bool plat_mv_blocking(void *ctx) { (void)ctx; return os_MVIsBlocking(); }
static void plat_mv_reset(void *ctx) { (void)ctx; os_MVReset(); }
static uint8_t plat_ir(void *ctx, int which) { (void)ctx; return os_ir_cm((uint8_t)which); }
static uint8_t plat_bumps(void *ctx) { (void)ctx; return os_BMPGetByte(); }
static int16_t plat_se_get(void *ctx, int c) { (void)ctx; return c == 1 ? os_SEGetTick1() : os_SEGetTick2(); }
static void plat_se_reset(void *ctx, int c)
{
    (void)ctx;
    if (c == 1) {
        os_SEResetTick1();
    } else {
        os_SEResetTick2();
    }
}
static bool plat_snr_blocking(void *ctx) { (void)ctx; return os_SNRIsBlocking(); }
static void plat_snr_reset(void *ctx) { (void)ctx; os_SNRReset(); }
static void plat_snr_forward(void *ctx) { (void)ctx; os_SNRSetFowardScan(); }
static bool plat_snr_distance(void *ctx, int16_t *d) { (void)ctx; return os_SNRGetFowardDistance(d); }
static void plat_snr_3point(void *ctx) { (void)ctx; os_SNRSet3PointScan(); }
static void plat_snr_kinds(void *ctx, int16_t k[3]) { (void)ctx; os_SNRGet3PointDistance(k); }
static void plat_beep(void *ctx, int16_t n, int16_t d) { (void)ctx; os_Beep(n, d); }
static void plat_send_node(void *ctx, const RobotNode *n) { (void)ctx; os_SendNode(n); }
static void plat_send_status(void *ctx, uint8_t s, uint16_t a) { (void)ctx; os_SendStatus(s, a); }
static void plat_send_text(void *ctx, const char *t) { (void)ctx; os_SendText(t); }
static int16_t plat_mouse(void *ctx, int axis) { (void)ctx; return axis == 0 ? os_MSGetX() : os_MSGetY(); }

const RobotPlatform os_platform = {
    .ctx = 0,
    .ticks = plat_ticks,
    .go = plat_go,
    .go_ticks = plat_go_ticks,
    .all_stop = plat_all_stop,
    .turn = plat_turn,
    .mv_blocking = plat_mv_blocking,
    .mv_reset = plat_mv_reset,
    .ir = plat_ir,
    .bumps = plat_bumps,
    .se_get = plat_se_get,
    .se_reset = plat_se_reset,
    .snr_blocking = plat_snr_blocking,
    .snr_reset = plat_snr_reset,
    .snr_forward = plat_snr_forward,
    .snr_distance = plat_snr_distance,
    .snr_3point = plat_snr_3point,
    .snr_kinds = plat_snr_kinds,
    .beep = plat_beep,
    .send_node = plat_send_node,
    .send_status = plat_send_status,
    .send_text = plat_send_text,
    .mouse = plat_mouse,
};
#endif /* OS_API_HOST */
