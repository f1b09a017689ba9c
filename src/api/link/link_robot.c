/*
 * link_robot.c - the robot's end of the link: answer every master packet
 * with exactly one packet, deliver nodes reliably, queue commands.
 *
 * The robot never speaks first (the radio is half-duplex and the PC is the
 * master, thesis 3.4.2.3), so all sending happens inside
 * link_robot_packet(): the answer is cut from a byte queue of framed
 * messages.  That queue is filled late, just before an answer is cut, and
 * only up to one packet ahead: status, pose and sensors are kept as latest
 * values and nodes in a table, so what goes out is always the freshest
 * state and a slow link never builds a backlog of stale telemetry.  Only
 * debug texts are queued as they come, since each one matters.
 *
 * Reliability: each SendNode gets a version number; the node stays in the
 * table until an ACK names its id and that version, and is framed again
 * whenever resend_ms passes without one.  A newer SendNode of the same id
 * replaces the pending version in place, so the monitor ends with the
 * latest.  A repeated packet (same sequence number as the one just
 * answered: our answer was lost) is answered from the cache and its data
 * not read again, so commands are not doubled by packet repeats; a
 * command repeated by the master (our CMDACK was lost) is recognised by
 * its bytes and only acknowledged again.
 */
#include "api/link/link.h"

#include <string.h>

#include "api/link/link_queue.h"

enum { SLOT_FREE, SLOT_DUE, SLOT_SENT };

void link_robot_init(LinkRobot *r, uint32_t resend_ms)
{
    memset(r, 0, sizeof *r);
    r->resend_ms = resend_ms ? resend_ms : LINK_RESEND_MS;
    r->last_seq = -1;
    r->flags = LINK_SF_RESET;
    link_dec_init(&r->dec);
}

/* ------------------------------------------------------------------------ */
/* Sending                                                                   */

static int queue_msg(LinkRobot *r, const LinkMsg *m)
{
    uint8_t frame[LINK_FRAME_MAX];
    int n = link_encode(m, frame, sizeof frame);
    if (n < 0) return n;
    if (lq_push(r->txq, LINK_TXQ_SIZE, r->txq_head, &r->txq_count, frame, (size_t)n) != 0)
        return LINK_ESPACE;
    return LINK_OK;
}

int link_robot_send_node(LinkRobot *r, const RobotNode *node)
{
    if (!link_node_valid(node)) return LINK_ERANGE;
    LinkNodeSlot *slot = NULL;
    for (int i = 0; i < LINK_NODE_SLOTS; i++) {
        LinkNodeSlot *s = &r->nodes[i];
        if (s->state != SLOT_FREE && s->node.id == node->id) {
            slot = s;
            r->stats.nodes_replaced++;
            break;
        }
        if (s->state == SLOT_FREE && slot == NULL) slot = s;
    }
    if (slot == NULL) {
        r->stats.nodes_refused++;
        r->flags |= LINK_SF_NODES_FULL;
        return LINK_ESPACE;
    }
    if (slot->state == SLOT_FREE) slot->order = r->node_order++;
    slot->node = *node;
    slot->ver = ++r->node_ver;
    slot->state = SLOT_DUE;
    return LINK_OK;
}

void link_robot_send_status(LinkRobot *r, const LinkStatus *st)
{
    r->status = *st;
    r->status_due = true;
}

void link_robot_send_pose(LinkRobot *r, const LinkPose *pose)
{
    r->pose = *pose;
    r->pose_due = true;
}

void link_robot_send_sensors(LinkRobot *r, const LinkSensors *s)
{
    r->sensors = *s;
    r->sensors_due = true;
}

int link_robot_send_text(LinkRobot *r, const char *text)
{
    LinkMsg m;
    m.type = LINK_MSG_TEXT;
    size_t n = 0;
    while (n < LINK_TEXT_MAX && text[n] != '\0') n++;
    memcpy(m.u.text.text, text, n);
    m.u.text.text[n] = '\0';
    m.u.text.len = (uint8_t)n;
    int rc = queue_msg(r, &m);
    if (rc == LINK_ESPACE) {
        r->stats.dropped++;
        r->flags |= LINK_SF_TXQ_OVERFLOW;
    }
    return rc;
}

int link_robot_send_value(LinkRobot *r, const char *key, int32_t value)
{
    LinkMsg m;
    size_t n = 0;
    m.type = LINK_MSG_VALUE;
    while (n < ROBOT_VALUE_KEY_MAX && key[n] != '\0') n++;
    memcpy(m.u.value.key, key, n);
    m.u.value.key[n] = '\0';
    m.u.value.value = value;
    if (!link_value_key_valid(m.u.value.key)) return LINK_ERANGE;
    int rc = queue_msg(r, &m);
    if (rc == LINK_ESPACE) {
        r->stats.dropped++;
        r->flags |= LINK_SF_TXQ_OVERFLOW;
    }
    return rc;
}

uint8_t link_robot_txq_level(const LinkRobot *r)
{
    return (uint8_t)(((uint32_t)r->txq_count * 100u) / LINK_TXQ_SIZE);
}

bool link_robot_node_pending(const LinkRobot *r, uint16_t id)
{
    for (int i = 0; i < LINK_NODE_SLOTS; i++)
        if (r->nodes[i].state != SLOT_FREE && r->nodes[i].node.id == id) return true;
    return false;
}

uint16_t link_robot_nodes_pending(const LinkRobot *r)
{
    uint16_t n = 0;
    for (int i = 0; i < LINK_NODE_SLOTS; i++)
        if (r->nodes[i].state != SLOT_FREE) n++;
    return n;
}

void link_robot_flush(LinkRobot *r)
{
    r->txq_head = r->txq_count = 0;
    r->flags |= LINK_SF_TXQ_FLUSHED;
}

/* The node to frame next: never sent, or unacknowledged for resend_ms;
 * the longest-waiting first. */
static LinkNodeSlot *due_node(LinkRobot *r, uint32_t now_ms)
{
    LinkNodeSlot *best = NULL;
    for (int i = 0; i < LINK_NODE_SLOTS; i++) {
        LinkNodeSlot *s = &r->nodes[i];
        bool due = s->state == SLOT_DUE ||
                   (s->state == SLOT_SENT && (uint32_t)(now_ms - s->sent_ms) >= r->resend_ms);
        if (due && (best == NULL || (int16_t)(s->order - best->order) < 0)) best = s;
    }
    return best;
}

/* Frame one pending item into the queue; false when nothing (that fits)
 * is pending.  Order: command acks (the master is waiting on them), nodes
 * (the map), then status, pose and sensors. */
static bool refill_one(LinkRobot *r, uint32_t now_ms)
{
    LinkMsg m;
    if (r->cmdack_due) {
        m.type = LINK_MSG_CMDACK;
        m.u.cmdack = r->cmdack_seq;
        if (queue_msg(r, &m) != LINK_OK) return false;
        r->cmdack_due = false;
        return true;
    }
    LinkNodeSlot *s = due_node(r, now_ms);
    if (s != NULL) {
        m.type = LINK_MSG_NODE;
        m.u.node.ver = s->ver;
        m.u.node.node = s->node;
        if (queue_msg(r, &m) != LINK_OK) return false;
        if (s->state == SLOT_SENT) {
            r->stats.node_resends++;
            s->order = r->node_order++;
        } else {
            r->stats.nodes_sent++;
        }
        s->state = SLOT_SENT;
        s->sent_ms = now_ms;
        return true;
    }
    if (r->status_due) {
        m.type = LINK_MSG_STATUS;
        m.u.status = r->status;
        m.u.status.flags |= r->flags;
        m.u.status.txq = link_robot_txq_level(r);
        if (queue_msg(r, &m) != LINK_OK) return false;
        r->flags = 0;
        r->status_due = false;
        return true;
    }
    if (r->pose_due) {
        m.type = LINK_MSG_POSE;
        m.u.pose = r->pose;
        if (queue_msg(r, &m) != LINK_OK) return false;
        r->pose_due = false;
        return true;
    }
    if (r->sensors_due) {
        m.type = LINK_MSG_SENSORS;
        m.u.sensors = r->sensors;
        if (queue_msg(r, &m) != LINK_OK) return false;
        r->sensors_due = false;
        return true;
    }
    return false;
}

/* ------------------------------------------------------------------------ */
/* Receiving                                                                 */

bool link_robot_command(LinkRobot *r, RobotCommand *cmd)
{
    if (r->cmdq_count == 0) return false;
    *cmd = r->cmdq[r->cmdq_head];
    r->cmdq_head = (uint8_t)((r->cmdq_head + 1u) % LINK_CMDQ_SIZE);
    r->cmdq_count--;
    return true;
}

static void on_command(LinkRobot *r, const LinkMsg *m, const uint8_t *wire)
{
    if (r->have_cmd && memcmp(wire, r->last_cmd, LINK_LEN_COMMAND) == 0) {
        r->stats.command_repeats++;
    } else {
        /* No room: stay silent, the master will repeat it. */
        if (r->cmdq_count >= LINK_CMDQ_SIZE) return;
        r->cmdq[(r->cmdq_head + r->cmdq_count) % LINK_CMDQ_SIZE] = m->u.command.cmd;
        r->cmdq_count++;
        memcpy(r->last_cmd, wire, LINK_LEN_COMMAND);
        r->have_cmd = true;
        r->stats.commands++;
    }
    r->cmdack_due = true;
    r->cmdack_seq = m->u.command.seq;
}

static void on_ack(LinkRobot *r, const LinkAck *a)
{
    for (int i = 0; i < LINK_NODE_SLOTS; i++) {
        LinkNodeSlot *s = &r->nodes[i];
        /* An ack for a replaced version says nothing about the new one. */
        if (s->state != SLOT_FREE && s->node.id == a->id && s->ver == a->ver) {
            s->state = SLOT_FREE;
            r->stats.nodes_acked++;
            return;
        }
    }
}

static void on_frame(LinkRobot *r)
{
    LinkMsg m;
    const uint8_t *body = r->dec.body;
    if (link_body_decode(body, link_dec_body_len(&r->dec), &m) != LINK_OK) {
        r->stats.bad_messages++;
        return;
    }
    if (m.type == LINK_MSG_ACK) {
        on_ack(r, &m.u.ack);
    } else if (m.type == LINK_MSG_COMMAND) {
        on_command(r, &m, body + 1);
    } else {
        r->stats.bad_messages++; /* a robot-to-PC type: not ours */
        return;
    }
    r->stats.messages++;
}

size_t link_robot_packet(LinkRobot *r, uint32_t now_ms, const uint8_t *pkt, size_t len,
                         uint8_t *out)
{
    int seq = (len >= 1 && len <= LINK_PACKET_MAX) ? link_hdr_seq(pkt[0]) : -1;
    if (seq < 0) {
        r->stats.bad_headers++;
        return 0;
    }
    r->stats.packets++;
    if (seq == r->last_seq) {
        r->stats.repeats++;
        memcpy(out, r->cache, r->cache_len);
        return r->cache_len;
    }
    for (size_t i = 1; i < len; i++)
        if (link_dec_push(&r->dec, pkt[i]) == LINK_DEC_FRAME) on_frame(r);

    while (r->txq_count < LINK_PACKET_DATA && refill_one(r, now_ms)) {
    }
    out[0] = LINK_HDR(seq);
    size_t n = lq_pop(r->txq, LINK_TXQ_SIZE, &r->txq_head, &r->txq_count, out + 1, LINK_PACKET_DATA);
    r->stats.answers++;
    if (n == 0) r->stats.blanks++;
    memcpy(r->cache, out, n + 1);
    r->cache_len = (uint8_t)(n + 1);
    r->last_seq = (int8_t)seq;
    return n + 1;
}
