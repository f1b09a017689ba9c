/*
 * fuzz_command.c - libFuzzer target for the command words parser.
 *
 * The input is one line of text (cut at its first NUL).  cmd_parse must
 * never misbehave on it; when it accepts a command, formatting that command
 * and parsing the result must give the same command back.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/command.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char line[512], err[128], text[128];
    if (size >= sizeof line) size = sizeof line - 1;
    memcpy(line, data, size);
    line[size] = '\0';
    RobotCommand c, back;
    int rc = cmd_parse(line, &c, err, sizeof err);
    if (rc < -1 || rc > 1) abort();
    if (rc == -1 && err[0] == '\0') abort(); /* a refusal always says why */
    if (rc != 1) return 0;
    cmd_format(&c, text, sizeof text);
    if (cmd_parse(text, &back, err, sizeof err) != 1 || memcmp(&c, &back, sizeof c) != 0) abort();
    return 0;
}
