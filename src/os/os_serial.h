/*
 * os_serial.h - ASC0, the serial port to the radio module
 * (thesis 3.4.2.3).
 *
 * 8N1 at OS_SER_BAUD on P3.10 (TXD0) / P3.11 (RXD0).  The receive
 * interrupt (S0RIC) puts each byte in the receive queue; the transmit
 * interrupt (S0TIC, "buffer empty") feeds the next byte from the transmit
 * queue.  Several producers in the main loop can queue whole messages
 * without waiting for the radio.  Both queues are watched by the system
 * monitor and flushed when they grow too full.
 */
#ifndef OS_SERIAL_H
#define OS_SERIAL_H

#include <stdbool.h>
#include <stdint.h>

#include "os/os_queue.h"

#define OS_SER_BAUD 9600ul
#define OS_SER_RXQ 256u
#define OS_SER_TXQ 512u

void os_ser_init(void);

/* Queue `n` bytes for sending, all or none; starts the transmitter. */
bool os_ser_write(const uint8_t *src, uint16_t n);

/* Next received byte; false when none. */
bool os_ser_read(uint8_t *b);

uint16_t os_ser_rx_level(void);
uint16_t os_ser_tx_level(void);
uint16_t os_ser_tx_space(void);

/* The queues themselves, for the monitor and tests. */
OsQueue *os_ser_rxq(void);
OsQueue *os_ser_txq(void);

#endif /* OS_SERIAL_H */
