/*
 * os_pins.h - how the robot is wired to the C167, in one place.
 *
 * The thesis lists the pins per driver (chapter 3.4).  Its lists overlap
 * on port 8: the bump switches are given as P7.4-P7.7 and P8.0-P8.3 while
 * P8.0/P8.2 also belong to the H-bridge, P8.1 to the LCD backlight and
 * P8.3 to the piezo.  navbot keeps every single-purpose assignment of the
 * thesis and moves the four bump switches that collide to P2.0-P2.3,
 * whose CAPCOM pins nothing else uses.  The LED pin is not given in the
 * thesis ("one of the evaluation board's LEDs"); P2.15 is navbot's choice.
 */
#ifndef OS_PINS_H
#define OS_PINS_H

#include <stdint.h>

#define OS_BIT(n) ((uint16_t)(1u << (n)))

/* Port 2 */
#define OS_P2_BUMP_LO_SHIFT 0      /* P2.0-P2.3: bumps 0x10,0x20,0x40,0x80 */
#define OS_P2_BUMP_MASK  0x000Fu
#define OS_P2_STEP_SHIFT 4         /* P2.4-P2.7: stepper coils A..D */
#define OS_P2_STEP_MASK  0x00F0u
#define OS_P2_FAN        OS_BIT(8) /* P2.8: fan, active low */
#define OS_P2_ECHO       OS_BIT(12) /* P2.12 = CC12IO: sonar ECHO in */
#define OS_P2_INIT       OS_BIT(13) /* P2.13: sonar INIT out */
#define OS_P2_BINH       OS_BIT(14) /* P2.14: sonar BINH out */
#define OS_P2_LED        OS_BIT(15) /* P2.15: the blinking LED */

/* Port 3 */
#define OS_P3_MTSR       OS_BIT(9)  /* SSC data in (slave), PS/2 data */
#define OS_P3_TXD0       OS_BIT(10) /* radio module */
#define OS_P3_RXD0       OS_BIT(11)
#define OS_P3_SCLK       OS_BIT(13) /* SSC clock in (slave), PS/2 clock */

/* Port 5 (analog) */
#define OS_ADC_IR0       0u  /* P5.0-P5.4: IR front, right-front, left-front, left, right */
#define OS_ADC_TEMP      8u  /* P5.8: H-bridge temperature chip */
/* P5.13 = T5IN (left track encoder), P5.12 = T6IN (right track) */

/* Port 7 */
#define OS_P7_PWM_MASK   0x000Fu /* P7.0-P7.3 = POUT0..POUT3 */
#define OS_P7_BUMP_SHIFT 4       /* P7.4-P7.7: bumps 0x01,0x02,0x04,0x08 */
#define OS_P7_BUMP_MASK  0x00F0u

/* Port 8 */
#define OS_P8_HB_STAT_L  OS_BIT(0) /* left MC33186 status, low = fault */
#define OS_P8_BACKLIGHT  OS_BIT(1)
#define OS_P8_HB_STAT_R  OS_BIT(2)
#define OS_P8_PIEZO      OS_BIT(3) /* active low */
#define OS_P8_PS2_CLK_DRV OS_BIT(4) /* 1 pulls the PS/2 clock low */
#define OS_P8_PS2_DAT_DRV OS_BIT(5) /* 1 pulls the PS/2 data low */
#define OS_P8_PS2_CLK_IN OS_BIT(6)
#define OS_P8_PS2_DAT_IN OS_BIT(7)

/* PWM channels of the H-bridge: each motor has a forward and a reverse
 * input (IN1/IN2 of its MC33186). */
#define OS_PWM_LEFT_FWD  0u
#define OS_PWM_LEFT_REV  1u
#define OS_PWM_RIGHT_FWD 2u
#define OS_PWM_RIGHT_REV 3u

#endif /* OS_PINS_H */
