/*
 * link.h - the radio link between the robot and the PC: one codec, both ends.
 *
 * The firmware (on the C167), botsim and botmon all include this header and
 * link the same src/api/link*.c, so the bytes each side writes are, by
 * construction, the bytes the other side reads.  The code is portable C99:
 * integers only, no allocation, no stdio, every buffer a fixed array inside
 * a struct that the caller allocates (statically on the robot).  Nothing
 * reads a clock: every function that needs the time takes `now_ms`.
 * docs/protocol.md describes the same thing for a user, with byte examples.
 *
 * Layers, bottom up
 *
 *   UART     a host (the C167's ASC0, botmon's tty) talks to its radio
 *            module in whole packets:  A5 LEN DATA[LEN] CRC8   (link_uart_*)
 *   packet   what the radio carries: 1..32 bytes.  Byte 0 is a header
 *            holding a 4-bit sequence number and its complement; the rest
 *            (up to 31 bytes) is a slice of the sender's byte stream.
 *   stream   each direction is a byte stream of frames:
 *              C0  stuffed(TYPE PAYLOAD CRC16hi CRC16lo)  C1
 *            Inside a frame C0, C1 and DB are sent as DB followed by the
 *            byte XOR 0x20, so no payload byte can look like a frame edge.
 *            A packet may hold several frames; a frame may span packets.
 *   message  TYPE selects one of the fixed layouts below (LinkMsg).
 *
 * CRC: CRC-16/CCITT-FALSE (also catalogued as CRC-16/IBM-3740): polynomial
 * 0x1021, initial value 0xFFFF, no reflection, no final XOR.  Check value:
 * the CRC of the ASCII bytes "123456789" is 0x29B1.  It covers TYPE and
 * PAYLOAD before stuffing and is sent high byte first, so the CRC of
 * TYPE..CRC16lo is zero for an intact frame.  The UART checksum is
 * CRC-8/SMBUS (polynomial 0x07, init 0, check value 0xF4).
 *
 * Handshake (thesis 3.4.2.3, with sequence numbers added): the PC is the
 * master.  It sends a packet; the robot answers every packet it receives
 * with exactly one packet (a lone header when it has nothing to say) that
 * echoes the sequence number.  A master that hears no matching answer
 * within its timeout sends the same packet again; a robot that receives a
 * sequence number it has just answered sends its previous answer again
 * instead of reading the data twice.  So a lost packet in either direction
 * costs one timeout and no data, except when corruption turns a PC
 * packet's header into another valid one: the robot then reads that data
 * twice, and the master never reads the answer's bytes (docs/protocol.md;
 * the resends below cover both).  Corruption is caught per message by the
 * CRC; the message is dropped.  Nodes are made reliable end to end on top:
 * the robot resends a node until the master acknowledges that node's
 * version, and commands are resent by the master until the robot
 * acknowledges their sequence number.
 *
 * Multi-byte fields are little-endian (the C167's own order).
 */
#ifndef LINK_H
#define LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "robot_api.h"

/* ------------------------------------------------------------------------ */
/* Sizes and framing constants                                               */

#define LINK_PACKET_MAX 32      /* data bytes a radio packet carries */
#define LINK_PACKET_DATA 31     /* stream bytes after the header byte */

#define LINK_START 0xC0u        /* first byte of every frame */
#define LINK_END   0xC1u        /* last byte of every frame */
#define LINK_ESC   0xDBu        /* next byte is a special byte XOR 0x20 */
#define LINK_ESC_XOR 0x20u

#define LINK_TEXT_MAX 60        /* text bytes carried (robot_api.h SendText) */
#define LINK_BODY_MAX (1 + LINK_TEXT_MAX + 2) /* TYPE + largest payload + CRC */
#define LINK_FRAME_MAX (2 + 2 * LINK_BODY_MAX) /* worst case after stuffing */

/* Packet header: low nibble the sequence number, high nibble its
 * complement, so a corrupted header is recognised and the packet ignored. */
#define LINK_HDR(seq) ((uint8_t)(((unsigned)(seq) & 0x0Fu) | ((~(unsigned)(seq) & 0x0Fu) << 4)))

/* The sequence number in header byte `hdr`, or -1 if it is not a header. */
int link_hdr_seq(uint8_t hdr);

/* ------------------------------------------------------------------------ */
/* Checksums                                                                 */

#define LINK_CRC_INIT 0xFFFFu
uint16_t link_crc16_update(uint16_t crc, uint8_t byte);
uint16_t link_crc16(const uint8_t *data, size_t len); /* from LINK_CRC_INIT */
uint8_t link_crc8(const uint8_t *data, size_t len);   /* CRC-8/SMBUS */

/* ------------------------------------------------------------------------ */
/* Messages                                                                  */

/* Robot to PC */
#define LINK_MSG_STATUS  0x01u
#define LINK_MSG_POSE    0x02u
#define LINK_MSG_SENSORS 0x03u
#define LINK_MSG_NODE    0x04u
#define LINK_MSG_TEXT    0x05u
#define LINK_MSG_CMDACK  0x06u
#define LINK_MSG_VALUE   0x07u  /* SendValue: a named number */
/* PC to robot */
#define LINK_MSG_ACK     0x81u  /* acknowledges one node version */
#define LINK_MSG_COMMAND 0x82u

/* Payload sizes (bytes after TYPE, before CRC).  Every type but TEXT has
 * exactly this size; a frame of another length is rejected. */
#define LINK_LEN_STATUS  13
#define LINK_LEN_POSE    10
#define LINK_LEN_SENSORS 9
#define LINK_LEN_NODE    24
#define LINK_LEN_CMDACK  1
#define LINK_LEN_ACK     3
#define LINK_LEN_COMMAND 9
#define LINK_LEN_VALUE   12     /* key (8, NUL-padded) value (4) */
/* TEXT: 0..LINK_TEXT_MAX bytes, no terminator on the wire. */

/* System monitor flags (thesis 3.4.2.4), LinkStatus.flags.  Flags report
 * events since the previous status message, or conditions now present. */
#define LINK_SF_RESET        0x0001u /* first status since power on */
#define LINK_SF_TXQ_FLUSHED  0x0002u /* tx queue got too full and was flushed */
#define LINK_SF_RXQ_FLUSHED  0x0004u /* rx queue got too full and was flushed */
#define LINK_SF_TXQ_OVERFLOW 0x0008u /* a message was dropped: tx queue full */
#define LINK_SF_NODES_FULL   0x0010u /* a SendNode was refused: node table full */
#define LINK_SF_HBRIDGE      0x0020u /* an H-bridge status flag is on (see hbridge) */
#define LINK_SF_TEMP_HIGH    0x0040u /* H-bridge temperature regulation active */
#define LINK_SF_AI_OVERRUN   0x0080u /* an AI step overran its period */
#define LINK_SF_ADC          0x0100u /* A/D scheduler fault */
#define LINK_SF_SONAR        0x0200u /* sonar fault (no echo line response) */

/* LinkStatus.hbridge: the MC33186 status flag of each driver (3.4.3.1). */
#define LINK_HB_LEFT  0x01u
#define LINK_HB_RIGHT 0x02u

typedef struct LinkStatus {   /* 13 bytes on the wire, in this order */
    uint16_t flags;           /* LINK_SF_* */
    uint8_t txq;              /* tx queue fill, percent */
    uint8_t rxq;              /* rx queue fill, percent */
    uint8_t hbridge;          /* LINK_HB_* */
    int8_t temp;              /* H-bridge temperature, degrees C */
    uint8_t ai_status;        /* ROBOT_STATUS_* of the latest SendStatus */
    uint16_t ai_arg;          /* its argument */
    uint32_t ticks;           /* KRNLGetTicksL() when the status was made */
} LinkStatus;
typedef struct LinkPose {     /* 10 bytes */
    int16_t x, y;             /* cm, robot frame (odometry) */
    int16_t heading;          /* tenths of a degree, counter-clockwise, 0..3599 */
    int16_t enc1, enc2;       /* SEGetTick1(), SEGetTick2() */
} LinkPose;

typedef struct LinkSensors {  /* 9 bytes */
    uint8_t ir[5];            /* cm or IR_NONE, in RP_IR_* order: front,
                               * right front, left front, left, right */
    uint16_t sonar;           /* forward sonar, cm; 0 = no echo */
    uint8_t bumps;            /* BMPGetByte() */
    uint8_t kinds;            /* SNRGet3PointDistance: 2 bits each (link_kinds_pack), right in
                               * bits 0-1, forward 2-3, left 4-5 */
} LinkSensors;

/* Node on the wire: ver(1) id(2) kind(1) x(2) y(2) link[E,N,W,S](8)
 * loop(2) size(2) path(2) parent(2).  kind packs type (bits 0-1), heading
 * (bits 2-3), side (bit 4) and event (bits 5-7); path holds one direction
 * per nibble, E in bits 0-3. */
typedef struct LinkNodeMsg {  /* 24 bytes: ver(1) then the node (23) */
    uint8_t ver;              /* robot's version counter for this send */
    RobotNode node;
} LinkNodeMsg;

typedef struct LinkAck {      /* 3 bytes */
    uint16_t id;
    uint8_t ver;
} LinkAck;

typedef struct LinkCommandMsg { /* 9 bytes: seq(1) then the command (8) */
    uint8_t seq;
    RobotCommand cmd;
} LinkCommandMsg;

typedef struct LinkText {
    uint8_t len;
    char text[LINK_TEXT_MAX + 1]; /* NUL-terminated after decode */
} LinkText;

typedef struct LinkValue {    /* 12 bytes: key[8], NUL-padded, then value */
    char key[ROBOT_VALUE_KEY_MAX + 1]; /* NUL-terminated after decode */
    int32_t value;
} LinkValue;

typedef struct LinkMsg {
    uint8_t type;             /* LINK_MSG_* */
    union {
        LinkValue value;
        LinkStatus status;
        LinkPose pose;
        LinkSensors sensors;
        LinkNodeMsg node;
        LinkText text;
        uint8_t cmdack;       /* sequence number of the command acknowledged */
        LinkAck ack;
        LinkCommandMsg command;
    } u;
} LinkMsg;

/* Result codes.  0 is success; functions that produce a length return it
 * and use 0 for "nothing". */
#define LINK_OK       0
#define LINK_ETYPE   (-1)  /* unknown message type */
#define LINK_ELEN    (-2)  /* payload length wrong for the type */
#define LINK_ERANGE  (-3)  /* a field value out of range */
#define LINK_ESPACE  (-4)  /* output buffer or queue too small / full */

/* A short name for a result code or message type ("crc", "node"...). */
const char *link_strerror(int code);

/* The pathway kinds of a 3-point scan (SNR_* of robot_api.h, in its
 * SNR_RIGHT, SNR_FORWARD, SNR_LEFT order) packed into LinkSensors.kinds,
 * and one of them back; both ends use these, so they pack alike. */
uint8_t link_kinds_pack(const int16_t kinds[3]);
uint8_t link_kinds_get(uint8_t packed, int which);
const char *link_type_name(uint8_t type);

/* True if the node's id is a node's (not ROBOT_NODE_NONE) and its
 * enumerated fields are in range (type 1..3, heading and directions 0..3,
 * side 0..1, event 0..4, path 0..4), i.e. it can be encoded and will
 * decode to the same struct.  The decoders refuse (LINK_ERANGE) a node or
 * an ack whose id is NONE, so a receiver's table of NONE entries indexed
 * by id is always in bounds. */
bool link_node_valid(const RobotNode *node);

/* Encode a message's TYPE and payload (no CRC, no stuffing) into `body`.
 * Returns the length, or a negative LINK_E* code. */
int link_body_encode(const LinkMsg *msg, uint8_t *body, size_t cap);

/* Decode a TYPE+payload body (CRC already checked and removed). */
int link_body_decode(const uint8_t *body, size_t len, LinkMsg *msg);

/* Frame a body: C0, stuffed body and CRC, C1.  Returns the frame length,
 * or 0 if `cap` is too small (LINK_FRAME_MAX always suffices). */
size_t link_frame(const uint8_t *body, size_t len, uint8_t *out, size_t cap);

/* link_body_encode + link_frame.  Returns the frame length or a negative
 * LINK_E* code. */
int link_encode(const LinkMsg *msg, uint8_t *out, size_t cap);

/* ------------------------------------------------------------------------ */
/* Stream decoder                                                            */

/* Counters shared by everything that decodes a stream.  "resyncs" counts
 * the times the decoder had lost frame sync (it discarded bytes outside a
 * frame, or abandoned a frame) and then found a start byte again. */
typedef struct LinkDecStats {
    uint32_t bytes;           /* bytes pushed */
    uint32_t frames;          /* frames whose CRC was right */
    uint32_t crc_errors;      /* complete frames whose CRC was wrong */
    uint32_t aborted;         /* frames abandoned: start byte inside, bad
                               * escape, too long, too short */
    uint32_t garbage;         /* bytes discarded outside any frame */
    uint32_t resyncs;
} LinkDecStats;

typedef struct LinkDecoder {
    uint8_t body[LINK_BODY_MAX]; /* unstuffed TYPE..CRC of the current frame */
    uint8_t len;
    uint8_t state;
    bool lost;                /* sync was lost since the last good start */
    LinkDecStats stats;
} LinkDecoder;

/* link_dec_push results */
#define LINK_DEC_NONE   0     /* nothing yet */
#define LINK_DEC_FRAME  1     /* a good frame: body in d->body, length
                               * link_dec_body_len(d) (TYPE+payload) */
#define LINK_DEC_CRC   (-10)  /* a frame failed its CRC and was dropped */
#define LINK_DEC_ABORT (-11)  /* a frame was abandoned (bad framing) */

void link_dec_init(LinkDecoder *d);
int link_dec_push(LinkDecoder *d, uint8_t byte);
size_t link_dec_body_len(const LinkDecoder *d);

/* ------------------------------------------------------------------------ */
/* UART framing to the radio module                                          */

/* A whole packet over a serial line to or from a radio module:
 *   A5  LEN(1..32)  DATA[LEN]  CRC8(LEN, DATA)
 * The decoder hunts for A5, and after a bad frame rescans the bytes it
 * buffered, so a false A5 inside garbage cannot hide a real frame. */
#define LINK_UART_SYNC 0xA5u
#define LINK_UART_FRAME_MAX (LINK_PACKET_MAX + 3)

typedef struct LinkUartStats {
    uint32_t packets;         /* good frames */
    uint32_t errors;          /* candidate frames rejected (length or CRC-8) */
    uint32_t garbage;         /* bytes skipped while hunting */
} LinkUartStats;

typedef struct LinkUart {
    uint8_t buf[LINK_UART_FRAME_MAX];
    uint8_t len;
    LinkUartStats stats;
} LinkUart;

/* Encode packet `pkt` (1..32 bytes) into `out` (LINK_UART_FRAME_MAX).
 * Returns the frame length, 0 if len is out of range. */
size_t link_uart_encode(const uint8_t *pkt, size_t len, uint8_t *out);

void link_uart_init(LinkUart *u);
/* Add one received byte.  Then call link_uart_pop until it returns 0. */
void link_uart_put(LinkUart *u, uint8_t byte);
/* Take the next complete packet into pkt (LINK_PACKET_MAX bytes); returns
 * its length, or 0 when none is complete. */
size_t link_uart_pop(LinkUart *u, uint8_t *pkt);
/* The line has been quiet (a radio module sends a frame without pauses,
 * so a few byte times of silence will do): whatever is buffered is not
 * waiting for more bytes.  A false sync byte whose length field reaches
 * past a real frame would otherwise hold that frame back until the next
 * bytes come.  Returns packets like link_uart_pop; call until 0. */
size_t link_uart_idle(LinkUart *u, uint8_t *pkt);

/* ------------------------------------------------------------------------ */
/* Robot endpoint                                                            */

#ifndef LINK_NODE_SLOTS
#define LINK_NODE_SLOTS 32    /* nodes awaiting acknowledgement */
#endif
#ifndef LINK_TXQ_SIZE
#define LINK_TXQ_SIZE 256     /* bytes of framed messages queued to send */
#endif
#ifndef LINK_CMDQ_SIZE
#define LINK_CMDQ_SIZE 4      /* received commands waiting for the AI */
#endif
#define LINK_RESEND_MS 1000u  /* default: resend an unacknowledged node */

typedef struct LinkRobotStats {
    uint32_t packets;         /* master packets with a good header */
    uint32_t bad_headers;     /* packets ignored: corrupt header or empty */
    uint32_t repeats;         /* repeated packets answered from the cache */
    uint32_t answers;         /* packets produced */
    uint32_t blanks;          /* ... of which blank */
    uint32_t messages;        /* good messages received */
    uint32_t bad_messages;    /* good CRC but bad type, length or range */
    uint32_t nodes_sent;      /* node frames queued, first sends */
    uint32_t node_resends;    /* node frames queued again (no ack in time) */
    uint32_t nodes_acked;
    uint32_t nodes_replaced;  /* pending version replaced by a newer one */
    uint32_t nodes_refused;   /* SendNode with the node table full */
    uint32_t commands;        /* commands queued for the AI */
    uint32_t command_repeats; /* duplicate commands (acknowledged again) */
    uint32_t dropped;         /* messages dropped: tx queue full */
} LinkRobotStats;

typedef struct LinkNodeSlot {
    RobotNode node;
    uint8_t ver;
    uint8_t state;            /* free, due, sent */
    uint16_t order;           /* queue order among due nodes */
    uint32_t sent_ms;
} LinkNodeSlot;

typedef struct LinkRobot {
    uint32_t resend_ms;
    /* receive side */
    LinkDecoder dec;
    int8_t last_seq;          /* sequence of the last packet answered, -1 none */
    uint8_t cache[LINK_PACKET_MAX];
    uint8_t cache_len;
    RobotCommand cmdq[LINK_CMDQ_SIZE];
    uint8_t cmdq_head, cmdq_count;
    bool have_cmd;            /* last_cmd valid */
    uint8_t last_cmd[LINK_LEN_COMMAND]; /* wire bytes of the last command */
    bool cmdack_due;
    uint8_t cmdack_seq;
    /* send side */
    uint8_t txq[LINK_TXQ_SIZE];
    uint16_t txq_head, txq_count;
    LinkNodeSlot nodes[LINK_NODE_SLOTS];
    uint8_t node_ver;
    uint16_t node_order;
    bool status_due, pose_due, sensors_due;
    LinkStatus status;
    LinkPose pose;
    LinkSensors sensors;
    uint16_t flags;           /* LINK_SF_* raised by the endpoint itself */
    LinkRobotStats stats;
} LinkRobot;

/* Reset; resend_ms 0 means LINK_RESEND_MS. */
void link_robot_init(LinkRobot *r, uint32_t resend_ms);

/* Handle one packet from the master (len 0..32) and write the answer into
 * `out` (LINK_PACKET_MAX bytes).  Returns the answer's length (1..32), or
 * 0 when the packet must not be answered (its header is corrupt): the
 * master will time out and repeat it. */
size_t link_robot_packet(LinkRobot *r, uint32_t now_ms, const uint8_t *pkt, size_t len,
                         uint8_t *out);

/* Send a node reliably (SendNode).  A node with the same id still waiting
 * for its acknowledgement is replaced by this newer version.  Returns
 * LINK_OK, LINK_ERANGE for an invalid node, LINK_ESPACE if the node table
 * is full (LINK_SF_NODES_FULL is raised in the next status). */
int link_robot_send_node(LinkRobot *r, const RobotNode *node);

/* Latest-value telemetry: each replaces an unsent predecessor, so a slow
 * link carries fresh values rather than a backlog.  For the status the
 * endpoint fills in txq and ORs in its own flags (only it knows them). */
void link_robot_send_status(LinkRobot *r, const LinkStatus *st);
void link_robot_send_pose(LinkRobot *r, const LinkPose *pose);
void link_robot_send_sensors(LinkRobot *r, const LinkSensors *s);

/* Queue a debug text (SendText; longer texts are cut to LINK_TEXT_MAX).
 * Returns LINK_OK or LINK_ESPACE (dropped, LINK_SF_TXQ_OVERFLOW raised). */
int link_robot_send_text(LinkRobot *r, const char *text);

/* Queue a named number (SendValue; a key longer than ROBOT_VALUE_KEY_MAX is
 * cut).  Returns LINK_OK, LINK_ERANGE for a key that is empty or holds a
 * character outside printable ASCII (dropped), or LINK_ESPACE (dropped,
 * LINK_SF_TXQ_OVERFLOW raised). */
int link_robot_send_value(LinkRobot *r, const char *key, int32_t value);

/* True when `key` (NUL-terminated) is a key SendValue carries: 1 to
 * ROBOT_VALUE_KEY_MAX characters, each printable ASCII, no blank. */
bool link_value_key_valid(const char *key);

/* The next received command for the AI; false when none is waiting. */
bool link_robot_command(LinkRobot *r, RobotCommand *cmd);

/* Tx queue fill in percent, nodes awaiting acknowledgement. */
uint8_t link_robot_txq_level(const LinkRobot *r);
uint16_t link_robot_nodes_pending(const LinkRobot *r);

/* Is a version of node `id` awaiting acknowledgement?  (A SendNode of it
 * then replaces that version and needs no free slot.) */
bool link_robot_node_pending(const LinkRobot *r, uint16_t id);

/* Empty the tx queue (the system monitor's remedy, thesis 3.4.2.4) and
 * raise LINK_SF_TXQ_FLUSHED.  Pending nodes stay pending. */
void link_robot_flush(LinkRobot *r);

/* ------------------------------------------------------------------------ */
/* Master endpoint (the PC)                                                  */

#define LINK_TIMEOUT_MS 150u  /* default answer timeout */
#define LINK_CMD_RESEND_MS 600u /* default: resend an unacknowledged command */
#ifndef LINK_MASTER_CMDQ
#define LINK_MASTER_CMDQ 8
#endif
#ifndef LINK_MASTER_TXQ
#define LINK_MASTER_TXQ 256
#endif

/* Events the master hands up besides messages. */
#define LINK_EV_MESSAGE 0     /* msg: a decoded message from the robot */
#define LINK_EV_CMD_DONE 1    /* msg: the COMMAND the robot acknowledged */

typedef void (*LinkMasterFn)(void *user, int event, const LinkMsg *msg, uint32_t now_ms);

typedef struct LinkMasterConfig {
    uint32_t timeout_ms;      /* 0: LINK_TIMEOUT_MS */
    uint32_t cmd_resend_ms;   /* 0: LINK_CMD_RESEND_MS */
    uint32_t poll_ms;         /* least time between new packets (0: none) */
    uint8_t first_seq;        /* initial packet sequence (low 4 bits) */
    uint8_t first_cmd_seq;    /* initial command sequence */
    LinkMasterFn fn;          /* may be NULL */
    void *user;
} LinkMasterConfig;

typedef struct LinkMasterStats {
    uint32_t packets;         /* new packets sent */
    uint32_t retransmissions; /* packets sent again after a timeout */
    uint32_t answers;         /* matching answers accepted */
    uint32_t stale;           /* answers ignored: wrong sequence / not awaited */
    uint32_t bad_headers;     /* answers ignored: corrupt header or empty */
    uint32_t messages;        /* good messages handed up */
    uint32_t bad_messages;    /* good CRC but bad type, length or range */
    uint32_t acks_sent;       /* node acknowledgements queued */
    uint32_t commands_sent;   /* command frames queued (with resends) */
    uint32_t commands_done;   /* commands acknowledged */
    uint32_t dropped;         /* acks dropped: master tx queue full */
    uint32_t goodput_bytes;   /* payload bytes of good messages received */
} LinkMasterStats;

typedef struct LinkMaster {
    LinkMasterConfig cfg;
    LinkDecoder dec;
    uint8_t seq;
    bool waiting;             /* a packet is out and unanswered */
    uint32_t sent_ms;         /* when it last went out */
    bool sent_any;
    uint8_t pkt[LINK_PACKET_MAX];
    uint8_t pkt_len;
    uint8_t txq[LINK_MASTER_TXQ];
    uint16_t txq_head, txq_count;
    LinkCommandMsg cmdq[LINK_MASTER_CMDQ];
    uint8_t cmdq_head, cmdq_count;
    uint8_t cmd_seq;
    bool cmd_out;             /* head command sent, not yet acknowledged */
    uint32_t cmd_sent_ms;
    LinkMasterStats stats;
} LinkMaster;

LinkMasterConfig link_master_default(void);
void link_master_init(LinkMaster *m, const LinkMasterConfig *cfg);

/* Called often (every millisecond in botsim): returns the length of a
 * packet to transmit now, written into `out` (LINK_PACKET_MAX), or 0.
 * That is a new packet when the previous one was answered (and poll_ms has
 * passed), or the previous one again when its timeout has run out. */
size_t link_master_poll(LinkMaster *m, uint32_t now_ms, uint8_t *out);

/* The first millisecond from now_ms on at which link_master_poll would
 * send: before it, it returns 0 and changes nothing, until a packet from
 * the robot (link_master_packet) or a command (link_master_command)
 * changes the master; so a caller may leave the polls out till then. */
uint32_t link_master_poll_due(const LinkMaster *m, uint32_t now_ms);

/* Handle a packet received from the robot; decoded messages go to the
 * callback, node messages are acknowledged. */
void link_master_packet(LinkMaster *m, uint32_t now_ms, const uint8_t *pkt, size_t len);

/* Queue a command for the robot (sent, and resent, until acknowledged,
 * one at a time in order).  Returns LINK_OK or LINK_ESPACE. */
int link_master_command(LinkMaster *m, const RobotCommand *cmd);

/* Commands queued or awaiting acknowledgement. */
uint8_t link_master_commands_pending(const LinkMaster *m);

#endif /* LINK_H */
