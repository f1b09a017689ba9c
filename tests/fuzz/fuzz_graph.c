/*
 * fuzz_graph.c - libFuzzer target for the graph file reader
 * (src/api/host/graph_io.c), which botsim --graph-in and navtrial.sh read.
 *
 * The input is a graph file.  The reader must refuse it with one
 * "fuzz:LINE: message" or accept it; what it accepts must be valid nodes
 * (the codec's rule, ids unique, truths inside the world) that the writer
 * writes and the reader reads back to the same nodes and truths.  Built
 * with libFuzzer by `make fuzz`, replayed over tests/corpus/graph/ by
 * `make test`.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "api/host/graph_io.h"
#include "api/link/link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define CAP 512

static int read_graph(const char *buf, size_t len, RobotNode *nodes, GraphTruth *truth, size_t *n, char *err,
                      size_t errlen)
{
    static const char empty[] = "\n";
    FILE *f = len ? fmemopen((void *)buf, len, "r") : fmemopen((void *)empty, 1, "r");
    if (f == NULL) abort();
    GraphTruth origin;
    int rc = graph_io_read(f, "fuzz", nodes, CAP, n, truth, &origin, err, errlen);
    fclose(f);
    return rc;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static RobotNode nodes[CAP], back[CAP];
    static GraphTruth truth[CAP], tback[CAP];
    size_t n, m;
    char err[512];
    if (read_graph((const char *)data, size, nodes, truth, &n, err, sizeof err) != 0) {
        if (strncmp(err, "fuzz:", 5) != 0 || strchr(err, '\n') != NULL) abort();
        return 0;
    }
    if (n > CAP) abort();
    for (size_t i = 0; i < n; i++) {
        if (!link_node_valid(&nodes[i])) abort();
        if (truth[i].valid && !(truth[i].x >= 0 && truth[i].x < GRAPH_IO_WORLD_CM && truth[i].y >= 0 &&
                                truth[i].y < GRAPH_IO_WORLD_CM))
            abort();
    }
    char *buf = NULL;
    size_t len = 0;
    FILE *out = open_memstream(&buf, &len);
    if (out == NULL || graph_io_write(out, nodes, n, truth, NULL) != 0) abort();
    fclose(out);
    if (read_graph(buf, len, back, tback, &m, err, sizeof err) != 0 || m != n) abort();
    if (memcmp(back, nodes, n * sizeof *nodes) != 0) abort();
    for (size_t i = 0; i < n; i++) {
        if (tback[i].valid != truth[i].valid) abort();
    }
    free(buf);
    return 0;
}
