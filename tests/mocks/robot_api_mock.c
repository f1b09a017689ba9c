/*
 * robot_api_mock.c - every function of robot_api.h, over a fake world a
 * test sets directly (robot_api_mock.h describes the fields and hooks).
 *
 * The test_ai_* suites link this file and libai.a and nothing else, so the
 * AI runs against a body whose every reading the test chose.  Getters
 * return the fields of `mock` (or, with a MOCK_SCRIPT_* hook on, values
 * queued with will_return); commands are recorded (and, with a
 * MOCK_CHECK_* hook on, checked against expect_value); SendNode and
 * SendStatus are logged in order.
 *
 * mock_world_step(ms) is a deliberately small kinematic model of the
 * API's promises, for suites that close a loop through the AI:
 *   - driving: speed factor s moves the robot s * 5 cm/s along its heading
 *     and rotation factor a turns it a * 10/9 deg/s counter-clockwise
 *     (times mock.rot_permille / 1000: tracks that slip turn less);
 *     both encoder counters count the distance (1 tick = 12 mm), the
 *     tracks are not told apart;
 *   - MVTurn(t): on the spot, mock.turn_rate ticks per track per step
 *     (left track back, right track forward for t > 0), 90 degrees per
 *     MOCK_TICKS90 ticks; MVIsBlocking() until done;
 *   - MVGoFowardT(s, t): as driving, until t ticks are counted;
 *   - the mouse counts mock.mouse_permille thousandths of the true motion
 *     (X: MOCK_MOUSE_CPCM counts a cm forward; Y: one count per
 *     MOCK_MOUSE_UDEG micro-degrees of turn, + counter-clockwise); the
 *     default 0 is a mouse that does not track;
 *   - a 3-point scan is busy for mock.scan_steps world steps, then
 *     SNRGet3PointDistance() gives mock.kinds.
 * IR readings are never computed here: a suite that wants them from
 * geometry computes them from mock.x_mm, y_mm, heading_deg.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "robot_api_mock.h"

Mock mock;

void mock_reset(void)
{
    memset(&mock, 0, sizeof mock);
    for (int i = 0; i < MOCK_IR_N; i++) mock.ir[i] = IR_NONE;
    mock.scan_steps = 3;
    mock.turn_rate = 1;
    mock.rot_permille = 1000;
}

static int16_t add16(int16_t v, int32_t d) { return (int16_t)(uint16_t)((uint32_t)(uint16_t)v + (uint32_t)d); }

/* Whole units out of an accumulator of fractions. */
static int32_t take(double *acc, double more)
{
    *acc += more;
    double whole = *acc >= 0 ? floor(*acc) : ceil(*acc);
    *acc -= whole;
    return (int32_t)whole;
}

static void mouse_turn(double deg)
{
    mock.mouse_y = add16(mock.mouse_y, take(&mock.my_frac, deg * 1e6 / MOCK_MOUSE_UDEG * mock.mouse_permille / 1000.0));
}

void mock_world_step(uint32_t ms)
{
    mock.now_ms += ms;
    if (mock.scan_left > 0 && --mock.scan_left == 0) mock.snr_blocking = false;
    if (mock.turn_left != 0) {
        int16_t n = mock.turn_left > 0 ? mock.turn_left : (int16_t)-mock.turn_left;
        if (n > mock.turn_rate) n = mock.turn_rate;
        int16_t sign = mock.turn_left > 0 ? 1 : -1;
        mock.tick1 = add16(mock.tick1, -sign * n);
        mock.tick2 = add16(mock.tick2, sign * n);
        double deg = sign * n * 90.0 / MOCK_TICKS90;
        mock.heading_deg += deg;
        mouse_turn(deg);
        mock.turn_left = (int16_t)(mock.turn_left - sign * n);
        if (mock.turn_left == 0) mock.mv_blocking = false;
        return;
    }
    if (mock.speed == 0 && mock.angle == 0) return;
    double s = ms / 1000.0;
    double d = mock.speed * MV_SPEED_CM_S * 10.0 * s; /* mm */
    double turn = mock.angle * 10.0 / 9.0 * s * mock.rot_permille / 1000; /* deg */
    double mid = (mock.heading_deg + turn / 2) * (3.14159265358979323846 / 180);
    mock.x_mm += d * cos(mid);
    mock.y_mm += d * sin(mid);
    mock.heading_deg += turn;
    int32_t ticks = take(&mock.enc_frac, d / SE_TICK_MM);
    mock.tick1 = add16(mock.tick1, ticks);
    mock.tick2 = add16(mock.tick2, ticks);
    mock.mouse_x = add16(mock.mouse_x, take(&mock.mx_frac, d / 10 * MOCK_MOUSE_CPCM * mock.mouse_permille / 1000.0));
    mouse_turn(turn);
    if (mock.go_left > 0) {
        mock.go_left = (int16_t)(mock.go_left - (ticks < 0 ? -ticks : ticks));
        if (mock.go_left <= 0) {
            mock.go_left = 0;
            mock.speed = mock.angle = 0;
            mock.mv_blocking = false;
        }
    }
}

const RobotNode *mock_node(uint16_t id)
{
    uint32_t n = mock.n_nodes < MOCK_NODES_MAX ? mock.n_nodes : MOCK_NODES_MAX;
    for (uint32_t i = n; i-- > 0;) {
        if (mock.nodes[i].id == id) return &mock.nodes[i];
    }
    return NULL;
}

RobotNode mock_new_node(uint16_t id, uint8_t type, int16_t x, int16_t y)
{
    RobotNode r;
    memset(&r, 0, sizeof r);
    r.id = id;
    r.type = type;
    r.x = x;
    r.y = y;
    r.loop = 1;
    r.parent = ROBOT_NODE_NONE;
    for (int d = 0; d < ROBOT_DIRS; d++) r.link[d] = ROBOT_NODE_NONE;
    return r;
}

uint32_t mock_status_count(uint8_t status)
{
    uint32_t n = mock.n_status < MOCK_STATUS_MAX ? mock.n_status : MOCK_STATUS_MAX, c = 0;
    for (uint32_t i = 0; i < n; i++) c += mock.status[i].status == status;
    return c;
}

MockStatus mock_last_status(void)
{
    MockStatus none = { ROBOT_STATUS_IDLE, 0 };
    uint32_t n = mock.n_status < MOCK_STATUS_MAX ? mock.n_status : MOCK_STATUS_MAX;
    return n ? mock.status[n - 1] : none;
}

/* ---- robot_api.h ------------------------------------------------------------ */

uint16_t KRNLGetTicks(void) { return (uint16_t)(mock.now_ms % 1000u); }
uint32_t KRNLGetTicksL(void)
{
    if (mock.script & MOCK_SCRIPT_TICKS) return mock_type(uint32_t);
    return mock.now_ms;
}

static void drive(int8_t speed, int8_t angle)
{
    mock.n_go++;
    mock.speed = speed > MV_SPEED_MAX ? MV_SPEED_MAX : speed < -MV_SPEED_MAX ? -MV_SPEED_MAX : speed;
    mock.angle = angle > MV_ANGLE_MAX ? MV_ANGLE_MAX : angle < -MV_ANGLE_MAX ? -MV_ANGLE_MAX : angle;
    mock.turn_left = mock.go_left = 0;
    mock.mv_blocking = false;
}

/* check_expected() takes the function's name from __func__, so each API
 * function checks its own parameters. */
void MVGoFoward(int8_t speed)
{
    int8_t angle = 0;
    if (mock.check & MOCK_CHECK_GO) {
        check_expected(speed);
        check_expected(angle);
    }
    drive(speed, angle);
}

void MVGoFowardWA(int8_t speed, int8_t angle)
{
    if (mock.check & MOCK_CHECK_GO) {
        check_expected(speed);
        check_expected(angle);
    }
    drive(speed, angle);
}

void MVGoFowardT(int8_t speed, int16_t ticks)
{
    drive(speed, 0);
    mock.go_ticks = ticks;
    mock.go_left = ticks > 0 ? ticks : 0;
    mock.mv_blocking = mock.go_left > 0;
}

void MVAllStop(void)
{
    mock.n_stop++;
    mock.speed = mock.angle = 0;
    mock.turn_left = mock.go_left = 0; /* the motors stop; the blocking flag stays (MVReset clears it) */
}

void MVTurn(int16_t ticks)
{
    if (mock.check & MOCK_CHECK_TURN) check_expected(ticks);
    mock.n_turn++;
    mock.last_turn = ticks;
    mock.speed = mock.angle = 0;
    mock.go_left = 0;
    mock.turn_left = ticks;
    mock.mv_blocking = ticks != 0;
}

bool MVIsBlocking(void) { return mock.mv_blocking; }

void MVReset(void)
{
    mock.n_reset++;
    mock.speed = mock.angle = 0;
    mock.turn_left = mock.go_left = 0;
    mock.mv_blocking = false;
}

/* An IR getter: the field, or a queued value when its script hook is on.
 * (mock() names the function by __func__, hence one body per getter.) */
#define IR_GETTER(name, which)                                                                                         \
    uint8_t name(void)                                                                                                 \
    {                                                                                                                  \
        if (mock.script & MOCK_SCRIPT_IR(which)) return mock_type(uint8_t);                                            \
        return mock.ir[which];                                                                                         \
    }
IR_GETTER(IRGetFrontD, MOCK_IR_FRONT)
IR_GETTER(IRGetRFrontD, MOCK_IR_RFRONT)
IR_GETTER(IRGetLFrontD, MOCK_IR_LFRONT)
IR_GETTER(IRGetLeftD, MOCK_IR_LEFT)
IR_GETTER(IRGetRightD, MOCK_IR_RIGHT)

uint8_t BMPGetByte(void) { return mock.bumps; }

int16_t SEGetTick1(void) { return mock.tick1; }
void SEResetTick1(void) { mock.tick1 = 0; }
int16_t SEGetTick2(void) { return mock.tick2; }
void SEResetTick2(void) { mock.tick2 = 0; }

bool SNRIsBlocking(void) { return mock.snr_blocking; }

/* Stops a scan; the kinds a test set are kept (a test sets them for the
 * scan it expects next). */
void SNRReset(void)
{
    mock.n_snr_reset++;
    mock.snr_blocking = false;
    mock.scan_left = 0;
}

void SNRSetFowardScan(void) { mock.n_snr_forward++; }

bool SNRGetFowardDistance(int16_t *distance)
{
    if (!mock.snr_valid) return false;
    *distance = mock.snr_cm;
    return true;
}

void SNRSet3PointScan(void)
{
    mock.n_scan++;
    mock.scan_left = mock.scan_steps;
    mock.snr_blocking = mock.scan_steps > 0;
}

void SNRGet3PointDistance(int16_t distance[3])
{
    for (int i = 0; i < 3; i++) distance[i] = mock.kinds[i];
}

int16_t MSGetX(void) { return mock.mouse_x; }
int16_t MSGetY(void) { return mock.mouse_y; }

void Beep(int16_t numofbeeps, int16_t duration)
{
    (void)numofbeeps;
    (void)duration;
    mock.n_beep++;
}

void SendNode(const RobotNode *node)
{
    if (mock.n_nodes < MOCK_NODES_MAX) mock.nodes[mock.n_nodes] = *node;
    mock.n_nodes++;
}

void SendStatus(uint8_t status, uint16_t arg)
{
    if (mock.check & MOCK_CHECK_STATUS) {
        check_expected(status);
        check_expected(arg);
    }
    if (mock.n_status < MOCK_STATUS_MAX) {
        mock.status[mock.n_status].status = status;
        mock.status[mock.n_status].arg = arg;
    }
    mock.n_status++;
}

void SendText(const char *text)
{
    (void)text;
    mock.n_text++;
}

void SendValue(const char *key, int32_t value)
{
    (void)key;
    (void)value;
    mock.n_value++;
}
