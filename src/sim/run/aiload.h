/*
 * aiload.h - finding, building, loading and guarding the AI a run uses.
 *
 * botsim runs any AI written against robot_api.h and robot_ai.h, and
 * finds it the same way whatever it is (docs/your-ai.md):
 *
 *   none        no AI: the script drives the robot
 *   NAME        a built-in AI, NAME.so in navbot's AI folder (build/lib/
 *               navbot/ai in the tree, PREFIX/lib/navbot/ai installed):
 *               the topological AI is `topo`, the examples theirs
 *   FILE.so     a shared object the user built (cc -shared -fPIC
 *               $(pkg-config --cflags navbot) ...)
 *   FILE.c, DIR one source, or a folder of them: compiled here with the
 *               system's C compiler into a cached shared object named by
 *               the hash of everything that goes into it (the sources and
 *               headers, navbot's two headers, the compiler and its
 *               flags), so an unchanged AI is not compiled again
 *
 * Every kind then goes through one path: dlopen, the robot_ai table, its
 * ABI.  The shared object's calls of robot_api.h resolve to botsim's own
 * (botsim exports exactly those names), so the same object runs on the
 * direct body and on the firmware's (--firmware), which botsim switches
 * between behind the API.
 *
 * The run calls the AI through the table aiload_table() returns: the same
 * entries, each under a guard.  A crash inside the AI (a bad pointer, a
 * division by zero) or a step that does not return within a limit is
 * caught there, not taken for botsim's own: the AI is not called again,
 * aiload_fault() says what happened, and the run ends with its outputs
 * complete.  The guard also times every step by the host's monotonic
 * clock (and, on request, counts its instructions), so a report can say
 * what the AI costs against the robot's ROBOT_STEP_MS.
 */
#ifndef AILOAD_H
#define AILOAD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "robot_ai.h"

#define AILOAD_PATH_MAX 4096

typedef enum { AILOAD_NONE, AILOAD_BUILTIN, AILOAD_OBJECT, AILOAD_SOURCE } AiloadKind;

typedef struct AiloadOptions {
    double hang_s;      /* a step running longer than this (host seconds) is stopped; 0: 10 s */
    bool count_instr;   /* count each step's instructions (perf events), where the host can */
    bool strict;        /* a step longer than ROBOT_STEP_MS is a fault, not only counted */
    const char *cc;     /* the compiler for sources; NULL: $CC, else "cc" */
    bool quiet;         /* say nothing on stderr when compiling */
} AiloadOptions;

typedef struct AiloadInfo {
    AiloadKind kind;
    char spec[AILOAD_PATH_MAX];   /* as given */
    char path[AILOAD_PATH_MAX];   /* the shared object loaded */
    char source[AILOAD_PATH_MAX]; /* SOURCE: the file or folder compiled */
    char hash[17];                /* SOURCE: the content hash; OBJECT, BUILTIN: the object's */
    bool cached;                  /* SOURCE: the object was already built */
} AiloadInfo;

typedef struct AiloadStats {
    uint64_t steps;
    double mean_us, max_us;       /* host time a step */
    uint64_t overruns;            /* steps longer than ROBOT_STEP_MS */
    bool instr_counted;
    double mean_instr, max_instr; /* when counted */
} AiloadStats;

AiloadOptions aiload_options_default(void);

/* Find, build if need be, and load the AI `spec`.  Returns 0 and fills
 * `info` (kind NONE for "none"), or -1 with one line in err.  One AI at a
 * time: a second aiload_open closes the first. */
int aiload_open(const char *spec, const AiloadOptions *opt, AiloadInfo *info, char *err, size_t errlen);

/* The guarded table of the AI loaded (NULL for none).  Its entries may be
 * handed to any body; they stop calling the AI after a fault. */
const RobotAi *aiload_table(void);

/* Guard an AI that is already linked in (tests, benches): the same table
 * and stats as for a loaded one. */
const RobotAi *aiload_guard(const RobotAi *ai, const AiloadOptions *opt);

/* NULL while the AI behaves; else one line: what it did, in which entry. */
const char *aiload_fault(void);

AiloadStats aiload_stats(void);

/* Unload; the table is no longer valid. */
void aiload_close(void);

/* The folder of the built-in AIs, and of navbot's headers, as this
 * program finds them (the build tree, or where it is installed). */
int aiload_builtin_dir(char *out, size_t n);
int aiload_include_dir(char *out, size_t n);

#endif /* AILOAD_H */
