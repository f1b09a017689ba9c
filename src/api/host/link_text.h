/*
 * link_text.h - radio link messages as one line of text, and as JSON.
 *
 * The text form is what botmon prints and what the test vectors in
 * tests/vectors/link/ are written in, so a person reading either sees the
 * same thing.  It is the message type's name followed by key=value fields:
 *
 *   status flags=0x0021 txq=12 rxq=0 hbridge=0x00 temp=31 ai=mapping arg=0 ticks=5000
 *   pose x=120 y=-35 heading=900 enc1=100 enc2=98
 *   sensors ir=20,35,none,60,none sonar=150 bumps=0x00 kinds=hallway,wall,unknown
 *   node ver=3 id=12 type=landmark ...      (the fields of graph_io.h)
 *   text "wall lost \x01"
 *   cmdack seq=7
 *   ack id=12 ver=3
 *   command seq=7 goto 12                    (the words of command.h)
 *
 * Host only (stdio).  The JSON form is one object with the same fields.
 */
#ifndef LINK_TEXT_H
#define LINK_TEXT_H

#include <stddef.h>
#include <stdint.h>

#include "api/link/link.h"

/* Write msg as text into buf.  Returns the length as snprintf does. */
int link_text_format(const LinkMsg *msg, char *buf, size_t len);

/* Parse the text form.  Returns 0, or -1 with a message in err. */
int link_text_parse(const char *text, LinkMsg *msg, char *err, size_t errlen);

/* One JSON object (no newline) with "t" (ms) and "from" ("robot"/"pc")
 * first, then "type" and the message's fields. */
int link_text_json(const LinkMsg *msg, uint32_t t_ms, const char *from, char *buf, size_t len);

/* Names of ROBOT_STATUS_* codes ("mapping"...), "?" when out of range. */
const char *link_text_status_name(unsigned status);

#endif
