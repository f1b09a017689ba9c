/*
 * command.c - operator command words to RobotCommand and back.
 *
 * One small table-free parser: split the line into at most a handful of
 * words, look the first up, then check the argument count and each
 * argument's range before touching *out, so a refused line leaves nothing
 * half-filled.  Words are matched without regard to case, since people
 * type them; command_format always writes the canonical lower-case form, and
 * parsing what command_format wrote gives back the same command.
 */

#include "api/host/command.h"
#include "api/host/num.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define MAX_WORDS 6
#define WORD_MAX 32

static const char *const dir_names[ROBOT_DIRS] = {"east", "north", "west", "south"};
static const char *const side_names[2] = {"right", "left"};

const char *command_dir_name(unsigned dir) { return dir < ROBOT_DIRS ? dir_names[dir] : "?"; }
const char *command_side_name(unsigned side) { return side < 2 ? side_names[side] : "?"; }

/* Split at blanks, stopping at '#'.  Returns the word count, or -1 when
 * there are too many words or one is too long. */
static int split(const char *line, char words[MAX_WORDS][WORD_MAX])
{
    int n = 0;
    const char *p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') p++;
        if (*p == '\0' || *p == '#') return n;
        if (n == MAX_WORDS) return -1;
        size_t len = 0;
        while (*p != '\0' && *p != '#' && !isspace((unsigned char)*p)) {
            if (len + 1 >= WORD_MAX) return -1;
            words[n][len++] = *p++;
        }
        words[n][len] = '\0';
        n++;
    }
}

/* A whole number by the one rule (num.h). */
static bool parse_long(const char *s, long lo, long hi, long *out)
{
    double v;
    char msg[160];
    if (num_parse(s, (NumRange){ (double)lo, (double)hi, false, true }, &v, msg, sizeof msg) != 0) return false;
    *out = (long)v;
    return true;
}

static int parse_dir(const char *s)
{
    for (int d = 0; d < ROBOT_DIRS; d++) {
        if (strcasecmp(s, dir_names[d]) == 0) return d;
        if (s[1] == '\0' && tolower((unsigned char)s[0]) == dir_names[d][0]) return d;
    }
    return -1;
}

static int parse_side(const char *s)
{
    for (int i = 0; i < 2; i++)
        if (strcasecmp(s, side_names[i]) == 0) return i;
    return -1;
}

typedef struct Verb {
    const char *name;
    uint8_t op;
    const char *args; /* one letter per argument: N node, D dir, S side, P param, V value */
} Verb;

static const Verb verbs[] = {
    {"map", ROBOT_CMD_MAP, "S"},       {"explore", ROBOT_CMD_EXPLORE, "NDS"},
    {"goto", ROBOT_CMD_GOTO, "N"},     {"at", ROBOT_CMD_AT, "ND"},
    {"stop", ROBOT_CMD_STOP, ""},      {"set", ROBOT_CMD_SET, "PV"},
};

static const char *arg_name(char kind)
{
    switch (kind) {
    case 'N': return "NODE";
    case 'D': return "DIR";
    case 'S': return "SIDE";
    case 'P': return "PARAM";
    default: return "VALUE";
    }
}

static int usage(const Verb *v, char *err, size_t errlen)
{
    char buf[64];
    size_t at = (size_t)snprintf(buf, sizeof buf, "%s", v->name);
    for (const char *a = v->args; *a && at < sizeof buf; a++)
        at += (size_t)snprintf(buf + at, sizeof buf - at, " %s", arg_name(*a));
    snprintf(err, errlen, "usage: %s", buf);
    return -1;
}

static int parse_arg(char kind, const char *word, RobotCommand *c, char *err, size_t errlen)
{
    long v;
    int k;
    switch (kind) {
    case 'N':
        if (!parse_long(word, 0, ROBOT_NODE_NONE - 1, &v)) break;
        c->node = (uint16_t)v;
        return 0;
    case 'D':
        if ((k = parse_dir(word)) < 0) {
            snprintf(err, errlen, "bad direction '%s' (east, north, west or south)", word);
            return -1;
        }
        c->dir = (uint8_t)k;
        return 0;
    case 'S':
        if ((k = parse_side(word)) < 0) {
            snprintf(err, errlen, "bad side '%s' (left or right)", word);
            return -1;
        }
        c->side = (uint8_t)k;
        return 0;
    case 'P':
        if (!parse_long(word, 0, 255, &v)) break;
        c->param = (uint8_t)v;
        return 0;
    default:
        if (!parse_long(word, INT16_MIN, INT16_MAX, &v)) break;
        c->value = (int16_t)v;
        return 0;
    }
    static const char *const ranges[] = {"0..65534", "0..255", "-32768..32767"};
    const char *range = kind == 'N' ? ranges[0] : kind == 'P' ? ranges[1] : ranges[2];
    snprintf(err, errlen, "bad %s '%s' (an integer %s)", arg_name(kind), word, range);
    return -1;
}

int command_parse(const char *line, RobotCommand *out, char *err, size_t errlen)
{
    char words[MAX_WORDS][WORD_MAX];
    int n = split(line, words);
    if (n < 0) {
        snprintf(err, errlen, "line too long or too many words");
        return -1;
    }
    if (n == 0) return 0;
    const Verb *v = NULL;
    for (size_t i = 0; i < sizeof verbs / sizeof verbs[0]; i++)
        if (strcasecmp(words[0], verbs[i].name) == 0) v = &verbs[i];
    if (v == NULL) {
        snprintf(err, errlen, "unknown command '%s' (map, explore, goto, at, stop, set)", words[0]);
        return -1;
    }
    RobotCommand c;
    memset(&c, 0, sizeof c);
    c.op = v->op;
    c.node = ROBOT_NODE_NONE;
    /* "explore all": every loop reachable, the AI choosing (node NONE) */
    if (v->op == ROBOT_CMD_EXPLORE && n == 2 && strcasecmp(words[1], "all") == 0) {
        *out = c;
        return 1;
    }
    if ((size_t)(n - 1) != strlen(v->args)) return usage(v, err, errlen);
    for (int i = 1; i < n; i++)
        if (parse_arg(v->args[i - 1], words[i], &c, err, errlen) != 0) return -1;
    *out = c;
    return 1;
}

int command_format(const RobotCommand *c, char *buf, size_t len)
{
    switch (c->op) {
    case ROBOT_CMD_MAP: return snprintf(buf, len, "map %s", command_side_name(c->side));
    case ROBOT_CMD_EXPLORE:
        if (c->node == ROBOT_NODE_NONE) return snprintf(buf, len, "explore all");
        return snprintf(buf, len, "explore %u %s %s", (unsigned)c->node, command_dir_name(c->dir),
                        command_side_name(c->side));
    case ROBOT_CMD_GOTO: return snprintf(buf, len, "goto %u", (unsigned)c->node);
    case ROBOT_CMD_AT:
        return snprintf(buf, len, "at %u %s", (unsigned)c->node, command_dir_name(c->dir));
    case ROBOT_CMD_STOP: return snprintf(buf, len, "stop");
    case ROBOT_CMD_SET: return snprintf(buf, len, "set %u %d", (unsigned)c->param, (int)c->value);
    default: return snprintf(buf, len, "?op%u", (unsigned)c->op); /* command_parse refuses it */
    }
}
