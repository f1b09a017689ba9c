/*
 * c167_main.c - the robot's main(): the firmware under the AI.
 *
 * The C startup code of the toolchain (stack, SYSCON, clearing RAM) runs
 * before this; the kernel and drivers take it from there.  The AI is the
 * robot_ai table (robot_ai.h) of whichever AI the image was linked with
 * (`make firmware AI=DIR`; src/ai by default); the main loop never
 * returns.
 */
#include "os/os.h"
#include "robot_ai.h"


int main(void)
{
    os_boot(&robot_ai);
    for (;;) {
        os_main_loop_once();
    }
}
