/*
 * os_serial.c - interrupt-driven ASC0 with a queue each way.
 *
 * S0TIR is raised when S0TBUF has been moved into the shift register, so
 * the next byte can be written at once and the line stays busy; when the
 * queue runs dry the interrupt simply does not write, and `tx_busy` tells
 * the next os_ser_write() to prime S0TBUF itself.
 */
#include "os/os_serial.h"

#include "os/os_monitor.h"
#include "os/os_pins.h"
#include "os/port/os_port.h"

static uint8_t ser_rxbuf[OS_SER_RXQ];
static uint8_t ser_txbuf[OS_SER_TXQ];

static struct {
    OsQueue rx;
    OsQueue tx;
    volatile uint8_t tx_busy;
} ser;

C167_ISR(os_ser_rx_isr, C167_TRAP_S0R)
{
    os_queue_put(&ser.rx, (uint8_t)(SFR(S0RBUF) & 0xFFu));
}

C167_ISR(os_ser_tx_isr, C167_TRAP_S0T)
{
    uint8_t b;
    if (os_queue_get(&ser.tx, &b)) {
        SFR(S0TBUF) = b;
    } else {
        ser.tx_busy = 0;
    }
}

C167_ISR(os_ser_err_isr, C167_TRAP_S0E)
{
    SFR(S0CON) &= (uint16_t)~C167_S0CON_S0OE;
    os_mon_flag(OS_MON_F_SER_OVERRUN);
}

void os_ser_init(void)
{
    os_queue_init(&ser.rx, ser_rxbuf, OS_SER_RXQ);
    os_queue_init(&ser.tx, ser_txbuf, OS_SER_TXQ);
    ser.tx_busy = 0;

    SFR(P3) |= OS_P3_TXD0; /* idle high before the pin becomes an output */
    SFR(DP3) = (uint16_t)((SFR(DP3) | OS_P3_TXD0) & ~OS_P3_RXD0);
    SFR(S0BG) = C167_S0BG_FOR(OS_SER_BAUD);
    c167_vector_set(C167_TRAP_S0R, os_ser_rx_isr);
    c167_vector_set(C167_TRAP_S0T, os_ser_tx_isr);
    c167_vector_set(C167_TRAP_S0E, os_ser_err_isr);
    SFR(S0RIC) = C167_IC(12, 0);
    SFR(S0TIC) = C167_IC(12, 1);
    SFR(S0EIC) = C167_IC(12, 2);
    SFR(S0CON) = (uint16_t)(C167_S0CON_S0M_8N1 | C167_S0CON_S0REN | C167_S0CON_S0R);
    SFR(S0TIC) &= (uint16_t)~C167_IC_IR;
    os_mon_watch_queue(&ser.rx, OS_MON_F_RXQ_FLUSHED);
    os_mon_watch_queue(&ser.tx, OS_MON_F_TXQ_FLUSHED);
}

bool os_ser_write(const uint8_t *src, uint16_t n)
{
    uint16_t irq;
    uint8_t b;
    if (!os_queue_write(&ser.tx, src, n)) return false;
    OS_IRQ_SAVE(irq);
    if (!ser.tx_busy && os_queue_get(&ser.tx, &b)) {
        ser.tx_busy = 1;
        SFR(S0TBUF) = b;
    }
    OS_IRQ_RESTORE(irq);
    return true;
}

bool os_ser_read(uint8_t *b) { return os_queue_get(&ser.rx, b); }
uint16_t os_ser_rx_level(void) { return os_queue_count(&ser.rx); }
uint16_t os_ser_tx_level(void) { return os_queue_count(&ser.tx); }
uint16_t os_ser_tx_space(void) { return os_queue_space(&ser.tx); }
OsQueue *os_ser_rxq(void) { return &ser.rx; }
OsQueue *os_ser_txq(void) { return &ser.tx; }
