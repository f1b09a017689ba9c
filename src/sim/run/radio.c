/*
 * radio.c - the simulated radio channel between the robot and the PC
 * (radio.h describes the model and how botsim drives it).
 *
 * The state is small and explicit: for each of the two modules the time it
 * may next transmit and the one packet it may be holding, the time the air
 * is free again, and a short list of packets in flight with their arrival
 * times.  A step delivers what has arrived (which lets the robot endpoint
 * answer at once), lets the PC side speak, then starts whatever a module
 * holds if the air and the module allow.  All randomness is drawn from a
 * splitmix64 generator seeded from the config, in a fixed order per
 * packet (loss, then one draw per byte), so a run is a pure function of
 * its seed and its inputs.
 *
 * Every packet is written to the radio log when it arrives (or would have
 * arrived): as received, and, if corrupted, as sent too (radio_log.h).
 */
#define _XOPEN_SOURCE 700 /* posix_openpt, grantpt, unlockpt, ptsname */

#include "sim/run/radio.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "api/host/num.h"
#include "api/host/radio_log.h"

enum { PORT_ENDPOINT, PORT_UART };
enum { MOD_PC, MOD_ROBOT }; /* the sender: MOD_PC sends RADIO_LOG_TO_ROBOT */

#define FLIGHTS 8
#define RADIO_UART_IDLE_MS 3 /* as the firmware's own deframer (OS_LINK_IDLE_MS) */
#define ROBOT_RX_MAX 1024

typedef struct Flight {
    uint32_t arrive;
    uint8_t dir; /* RADIO_LOG_TO_* */
    bool lost, corrupted;
    uint8_t len;
    uint8_t data[LINK_PACKET_MAX];
    uint8_t sent[LINK_PACKET_MAX];
} Flight;

/* A module holds the packet its host handed it until the air lets it go;
 * what the channel will do to it is drawn when it is handed over. */
typedef struct Module {
    uint32_t ready_at;
    bool held;
    Flight pkt;
} Module;

struct Radio {
    RadioConfig cfg;
    uint64_t rng;
    uint64_t loss_th, corrupt_th; /* probabilities scaled to 2^32 */
    int robot_port, pc_port;
    LinkRobot robot;
    LinkMaster master;
    LinkMasterFn fn;
    void *user;
    Module mod[2];
    uint32_t air_until;
    Flight flight[FLIGHTS];
    int nflight;
    LinkUart robot_in;
    uint32_t robot_in_last; /* when the C167 last sent a byte */
    uint8_t robot_rx[ROBOT_RX_MAX];
    uint16_t robot_rx_head, robot_rx_count;
    int pty_fd, pty_slave;
    LinkUart pty_in;
    RadioLogWriter log;
    bool logging, log_failed;
    uint32_t now, last_log_t;
    uint32_t due;          /* radio_step has nothing to do before this ms (radio_due) */
    RadioStats stats;
    RadioTelemetry telemetry;
};

/* ------------------------------------------------------------------------ */
/* Configuration                                                             */

RadioConfig radio_config_default(void)
{
    return (RadioConfig){ .bandwidth = 1200, .latency_ms = 5, .turnaround_ms = 5, .overhead = 4, .seed = 1 };
}

static uint32_t airtime(const RadioConfig *c, size_t len)
{
    uint64_t bytes = len + c->overhead;
    return (uint32_t)((bytes * 1000u + c->bandwidth - 1) / c->bandwidth);
}

uint32_t radio_timeout_ms(const RadioConfig *c)
{
    if (c->timeout_ms) return c->timeout_ms;
    /* a UART byte is 10 bits: start, 8 data, stop */
    uint32_t uart = c->uart_baud ? (uint32_t)((LINK_UART_FRAME_MAX * 10u * 1000u + c->uart_baud - 1) / c->uart_baud) : 0;
    return 2 * airtime(c, LINK_PACKET_MAX) + 2 * c->latency_ms + 2 * c->turnaround_ms + 2 * uart + 10;
}

/* value as a number in r, by the one rule (num.h); the message names the
 * option. */
static int option_num(const char *name, const char *value, NumRange r, double *v, char *err, size_t errlen)
{
    char msg[160];
    if (num_parse(value, r, v, msg, sizeof msg) == 0) return 0;
    snprintf(err, errlen, "--%s: %s", name, msg);
    return -1;
}

int radio_config_set(RadioConfig *c, const char *name, const char *value, char *err, size_t errlen)
{
    double v;
    if (strcmp(name, "loss") == 0 || strcmp(name, "corrupt") == 0) {
        if (option_num(name, value, (NumRange){ 0, 1, false, false }, &v, err, errlen) != 0) return -1;
        *(name[0] == 'l' ? &c->loss : &c->corrupt) = v;
        return 0;
    }
    if (strcmp(name, "seed") == 0) {
        if (option_num(name, value, (NumRange){ 0, 9007199254740992.0, false, true }, &v, err, errlen) != 0) return -1;
        c->seed = (uint64_t)v;
        return 0;
    }
    static const char *const names[] = {"bandwidth", "latency", "turnaround", "overhead",
                                        "timeout",   "resend"};
    uint32_t *fields[] = {&c->bandwidth, &c->latency_ms, &c->turnaround_ms, &c->overhead,
                          &c->timeout_ms, &c->resend_ms};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        if (strcmp(name, names[i]) != 0) continue;
        NumRange r = { i == 0 ? 1 : 0, 10000000, false, true };
        if (option_num(name, value, r, &v, err, errlen) != 0) return -1;
        *fields[i] = (uint32_t)v;
        return 0;
    }
    snprintf(err, errlen, "%s: unknown radio option", name);
    return -1;
}

int radio_config_format(const RadioConfig *c, char *buf, size_t len)
{
    return snprintf(buf, len,
                    "bandwidth=%lu latency=%lu loss=%g corrupt=%g turnaround=%lu overhead=%lu "
                    "timeout=%lu seed=%llu",
                    (unsigned long)c->bandwidth, (unsigned long)c->latency_ms, c->loss, c->corrupt,
                    (unsigned long)c->turnaround_ms, (unsigned long)c->overhead,
                    (unsigned long)radio_timeout_ms(c), (unsigned long long)c->seed);
}

/* ------------------------------------------------------------------------ */
/* Random numbers                                                            */

static uint32_t draw(Radio *r)
{
    uint64_t z = (r->rng += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return (uint32_t)((z ^ (z >> 31)) >> 32);
}

/* A probability as a threshold on a 32-bit draw; 1.0 maps past every draw. */
static uint64_t threshold(double p) { return (uint64_t)llround(p * 4294967296.0); }

/* ------------------------------------------------------------------------ */
/* Life cycle                                                                */

Radio *radio_new(const RadioConfig *cfg, char *err, size_t errlen)
{
    if (cfg->bandwidth == 0 || !(cfg->loss >= 0 && cfg->loss <= 1) ||
        !(cfg->corrupt >= 0 && cfg->corrupt <= 1)) {
        snprintf(err, errlen, "radio: bad channel parameters");
        return NULL;
    }
    Radio *r = calloc(1, sizeof *r);
    if (r == NULL) {
        snprintf(err, errlen, "radio: out of memory");
        return NULL;
    }
    r->cfg = *cfg;
    r->rng = cfg->seed;
    r->loss_th = threshold(cfg->loss);
    r->corrupt_th = threshold(cfg->corrupt);
    r->pty_fd = r->pty_slave = -1;
    link_robot_init(&r->robot, cfg->resend_ms);
    radio_telemetry_init(&r->telemetry);
    LinkMasterConfig mc = link_master_default();
    mc.timeout_ms = radio_timeout_ms(cfg);
    mc.first_seq = (uint8_t)draw(r);
    mc.first_cmd_seq = (uint8_t)draw(r);
    link_master_init(&r->master, &mc);
    link_uart_init(&r->robot_in);
    link_uart_init(&r->pty_in);
    return r;
}

int radio_close(Radio *r, char *err, size_t errlen)
{
    int rc = 0;
    if (r == NULL) return 0;
    if (r->logging) rc = radio_log_close(&r->log, err, errlen);
    if (r->pty_fd >= 0) close(r->pty_fd);
    if (r->pty_slave >= 0) close(r->pty_slave);
    free(r);
    return rc;
}

LinkRobot *radio_robot(Radio *r) { return &r->robot; }
LinkMaster *radio_master(Radio *r) { return &r->master; }
const RadioStats *radio_stats(const Radio *r) { return &r->stats; }
void radio_robot_use_uart(Radio *r) { r->robot_port = PORT_UART; }

/* The monitor function is installed into the master endpoint's config;
 * the master keeps its state, only the callback changes. */
void radio_set_monitor(Radio *r, LinkMasterFn fn, void *user)
{
    r->master.cfg.fn = fn;
    r->master.cfg.user = user;
}

int radio_record_open(Radio *r, const char *path, char *err, size_t errlen)
{
    /* "sim " tells botmon the log holds what was sent as well as received. */
    char note[256] = "sim ";
    radio_config_format(&r->cfg, note + 4, sizeof note - 4);
    if (radio_log_create(&r->log, path, note, err, errlen) != 0) return -1;
    r->logging = true;
    return 0;
}

int radio_record_end(Radio *r, OutFile **out, char *err, size_t errlen)
{
    *out = NULL;
    if (!r->logging) return 0;
    r->logging = false;
    *out = radio_log_end(&r->log, err, errlen);
    return *out ? 0 : -1;
}

int radio_record_finish(Radio *r, char *err, size_t errlen)
{
    if (!r->logging) return 0;
    r->logging = false;
    return radio_log_close(&r->log, err, errlen);
}

void radio_record_abandon(Radio *r)
{
    if (!r->logging) return;
    r->logging = false;
    radio_log_abandon(&r->log);
}

static int set_raw(int fd)
{
    struct termios t;
    if (tcgetattr(fd, &t) != 0) return -1;
    t.c_iflag &= ~(tcflag_t)(IGNBRK | BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON);
    t.c_oflag &= ~(tcflag_t)OPOST;
    t.c_lflag &= ~(tcflag_t)(ECHO | ECHONL | ICANON | ISIG | IEXTEN);
    t.c_cflag &= ~(tcflag_t)(CSIZE | PARENB);
    t.c_cflag |= CS8;
    t.c_cc[VMIN] = 0;
    t.c_cc[VTIME] = 0;
    return tcsetattr(fd, TCSANOW, &t);
}

int radio_open_pty(Radio *r, char *path, size_t len, char *err, size_t errlen)
{
    int fd = posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0 || grantpt(fd) != 0 || unlockpt(fd) != 0) {
        snprintf(err, errlen, "radio: cannot create a pty: %s", strerror(errno));
        if (fd >= 0) close(fd);
        return -1;
    }
    const char *name = ptsname(fd);
    /* Keeping a slave descriptor open means reads on the master never see
     * a hang-up while no botmon is attached, and lets us make the line raw
     * before anyone opens it. */
    int slave = name ? open(name, O_RDWR | O_NOCTTY) : -1;
    /* Close-on-exec: a child of the simulator must not keep the pty alive
     * (botmon would never see the simulator go away). */
    if (slave < 0 || set_raw(slave) != 0 || fcntl(fd, F_SETFL, O_NONBLOCK) != 0 ||
        fcntl(fd, F_SETFD, FD_CLOEXEC) != 0 || fcntl(slave, F_SETFD, FD_CLOEXEC) != 0) {
        snprintf(err, errlen, "radio: cannot set up the pty: %s", strerror(errno));
        if (slave >= 0) close(slave);
        close(fd);
        return -1;
    }
    snprintf(path, len, "%s", name);
    r->pty_fd = fd;
    r->pty_slave = slave;
    r->pc_port = PORT_UART;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* The air                                                                   */

static int log_flight(Radio *r, const Flight *f)
{
    if (!r->logging) return 0;
    RadioLogRecord rec;
    rec.t_ms = r->now > r->last_log_t ? r->now : r->last_log_t;
    rec.dir = f->dir;
    rec.flags = (uint8_t)((f->lost ? RADIO_LOG_LOST : 0) | (f->corrupted ? RADIO_LOG_CORRUPTED : 0));
    rec.len = f->len;
    memcpy(rec.data, f->data, f->len);
    memcpy(rec.sent, f->sent, f->len);
    if (radio_log_write(&r->log, &rec) != 0) {
        r->log_failed = true;
        return -1;
    }
    r->last_log_t = rec.t_ms;
    return 0;
}

/* The channel's verdict on a packet: lost, or which bytes arrive changed.
 * Drawn in a fixed order (loss, then each byte) for repeatability. */
static void judge(Radio *r, Flight *f, RadioDirStats *ds)
{
    f->lost = draw(r) < r->loss_th;
    f->corrupted = false;
    uint32_t bad = 0;
    for (int i = 0; i < f->len; i++) {
        if (draw(r) < r->corrupt_th) {
            f->data[i] ^= (uint8_t)(1 + draw(r) % 255);
            bad++;
        }
    }
    if (f->lost) /* nobody received it: the log keeps it as sent */
        memcpy(f->data, f->sent, f->len);
    else if (bad > 0)
        f->corrupted = true;
    ds->lost += f->lost;
    ds->corrupted += f->corrupted;
    if (f->corrupted) ds->corrupt_bytes += bad;
}

/* A host hands a packet to its module.  The log stamps a PC packet now,
 * when the master sent it, and a robot packet when it reaches the PC (or
 * now, if it never will): the records are then in the order the master
 * saw its own events, so a reader can replay the master's decisions
 * exactly (link_trace.h). */
static void give(Radio *r, int mod, const uint8_t *pkt, size_t len)
{
    Module *m = &r->mod[mod];
    if (len < 1 || len > LINK_PACKET_MAX) return;
    Flight f;
    f.dir = mod == MOD_PC ? RADIO_LOG_TO_ROBOT : RADIO_LOG_TO_PC;
    f.len = (uint8_t)len;
    f.arrive = 0;
    memcpy(f.sent, pkt, len);
    memcpy(f.data, pkt, len);
    RadioDirStats *ds = mod == MOD_PC ? &r->stats.to_robot : &r->stats.to_pc;
    ds->packets++;
    ds->bytes += (uint32_t)len;
    if (m->held) { /* the module is busy and ignores it: lost */
        r->stats.busy_drops++;
        f.lost = true;
        f.corrupted = false;
        ds->lost++;
        log_flight(r, &f);
        return;
    }
    judge(r, &f, ds);
    if (mod == MOD_PC || f.lost) log_flight(r, &f);
    m->pkt = f;
    m->held = true;
}

static void transmit(Radio *r, int mod)
{
    Module *m = &r->mod[mod];
    if (r->nflight == FLIGHTS) return; /* cannot happen with one packet per module */
    uint32_t air = airtime(&r->cfg, m->pkt.len);
    Flight *f = &r->flight[r->nflight++];
    *f = m->pkt;
    f->arrive = r->now + air + r->cfg.latency_ms;
    r->air_until = r->now + air;
    r->stats.air_ms += air;
    m->ready_at = r->now + air;
    m->held = false;
    if (!f->lost) {
        Module *rx = &r->mod[1 - mod];
        uint32_t ready = f->arrive + r->cfg.turnaround_ms;
        if ((int32_t)(ready - rx->ready_at) > 0) rx->ready_at = ready;
    }
}

static void try_start(Radio *r, int mod)
{
    const Module *m = &r->mod[mod];
    if (m->held && (int32_t)(r->now - m->ready_at) >= 0 && (int32_t)(r->now - r->air_until) >= 0)
        transmit(r, mod);
}

static int write_all(int fd, const uint8_t *p, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, p, n);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        p += w;
        n -= (size_t)w;
    }
    return 0;
}

static void to_robot_rx(Radio *r, const uint8_t *bytes, size_t n)
{
    for (size_t i = 0; i < n && r->robot_rx_count < ROBOT_RX_MAX; i++) {
        r->robot_rx[(r->robot_rx_head + r->robot_rx_count) % ROBOT_RX_MAX] = bytes[i];
        r->robot_rx_count++;
    }
}

static void deliver(Radio *r, const Flight *f)
{
    if (f->lost) return;
    uint8_t out[LINK_UART_FRAME_MAX];
    if (f->dir == RADIO_LOG_TO_ROBOT) {
        r->stats.to_robot.delivered++;
        if (r->robot_port == PORT_ENDPOINT) {
            size_t n = link_robot_packet(&r->robot, r->now, f->data, f->len, out);
            if (n) give(r, MOD_ROBOT, out, n);
        } else {
            to_robot_rx(r, out, link_uart_encode(f->data, f->len, out));
        }
    } else {
        r->stats.to_pc.delivered++;
        log_flight(r, f);
        if (r->pc_port == PORT_ENDPOINT) {
            link_master_packet(&r->master, r->now, f->data, f->len);
        } else {
            size_t n = link_uart_encode(f->data, f->len, out);
            if (write_all(r->pty_fd, out, n) != 0) r->stats.pty_drops++;
        }
    }
}

static void deliver_arrived(Radio *r)
{
    for (;;) {
        int best = -1;
        for (int i = 0; i < r->nflight; i++)
            if ((int32_t)(r->now - r->flight[i].arrive) >= 0 &&
                (best < 0 || (int32_t)(r->flight[i].arrive - r->flight[best].arrive) < 0))
                best = i;
        if (best < 0) return;
        Flight f = r->flight[best];
        r->flight[best] = r->flight[--r->nflight];
        deliver(r, &f);
    }
}

/* ------------------------------------------------------------------------ */
/* UART sides                                                                */

void radio_uart_from_robot(Radio *r, uint8_t byte)
{
    uint8_t pkt[LINK_PACKET_MAX];
    size_t n;
    link_uart_put(&r->robot_in, byte);
    while ((n = link_uart_pop(&r->robot_in, pkt)) > 0) give(r, MOD_ROBOT, pkt, n);
    r->robot_in_last = r->now;
}

bool radio_uart_to_robot(Radio *r, uint8_t *byte)
{
    if (r->robot_rx_count == 0) return false;
    *byte = r->robot_rx[r->robot_rx_head];
    r->robot_rx_head = (uint16_t)((r->robot_rx_head + 1) % ROBOT_RX_MAX);
    r->robot_rx_count--;
    return true;
}

static int read_pty(Radio *r, char *err, size_t errlen)
{
    uint8_t buf[256], pkt[LINK_PACKET_MAX];
    size_t n;
    ssize_t got = read(r->pty_fd, buf, sizeof buf);
    if (got < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != EIO) {
        snprintf(err, errlen, "radio: pty read failed: %s", strerror(errno));
        return -1;
    }
    for (ssize_t i = 0; i < got; i++) {
        link_uart_put(&r->pty_in, buf[i]);
        while ((n = link_uart_pop(&r->pty_in, pkt)) > 0) give(r, MOD_PC, pkt, n);
    }
    if (got <= 0)
        while ((n = link_uart_idle(&r->pty_in, pkt)) > 0) give(r, MOD_PC, pkt, n);
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Stepping                                                                  */

/* The earlier of two times not before r->now. */
static uint32_t earlier(const Radio *r, uint32_t a, uint32_t b)
{
    return (uint32_t)(a - r->now) < (uint32_t)(b - r->now) ? a : b;
}

/* The first ms after r->now at which a step can do anything: a flight
 * arriving, a held packet free to go, the master's next poll.  Nothing
 * but a step changes these (a host's LinkRobot calls only change what the
 * robot answers when it is polled); a pty or a UART side is read every
 * ms.  A time already past counts as now. */
static uint32_t next_due(const Radio *r)
{
    if (r->pc_port != PORT_ENDPOINT || r->robot_port != PORT_ENDPOINT) return r->now + 1;
    uint32_t due = link_master_poll_due(&r->master, r->now + 1);
    for (int i = 0; i < r->nflight; i++) {
        uint32_t a = r->flight[i].arrive;
        due = earlier(r, due, (int32_t)(a - r->now) > 0 ? a : r->now + 1);
    }
    for (int k = 0; k < 2; k++) {
        const Module *m = &r->mod[k];
        if (!m->held) continue;
        uint32_t go = (int32_t)(m->ready_at - r->air_until) > 0 ? m->ready_at : r->air_until;
        due = earlier(r, due, (int32_t)(go - r->now) > 0 ? go : r->now + 1);
    }
    return due;
}

bool radio_due(const Radio *r, uint32_t now_ms) { return (int32_t)(now_ms - r->due) >= 0; }
uint32_t radio_due_at(const Radio *r) { return r->due; }

int radio_step(Radio *r, uint32_t now_ms, char *err, size_t errlen)
{
    bool due = radio_due(r, now_ms);
    r->now = now_ms;
    if (!due) return 0; /* every test below would fail: most ms */
    deliver_arrived(r);
    uint8_t pkt[LINK_PACKET_MAX];
    if (r->pc_port == PORT_ENDPOINT) {
        size_t n = link_master_poll(&r->master, now_ms, pkt);
        if (n) give(r, MOD_PC, pkt, n);
    } else if (read_pty(r, err, errlen) != 0) {
        return -1;
    }
    /* a UART sends a frame without pauses, but at 9600 baud a byte takes
     * about a millisecond, so only a line quiet for a few ms means that a
     * false sync is holding a frame back */
    if (r->robot_port == PORT_UART && (uint32_t)(now_ms - r->robot_in_last) >= RADIO_UART_IDLE_MS) {
        size_t n;
        while ((n = link_uart_idle(&r->robot_in, pkt)) > 0) give(r, MOD_ROBOT, pkt, n);
    }
    /* The robot answers first when both could go: it was spoken to. */
    try_start(r, MOD_ROBOT);
    try_start(r, MOD_PC);
    r->due = next_due(r);
    if (r->log_failed) {
        snprintf(err, errlen, "radio: cannot write the radio log");
        return -1;
    }
    return 0;
}

RadioTelemetry *radio_telemetry(Radio *r) { return &r->telemetry; }

bool radio_idle(const Radio *r)
{
    /* The master polls for ever, so packets are nearly always in flight;
     * what matters is that nothing of value waits on the robot's side. */
    for (int i = 0; i < r->nflight; i++)
        if (r->flight[i].dir == RADIO_LOG_TO_PC) return false;
    return !r->mod[MOD_ROBOT].held && r->robot.txq_count == 0 &&
           link_robot_nodes_pending(&r->robot) == 0 && link_master_commands_pending(&r->master) == 0;
}
