/* The link codec against the byte-exact vectors in tests/vectors/link/,
 * which a second implementation (gen_vectors.py) wrote: every message
 * encodes to exactly its frame and decodes back to exactly its text, the
 * decoder's reaction to each damaged stream is the documented one, and the
 * packet headers and UART frames match.  This is the codec as the PC's end
 * (botmon, botsim's master) uses it; test_os_link_vectors puts the same
 * files through the firmware's end on the simulated C167. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/link_text.h"
#include "api/link/link.h"
#include "link_vectors.h"

static void format_msg(const LinkMsg *m, char *buf, size_t len)
{
    link_text_format(m, buf, len);
}

static void test_messages(void **state)
{
    (void)state;
    FILE *f = open_vector("messages.txt");
    char line[1024], text[1024] = "";
    int vectors = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (strncmp(line, "msg ", 4) == 0) {
            snprintf(text, sizeof text, "%s", line + 4);
            continue;
        }
        if (strncmp(line, "frame ", 6) != 0) continue;
        uint8_t want[LINK_FRAME_MAX], got[LINK_FRAME_MAX];
        size_t wn = parse_hex(line + 6, want, sizeof want);

        LinkMsg m;
        char err[200];
        if (link_text_parse(text, &m, err, sizeof err) != 0) fail_msg("'%s': %s", text, err);
        int n = link_encode(&m, got, sizeof got);
        assert_int_equal(n, wn);
        assert_memory_equal(got, want, wn);

        LinkDecoder d;
        link_dec_init(&d);
        int frames = 0;
        for (size_t i = 0; i < wn; i++) {
            int rc = link_dec_push(&d, want[i]);
            if (rc == LINK_DEC_FRAME) {
                LinkMsg back;
                assert_int_equal(link_body_decode(d.body, link_dec_body_len(&d), &back), LINK_OK);
                char again[1024];
                format_msg(&back, again, sizeof again);
                assert_string_equal(again, text);
                frames++;
            }
        }
        assert_int_equal(frames, 1);
        vectors++;
    }
    fclose(f);
    assert_true(vectors >= 20);
}

static void test_streams(void **state)
{
    (void)state;
    FILE *f = open_vector("streams.txt");
    char line[1024];
    uint8_t data[1024];
    size_t n = 0;
    char out[16][256];
    int nout = 0, next = 0, streams = 0;
    LinkDecStats stats;
    memset(&stats, 0, sizeof stats);
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (strncmp(line, "stream ", 7) == 0) {
            n = parse_hex(line + 7, data, sizeof data);
            LinkDecoder d;
            link_dec_init(&d);
            nout = next = 0;
            for (size_t i = 0; i < n; i++) {
                if (link_dec_push(&d, data[i]) != LINK_DEC_FRAME) continue;
                LinkMsg m;
                if (link_body_decode(d.body, link_dec_body_len(&d), &m) == LINK_OK && nout < 16)
                    format_msg(&m, out[nout++], sizeof out[0]);
            }
            stats = d.stats; /* checked by the "stats" line after the expects */
        } else if (strncmp(line, "expect ", 7) == 0) {
            assert_true(next < nout);
            assert_string_equal(out[next], line + 7);
            next++;
        } else if (strncmp(line, "stats ", 6) == 0) {
            assert_int_equal(next, nout); /* no message beyond those expected */
            check_stats(&stats, line + 6);
            streams++;
        }
    }
    fclose(f);
    assert_true(streams >= 10);
}

static void test_uart_and_headers(void **state)
{
    (void)state;
    FILE *f = open_vector("uart.txt");
    char line[1024];
    uint8_t pkt[64], want[64], got[64];
    size_t pn = 0;
    int headers = 0, frames = 0;
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        unsigned seq, byte;
        if (sscanf(line, "header %u %x", &seq, &byte) == 2) {
            assert_int_equal(LINK_HDR(seq), byte);
            assert_int_equal(link_hdr_seq((uint8_t)byte), (int)seq);
            headers++;
        } else if (strncmp(line, "packet ", 7) == 0) {
            pn = parse_hex(line + 7, pkt, sizeof pkt);
        } else if (strncmp(line, "uart ", 5) == 0) {
            size_t wn = parse_hex(line + 5, want, sizeof want);
            assert_int_equal(link_uart_encode(pkt, pn, got), wn);
            assert_memory_equal(got, want, wn);
            LinkUart u;
            link_uart_init(&u);
            size_t seen = 0;
            for (size_t i = 0; i < wn; i++) {
                link_uart_put(&u, want[i]);
                size_t k;
                while ((k = link_uart_pop(&u, got)) > 0) {
                    assert_int_equal(k, pn);
                    assert_memory_equal(got, pkt, pn);
                    seen++;
                }
            }
            assert_int_equal(seen, 1);
            frames++;
        }
    }
    fclose(f);
    assert_int_equal(headers, 16);
    assert_int_equal(frames, 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_messages),
        cmocka_unit_test(test_streams),
        cmocka_unit_test(test_uart_and_headers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
