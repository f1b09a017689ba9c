/*
 * fuzz_command.c - libFuzzer target for the command words parsers.
 *
 * The input is one line of text (cut at its first NUL).  command_parse (the
 * operator's words, src/api/host/command.c) must never misbehave on it;
 * when it accepts a command, formatting that command and parsing the
 * result must give the same command back.  The same line then goes to
 * session_cmd_parse (a line of botsim's --commands script, which wraps
 * command_parse): it too must never misbehave and must say why it refuses.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/command.h"
#include "sim/run/session.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char line[512], err[128], text[128];
    if (size >= sizeof line) size = sizeof line - 1;
    memcpy(line, data, size);
    line[size] = '\0';
    RobotCommand c, back;
    err[0] = '\0';
    int rc = command_parse(line, &c, err, sizeof err);
    if (rc < -1 || rc > 1) abort();
    if (rc == -1 && err[0] == '\0') abort(); /* a refusal always says why */
    if (rc == 1) {
        command_format(&c, text, sizeof text);
        if (command_parse(text, &back, err, sizeof err) != 1 || memcmp(&c, &back, sizeof c) != 0) abort();
    }

    SessionCmd sc;
    err[0] = '\0';
    rc = session_cmd_parse(line, &sc, err, sizeof err);
    if (rc < -1 || rc > 1) abort();
    if (rc == -1 && err[0] == '\0') abort();
    if (rc == 1) {
        if (sc.kind < SESSION_AI || sc.kind > SESSION_END) abort();
        if (sc.kind == SESSION_AI && (sc.ai.op < ROBOT_CMD_MAP || sc.ai.op > ROBOT_CMD_SET)) abort();
        if (sc.kind == SESSION_WAIT && !(sc.seconds >= 0)) abort();
    }
    return 0;
}
