/* The live view's exchange (src/tools/view/view_hub.c): kept state and its
 * snapshot, the stream after it, a reader that falls behind getting the
 * latest state again instead of a backlog, no ring writes without a
 * reader, the bounded request queue and its answers, the world's versions. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/view/view_hub.h"

static ViewHub *hub_new(size_t ring)
{
    ViewHub *h = malloc(sizeof *h);
    char err[100];
    assert_non_null(h);
    assert_int_equal(view_hub_init(h, ring, err, sizeof err), 0);
    return h;
}

static void hub_free(ViewHub *h)
{
    view_hub_destroy(h);
    free(h);
}

static void ev(ViewHub *h, const char *key, const char *json) { view_hub_event(h, key, json, strlen(json)); }

/* Everything the reader has now, as one string. */
static char *read_all(ViewHub *h, ViewCursor *c)
{
    static char buf[1 << 16];
    size_t n = 0;
    long got;
    while (n < sizeof buf - 1 && (got = view_hub_read(h, c, buf + n, 7, 0)) > 0) n += (size_t)got; /* small pieces */
    buf[n] = '\0';
    return buf;
}

static void test_snapshot_then_stream(void **state)
{
    (void)state;
    ViewHub *h = hub_new(0);
    ev(h, "node:1", "{\"event\":\"node\",\"id\":1,\"x\":5}");
    ev(h, "status", "{\"event\":\"status\",\"status\":1}");
    ev(h, "node:1", "{\"event\":\"node\",\"id\":1,\"x\":6}"); /* replaces, keeps its place */
    ev(h, NULL, "{\"event\":\"scan\"}");                      /* not kept, and nobody reads: gone */
    size_t len;
    char *lines = view_hub_snapshot(h, false, &len);
    assert_string_equal(lines, "{\"event\":\"snapshot\"}\n{\"event\":\"node\",\"id\":1,\"x\":6}\n{\"event\":\"status\",\"status\":1}\n");
    assert_int_equal(len, strlen(lines));
    free(lines);
    assert_int_equal(h->head, 0); /* no reader: the ring was never written */

    ViewCursor c;
    assert_true(view_hub_open(h, &c, 4));
    assert_int_equal(atomic_load(&h->streams), 1);
    char *got = read_all(h, &c);
    assert_string_equal(got, "data: {\"event\":\"snapshot\"}\n\ndata: {\"event\":\"node\",\"id\":1,\"x\":6}\n\n"
                             "data: {\"event\":\"status\",\"status\":1}\n\n");
    ev(h, NULL, "{\"event\":\"scan\"}");
    ev(h, "status", "{\"event\":\"status\",\"status\":3}");
    got = read_all(h, &c);
    assert_string_equal(got, "data: {\"event\":\"scan\"}\n\ndata: {\"event\":\"status\",\"status\":3}\n\n");
    char one[8];
    assert_int_equal(view_hub_read(h, &c, one, sizeof one, 10), 0); /* nothing new: a timeout */
    view_hub_forget(h, "node:1");
    lines = view_hub_snapshot(h, false, &len);
    assert_string_equal(lines, "{\"event\":\"snapshot\"}\n{\"event\":\"status\",\"status\":3}\n");
    free(lines);
    view_hub_cursor_free(h, &c);
    assert_int_equal(atomic_load(&h->streams), 0);
    hub_free(h);
}

static void test_behind_gets_latest_state(void **state)
{
    (void)state;
    ViewHub *h = hub_new(256); /* a tiny ring */
    ViewCursor c;
    assert_true(view_hub_open(h, &c, 4));
    char *got = read_all(h, &c);
    assert_string_equal(got, "data: {\"event\":\"snapshot\"}\n\n");
    char e[64];
    for (int i = 0; i < 100; i++) { /* far more than the ring holds, none read */
        snprintf(e, sizeof e, "{\"event\":\"tick\",\"i\":%d}", i);
        ev(h, "tick", e);
    }
    assert_true(h->head > h->ring_size);
    got = read_all(h, &c);
    /* not the backlog: the state as it is now, then the stream from here */
    assert_string_equal(got, "data: {\"event\":\"snapshot\"}\n\ndata: {\"event\":\"tick\",\"i\":99}\n\n");
    assert_int_equal(c.restarts, 1);
    ev(h, NULL, "{\"event\":\"x\"}");
    assert_string_equal(read_all(h, &c), "data: {\"event\":\"x\"}\n\n");
    /* an event longer than the ring, or holding a newline, never enters it */
    uint64_t head = h->head;
    char big[400];
    memset(big, 'a', sizeof big - 1);
    big[sizeof big - 1] = '\0';
    ev(h, NULL, big);
    ev(h, NULL, "{\"a\":\n1}");
    assert_int_equal(h->head, head);
    view_hub_cursor_free(h, &c);
    hub_free(h);
}

static void test_stream_cap(void **state)
{
    (void)state;
    ViewHub *h = hub_new(0);
    ViewCursor a, b, c;
    assert_true(view_hub_open(h, &a, 2));
    assert_true(view_hub_open(h, &b, 2));
    assert_false(view_hub_open(h, &c, 2));
    view_hub_cursor_free(h, &a);
    assert_true(view_hub_open(h, &c, 2));
    view_hub_cursor_free(h, &b);
    view_hub_cursor_free(h, &c);
    hub_free(h);
}

static void test_requests(void **state)
{
    (void)state;
    ViewHub *h = hub_new(0);
    ViewRequest r;
    assert_false(view_hub_take(h, &r));
    assert_false(view_hub_wait_request(h, 10));
    uint32_t ids[VIEW_QUEUE];
    for (int i = 0; i < VIEW_QUEUE; i++) {
        char t[32];
        snprintf(t, sizeof t, "goto %d", i);
        ids[i] = view_hub_request(h, i % 2 ? VIEW_CONTROL : VIEW_COMMAND, t);
        assert_true(ids[i] != 0);
    }
    assert_int_equal(view_hub_request(h, VIEW_COMMAND, "one too many"), 0); /* bounded */
    assert_true(view_hub_wait_request(h, 0));
    assert_true(view_hub_take(h, &r));
    assert_int_equal(r.id, ids[0]);
    assert_int_equal(r.kind, VIEW_COMMAND);
    assert_string_equal(r.text, "goto 0");
    view_hub_reply(h, r.id, false, "no such node");
    bool ok = true;
    char msg[64];
    assert_int_equal(view_hub_await(h, ids[0], 0, &ok, msg, sizeof msg), 1);
    assert_false(ok);
    assert_string_equal(msg, "no such node");
    assert_int_equal(view_hub_await(h, ids[1], 10, &ok, msg, sizeof msg), 0); /* not answered: a timeout */
    int n = 1;
    while (view_hub_take(h, &r)) n++;
    assert_int_equal(n, VIEW_QUEUE);
    assert_int_equal(atomic_load(&h->pending), 0);
    view_hub_close(h);
    assert_int_equal(view_hub_request(h, VIEW_COMMAND, "after the end"), 0);
    hub_free(h);
}

static void test_world_versions(void **state)
{
    (void)state;
    ViewHub *h = hub_new(0);
    size_t len = 0;
    assert_null(view_hub_world_copy(h, &len));
    view_hub_world(h, "{\"segments\":[]}", 15);
    view_hub_world(h, "{\"segments\":[[0,0,1,1]]}", 24);
    char *w = view_hub_world_copy(h, &len);
    assert_string_equal(w, "{\"segments\":[[0,0,1,1]]}");
    assert_int_equal(len, 24);
    free(w);
    char *lines = view_hub_snapshot(h, false, &len);
    assert_string_equal(lines, "{\"event\":\"snapshot\"}\n{\"event\":\"world\",\"version\":2}\n");
    free(lines);
    hub_free(h);
}

static void test_close_ends_readers(void **state)
{
    (void)state;
    ViewHub *h = hub_new(0);
    ViewCursor c;
    assert_true(view_hub_open(h, &c, 4));
    read_all(h, &c);
    ev(h, NULL, "{\"event\":\"end\"}");
    view_hub_close(h);
    char buf[64];
    assert_true(view_hub_read(h, &c, buf, sizeof buf, 1000) > 0); /* what is left, first */
    assert_int_equal(view_hub_read(h, &c, buf, sizeof buf, 1000), -1);
    ViewCursor d;
    assert_false(view_hub_open(h, &d, 4)); /* no new reader once closing */
    view_hub_drain(h, 100);
    view_hub_cursor_free(h, &c);
    hub_free(h);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_snapshot_then_stream),
        cmocka_unit_test(test_behind_gets_latest_state),
        cmocka_unit_test(test_stream_cap),
        cmocka_unit_test(test_requests),
        cmocka_unit_test(test_world_versions),
        cmocka_unit_test(test_close_ends_readers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
