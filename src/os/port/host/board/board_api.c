/*
 * board_api.c - the firmware's robot_api.h as a RobotPlatform.
 *
 * On the host the simulator's body and the firmware's share one process,
 * so the firmware's API functions carry os_ names (os/os_api.h) and reach
 * an AI only through the dispatcher of src/api/host/robot_platform.c.
 * This table adapts them; hardware-in-the-loop (src/sim/run/hil.c) hands
 * it to the dispatcher, or wraps a few entries to watch what the AI sends.
 */
#include "os/os_api.h" /* first: the firmware's names for the API */

#include "api/host/robot_platform.h"
#include "os/os_ir.h"
#include "os/port/host/board/board.h"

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
static void plat_send_value(void *ctx, const char *k, int32_t v) { (void)ctx; os_SendValue(k, v); }
static int16_t plat_mouse(void *ctx, int axis) { (void)ctx; return axis == 0 ? os_MSGetX() : os_MSGetY(); }

static const RobotPlatform platform = {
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
    .send_value = plat_send_value,
    .mouse = plat_mouse,
};

const RobotPlatform *board_platform(void) { return &platform; }
