/*
 * os_monitor.c - deadlines, queue levels and the periodic status record.
 *
 * The monitor only requests queue flushes: the queue's consumer carries
 * them out (os_queue.h), so a flush can never tear a byte the consumer is
 * reading.  Flags raised between two status messages are ORed together,
 * so a problem that came and went is still reported once.
 */
#include "os/os_monitor.h"

#include <stddef.h>

#include "os/os_hbridge.h"
#include "os/os_krnl.h"
#include "os/os_move.h"
#include "os/port/os_port.h"
#include "os/os_serial.h"
#include "os/os_sonar.h"
#include "os/os_temp.h"

#define MON_MAX_QUEUES 4

typedef struct MonModule {
    uint16_t deadline; /* 0: not watched */
    uint16_t flag;
    OsMonRemedy remedy;
    volatile uint16_t age;
    volatile uint8_t awake;
} MonModule;

typedef struct MonQueue {
    OsQueue *q;
    uint16_t flag;
} MonQueue;

static struct {
    volatile uint16_t flags;
    volatile uint16_t history;
    MonModule mod[OS_MON_MODULES];
    MonQueue queue[MON_MAX_QUEUES];
    uint8_t nqueues;
    uint16_t status_age;
    volatile uint8_t status_due;
    uint8_t ai_status;
    uint16_t ai_arg;
} mon;

void os_mon_flag(uint16_t flag)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    mon.flags |= flag;
    mon.history |= flag;
    OS_IRQ_RESTORE(irq);
}

uint16_t os_mon_flags(void) { return mon.flags; }
uint16_t os_mon_history(void) { return mon.history; }

void os_mon_watch(uint8_t id, uint16_t deadline_ms, uint16_t flag, OsMonRemedy remedy)
{
    if (id >= OS_MON_MODULES) return;
    mon.mod[id].deadline = deadline_ms;
    mon.mod[id].flag = flag;
    mon.mod[id].remedy = remedy;
    mon.mod[id].age = 0;
    mon.mod[id].awake = 1;
}

void os_mon_alive(uint8_t id)
{
    if (id >= OS_MON_MODULES) return;
    mon.mod[id].age = 0;
    mon.mod[id].awake = 1;
}

void os_mon_sleep(uint8_t id)
{
    if (id < OS_MON_MODULES) mon.mod[id].awake = 0;
}

bool os_mon_watch_queue(OsQueue *q, uint16_t flag)
{
    if (q == NULL || mon.nqueues >= MON_MAX_QUEUES) return false;
    mon.queue[mon.nqueues].q = q;
    mon.queue[mon.nqueues].flag = flag;
    mon.nqueues++;
    return true;
}

void os_mon_ai_status(uint8_t *status, uint16_t *arg)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    *status = mon.ai_status;
    *arg = mon.ai_arg;
    OS_IRQ_RESTORE(irq);
}

void os_mon_set_ai_status(uint8_t status, uint16_t arg)
{
    uint16_t irq;
    OS_IRQ_SAVE(irq);
    mon.ai_status = status;
    mon.ai_arg = arg;
    OS_IRQ_RESTORE(irq);
}

static void mon_check_modules(void)
{
    uint8_t i;
    for (i = 0; i < OS_MON_MODULES; i++) {
        MonModule *m = &mon.mod[i];
        if (m->deadline == 0u || !m->awake) continue;
        m->age = (uint16_t)(m->age + OS_MON_PERIOD_MS);
        if (m->age > m->deadline) {
            mon.flags |= m->flag;
            mon.history |= m->flag;
            m->age = 0;
            if (m->remedy != NULL) m->remedy();
        }
    }
}

static void mon_check_queues(void)
{
    uint8_t i;
    for (i = 0; i < mon.nqueues; i++) {
        OsQueue *q = mon.queue[i].q;
        if (os_queue_count(q) > (uint16_t)(os_queue_size(q) / 4u * 3u)) {
            os_queue_request_flush(q);
            mon.flags |= mon.queue[i].flag;
            mon.history |= mon.queue[i].flag;
        }
    }
}

void os_mon_run(void)
{
    mon_check_modules();
    mon_check_queues();
    if (os_hb_faults() != 0u) {
        mon.flags |= OS_MON_F_HB_FAULT;
        mon.history |= OS_MON_F_HB_FAULT;
    }
    mon.status_age = (uint16_t)(mon.status_age + OS_MON_PERIOD_MS);
    if (mon.status_age >= OS_MON_STATUS_MS) {
        mon.status_age = 0;
        mon.status_due = 1;
    }
}

bool os_mon_status_due(void) { return mon.status_due != 0u; }

void os_mon_status_take(OsMonStatus *out)
{
    uint16_t irq;
    uint16_t state = 0;
    if (os_temp_fan_on()) state |= OS_MON_F_FAN_ON;
    if (os_hb_inhibited()) state |= OS_MON_F_OVERHEAT;
    if (os_mv_blocking()) state |= OS_MON_F_MV_BLOCKING;
    if (os_snr_blocking()) state |= OS_MON_F_SNR_BLOCKING;
    OS_IRQ_SAVE(irq);
    out->flags = (uint16_t)(mon.flags | state);
    mon.flags = 0;
    mon.status_due = 0;
    out->ai_status = mon.ai_status;
    out->ai_arg = mon.ai_arg;
    OS_IRQ_RESTORE(irq);
    out->ticks = os_krnl_ticks();
    out->temp_dc = os_temp_dc();
    out->hb_faults = os_hb_faults();
    out->rxq = os_ser_rx_level();
    out->txq = os_ser_tx_level();
    out->mv_timeouts = os_mv_timeouts();
}

void os_mon_init(void)
{
    uint8_t i;
    mon.flags = 0;
    mon.history = 0;
    mon.nqueues = 0;
    mon.status_age = 0;
    mon.status_due = 0;
    mon.ai_status = 0;
    mon.ai_arg = 0;
    for (i = 0; i < OS_MON_MODULES; i++) {
        mon.mod[i].deadline = 0;
        mon.mod[i].remedy = NULL;
        mon.mod[i].age = 0;
        mon.mod[i].awake = 0;
    }
    os_krnl_add(os_mon_run, OS_MON_PERIOD_MS, OS_MON_PERIOD_MS);
}
