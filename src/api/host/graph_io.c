/*
 * graph_io.c - the graph dump: write a robot graph as text, read it back
 * strictly.
 *
 * A dump is a header "navbot-graph 1 nodes=N [origin=X,Y,HEADING]" and then
 * key=value fields (docs/graph-format.md).  The header's count lets the
 * reader tell a cut-off file from a short graph.  The reader trusts
 * nothing: every key must be known and appear once, every value must parse
 * completely and be in range, ids must be unique, and a second pass checks
 * that every link and parent names a node of the same file.  The first
 * problem found is reported as "NAME:LINE: message" and nothing is
 * returned, so a caller never acts on half a graph.
 *
 * The writer always writes the fields every node has, and the type's own
 * fields (event and size for landmarks, path for decisions, parent for
 * unknown areas) plus any other field that differs from its default, so
 * that reading a dump gives back exactly the structs that were written.
 */

#include "api/host/graph_io.h"
#include "api/host/num.h"
#include "api/host/strbuf.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define GRAPH_VERSION 1
#define LINE_MAX_LEN 1024

static const char *const type_names[] = {"?", "landmark", "decision", "unknown"};
static const char *const dir_names[] = {"east", "north", "west", "south"};
static const char *const side_names[] = {"right", "left"};
static const char *const event_names[] = {"none", "closer", "further", "gain", "loss"};
static const char *const path_names[] = {"none", "hallway", "wall", "unknown", "explored"};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

static const char *name_of(const char *const *names, size_t n, unsigned v)
{
    return v < n ? names[v] : "?";
}

/* ------------------------------------------------------------------------ */
/* Writing                                                                   */

static void add_id(char *buf, size_t len, size_t *at, const char *prefix, uint16_t id)
{
    if (id == ROBOT_NODE_NONE)
        strbuf_add(buf, len, at, "%s-", prefix);
    else
        strbuf_add(buf, len, at, "%s%u", prefix, (unsigned)id);
}

int graph_io_node_format(const RobotNode *n, const GraphTruth *truth, char *buf, size_t len)
{
    size_t at = 0;
    if (len > 0) buf[0] = '\0';
    strbuf_add(buf, len, &at, "id=%u type=%s heading=%s x=%d y=%d", (unsigned)n->id,
        name_of(type_names, COUNT(type_names), n->type),
        name_of(dir_names, COUNT(dir_names), n->heading), (int)n->x, (int)n->y);
    for (int d = 0; d < ROBOT_DIRS; d++) add_id(buf, len, &at, d == 0 ? " links=" : ",", n->link[d]);
    add_id(buf, len, &at, " loop=", n->loop);
    strbuf_add(buf, len, &at, " side=%s", name_of(side_names, COUNT(side_names), n->side));
    if (n->type == ROBOT_NODE_LANDMARK || n->event != 0 || n->size != 0)
        strbuf_add(buf, len, &at, " event=%s size=%d", name_of(event_names, COUNT(event_names), n->event),
            (int)n->size);
    bool any_path = false;
    for (int d = 0; d < ROBOT_DIRS; d++) any_path |= n->path[d] != 0;
    if (n->type == ROBOT_NODE_DECISION || any_path) {
        for (int d = 0; d < ROBOT_DIRS; d++)
            strbuf_add(buf, len, &at, "%s%s", d == 0 ? " path=" : ",",
                name_of(path_names, COUNT(path_names), n->path[d]));
    }
    if (n->type == ROBOT_NODE_UNKNOWN || n->parent != ROBOT_NODE_NONE)
        add_id(buf, len, &at, " parent=", n->parent);
    if (truth != NULL && truth->valid)
        strbuf_add(buf, len, &at, " truth=%.3f,%.3f,%.3f", truth->x, truth->y, truth->heading);
    return (int)at;
}

int graph_io_write(FILE *f, const RobotNode *nodes, size_t count, const GraphTruth *truth,
                const GraphTruth *origin)
{
    if (fprintf(f, "navbot-graph %d nodes=%zu", GRAPH_VERSION, count) < 0) return -1;
    if (origin && origin->valid &&
        fprintf(f, " origin=%.3f,%.3f,%.3f", origin->x, origin->y, origin->heading) < 0)
        return -1;
    if (fputc('\n', f) == EOF) return -1;
    for (size_t i = 0; i < count; i++) {
        char line[LINE_MAX_LEN];
        graph_io_node_format(&nodes[i], truth ? &truth[i] : NULL, line, sizeof line);
        if (fprintf(f, "node %s\n", line) < 0) return -1;
    }
    return fflush(f) == 0 && !ferror(f) ? 0 : -1;
}

/* ------------------------------------------------------------------------ */
/* Parsing one node line                                                     */

/* Numbers by the one rule (num.h). */
static bool parse_int(const char *s, long lo, long hi, long *out)
{
    double v;
    char msg[160];
    if (*s == '+' || num_parse(s, (NumRange){ (double)lo, (double)hi, false, true }, &v, msg, sizeof msg) != 0)
        return false;
    *out = (long)v;
    return true;
}

static bool parse_id(const char *s, uint16_t *out)
{
    long v;
    if (strcmp(s, "-") == 0) {
        *out = ROBOT_NODE_NONE;
        return true;
    }
    if (!parse_int(s, 0, ROBOT_NODE_NONE - 1, &v)) return false;
    *out = (uint16_t)v;
    return true;
}

static int parse_name(const char *s, const char *const *names, size_t n, size_t first)
{
    for (size_t i = first; i < n; i++)
        if (strcmp(s, names[i]) == 0) return (int)i;
    return -1;
}

/* Split "a,b,c,d" into exactly `want` parts (modifies s). */
static bool split_list(char *s, char **parts, int want)
{
    int n = 0;
    for (char *p = s;; p++) {
        if (n == want) return false;
        parts[n++] = p;
        p = strchr(p, ',');
        if (p == NULL) break;
        *p = '\0';
    }
    return n == want;
}

static bool parse_pose(const char *s, GraphTruth *out);

enum {
    K_ID, K_TYPE, K_HEADING, K_X, K_Y, K_LINKS, K_LOOP, K_SIDE, K_EVENT, K_SIZE, K_PATH,
    K_PARENT, K_TRUTH, K_COUNT
};
static const char *const key_names[K_COUNT] = {"id",   "type", "heading", "x",     "y",
                                               "links", "loop", "side",   "event", "size",
                                               "path", "parent", "truth"};
#define REQUIRED_KEYS 8 /* id .. side */

static int bad_value(const char *key, const char *val, char *err, size_t errlen)
{
    snprintf(err, errlen, "bad %s '%.40s'", key, val);
    return -1;
}

static int parse_field(int k, char *val, RobotNode *n, GraphTruth *t, char *err, size_t errlen)
{
    long v;
    int i;
    char *parts[ROBOT_DIRS];
    switch (k) {
    case K_ID:
        if (!parse_int(val, 0, ROBOT_NODE_NONE - 1, &v)) break;
        n->id = (uint16_t)v;
        return 0;
    case K_TYPE:
        if ((i = parse_name(val, type_names, COUNT(type_names), 1)) < 0) break;
        n->type = (uint8_t)i;
        return 0;
    case K_HEADING:
        if ((i = parse_name(val, dir_names, COUNT(dir_names), 0)) < 0) break;
        n->heading = (uint8_t)i;
        return 0;
    case K_X:
    case K_Y:
    case K_SIZE:
        if (!parse_int(val, INT16_MIN, INT16_MAX, &v)) break;
        *(k == K_X ? &n->x : k == K_Y ? &n->y : &n->size) = (int16_t)v;
        return 0;
    case K_LINKS: {
        char copy[LINE_MAX_LEN];
        snprintf(copy, sizeof copy, "%s", val);
        if (!split_list(copy, parts, ROBOT_DIRS)) break;
        for (int d = 0; d < ROBOT_DIRS; d++)
            if (!parse_id(parts[d], &n->link[d])) return bad_value("link", parts[d], err, errlen);
        return 0;
    }
    case K_LOOP: return parse_id(val, &n->loop) ? 0 : bad_value("loop", val, err, errlen);
    case K_PARENT: return parse_id(val, &n->parent) ? 0 : bad_value("parent", val, err, errlen);
    case K_SIDE:
        if ((i = parse_name(val, side_names, COUNT(side_names), 0)) < 0) break;
        n->side = (uint8_t)i;
        return 0;
    case K_EVENT:
        if ((i = parse_name(val, event_names, COUNT(event_names), 0)) < 0) break;
        n->event = (uint8_t)i;
        return 0;
    case K_PATH: {
        char copy[LINE_MAX_LEN];
        snprintf(copy, sizeof copy, "%s", val);
        if (!split_list(copy, parts, ROBOT_DIRS)) break;
        for (int d = 0; d < ROBOT_DIRS; d++) {
            if ((i = parse_name(parts[d], path_names, COUNT(path_names), 0)) < 0)
                return bad_value("path", parts[d], err, errlen);
            n->path[d] = (uint8_t)i;
        }
        return 0;
    }
    case K_TRUTH: {
        GraphTruth pose;
        if (!parse_pose(val, &pose)) return bad_value("truth", val, err, errlen);
        if (t != NULL) *t = pose;
        return 0;
    }
    }
    return bad_value(key_names[k], val, err, errlen);
}

int graph_io_node_parse(const char *text, RobotNode *node, GraphTruth *truth, char *err,
                     size_t errlen)
{
    char line[LINE_MAX_LEN];
    if (strlen(text) >= sizeof line) {
        snprintf(err, errlen, "line too long");
        return -1;
    }
    strcpy(line, text);
    RobotNode n;
    memset(&n, 0, sizeof n);
    n.parent = ROBOT_NODE_NONE;
    GraphTruth t = { .valid = false };
    bool seen[K_COUNT] = {false};
    char *save = NULL;
    for (char *w = strtok_r(line, " \t\r\n", &save); w != NULL; w = strtok_r(NULL, " \t\r\n", &save)) {
        char *eq = strchr(w, '=');
        if (eq == NULL) {
            snprintf(err, errlen, "expected key=value, got '%.40s'", w);
            return -1;
        }
        *eq = '\0';
        int k = -1;
        for (int i = 0; i < K_COUNT; i++)
            if (strcmp(w, key_names[i]) == 0) k = i;
        if (k < 0) {
            snprintf(err, errlen, "unknown key '%.40s'", w);
            return -1;
        }
        if (seen[k]) {
            snprintf(err, errlen, "key '%s' given twice", w);
            return -1;
        }
        seen[k] = true;
        if (parse_field(k, eq + 1, &n, &t, err, errlen) != 0) return -1;
    }
    for (int k = 0; k < REQUIRED_KEYS; k++) {
        if (!seen[k]) {
            snprintf(err, errlen, "missing key '%s'", key_names[k]);
            return -1;
        }
    }
    *node = n;
    if (truth != NULL) *truth = t;
    return 0;
}

/* ------------------------------------------------------------------------ */
/* Reading a dump                                                            */

typedef struct Reader {
    FILE *f;
    const char *name;
    unsigned line;
    char *err;
    size_t errlen;
    char buf[LINE_MAX_LEN + 2];
} Reader;

static int fail(Reader *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static int fail(Reader *r, const char *fmt, ...)
{
    char msg[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    snprintf(r->err, r->errlen, "%s:%u: %s", r->name, r->line, msg);
    return -1;
}

/* Next line that is not blank or a comment: 1, 0 at end of file, -1 error. */
static int next_line(Reader *r, char **out)
{
    for (;;) {
        if (fgets(r->buf, sizeof r->buf, r->f) == NULL) {
            if (ferror(r->f)) return fail(r, "read error");
            return 0;
        }
        r->line++;
        size_t n = strlen(r->buf);
        if (n > 0 && r->buf[n - 1] == '\n') {
            r->buf[--n] = '\0';
        } else if (!feof(r->f)) {
            return fail(r, "line longer than %d characters", LINE_MAX_LEN);
        }
        if (n > 0 && r->buf[n - 1] == '\r') r->buf[--n] = '\0';
        char *p = r->buf;
        while (*p == ' ' || *p == '\t') p++;
        if (*p == '\0' || *p == '#') continue;
        *out = p;
        return 1;
    }
}

/* "x,y,heading": a world pose, x and y inside the world [0, 12800). */
static bool parse_pose(const char *s, GraphTruth *out)
{
    const NumRange w = { 0, GRAPH_IO_WORLD_CM, true, false };
    const NumRange r[3] = { w, w, NUM_ANY };
    double v[3];
    char msg[160];
    if (num_list(s, 3, r, v, msg, sizeof msg) != 0) return false;
    out->valid = true;
    out->x = v[0], out->y = v[1], out->heading = v[2];
    return true;
}

static int read_header(Reader *r, size_t *declared, GraphTruth *origin)
{
    char *line;
    int rc = next_line(r, &line);
    if (rc < 0) return -1;
    if (rc == 0) return fail(r, "empty file: no 'navbot-graph' header");
    char *save = NULL;
    char *magic = strtok_r(line, " \t", &save);
    char *version = strtok_r(NULL, " \t", &save);
    char *nodes = strtok_r(NULL, " \t", &save);
    char *org = strtok_r(NULL, " \t", &save);
    char *extra = strtok_r(NULL, " \t", &save);
    long v, n;
    if (magic == NULL || strcmp(magic, "navbot-graph") != 0 || version == NULL)
        return fail(r, "expected header 'navbot-graph %d nodes=N'", GRAPH_VERSION);
    if (!parse_int(version, 0, 1000000, &v)) return fail(r, "bad version '%.20s'", version);
    if (v != GRAPH_VERSION)
        return fail(r, "unsupported version %ld (this reader knows %d)", v, GRAPH_VERSION);
    if (nodes == NULL || strncmp(nodes, "nodes=", 6) != 0 || extra != NULL ||
        (org != NULL && strncmp(org, "origin=", 7) != 0))
        return fail(r, "expected header 'navbot-graph %d nodes=N [origin=X,Y,HEADING]'", GRAPH_VERSION);
    if (!parse_int(nodes + 6, 0, 1000000, &n)) return fail(r, "bad node count '%.20s'", nodes + 6);
    GraphTruth o = { .valid = false };
    if (org != NULL && !parse_pose(org + 7, &o)) return fail(r, "bad origin '%.40s' (X,Y,HEADING)", org + 7);
    if (origin) *origin = o;
    *declared = (size_t)n;
    return 0;
}

static int check_ref(Reader *r, const RobotNode *nodes, size_t count, uint16_t id, const char *what)
{
    if (id == ROBOT_NODE_NONE) return 0;
    for (size_t j = 0; j < count; j++)
        if (nodes[j].id == id) return 0;
    return fail(r, "%s %u is not a node in the file", what, (unsigned)id);
}

int graph_io_read(FILE *f, const char *name, RobotNode *nodes, size_t cap, size_t *count,
               GraphTruth *truth, GraphTruth *origin, char *err, size_t errlen)
{
    Reader r = {.f = f, .name = name, .line = 0, .err = err, .errlen = errlen};
    size_t declared = 0, n = 0;
    unsigned *lines = NULL;
    *count = 0;
    if (read_header(&r, &declared, origin) != 0) return -1;
    if (declared > cap) {
        return fail(&r, "%zu nodes declared, room for %zu", declared, cap);
    }
    lines = malloc((declared ? declared : 1) * sizeof *lines);
    if (lines == NULL) return fail(&r, "out of memory");
    char *line;
    int rc;
    while ((rc = next_line(&r, &line)) > 0) {
        if (strncmp(line, "node ", 5) != 0) {
            rc = fail(&r, "expected 'node ...', got '%.40s'", line);
            break;
        }
        if (n == declared) {
            rc = fail(&r, "more nodes than the header declares");
            break;
        }
        char msg[200];
        GraphTruth t;
        if (graph_io_node_parse(line + 5, &nodes[n], &t, msg, sizeof msg) != 0) {
            rc = fail(&r, "%s", msg);
            break;
        }
        for (size_t j = 0; j < n; j++) {
            if (nodes[j].id == nodes[n].id) {
                rc = fail(&r, "node id %u repeated (first on line %u)", (unsigned)nodes[n].id,
                          lines[j]);
                break;
            }
        }
        if (rc < 0) break;
        if (truth != NULL) truth[n] = t;
        lines[n++] = r.line;
    }
    if (rc == 0 && n != declared) {
        rc = fail(&r, "file ends after %zu of %zu nodes (truncated?)", n, declared);
    }
    for (size_t i = 0; rc == 0 && i < n; i++) {
        r.line = lines[i];
        for (int d = 0; rc == 0 && d < ROBOT_DIRS; d++)
            rc = check_ref(&r, nodes, n, nodes[i].link[d], "link");
        if (rc == 0) rc = check_ref(&r, nodes, n, nodes[i].parent, "parent");
    }
    free(lines);
    if (rc < 0) return -1;
    *count = n;
    return 0;
}
