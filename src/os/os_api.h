/*
 * os_api.h - the names robot_api.h's functions take in the firmware.
 *
 * On the C167 the firmware's API functions are the API itself, under the
 * thesis's names.  On the host those names belong to the dispatcher in
 * src/api/host/robot_platform.c (the simulator's body and the firmware's
 * share one process), so before robot_api.h is read every function is
 * renamed os_<name>; robot_api.h then declares them under the new names.
 * Include this header first, before robot_api.h, wherever the firmware's
 * own functions are called by those names (os_api.c, the host board's
 * platform table).
 */
#ifndef OS_API_H
#define OS_API_H

#if !defined(OS_PORT_C167) && !defined(NAVBOT_PORTCHECK)
#define OS_API_HOST 1
#define KRNLGetTicks os_KRNLGetTicks
#define KRNLGetTicksL os_KRNLGetTicksL
#define MVGoFoward os_MVGoFoward
#define MVGoFowardWA os_MVGoFowardWA
#define MVGoFowardT os_MVGoFowardT
#define MVAllStop os_MVAllStop
#define MVTurn os_MVTurn
#define MVIsBlocking os_MVIsBlocking
#define MVReset os_MVReset
#define IRGetFrontD os_IRGetFrontD
#define IRGetRFrontD os_IRGetRFrontD
#define IRGetLFrontD os_IRGetLFrontD
#define IRGetLeftD os_IRGetLeftD
#define IRGetRightD os_IRGetRightD
#define BMPGetByte os_BMPGetByte
#define SEGetTick1 os_SEGetTick1
#define SEResetTick1 os_SEResetTick1
#define SEGetTick2 os_SEGetTick2
#define SEResetTick2 os_SEResetTick2
#define SNRIsBlocking os_SNRIsBlocking
#define SNRReset os_SNRReset
#define SNRSetFowardScan os_SNRSetFowardScan
#define SNRGetFowardDistance os_SNRGetFowardDistance
#define SNRSet3PointScan os_SNRSet3PointScan
#define SNRGet3PointDistance os_SNRGet3PointDistance
#define Beep os_Beep
#define SendNode os_SendNode
#define SendStatus os_SendStatus
#define SendText os_SendText
#define SendValue os_SendValue
#define MSGetX os_MSGetX
#define MSGetY os_MSGetY
#endif

#include "robot_api.h"

#endif /* OS_API_H */
