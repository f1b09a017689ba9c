/* The live view's server (src/tools/view/view_http.c) over real loopback
 * sockets: the page, /world, /state, the SSE stream's snapshot, commands
 * answered by a stand-in run thread, the X-View-Token rules on loopback and
 * beyond it, and the clean errors: unknown paths, wrong methods, oversized
 * bodies, malformed requests, control characters, too many streams. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include "tools/view/view.h"

static int connect_to(uint16_t port)
{
    int fd = socket(AF_INET, SOCK_STREAM, 0);
    assert_true(fd >= 0);
    struct sockaddr_in sa = { .sin_family = AF_INET, .sin_port = htons(port) };
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    assert_int_equal(connect(fd, (struct sockaddr *)&sa, sizeof sa), 0);
    struct timeval tv = { 10, 0 }; /* a hung server fails the test instead of hanging it */
    setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    return fd;
}

/* Send raw bytes, read the answer until the server closes (or `enough`
 * bytes came), return its status code; the answer is in buf. */
static int http_raw(uint16_t port, const char *req, size_t reqlen, char *buf, size_t cap, size_t enough)
{
    int fd = connect_to(port);
    assert_int_equal(write(fd, req, reqlen), (ssize_t)reqlen);
    size_t n = 0;
    ssize_t got;
    while (n < cap - 1 && n < enough && (got = read(fd, buf + n, cap - 1 - n)) > 0) n += (size_t)got;
    buf[n] = '\0';
    close(fd);
    int code = 0;
    if (sscanf(buf, "HTTP/1.%*d %d", &code) != 1) code = -1;
    return code;
}

static int http(uint16_t port, const char *req, char *buf, size_t cap)
{
    return http_raw(port, req, strlen(req), buf, cap, cap);
}

static const char *body_of(const char *answer)
{
    const char *b = strstr(answer, "\r\n\r\n");
    return b ? b + 4 : "";
}

/* The run thread: answers every request until told to stop. */
typedef struct Runner {
    View *v;
    atomic_bool stop;
    pthread_t th;
} Runner;

static void *run_thread(void *arg)
{
    Runner *r = arg;
    while (!atomic_load(&r->stop)) {
        ViewRequest q;
        if (!view_wait(r->v, 50)) continue;
        while (view_take(r->v, &q)) {
            char msg[VIEW_TEXT_MAX + 16];
            snprintf(msg, sizeof msg, "%s: %s", q.kind == VIEW_CONTROL ? "control" : "command", q.text);
            view_reply(r->v, q.id, strncmp(q.text, "bad", 3) != 0, msg);
        }
    }
    return NULL;
}

static View *start(const char *listen, Runner *r)
{
    char err[200] = "";
    ViewConfig cfg = { .listen = listen, .program = "test", .max_streams = 2 };
    View *v = view_start(&cfg, err, sizeof err);
    if (v == NULL) fail_msg("view_start: %s", err);
    r->v = v;
    atomic_init(&r->stop, false);
    pthread_create(&r->th, NULL, run_thread, r);
    return v;
}

static void stop(Runner *r)
{
    atomic_store(&r->stop, true);
    pthread_join(r->th, NULL);
    view_stop(r->v);
}

static char buf[1 << 20];

static void test_pages(void **state)
{
    (void)state;
    Runner r;
    View *v = start("127.0.0.1:0", &r);
    uint16_t port = view_port(v);
    assert_true(port != 0);
    char url[64];
    snprintf(url, sizeof url, "http://127.0.0.1:%u/", port);
    assert_string_equal(view_url(v), url);
    assert_null(view_token(v));
    assert_int_equal(http(port, "GET / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 200);
    assert_non_null(strstr(buf, "Content-Type: text/html"));
    assert_non_null(strstr(buf, "Content-Security-Policy"));
    assert_int_equal(strlen(body_of(buf)), view_page_html_len);
    assert_int_equal(http(port, "GET /world HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 200);
    assert_string_equal(body_of(buf), "null");
    view_set_world(v, "{\"segments\":[[1,2,3,4,0,0]]}", 28);
    view_event(v, "status", "{\"event\":\"status\",\"status\":1}", 29);
    assert_int_equal(http(port, "GET /world HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 200);
    assert_string_equal(body_of(buf), "{\"segments\":[[1,2,3,4,0,0]]}");
    assert_int_equal(http(port, "GET /state HTTP/1.0\r\n\r\n", buf, sizeof buf), 200);
    assert_string_equal(body_of(buf),
                        "{\"event\":\"snapshot\"}\n{\"event\":\"world\",\"version\":1}\n{\"event\":\"status\",\"status\":1}\n");
    /* the stream: headers, then the snapshot at once */
    const char *ask = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
    assert_int_equal(http_raw(port, ask, strlen(ask), buf, sizeof buf, 200), 200);
    assert_non_null(strstr(buf, "text/event-stream"));
    assert_non_null(strstr(buf, "data: {\"event\":\"snapshot\"}"));
    stop(&r);
}

static void test_commands_and_tokens(void **state)
{
    (void)state;
    Runner r;
    View *v = start("127.0.0.1:0", &r);
    uint16_t port = view_port(v);
    /* without the header: refused, even on loopback (another site's form) */
    assert_int_equal(http(port, "POST /command HTTP/1.1\r\nHost: x\r\nContent-Length: 6\r\nConnection: close\r\n\r\ngoto 3",
                          buf, sizeof buf), 403);
    assert_int_equal(http(port, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: \r\nContent-Length: 8\r\n"
                                "Connection: close\r\n\r\n goto 3\n", buf, sizeof buf), 200);
    assert_string_equal(body_of(buf), "command: goto 3\n");
    assert_int_equal(http(port, "POST /control HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 5\r\n"
                                "Connection: close\r\n\r\npause", buf, sizeof buf), 200);
    assert_string_equal(body_of(buf), "control: pause\n");
    assert_int_equal(http(port, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 7\r\n"
                                "Connection: close\r\n\r\nbad one", buf, sizeof buf), 422);
    assert_int_equal(http(port, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 8\r\n"
                                "Connection: close\r\n\r\ngoto\0013 x", buf, sizeof buf), 400);
    assert_int_equal(http(port, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 2\r\n"
                                "Connection: close\r\n\r\n  ", buf, sizeof buf), 400);
    stop(&r);

    v = start("0.0.0.0:0", &r); /* beyond loopback: a token */
    port = view_port(v);
    const char *tok = view_token(v);
    assert_non_null(tok);
    assert_int_equal(strlen(tok), 32);
    assert_non_null(strstr(view_url(v), tok));
    assert_int_equal(http(port, "GET / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 200);
    assert_int_equal(http(port, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: 0123\r\nContent-Length: 6\r\n"
                                "Connection: close\r\n\r\ngoto 3", buf, sizeof buf), 403);
    char req[300];
    snprintf(req, sizeof req, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: %s\r\nContent-Length: 6\r\n"
                              "Connection: close\r\n\r\ngoto 3", tok);
    assert_int_equal(http(port, req, buf, sizeof buf), 200);
    stop(&r);
}

static void test_errors(void **state)
{
    (void)state;
    Runner r;
    View *v = start("127.0.0.1:0", &r);
    uint16_t port = view_port(v);
    assert_int_equal(http(port, "GET /nope HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 404);
    assert_int_equal(http(port, "GET /../etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 404);
    assert_int_equal(http(port, "DELETE / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 405);
    assert_int_equal(http(port, "GET /command HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 405);
    assert_int_equal(http(port, "POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 1\r\nConnection: close\r\n\r\nx", buf, sizeof buf), 405);
    /* a request line that is no request: libmicrohttpd closes at once, or says 400 */
    int code = http(port, "GARBAGE\r\n\r\n", buf, sizeof buf);
    assert_true(code == 400 || (code == -1 && buf[0] == '\0'));
    assert_int_equal(http(port, "GET / FOO/1.1\r\nHost: x\r\n\r\n", buf, sizeof buf), 400);
    /* a body too long: 413, and the run never sees it */
    static char big[40000];
    int n = snprintf(big, sizeof big, "POST /command HTTP/1.1\r\nHost: x\r\nX-View-Token: x\r\nContent-Length: 4000\r\n"
                                      "Connection: close\r\n\r\n");
    memset(big + n, 'a', 4000);
    assert_int_equal(http_raw(port, big, (size_t)n + 4000, buf, sizeof buf, sizeof buf), 413);
    /* headers beyond the connection's memory: refused by libmicrohttpd */
    n = snprintf(big, sizeof big, "GET / HTTP/1.1\r\nHost: x\r\nX-Big: ");
    memset(big + n, 'b', 30000);
    memcpy(big + n + 30000, "\r\n\r\n", 4);
    code = http_raw(port, big, (size_t)n + 30004, buf, sizeof buf, sizeof buf);
    assert_true(code == 431 || code == 413 || code == 400);
    /* a third stream beyond the cap of two: 503 */
    const char *ask = "GET /events HTTP/1.1\r\nHost: x\r\n\r\n";
    int a = connect_to(port), b = connect_to(port);
    assert_int_equal(write(a, ask, strlen(ask)), (ssize_t)strlen(ask));
    assert_int_equal(write(b, ask, strlen(ask)), (ssize_t)strlen(ask));
    char tmp[256];
    assert_true(read(a, tmp, sizeof tmp) > 0);
    assert_true(read(b, tmp, sizeof tmp) > 0);
    assert_true(view_watched(v));
    assert_int_equal(http(port, "GET /events HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", buf, sizeof buf), 503);
    close(a);
    close(b);
    stop(&r);
}

static void test_listen_parse(void **state)
{
    (void)state;
    uint32_t a;
    uint16_t p;
    char err[200];
    assert_int_equal(view_parse_listen("8080", &a, &p, err, sizeof err), 0);
    assert_int_equal(p, 8080);
    assert_int_equal(ntohl(a), 0x7f000001);
    assert_int_equal(view_parse_listen("0.0.0.0:0", &a, &p, err, sizeof err), 0);
    assert_int_equal(a, 0);
    assert_int_equal(view_parse_listen("65536", &a, &p, err, sizeof err), -1);
    assert_int_equal(view_parse_listen("-1", &a, &p, err, sizeof err), -1);
    assert_int_equal(view_parse_listen("host:80", &a, &p, err, sizeof err), -1);
    assert_non_null(strstr(err, "IPv4"));
    assert_int_equal(view_parse_listen(":80", &a, &p, err, sizeof err), -1);
    assert_int_equal(view_parse_listen("80x", &a, &p, err, sizeof err), -1);
    assert_int_equal(view_parse_listen("", &a, &p, err, sizeof err), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pages),
        cmocka_unit_test(test_commands_and_tokens),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_listen_parse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
