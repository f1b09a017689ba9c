/*
 * os_sonar.h - the Polaroid 6500 ranging module on its stepper
 * (thesis 3.4.4.2).
 *
 * Timer T1 (fCPU/64, 3.2 us a count) times everything: CC4 in compare
 * mode paces the stepper (one 3.6 degree step per OS_SNR_STEP_MS) and the
 * settling and repeat delays, CC12 captures T1 on the rising edge of ECHO
 * (P2.12), and CC13 in compare mode ends a ping that hears nothing.  The
 * ping sequencing runs in those interrupts; they only queue the raw echo
 * time, and the main loop turns it into centimetres at the speed of sound
 * (343 m/s at 20 C: 58.3 us of round trip per cm).
 *
 * Forward scan: the transducer faces ahead and pings every 100 ms (10 Hz
 * at most, to save power).  3-point scan: 11 readings at -18..+18 degrees
 * in 3.6 degree steps around each of -90 (right), 0 and +90 (left), as
 * pathway.h expects them; then pathway_classify() gives the three kinds and the
 * forward scan resumes.
 */
#ifndef OS_SONAR_H
#define OS_SONAR_H

#include <stdbool.h>
#include <stdint.h>

#define OS_SNR_STEPS_PER_REV 100   /* 3.6 degrees a step */
#define OS_SNR_STEP_MS 10u         /* stepper pacing */
#define OS_SNR_SETTLE_MS 30u       /* let the transducer stop swinging */
#define OS_SNR_PERIOD_MS 100u      /* forward scan: 10 Hz */
#define OS_SNR_LISTEN_MS 60u       /* 10 m round trip is 58.3 ms */
#define OS_SNR_BLANK_US 900u       /* BINH after this: echoes from 15 cm on */
#define OS_SNR_SIDE_STEPS 25       /* 90 degrees */
#define OS_SNR_POINTS 33           /* 3 directions x 11 readings */
/* A 3-point scan takes at most about 4 s (33 x (30 ms settle + 60 ms
 * listen) plus about 100 steps of 10 ms); one still blocking after this
 * has lost its interrupt chain and ends with what it has. */
#define OS_SNR_SCAN_TIMEOUT_MS 6000u

/* T1 counts for a time in microseconds (T1 runs at 312.5 kHz). */
#define OS_SNR_T1_HZ (C167_FCPU_HZ / 64u)
#define OS_SNR_US_TO_T1(us) ((uint16_t)((uint32_t)(us) * 5u / 16u))

void os_snr_init(void);

/* Main loop: turn queued echo times into readings; classify a finished
 * 3-point scan. */
void os_snr_process(void);

/* API behaviour (robot_api.h). */
bool os_snr_blocking(void);
void os_snr_reset(void);
void os_snr_forward(void);
bool os_snr_distance(int16_t *cm);
void os_snr_3point(void);
void os_snr_kinds(int16_t kinds[3]);

/* Raw T1 counts of an echo -> cm, 0 outside 15..1000 cm (exposed for
 * tests). */
int16_t os_snr_counts_to_cm(uint16_t counts);

/* Stepper position in steps, counter-clockwise positive. */
int16_t os_snr_position(void);

/* Pings completed since boot. */
uint32_t os_snr_pings(void);

/* The monitor's remedy when the sonar stops pinging. */
void os_snr_restart(void);

/* Results the ring could not hold (the main loop far behind), and 3-point
 * scans ended by OS_SNR_SCAN_TIMEOUT_MS, since boot.  Either raises
 * OS_MON_F_AUXQ_FLUSHED.  A scan whose results were dropped still ends:
 * the interrupt side marks the end of each scan, and the main loop then
 * classifies what it has (a dropped point reads as no echo). */
uint16_t os_snr_dropped(void);
uint16_t os_snr_scan_timeouts(void);

#endif /* OS_SONAR_H */
