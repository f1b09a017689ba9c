/*
 * link_text.c - the text and JSON forms of link messages (link_text.h).
 *
 * Formatting and parsing share one field table per message type in
 * spirit, not in code: each type is a handful of lines either way, and the
 * node and command types reuse graph_io's and command.c's own text so that
 * a node looks the same in botmon's output, in a graph dump and in a test
 * vector.  The parser is strict (every field present once, every value in
 * range) because its main user is the test-vector suite, where a typo must
 * fail loudly rather than test the wrong thing.
 */

#include "api/host/link_text.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/command.h"
#include "api/host/graph_io.h"
#include "api/host/strbuf.h"

static const char *const ai_names[] = {"idle",         "mapping",   "loop_closed",
                                       "navigating",   "goal_reached", "pool_full",
                                       "lost",         "bad_command", "collision",
                                       "gave_up",      "stuck",       "explored"};
static const char *const kind_names[] = {"none", "hallway", "wall", "unknown"};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

const char *link_text_status_name(unsigned s) { return s < COUNT(ai_names) ? ai_names[s] : "?"; }

static void add_ir(char *buf, size_t len, size_t *at, uint8_t v, bool first)
{
    const char *sep = first ? "" : ",";
    if (v == IR_NONE)
        strbuf_add(buf, len, at, "%snone", sep);
    else
        strbuf_add(buf, len, at, "%s%u", sep, (unsigned)v);
}

/* Text escaped for both forms: printable ASCII as is, '"' and '\' with a
 * backslash, everything else as \xHH. */
static void add_quoted(char *buf, size_t len, size_t *at, const char *s, size_t n)
{
    strbuf_add(buf, len, at, "\"");
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c == '"' || c == '\\')
            strbuf_add(buf, len, at, "\\%c", c);
        else if (c >= 0x20 && c < 0x7F)
            strbuf_add(buf, len, at, "%c", c);
        else
            strbuf_add(buf, len, at, "\\x%02x", c);
    }
    strbuf_add(buf, len, at, "\"");
}

int link_text_format(const LinkMsg *m, char *buf, size_t len)
{
    size_t at = 0;
    if (len > 0) buf[0] = '\0';
    strbuf_add(buf, len, &at, "%s", link_type_name(m->type));
    switch (m->type) {
    case LINK_MSG_STATUS: {
        const LinkStatus *s = &m->u.status;
        strbuf_add(buf, len, &at, " flags=0x%04x txq=%u rxq=%u hbridge=0x%02x temp=%d", s->flags, s->txq,
            s->rxq, s->hbridge, s->temp);
        if (s->ai_status < COUNT(ai_names))
            strbuf_add(buf, len, &at, " ai=%s", ai_names[s->ai_status]);
        else
            strbuf_add(buf, len, &at, " ai=%u", s->ai_status);
        strbuf_add(buf, len, &at, " arg=%u ticks=%lu", s->ai_arg, (unsigned long)s->ticks);
        break;
    }
    case LINK_MSG_POSE: {
        const LinkPose *p = &m->u.pose;
        strbuf_add(buf, len, &at, " x=%d y=%d heading=%d enc1=%d enc2=%d", p->x, p->y, p->heading, p->enc1,
            p->enc2);
        break;
    }
    case LINK_MSG_SENSORS: {
        const LinkSensors *s = &m->u.sensors;
        strbuf_add(buf, len, &at, " ir=");
        for (int i = 0; i < 5; i++) add_ir(buf, len, &at, s->ir[i], i == 0);
        strbuf_add(buf, len, &at, " sonar=%u bumps=0x%02x kinds=%s,%s,%s", s->sonar, s->bumps,
            kind_names[link_kinds_get(s->kinds, 0)], kind_names[link_kinds_get(s->kinds, 1)],
            kind_names[link_kinds_get(s->kinds, 2)]);
        break;
    }
    case LINK_MSG_NODE: {
        char node[512];
        graph_io_node_format(&m->u.node.node, NULL, node, sizeof node);
        strbuf_add(buf, len, &at, " ver=%u %s", m->u.node.ver, node);
        break;
    }
    case LINK_MSG_TEXT:
        strbuf_add(buf, len, &at, " ");
        add_quoted(buf, len, &at, m->u.text.text, m->u.text.len);
        break;
    case LINK_MSG_CMDACK: strbuf_add(buf, len, &at, " seq=%u", m->u.cmdack); break;
    case LINK_MSG_VALUE: strbuf_add(buf, len, &at, " key=%s value=%ld", m->u.value.key, (long)m->u.value.value); break;
    case LINK_MSG_ACK: strbuf_add(buf, len, &at, " id=%u ver=%u", m->u.ack.id, m->u.ack.ver); break;
    case LINK_MSG_COMMAND: {
        char words[96];
        command_format(&m->u.command.cmd, words, sizeof words);
        strbuf_add(buf, len, &at, " seq=%u %s", m->u.command.seq, words);
        break;
    }
    default: strbuf_add(buf, len, &at, " type=0x%02x", m->type); break;
    }
    return (int)at;
}

/* ------------------------------------------------------------------------ */
/* Parsing                                                                   */

static int perr(char *err, size_t errlen, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int perr(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

static bool to_long(const char *s, long lo, long hi, long *out)
{
    if (*s == '\0') return false;
    errno = 0;
    char *end;
    long v = strtol(s, &end, 0); /* 0: flags and bumps are written in hex */
    if (*end != '\0' || errno != 0 || v < lo || v > hi) return false;
    *out = v;
    return true;
}

/* The key=value words of a line, each key once, in any order. */
#define MAX_FIELDS 12
typedef struct Fields {
    int n;
    char *key[MAX_FIELDS];
    char *val[MAX_FIELDS];
    bool used[MAX_FIELDS];
} Fields;

static int split_fields(char *s, Fields *f, char *err, size_t errlen)
{
    char *save = NULL;
    f->n = 0;
    for (char *w = strtok_r(s, " \t", &save); w; w = strtok_r(NULL, " \t", &save)) {
        char *eq = strchr(w, '=');
        if (eq == NULL) return perr(err, errlen, "expected key=value, got '%.30s'", w);
        if (f->n == MAX_FIELDS) return perr(err, errlen, "too many fields");
        *eq = '\0';
        for (int i = 0; i < f->n; i++)
            if (strcmp(f->key[i], w) == 0) return perr(err, errlen, "key '%.30s' given twice", w);
        f->key[f->n] = w;
        f->val[f->n] = eq + 1;
        f->used[f->n] = false;
        f->n++;
    }
    return 0;
}

static const char *field(Fields *f, const char *key)
{
    for (int i = 0; i < f->n; i++) {
        if (strcmp(f->key[i], key) == 0) {
            f->used[i] = true;
            return f->val[i];
        }
    }
    return NULL;
}

static int get_num(Fields *f, const char *key, long lo, long hi, long *out, char *err, size_t errlen)
{
    const char *v = field(f, key);
    if (v == NULL) return perr(err, errlen, "missing %s", key);
    if (!to_long(v, lo, hi, out)) return perr(err, errlen, "bad %s '%.30s'", key, v);
    return 0;
}

static int all_used(const Fields *f, char *err, size_t errlen)
{
    for (int i = 0; i < f->n; i++)
        if (!f->used[i]) return perr(err, errlen, "unknown key '%.30s'", f->key[i]);
    return 0;
}

static int parse_status(Fields *f, LinkStatus *s, char *err, size_t errlen)
{
    long v[7];
    if (get_num(f, "flags", 0, 0xFFFF, &v[0], err, errlen) || get_num(f, "txq", 0, 255, &v[1], err, errlen) ||
        get_num(f, "rxq", 0, 255, &v[2], err, errlen) ||
        get_num(f, "hbridge", 0, 255, &v[3], err, errlen) ||
        get_num(f, "temp", -128, 127, &v[4], err, errlen) ||
        get_num(f, "arg", 0, 0xFFFF, &v[5], err, errlen) ||
        get_num(f, "ticks", 0, 0xFFFFFFFFL, &v[6], err, errlen))
        return -1;
    const char *ai = field(f, "ai");
    if (ai == NULL) return perr(err, errlen, "missing ai");
    long a = -1;
    for (size_t i = 0; i < COUNT(ai_names); i++)
        if (strcmp(ai, ai_names[i]) == 0) a = (long)i;
    if (a < 0 && !to_long(ai, 0, 255, &a)) return perr(err, errlen, "bad ai '%.30s'", ai);
    *s = (LinkStatus){(uint16_t)v[0], (uint8_t)v[1], (uint8_t)v[2], (uint8_t)v[3],
                      (int8_t)v[4], (uint8_t)a, (uint16_t)v[5], (uint32_t)v[6]};
    return 0;
}

static int parse_pose(Fields *f, LinkPose *p, char *err, size_t errlen)
{
    long v[5];
    static const char *const keys[5] = {"x", "y", "heading", "enc1", "enc2"};
    for (int i = 0; i < 5; i++)
        if (get_num(f, keys[i], INT16_MIN, INT16_MAX, &v[i], err, errlen)) return -1;
    *p = (LinkPose){(int16_t)v[0], (int16_t)v[1], (int16_t)v[2], (int16_t)v[3], (int16_t)v[4]};
    return 0;
}

static int parse_sensors(Fields *f, LinkSensors *s, char *err, size_t errlen)
{
    long sonar, bumps;
    if (get_num(f, "sonar", 0, 0xFFFF, &sonar, err, errlen) ||
        get_num(f, "bumps", 0, 255, &bumps, err, errlen))
        return -1;
    const char *ir = field(f, "ir"), *kinds = field(f, "kinds");
    if (ir == NULL || kinds == NULL) return perr(err, errlen, "missing %s", ir ? "kinds" : "ir");
    char copy[128], *save = NULL;
    snprintf(copy, sizeof copy, "%s", ir);
    int n = 0;
    for (char *w = strtok_r(copy, ",", &save); w; w = strtok_r(NULL, ",", &save), n++) {
        long v;
        if (n == 5) return perr(err, errlen, "ir wants 5 readings");
        if (strcmp(w, "none") == 0)
            v = IR_NONE;
        else if (!to_long(w, 0, 254, &v))
            return perr(err, errlen, "bad ir reading '%.30s'", w);
        s->ir[n] = (uint8_t)v;
    }
    if (n != 5) return perr(err, errlen, "ir wants 5 readings");
    snprintf(copy, sizeof copy, "%s", kinds);
    n = 0;
    int16_t k3[3] = { 0, 0, 0 };
    for (char *w = strtok_r(copy, ",", &save); w; w = strtok_r(NULL, ",", &save), n++) {
        int k = -1;
        for (int i = 0; i < 4; i++)
            if (strcmp(w, kind_names[i]) == 0) k = i;
        if (k < 0 || n == 3) return perr(err, errlen, "bad kinds '%.30s'", kinds);
        k3[n] = (int16_t)k;
    }
    if (n != 3) return perr(err, errlen, "kinds wants 3 names");
    s->kinds = link_kinds_pack(k3);
    s->sonar = (uint16_t)sonar;
    s->bumps = (uint8_t)bumps;
    return 0;
}

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

static int parse_text(const char *s, LinkText *t, char *err, size_t errlen)
{
    while (*s == ' ') s++;
    if (*s++ != '"') return perr(err, errlen, "text wants a quoted string");
    size_t n = 0;
    for (; *s != '"'; s++) {
        int c = (unsigned char)*s;
        if (c == '\0') return perr(err, errlen, "unterminated string");
        if (c == '\\') {
            s++;
            if (*s == 'x' && hexval(s[1]) >= 0 && hexval(s[2]) >= 0) {
                c = hexval(s[1]) * 16 + hexval(s[2]);
                s += 2;
            } else if (*s == '"' || *s == '\\') {
                c = (unsigned char)*s;
            } else {
                return perr(err, errlen, "bad escape in string");
            }
        }
        if (n == LINK_TEXT_MAX) return perr(err, errlen, "text longer than %d bytes", LINK_TEXT_MAX);
        t->text[n++] = (char)c;
    }
    s++;
    while (*s == ' ') s++;
    if (*s != '\0') return perr(err, errlen, "junk after string");
    t->text[n] = '\0';
    t->len = (uint8_t)n;
    return 0;
}

/* "seq=N rest": the sequence number of a command line. */
static int parse_seq_prefix(char *s, long *seq, char **rest, char *err, size_t errlen)
{
    while (*s == ' ') s++;
    if (strncmp(s, "seq=", 4) != 0) return perr(err, errlen, "missing seq");
    char *end = strchr(s, ' ');
    if (end != NULL) *end = '\0';
    if (!to_long(s + 4, 0, 255, seq)) return perr(err, errlen, "bad seq '%.30s'", s + 4);
    *rest = end ? end + 1 : s + strlen(s);
    return 0;
}

static int parse_body(const char *type, char *rest, LinkMsg *m, char *err, size_t errlen)
{
    Fields f;
    long v, w;
    if (strcmp(type, "text") == 0) {
        m->type = LINK_MSG_TEXT;
        return parse_text(rest, &m->u.text, err, errlen);
    }
    if (strcmp(type, "node") == 0) {
        m->type = LINK_MSG_NODE;
        while (*rest == ' ') rest++;
        if (strncmp(rest, "ver=", 4) != 0) return perr(err, errlen, "missing ver");
        char *end = strchr(rest, ' ');
        if (end == NULL) return perr(err, errlen, "node fields missing");
        *end = '\0';
        if (!to_long(rest + 4, 0, 255, &v)) return perr(err, errlen, "bad ver '%.30s'", rest + 4);
        m->u.node.ver = (uint8_t)v;
        return graph_io_node_parse(end + 1, &m->u.node.node, NULL, err, errlen);
    }
    if (strcmp(type, "command") == 0) {
        m->type = LINK_MSG_COMMAND;
        if (parse_seq_prefix(rest, &v, &rest, err, errlen)) return -1;
        m->u.command.seq = (uint8_t)v;
        int rc = command_parse(rest, &m->u.command.cmd, err, errlen);
        return rc == 1 ? 0 : rc == 0 ? perr(err, errlen, "command words missing") : -1;
    }
    if (split_fields(rest, &f, err, errlen)) return -1;
    if (strcmp(type, "status") == 0) {
        m->type = LINK_MSG_STATUS;
        if (parse_status(&f, &m->u.status, err, errlen)) return -1;
    } else if (strcmp(type, "pose") == 0) {
        m->type = LINK_MSG_POSE;
        if (parse_pose(&f, &m->u.pose, err, errlen)) return -1;
    } else if (strcmp(type, "sensors") == 0) {
        m->type = LINK_MSG_SENSORS;
        if (parse_sensors(&f, &m->u.sensors, err, errlen)) return -1;
    } else if (strcmp(type, "cmdack") == 0) {
        m->type = LINK_MSG_CMDACK;
        if (get_num(&f, "seq", 0, 255, &v, err, errlen)) return -1;
        m->u.cmdack = (uint8_t)v;
    } else if (strcmp(type, "value") == 0) {
        m->type = LINK_MSG_VALUE;
        const char *key = field(&f, "key");
        if (key == NULL || strlen(key) > ROBOT_VALUE_KEY_MAX || !link_value_key_valid(key))
            return perr(err, errlen, "value wants key=K, 1 to %d printable characters", ROBOT_VALUE_KEY_MAX);
        snprintf(m->u.value.key, sizeof m->u.value.key, "%s", key);
        if (get_num(&f, "value", INT32_MIN, INT32_MAX, &v, err, errlen)) return -1;
        m->u.value.value = (int32_t)v;
    } else if (strcmp(type, "ack") == 0) {
        m->type = LINK_MSG_ACK;
        if (get_num(&f, "id", 0, 0xFFFF, &v, err, errlen) || get_num(&f, "ver", 0, 255, &w, err, errlen))
            return -1;
        m->u.ack.id = (uint16_t)v;
        m->u.ack.ver = (uint8_t)w;
    } else {
        return perr(err, errlen, "unknown message type '%.30s'", type);
    }
    return all_used(&f, err, errlen);
}

int link_text_parse(const char *text, LinkMsg *msg, char *err, size_t errlen)
{
    char line[1024];
    if (strlen(text) >= sizeof line) return perr(err, errlen, "line too long");
    strcpy(line, text);
    size_t n = strlen(line);
    while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r' || line[n - 1] == ' ')) line[--n] = '\0';
    char *type = line;
    while (*type == ' ') type++;
    char *rest = type + strcspn(type, " ");
    if (*rest != '\0') *rest++ = '\0';
    LinkMsg m;
    memset(&m, 0, sizeof m);
    if (parse_body(type, rest, &m, err, errlen) != 0) return -1;
    *msg = m;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* JSON                                                                      */

static void json_id(char *buf, size_t len, size_t *at, uint16_t id)
{
    if (id == ROBOT_NODE_NONE)
        strbuf_add(buf, len, at, "null");
    else
        strbuf_add(buf, len, at, "%u", id);
}

static void json_node(const LinkNodeMsg *nm, char *buf, size_t len, size_t *at)
{
    static const char *const types[] = {"?", "landmark", "decision", "unknown"};
    static const char *const events[] = {"none", "closer", "further", "gain", "loss"};
    static const char *const paths[] = {"none", "hallway", "wall", "unknown", "explored"};
    const RobotNode *n = &nm->node;
    strbuf_add(buf, len, at, ",\"ver\":%u,\"id\":%u,\"kind\":\"%s\",\"heading\":\"%s\",\"x\":%d,\"y\":%d,\"links\":[",
        nm->ver, n->id, types[n->type & 3u], command_dir_name(n->heading), n->x, n->y);
    for (int d = 0; d < ROBOT_DIRS; d++) {
        if (d) strbuf_add(buf, len, at, ",");
        json_id(buf, len, at, n->link[d]);
    }
    strbuf_add(buf, len, at, "],\"loop\":");
    json_id(buf, len, at, n->loop);
    strbuf_add(buf, len, at, ",\"side\":\"%s\",\"event\":\"%s\",\"size\":%d,\"path\":[", command_side_name(n->side),
        n->event < 5 ? events[n->event] : "?", n->size);
    for (int d = 0; d < ROBOT_DIRS; d++)
        strbuf_add(buf, len, at, "%s\"%s\"", d ? "," : "", n->path[d] < 5 ? paths[n->path[d]] : "?");
    strbuf_add(buf, len, at, "],\"parent\":");
    json_id(buf, len, at, n->parent);
}

int link_text_json(const LinkMsg *m, uint32_t t_ms, const char *from, char *buf, size_t len)
{
    size_t at = 0;
    if (len > 0) buf[0] = '\0';
    strbuf_add(buf, len, &at, "{\"t\":%lu,\"from\":\"%s\",\"type\":\"%s\"", (unsigned long)t_ms, from,
        link_type_name(m->type));
    switch (m->type) {
    case LINK_MSG_STATUS: {
        const LinkStatus *s = &m->u.status;
        strbuf_add(buf, len, &at,
            ",\"flags\":%u,\"txq\":%u,\"rxq\":%u,\"hbridge\":%u,\"temp\":%d,\"ai\":\"%s\",\"arg\":%u,\"ticks\":%lu",
            s->flags, s->txq, s->rxq, s->hbridge, s->temp, link_text_status_name(s->ai_status), s->ai_arg,
            (unsigned long)s->ticks);
        break;
    }
    case LINK_MSG_POSE: {
        const LinkPose *p = &m->u.pose;
        strbuf_add(buf, len, &at, ",\"x\":%d,\"y\":%d,\"heading\":%d,\"enc1\":%d,\"enc2\":%d", p->x, p->y,
            p->heading, p->enc1, p->enc2);
        break;
    }
    case LINK_MSG_SENSORS: {
        const LinkSensors *s = &m->u.sensors;
        strbuf_add(buf, len, &at, ",\"ir\":[");
        for (int i = 0; i < 5; i++) {
            if (i) strbuf_add(buf, len, &at, ",");
            if (s->ir[i] == IR_NONE)
                strbuf_add(buf, len, &at, "null");
            else
                strbuf_add(buf, len, &at, "%u", s->ir[i]);
        }
        strbuf_add(buf, len, &at, "],\"sonar\":%u,\"bumps\":%u,\"kinds\":[\"%s\",\"%s\",\"%s\"]", s->sonar,
            s->bumps, kind_names[s->kinds & 3u], kind_names[(s->kinds >> 2) & 3u],
            kind_names[(s->kinds >> 4) & 3u]);
        break;
    }
    case LINK_MSG_NODE: json_node(&m->u.node, buf, len, &at); break;
    case LINK_MSG_TEXT: {
        /* JSON has no \x escape: use \u00HH for control bytes, and keep
         * bytes >= 0x80 out of the string the same way. */
        strbuf_add(buf, len, &at, ",\"text\":\"");
        for (size_t i = 0; i < m->u.text.len; i++) {
            unsigned char c = (unsigned char)m->u.text.text[i];
            if (c == '"' || c == '\\')
                strbuf_add(buf, len, &at, "\\%c", c);
            else if (c >= 0x20 && c < 0x7F)
                strbuf_add(buf, len, &at, "%c", c);
            else
                strbuf_add(buf, len, &at, "\\u%04x", c);
        }
        strbuf_add(buf, len, &at, "\"");
        break;
    }
    case LINK_MSG_CMDACK: strbuf_add(buf, len, &at, ",\"seq\":%u", m->u.cmdack); break;
    case LINK_MSG_VALUE: /* the key is printable ASCII, but may hold a quote or a backslash */
        strbuf_add(buf, len, &at, ",\"key\":\"");
        for (const char *k = m->u.value.key; *k; k++) strbuf_add(buf, len, &at, *k == '"' || *k == '\\' ? "\\%c" : "%c", *k);
        strbuf_add(buf, len, &at, "\",\"value\":%ld", (long)m->u.value.value);
        break;
    case LINK_MSG_ACK: strbuf_add(buf, len, &at, ",\"id\":%u,\"ver\":%u", m->u.ack.id, m->u.ack.ver); break;
    case LINK_MSG_COMMAND: {
        char words[96];
        command_format(&m->u.command.cmd, words, sizeof words);
        strbuf_add(buf, len, &at, ",\"seq\":%u,\"command\":\"%s\"", m->u.command.seq, words);
        break;
    }
    default: break;
    }
    strbuf_add(buf, len, &at, "}");
    return (int)at;
}
