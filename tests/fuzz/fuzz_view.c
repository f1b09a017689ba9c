/*
 * fuzz_view.c - libFuzzer target for the live view's request handling.
 *
 * One View without a listening socket (src/tools/view/view.h) lives for
 * the whole run, with a thread answering its requests as a run thread
 * would, some kept state and a world.  Each input is raw bytes from a
 * client: they go into one end of a socketpair whose other end the server
 * takes (view_add_connection, libmicrohttpd's own parsing, then ours:
 * routes, the token header, bodies and their limits, the SSE stream), and
 * what comes back is read until the server closes or a short while has
 * passed (the client shuts its side after sending, so the server
 * answers and closes without waiting on keep-alive).  The first line of the input is also tried as a --serve
 * argument (view_parse_listen).  Nothing here may crash, hang or leak.
 */
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "tools/view/view.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static View *view;

static void *answer(void *arg)
{
    (void)arg;
    for (;;) {
        ViewRequest q;
        if (!view_wait(view, 1000)) continue;
        while (view_take(view, &q)) view_reply(view, q.id, q.text[0] != 'x', q.text);
    }
    return NULL;
}

static void setup(void)
{
    char err[200];
    ViewConfig cfg = { .listen = NULL, .program = "fuzz", .ring_bytes = 4096, .max_streams = 4, .max_connections = 16 };
    view = view_start(&cfg, err, sizeof err);
    if (view == NULL) {
        fprintf(stderr, "fuzz_view: %s\n", err);
        abort();
    }
    view_set_world(view, "{\"segments\":[]}", 15);
    static const char ev[] = "{\"event\":\"status\",\"status\":1}";
    view_event(view, "status", ev, sizeof ev - 1);
    pthread_t th;
    pthread_create(&th, NULL, answer, NULL);
    pthread_detach(th);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (view == NULL) setup();
    char line[128];
    size_t n = 0;
    while (n < size && n < sizeof line - 1 && data[n] != '\n') line[n] = (char)data[n], n++;
    line[n] = '\0';
    uint32_t addr;
    uint16_t port;
    char err[200];
    if (view_parse_listen(line, &addr, &port, err, sizeof err) != 0 && err[0] == '\0') abort(); /* a refusal says why */

    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM, 0, sv) != 0) return 0;
    if (view_add_connection(view, sv[0]) != 0) {
        close(sv[1]);
        return 0;
    }
    struct timeval tv = { 0, 300000 };
    setsockopt(sv[1], SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    setsockopt(sv[1], SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
    for (size_t off = 0; off < size;) {
        ssize_t w = send(sv[1], data + off, size - off, MSG_NOSIGNAL);
        if (w <= 0) break;
        off += (size_t)w;
    }
    shutdown(sv[1], SHUT_WR); /* the client is done: the server answers and closes, no keep-alive wait */
    char buf[4096];
    while (read(sv[1], buf, sizeof buf) > 0) {
    }
    close(sv[1]);
    return 0;
}
