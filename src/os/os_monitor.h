/*
 * os_monitor.h - the system monitor (thesis 3.4.2.4).
 *
 * A software watchdog at interrupt level.  Modules report that they are
 * alive and raise error flags; every OS_MON_PERIOD_MS the monitor checks
 * each watched module against its deadline and applies the module's
 * remedy, checks each watched queue and has it flushed when it is more
 * than three quarters full, and once a second prepares a status message
 * so the PC monitor hears about every problem (and can, for instance,
 * send less when the robot's queues overflow).
 */
#ifndef OS_MONITOR_H
#define OS_MONITOR_H

#include <stdbool.h>
#include <stdint.h>

#include "os/os_queue.h"

#define OS_MON_PERIOD_MS 100u
#define OS_MON_STATUS_MS 1000u

/* Sticky flags: raised by an event, cleared once a status message has
 * carried them. */
#define OS_MON_F_ADC_STALL   0x0001u /* no conversion for too long; restarted */
#define OS_MON_F_SONAR_STALL 0x0002u /* sonar stopped pinging; restarted */
#define OS_MON_F_MAIN_STALL  0x0004u /* the main loop stopped running */
#define OS_MON_F_RXQ_FLUSHED 0x0008u /* serial receive queue flushed */
#define OS_MON_F_TXQ_FLUSHED 0x0010u /* serial transmit queue flushed */
#define OS_MON_F_AUXQ_FLUSHED 0x0020u /* a sensor queue lost data (mouse flushed, sonar result dropped or scan timed out) */
#define OS_MON_F_MV_TIMEOUT  0x0040u /* a blocking move timed out */
#define OS_MON_F_HB_FAULT    0x0080u /* an H-bridge status flag was seen */
#define OS_MON_F_MOUSE_FAIL  0x0100u /* the PS/2 start sequence failed */
#define OS_MON_F_SER_OVERRUN 0x0200u /* ASC0 receive overrun */
#define OS_MON_F_LINK_ERROR  0x0400u /* a bad packet from the radio */
/* State flags: true now (taken when the message is built). */
#define OS_MON_F_FAN_ON      0x1000u
#define OS_MON_F_OVERHEAT    0x2000u /* motors forced off */
#define OS_MON_F_MV_BLOCKING 0x4000u
#define OS_MON_F_SNR_BLOCKING 0x8000u

/* Modules with a deadline. */
#define OS_MON_MOD_MAIN 0u
#define OS_MON_MOD_ADC 1u
#define OS_MON_MOD_SONAR 2u
#define OS_MON_MODULES 3u

typedef struct OsMonStatus {
    uint32_t ticks;       /* ms since boot */
    uint16_t flags;       /* OS_MON_F_* */
    int16_t temp_dc;      /* H-bridge temperature, tenths of a degree C */
    uint8_t hb_faults;    /* bit 0 left, bit 1 right */
    uint8_t ai_status;    /* the AI's last SendStatus */
    uint16_t ai_arg;
    uint16_t rxq, txq;    /* serial queue levels, bytes */
    uint16_t mv_timeouts; /* since boot */
} OsMonStatus;

typedef void (*OsMonRemedy)(void);

void os_mon_init(void);

void os_mon_flag(uint16_t flag);
/* Sticky flags not yet reported, and every flag raised since boot. */
uint16_t os_mon_flags(void);
uint16_t os_mon_history(void);

/* Module `id` must call os_mon_alive() at least every `deadline_ms`;
 * otherwise `flag` is raised and `remedy` (may be NULL) is run. */
void os_mon_watch(uint8_t id, uint16_t deadline_ms, uint16_t flag, OsMonRemedy remedy);
void os_mon_alive(uint8_t id);
/* Stop watching a module until its next os_mon_alive (a module that is
 * idle on purpose). */
void os_mon_sleep(uint8_t id);

/* Flush `q` and raise `flag` whenever it is more than 3/4 full. */
bool os_mon_watch_queue(OsQueue *q, uint16_t flag);

/* The AI's status path (SendStatus). */
void os_mon_set_ai_status(uint8_t status, uint16_t arg);
/* The AI's last SendStatus, for the LCD. */
void os_mon_ai_status(uint8_t *status, uint16_t *arg);

/* Main loop: a status message is due; take it (clears the sticky flags
 * it carries). */
bool os_mon_status_due(void);
void os_mon_status_take(OsMonStatus *out);

/* Interrupt level: one monitor pass (normally a kernel block). */
void os_mon_run(void);

#endif /* OS_MONITOR_H */
