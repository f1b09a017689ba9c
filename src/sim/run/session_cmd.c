/*
 * session_cmd.c - the words of botsim's --commands script.
 *
 * A script line is an optional "@SECONDS" (issue at that simulated time;
 * without it a line waits for the one before to finish), then either an
 * operator command for the AI (the words of src/api/host/command.h, where a
 * node may also be given as "near X Y": the decision node nearest to that
 * point of the robot's own graph, as an operator would pick it off the
 * monitor's picture) or a command for the robot itself (go, forward, turn,
 * halt, reset, sonar, beep, wait, idle, end).  docs/simulator.md lists
 * them.  Lines are checked completely before anything is filled in.
 */
#include "sim/run/session.h"

#include "api/host/num.h"

#include "api/host/command.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define WORDS 10

static int split(char *buf, char **w)
{
    int n = 0;
    for (char *p = strtok(buf, " \t\r\n"); p && n < WORDS; p = strtok(NULL, " \t\r\n")) {
        if (p[0] == '#') break;
        w[n++] = p;
    }
    return n;
}

/* Numbers by the one rule (src/api/host/num.h). */
static bool num(const char *s, double *v)
{
    char msg[160];
    return num_parse(s, NUM_ANY, v, msg, sizeof msg) == 0;
}

static bool whole(const char *s, long lo, long hi, int *v)
{
    double d;
    char msg[160];
    if (num_parse(s, (NumRange){ (double)lo, (double)hi, false, true }, &d, msg, sizeof msg) != 0) return false;
    *v = (int)d;
    return true;
}

/* Robot-level commands. */
static int robot_word(char **w, int n, SessionCmd *c, char *err, size_t errlen)
{
    const char *k = w[0];
    bool ok = true;
    if (strcmp(k, "go") == 0) {
        c->kind = SESSION_GO;
        ok = (n == 2 || n == 3) && whole(w[1], -9, 9, &c->a) && (n == 2 || whole(w[2], -9, 9, &c->b));
        if (!ok) snprintf(err, errlen, "go needs SPEED [ANGLE], each -9..9");
    } else if (strcmp(k, "forward") == 0) {
        c->kind = SESSION_FORWARD;
        ok = n == 3 && whole(w[1], -9, 9, &c->a) && whole(w[2], 1, 32767, &c->b);
        if (!ok) snprintf(err, errlen, "forward needs SPEED (-9..9) and TICKS (1..32767)");
    } else if (strcmp(k, "turn") == 0) {
        c->kind = SESSION_TURN;
        ok = n == 2 && whole(w[1], -32768, 32767, &c->a);
        if (!ok) snprintf(err, errlen, "turn needs TICKS (counter-clockwise positive)");
    } else if (strcmp(k, "halt") == 0 || strcmp(k, "reset") == 0 || strcmp(k, "idle") == 0 || strcmp(k, "end") == 0) {
        c->kind = k[0] == 'h' ? SESSION_HALT : k[0] == 'r' ? SESSION_RESET : k[0] == 'i' ? SESSION_IDLE : SESSION_END;
        ok = n == 1;
        if (!ok) snprintf(err, errlen, "%s takes no arguments", k);
    } else if (strcmp(k, "sonar") == 0) {
        c->kind = SESSION_SONAR;
        ok = n == 2;
        if (ok && strcmp(w[1], "forward") == 0) c->a = 0;
        else if (ok && strcmp(w[1], "scan") == 0) c->a = 1;
        else if (ok && strcmp(w[1], "reset") == 0) c->a = 2;
        else ok = false;
        if (!ok) snprintf(err, errlen, "sonar needs forward, scan or reset");
    } else if (strcmp(k, "beep") == 0) {
        c->kind = SESSION_BEEP;
        ok = n == 3 && whole(w[1], 1, 100, &c->a) && whole(w[2], 1, 10000, &c->b);
        if (!ok) snprintf(err, errlen, "beep needs COUNT (1..100) and MS (1..10000)");
    } else if (strcmp(k, "wait") == 0) {
        c->kind = SESSION_WAIT;
        ok = n == 2 && num(w[1], &c->seconds) && c->seconds >= 0 && c->seconds <= SESSION_MAX_SECONDS;
        if (!ok) snprintf(err, errlen, "wait needs SECONDS, 0..%g", SESSION_MAX_SECONDS);
    } else {
        return 0;
    }
    return ok ? 1 : -1;
}

int session_cmd_parse(const char *line, SessionCmd *out, char *err, size_t errlen)
{
    char buf[512];
    if (strlen(line) >= sizeof buf) {
        snprintf(err, errlen, "line too long");
        return -1;
    }
    snprintf(buf, sizeof buf, "%s", line);
    char *w[WORDS];
    int n = split(buf, w);
    if (n == 0) return 0;
    SessionCmd c;
    memset(&c, 0, sizeof c);
    c.at = -1;
    if (w[0][0] == '@') {
        /* bounded, so that the time in milliseconds fits its uint32_t */
        if (!num(w[0] + 1, &c.at) || c.at < 0 || c.at > SESSION_MAX_SECONDS) {
            snprintf(err, errlen, "'%s': the time must be @SECONDS, 0..%g", w[0], SESSION_MAX_SECONDS);
            return -1;
        }
        memmove(w, w + 1, (size_t)(--n) * sizeof *w);
        if (n == 0) {
            snprintf(err, errlen, "a time but no command");
            return -1;
        }
    }
    int r = robot_word(w, n, &c, err, errlen);
    if (r < 0) return -1;
    if (r == 0) {
        /* an AI command; "near X Y" stands for a node id */
        char text[600] = "";
        for (int i = 0; i < n; i++) {
            if (strcmp(w[i], "near") == 0) {
                if (i + 2 >= n || !num(w[i + 1], &c.x) || !num(w[i + 2], &c.y)) {
                    snprintf(err, errlen, "near needs X Y (cm, the robot's frame)");
                    return -1;
                }
                c.near = true;
                strcat(text, " 0");
                i += 2;
                continue;
            }
            strcat(text, " ");
            strcat(text, w[i]);
        }
        char msg[256];
        int rc = command_parse(text, &c.ai, msg, sizeof msg);
        if (rc < 0 && strncmp(msg, "unknown command", 15) == 0) {
            /* command_parse knows only the AI's words; a script has both kinds */
            snprintf(err, errlen,
                     "unknown command '%.40s' (AI: map, explore, goto, at, stop, set; robot: go, forward, turn, halt, "
                     "reset, sonar, beep, wait, idle, end)",
                     w[0]);
            return -1;
        }
        if (rc <= 0) {
            snprintf(err, errlen, "%s", rc < 0 ? msg : "empty command");
            return -1;
        }
        if (c.near && c.ai.op != ROBOT_CMD_EXPLORE && c.ai.op != ROBOT_CMD_GOTO && c.ai.op != ROBOT_CMD_AT) {
            snprintf(err, errlen, "near only stands for the node of explore, goto or at");
            return -1;
        }
        c.kind = SESSION_AI;
    }
    *out = c;
    return 1;
}
