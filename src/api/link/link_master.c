/*
 * link_master.c - the PC's end of the link: poll the robot, repeat what
 * goes unanswered, acknowledge nodes, deliver commands.
 *
 * The master is stop-and-wait: one packet is out at a time.  It is sent
 * again, byte for byte, until an answer with its sequence number comes
 * back; the robot recognises the repeat and answers from its cache, so a
 * loss in either direction costs a timeout and nothing else.  Answers with
 * another sequence number (late answers to a packet already answered) are
 * ignored, so every byte of the robot's stream is read at most once and in
 * order.  (Not always at least once: a PC header corrupted into another
 * sequence number gets an answer this master ignores; docs/protocol.md.)
 *
 * The master rebuilds nothing: each decoded message goes to the caller's
 * function (botsim's simulated monitor, botmon), which keeps whatever
 * state it wants.  What the master does itself is protocol: an ACK for
 * every node message (duplicates included, since the robot may have missed
 * the first ack), and commands one at a time, resent until the robot's
 * CMDACK names their sequence number.
 */
#include "api/link/link.h"

#include <string.h>

#include "api/link/link_queue.h"

LinkMasterConfig link_master_default(void)
{
    return (LinkMasterConfig){ .timeout_ms = LINK_TIMEOUT_MS, .cmd_resend_ms = LINK_CMD_RESEND_MS };
}

void link_master_init(LinkMaster *m, const LinkMasterConfig *cfg)
{
    memset(m, 0, sizeof *m);
    m->cfg = *cfg;
    if (m->cfg.timeout_ms == 0) m->cfg.timeout_ms = LINK_TIMEOUT_MS;
    if (m->cfg.cmd_resend_ms == 0) m->cfg.cmd_resend_ms = LINK_CMD_RESEND_MS;
    /* seq is pre-incremented for each new packet. */
    m->seq = (uint8_t)((cfg->first_seq - 1u) & 0x0Fu);
    m->cmd_seq = cfg->first_cmd_seq;
    link_dec_init(&m->dec);
}

static int queue_msg(LinkMaster *m, const LinkMsg *msg)
{
    uint8_t frame[LINK_FRAME_MAX];
    int n = link_encode(msg, frame, sizeof frame);
    if (n < 0) return n;
    if (lq_push(m->txq, LINK_MASTER_TXQ, m->txq_head, &m->txq_count, frame, (size_t)n) != 0)
        return LINK_ESPACE;
    return LINK_OK;
}

int link_master_command(LinkMaster *m, const RobotCommand *cmd)
{
    if (m->cmdq_count >= LINK_MASTER_CMDQ) return LINK_ESPACE;
    LinkMsg probe;
    probe.type = LINK_MSG_COMMAND;
    probe.u.command.seq = 0;
    probe.u.command.cmd = *cmd;
    uint8_t body[LINK_BODY_MAX];
    int rc = link_body_encode(&probe, body, sizeof body);
    if (rc < 0) return rc; /* refuse now what could never be sent */
    LinkCommandMsg *slot = &m->cmdq[(m->cmdq_head + m->cmdq_count) % LINK_MASTER_CMDQ];
    slot->seq = m->cmd_seq++;
    slot->cmd = *cmd;
    m->cmdq_count++;
    return LINK_OK;
}

uint8_t link_master_commands_pending(const LinkMaster *m) { return m->cmdq_count; }

/* The head command goes into the queue when it has not gone out yet, or
 * has waited cmd_resend_ms for its CMDACK. */
static void refill(LinkMaster *m, uint32_t now_ms)
{
    if (m->cmdq_count == 0) return;
    if (m->cmd_out && (uint32_t)(now_ms - m->cmd_sent_ms) < m->cfg.cmd_resend_ms) return;
    LinkMsg msg;
    msg.type = LINK_MSG_COMMAND;
    msg.u.command = m->cmdq[m->cmdq_head];
    if (queue_msg(m, &msg) != LINK_OK) return;
    m->cmd_out = true;
    m->cmd_sent_ms = now_ms;
    m->stats.commands_sent++;
}

size_t link_master_poll(LinkMaster *m, uint32_t now_ms, uint8_t *out)
{
    if (m->waiting) {
        if ((uint32_t)(now_ms - m->sent_ms) < m->cfg.timeout_ms) return 0;
        m->stats.retransmissions++;
    } else {
        if (m->sent_any && (uint32_t)(now_ms - m->sent_ms) < m->cfg.poll_ms) return 0;
        refill(m, now_ms);
        m->seq = (uint8_t)((m->seq + 1u) & 0x0Fu);
        m->pkt[0] = LINK_HDR(m->seq);
        size_t n = lq_pop(m->txq, LINK_MASTER_TXQ, &m->txq_head, &m->txq_count, m->pkt + 1,
                          LINK_PACKET_DATA);
        m->pkt_len = (uint8_t)(n + 1);
        m->waiting = true;
        m->sent_any = true;
        m->stats.packets++;
    }
    m->sent_ms = now_ms;
    memcpy(out, m->pkt, m->pkt_len);
    return m->pkt_len;
}

uint32_t link_master_poll_due(const LinkMaster *m, uint32_t now_ms)
{
    /* the same tests as link_master_poll's, solved for the time */
    uint32_t wait = m->waiting ? m->cfg.timeout_ms : m->sent_any ? m->cfg.poll_ms : 0;
    uint32_t since = (uint32_t)(now_ms - m->sent_ms);
    return wait == 0 || since >= wait ? now_ms : now_ms + (wait - since);
}

static void hand_up(LinkMaster *m, int event, const LinkMsg *msg, uint32_t now_ms)
{
    if (m->cfg.fn != NULL) m->cfg.fn(m->cfg.user, event, msg, now_ms);
}

static void on_frame(LinkMaster *m, uint32_t now_ms)
{
    LinkMsg msg;
    size_t len = link_dec_body_len(&m->dec);
    if (link_body_decode(m->dec.body, len, &msg) != LINK_OK) {
        m->stats.bad_messages++;
        return;
    }
    m->stats.messages++;
    m->stats.goodput_bytes += (uint32_t)len;
    if (msg.type == LINK_MSG_NODE) {
        LinkMsg ack;
        ack.type = LINK_MSG_ACK;
        ack.u.ack.id = msg.u.node.node.id;
        ack.u.ack.ver = msg.u.node.ver;
        if (queue_msg(m, &ack) == LINK_OK)
            m->stats.acks_sent++;
        else
            m->stats.dropped++; /* the robot resends; we ack that copy */
    }
    hand_up(m, LINK_EV_MESSAGE, &msg, now_ms);
    if (msg.type == LINK_MSG_CMDACK && m->cmd_out && m->cmdq_count > 0 &&
        msg.u.cmdack == m->cmdq[m->cmdq_head].seq) {
        LinkMsg done;
        done.type = LINK_MSG_COMMAND;
        done.u.command = m->cmdq[m->cmdq_head];
        m->cmdq_head = (uint8_t)((m->cmdq_head + 1u) % LINK_MASTER_CMDQ);
        m->cmdq_count--;
        m->cmd_out = false;
        m->stats.commands_done++;
        hand_up(m, LINK_EV_CMD_DONE, &done, now_ms);
    }
}

void link_master_packet(LinkMaster *m, uint32_t now_ms, const uint8_t *pkt, size_t len)
{
    int seq = (len >= 1 && len <= LINK_PACKET_MAX) ? link_hdr_seq(pkt[0]) : -1;
    if (seq < 0) {
        m->stats.bad_headers++;
        return;
    }
    if (!m->waiting || (uint8_t)seq != m->seq) {
        m->stats.stale++;
        return;
    }
    m->waiting = false;
    m->stats.answers++;
    for (size_t i = 1; i < len; i++)
        if (link_dec_push(&m->dec, pkt[i]) == LINK_DEC_FRAME) on_frame(m, now_ms);
}
