/*
 * ai_test.h - shared by the test_ai_* suites: cmocka's includes, the
 * mock body (tests/mocks/robot_api_mock.h), the AI's private module
 * interfaces, and small helpers.  The suites link the mock and libai.a
 * only (no simulator); everything here is static inline.
 */
#ifndef AI_TEST_H
#define AI_TEST_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../mocks/robot_api_mock.h"
#include "ai/ai.h"
#include "ai/ai_internal.h"

/* A fresh world and a fresh AI. */
static inline void ai_test_reset(void)
{
    mock_reset();
    ai_init();
}

/* One AI step, then the world moves for the step's 35 ms under what the
 * AI commanded. */
static inline void ai_test_tick(void)
{
    ai_step();
    mock_world_step(ROBOT_STEP_MS);
}

/* Send every node still marked to send.  (One ai_graph_send_some() call
 * need not reach them all: see test_ai_graph.c.) */
static inline void ai_test_flush(void)
{
    for (int i = 0; i < 1000 && ai_graph_dirty(); i++) ai_graph_send_some(255);
    assert_false(ai_graph_dirty());
}

/* The first SendNode of a node of `type` after log entry `from`: its
 * index in mock.nodes, or -1. */
static inline int ai_test_sent(uint8_t type, uint32_t from)
{
    uint32_t n = mock.n_nodes < MOCK_NODES_MAX ? mock.n_nodes : MOCK_NODES_MAX;
    for (uint32_t i = from; i < n; i++) {
        if (mock.nodes[i].type == type) return (int)i;
    }
    return -1;
}

/* A small deterministic generator, so failures reproduce. */
static inline uint32_t ai_test_rand(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

#endif
