/*
 * os_link.c - ASC0 bytes to link packets and back.
 *
 * Packets are answered from a 1 ms kernel block, at interrupt level: the
 * one exception the thesis makes to "processing in the main loop"
 * (3.4.1), so that the master hears its answer in time however long an
 * AI step takes.  Everything the main loop does to the endpoint (sending
 * nodes, texts and telemetry, taking commands) is therefore done with
 * interrupts masked; each such call is short and bounded.
 */
#include "os/os_link.h"

#include "os/os.h"
#include "os/os_bump.h"
#include "os/os_enc.h"
#include "os/os_ir.h"
#include "os/os_krnl.h"
#include "os/os_monitor.h"
#include "os/os_odo.h"
#include "os/port/os_port.h"
#include "os/os_serial.h"
#include "os/os_sonar.h"

static struct {
    LinkRobot robot;
    LinkUart uart;
    RobotNode backlog[OS_LINK_BACKLOG]; /* a ring, oldest at head */
    uint16_t back_head, back_count;
    uint32_t last_rx;
    uint32_t last_telemetry;
    uint32_t last_odo;
} lk;

static void link_tick(void);

void os_link_init(void)
{
    link_robot_init(&lk.robot, 0);
    link_uart_init(&lk.uart);
    lk.back_head = 0;
    lk.back_count = 0;
    lk.last_rx = 0;
    lk.last_telemetry = 0;
    lk.last_odo = 0;
    os_odo_init();
    os_krnl_add(link_tick, 1, 1);
}

const LinkRobot *os_link_robot(void) { return &lk.robot; }
const LinkUartStats *os_link_uart_stats(void) { return &lk.uart.stats; }

static RobotNode *back_at(uint16_t i)
{
    return &lk.backlog[(uint16_t)((lk.back_head + i) % OS_LINK_BACKLOG)];
}

static bool table_room(void) { return link_robot_nodes_pending(&lk.robot) < LINK_NODE_SLOTS; }

void os_link_send_node(const RobotNode *node)
{
    uint16_t irq;
    uint16_t i;
    OS_IRQ_SAVE(irq);
    for (i = 0; i < lk.back_count; i++) {
        if (back_at(i)->id == node->id) { /* still waiting: the newer version waits instead */
            *back_at(i) = *node;
            OS_IRQ_RESTORE(irq);
            return;
        }
    }
    if (link_robot_node_pending(&lk.robot, node->id) || (lk.back_count == 0 && table_room()) ||
        lk.back_count == OS_LINK_BACKLOG) {
        /* into the table (refused, and reported, only with the backlog full) */
        (void)link_robot_send_node(&lk.robot, node);
    } else {
        *back_at(lk.back_count) = *node;
        lk.back_count++;
    }
    OS_IRQ_RESTORE(irq);
}

uint16_t os_link_backlog(void) { return lk.back_count; }

void os_link_node_counts(uint32_t *sent, uint16_t *waiting)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq); /* a 32-bit count is two words on the C167 */
    *sent = lk.robot.stats.nodes_sent;
    *waiting = (uint16_t)(link_robot_nodes_pending(&lk.robot) + lk.back_count);
    OS_IRQ_RESTORE(irq);
}

/* Main loop: waiting nodes into the slots acknowledgements have freed. */
static void link_drain(void)
{
    uint16_t irq;
    bool more = true;
    while (more) {
        OS_IRQ_SAVE(irq);
        more = lk.back_count > 0u && table_room();
        if (more) {
            (void)link_robot_send_node(&lk.robot, back_at(0));
            lk.back_head = (uint16_t)((lk.back_head + 1u) % OS_LINK_BACKLOG);
            lk.back_count--;
        }
        OS_IRQ_RESTORE(irq);
    }
}

void os_link_send_text(const char *text)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    (void)link_robot_send_text(&lk.robot, text);
    OS_IRQ_RESTORE(irq);
}

void os_link_send_value(const char *key, int32_t value)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    (void)link_robot_send_value(&lk.robot, key, value);
    OS_IRQ_RESTORE(irq);
}

/* One packet from the master: answer it, in one UART frame. */
static void link_answer(const uint8_t *pkt, size_t len, uint32_t now)
{
    uint8_t out[LINK_PACKET_MAX];
    uint8_t frame[LINK_UART_FRAME_MAX];
    size_t n = link_robot_packet(&lk.robot, now, pkt, len, out);
    size_t f;
    if (n == 0u) return; /* corrupt header: the master will repeat */
    f = link_uart_encode(out, n, frame);
    /* a full transmit queue loses the answer; the master repeats and the
     * endpoint answers again from its cache */
    if (f != 0u) (void)os_ser_write(frame, (uint16_t)f);
}

static void link_receive(uint32_t now)
{
    uint8_t pkt[LINK_PACKET_MAX];
    uint8_t b;
    size_t n;
    uint32_t errors = lk.uart.stats.errors;
    bool any = false;
    while (os_ser_read(&b)) {
        any = true;
        link_uart_put(&lk.uart, b);
        while ((n = link_uart_pop(&lk.uart, pkt)) != 0u) link_answer(pkt, n, now);
    }
    if (any) {
        lk.last_rx = now;
    } else if (now - lk.last_rx >= OS_LINK_IDLE_MS && lk.uart.len != 0u) {
        while ((n = link_uart_idle(&lk.uart, pkt)) != 0u) link_answer(pkt, n, now);
    }
    if (lk.uart.stats.errors != errors) os_mon_flag(OS_MON_F_LINK_ERROR);
}

static int8_t link_temp(int16_t dc)
{
    int16_t c;
    if (dc == -32768) return INT8_MIN; /* not measured yet */
    c = (int16_t)(dc / 10);
    return (int8_t)(c > 127 ? 127 : (c < -127 ? -127 : c));
}

static uint16_t link_flags(uint16_t f, uint8_t hb)
{
    uint16_t o = 0;
    if (f & OS_MON_F_TXQ_FLUSHED) o |= LINK_SF_TXQ_FLUSHED;
    if (f & OS_MON_F_RXQ_FLUSHED) o |= LINK_SF_RXQ_FLUSHED;
    if ((f & OS_MON_F_HB_FAULT) || hb != 0u) o |= LINK_SF_HBRIDGE;
    if (f & (OS_MON_F_FAN_ON | OS_MON_F_OVERHEAT)) o |= LINK_SF_TEMP_HIGH;
    if (f & OS_MON_F_MAIN_STALL) o |= LINK_SF_AI_OVERRUN;
    if (f & OS_MON_F_ADC_STALL) o |= LINK_SF_ADC;
    if (f & OS_MON_F_SONAR_STALL) o |= LINK_SF_SONAR;
    if (f & OS_MON_F_MV_TIMEOUT) o |= OS_LINK_SF_MV_TIMEOUT;
    if (f & OS_MON_F_MOUSE_FAIL) o |= OS_LINK_SF_MOUSE;
    if (f & OS_MON_F_SER_OVERRUN) o |= OS_LINK_SF_OVERRUN;
    if (f & OS_MON_F_LINK_ERROR) o |= OS_LINK_SF_BAD_PACKET;
    return o;
}

static void link_status(void)
{
    OsMonStatus m;
    LinkStatus s;
    uint16_t irq;
    os_mon_status_take(&m);
    s.flags = link_flags(m.flags, m.hb_faults);
    s.txq = 0; /* the endpoint fills in its own queue level */
    s.rxq = (uint8_t)((uint32_t)m.rxq * 100u / OS_SER_RXQ);
    s.hbridge = (uint8_t)(((m.hb_faults & 1u) ? LINK_HB_LEFT : 0u) | ((m.hb_faults & 2u) ? LINK_HB_RIGHT : 0u));
    s.temp = link_temp(m.temp_dc);
    s.ai_status = m.ai_status;
    s.ai_arg = m.ai_arg;
    s.ticks = m.ticks;
    OS_IRQ_SAVE(irq);
    link_robot_send_status(&lk.robot, &s);
    OS_IRQ_RESTORE(irq);
}

static void link_telemetry(void)
{
    LinkSensors s;
    LinkPose p;
    uint16_t irq;
    int16_t kinds[3];
    int16_t d = 0;
    uint8_t i;
    for (i = 0; i < 5u; i++) s.ir[i] = os_ir_cm(i);
    s.sonar = os_snr_distance(&d) ? (uint16_t)d : 0u;
    s.bumps = os_bump_byte();
    os_snr_kinds(kinds);
    s.kinds = link_kinds_pack(kinds);
    p.x = os_odo_x_cm();
    p.y = os_odo_y_cm();
    p.heading = os_odo_heading10();
    p.enc1 = os_enc_get(1);
    p.enc2 = os_enc_get(2);
    OS_IRQ_SAVE(irq);
    link_robot_send_sensors(&lk.robot, &s);
    link_robot_send_pose(&lk.robot, &p);
    OS_IRQ_RESTORE(irq);
}

/* Kernel block, every tick: received bytes -> packets -> answers.  The
 * endpoint's own queue is watched here too, as the monitor watches the
 * others: one that backs up is flushed, and the endpoint reports it with
 * LINK_SF_TXQ_FLUSHED. */
static void link_tick(void)
{
    link_receive(os_krnl_ticks());
    if (link_robot_txq_level(&lk.robot) > OS_LINK_FLUSH_PERCENT) {
        link_robot_flush(&lk.robot);
        os_mon_flag(OS_MON_F_TXQ_FLUSHED);
    }
}

static bool link_take_command(RobotCommand *cmd)
{
    uint16_t irq;
    bool got;
    OS_IRQ_SAVE(irq);
    got = link_robot_command(&lk.robot, cmd);
    OS_IRQ_RESTORE(irq);
    return got;
}

void os_link_process(void)
{
    uint32_t now = os_krnl_ticks();
    RobotCommand cmd;
    link_drain();
    while (link_take_command(&cmd)) os_main_command(&cmd);
    if (os_mon_status_due()) link_status();
    if (now - lk.last_odo >= OS_ODO_PERIOD_MS) {
        lk.last_odo = now;
        os_odo_update();
    }
    if (now - lk.last_telemetry >= OS_LINK_TELEMETRY_MS) {
        lk.last_telemetry = now;
        link_telemetry();
    }
}
