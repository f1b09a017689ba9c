/*
 * c167_main.c - the robot's main(): the firmware under the AI.
 *
 * The C startup code of the toolchain (stack, SYSCON, clearing RAM) runs
 * before this; the kernel and drivers take it from there.  The hooks are
 * the AI's entry points (ai.h); the main loop never returns.
 */
#include "ai/ai.h"
#include "os/os.h"

static const OsAppHooks c167_ai_hooks = { .init = ai_init, .step = ai_step, .command = ai_command };

int main(void)
{
    os_boot(&c167_ai_hooks);
    for (;;) {
        os_main_loop_once();
    }
}
