/*
 * c167_main.c - the robot's main(): the firmware under the AI.
 *
 * The C startup code of the toolchain (stack, SYSCON, clearing RAM) runs
 * before this; the kernel and drivers take it from there.  The hooks are
 * the AI's entry points (ai.h); the main loop never returns.
 */
#include "ai/ai.h"
#include "os/os.h"

/* The main loop paces the application at OS_APP_STEP_MS; the AI was
 * written for AI_STEP_MS.  A mismatch fails to compile. */
typedef char c167_step_period_matches[(OS_APP_STEP_MS == AI_STEP_MS) ? 1 : -1];

static const OsAppHooks c167_ai_hooks = {ai_init, ai_step, ai_command};

int main(void)
{
    os_boot(&c167_ai_hooks);
    for (;;) {
        os_main_loop_once();
    }
}
