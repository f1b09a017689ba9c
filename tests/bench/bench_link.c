/*
 * bench_link.c - throughput of the link decoder, in MB/s and messages/s.
 *
 * Encodes a few megabytes of a realistic mix (mostly nodes and telemetry,
 * some texts), then times the stream decoder plus message decoding over it,
 * clean and with 1% of the bytes corrupted.  Prints figures only; a
 * benchmark never fails a build on time.
 */

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "api/link/link.h"

static double seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static uint32_t rng = 12345;
static uint32_t rnd(void)
{
    rng = rng * 1664525u + 1013904223u;
    return rng >> 8;
}

static size_t fill(uint8_t *buf, size_t cap, size_t *messages)
{
    size_t len = 0;
    *messages = 0;
    while (cap - len > LINK_FRAME_MAX) {
        LinkMsg m;
        memset(&m, 0, sizeof m);
        switch (rnd() % 4) {
        case 0:
            m.type = LINK_MSG_NODE;
            m.u.node.ver = (uint8_t)rnd();
            m.u.node.node.id = (uint16_t)(rnd() % 500);
            m.u.node.node.type = ROBOT_NODE_DECISION;
            m.u.node.node.x = (int16_t)rnd();
            m.u.node.node.y = (int16_t)rnd();
            for (int d = 0; d < ROBOT_DIRS; d++) m.u.node.node.link[d] = (uint16_t)(rnd() % 500);
            break;
        case 1:
            m.type = LINK_MSG_POSE;
            m.u.pose.x = (int16_t)rnd();
            m.u.pose.heading = (int16_t)(rnd() % 3600);
            break;
        case 2:
            m.type = LINK_MSG_STATUS;
            m.u.status.ticks = rnd();
            break;
        default:
            m.type = LINK_MSG_TEXT;
            m.u.text.len = 20;
            memcpy(m.u.text.text, "wall lost at node 12", 20);
            break;
        }
        len += (size_t)link_encode(&m, buf + len, cap - len);
        (*messages)++;
    }
    return len;
}

static void run(const char *name, const uint8_t *buf, size_t len)
{
    LinkDecoder d;
    size_t good = 0;
    int rounds = 0;
    double t0 = seconds(), t;
    do {
        link_dec_init(&d);
        for (size_t i = 0; i < len; i++) {
            if (link_dec_push(&d, buf[i]) != LINK_DEC_FRAME) continue;
            LinkMsg m;
            if (link_body_decode(d.body, link_dec_body_len(&d), &m) == LINK_OK) good++;
        }
        rounds++;
        t = seconds() - t0;
    } while (t < 0.5);
    printf("bench_link: %-9s %8.1f MB/s %12.0f messages/s  (%u CRC errors, %u resyncs per pass)\n", name,
           rounds * (double)len / t / 1e6, good / t, (unsigned)d.stats.crc_errors, (unsigned)d.stats.resyncs);
}

int main(void)
{
    size_t cap = 4u << 20, messages;
    uint8_t *buf = malloc(cap);
    if (buf == NULL) return 1;
    size_t len = fill(buf, cap, &messages);
    printf("bench_link: %zu messages, %zu bytes, %.1f bytes a frame\n", messages, len, (double)len / messages);
    run("clean", buf, len);
    for (size_t i = 0; i < len; i++)
        if (rnd() % 100 == 0) buf[i] ^= (uint8_t)(1 + rnd() % 255);
    run("corrupt1%", buf, len);
    free(buf);
    return 0;
}
