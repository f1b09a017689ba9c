/*
 * outfile.h - the one output writer every tool uses, and the signals that
 * may cut a run short.
 *
 * The rules (docs/files.md says them for a user):
 *
 *   - An output that is the same file as an input the run read (through
 *     infile.h) or as another output of the run is refused before anything
 *     is written: a usage error (outfile_refused()).  Files are compared by
 *     device and inode, not by name; an output that does not exist yet by
 *     its directory's device and inode and its name.  Character devices
 *     (/dev/null, a terminal) are exempt: writing two outputs there
 *     destroys nothing.
 *   - A regular file (or a new one) is written into a unique temporary
 *     beside it (".NAME.XXXXXX", mkstemp), renamed over it when complete,
 *     so a reader never sees half of it and a failure leaves the previous
 *     file as it was.  A symlink is followed: the temporary goes beside
 *     the target and the target is replaced, the link kept.
 *   - "-" (standard output), a FIFO, a character device or a terminal is
 *     written straight through: there is nothing to rename, and renaming
 *     would replace the device node (or /dev/stdout) with a file.
 *   - Several outputs of one run are committed together (outfile_commit):
 *     all are flushed and closed first, then renamed with SIGINT, SIGTERM
 *     and SIGHUP blocked, so a run's outputs are replaced all together or
 *     not at all.
 *
 * Signals (outfile_signals): SIGTERM and SIGHUP abandon at once: the
 * handler removes every live temporary (unlink on paths stored before,
 * the only async-signal-safe way), writes one line with write(2) and
 * _exits 1, so no output is replaced.  SIGINT either abandons the same
 * way (OUTFILE_SIGINT_ABANDONS: a tool with nothing to salvage) or only
 * asks the tool to stop at its next safe point (OUTFILE_SIGINT_STOPS:
 * outfile_interrupted() then says so, and the tool writes complete
 * outputs that say they were interrupted, and exits 1); a second SIGINT
 * while the first is being honoured abandons.
 */
#ifndef OUTFILE_H
#define OUTFILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <sys/stat.h>

typedef struct OutFile OutFile;

/* At most this many outputs may be open at once in a process. */
#define OUTFILE_MAX 64

typedef enum { OUTFILE_SIGINT_ABANDONS, OUTFILE_SIGINT_STOPS } OutfileSigint;

/* Install the handlers for SIGINT, SIGTERM and SIGHUP; `prog` names the
 * tool in the one line said on abandoning. */
void outfile_signals(const char *prog, OutfileSigint mode);

/* 0, or the signal (SIGINT) that asked the tool to stop. */
int outfile_interrupted(void);

/* "SIGINT" and the like. */
const char *outfile_signal_name(int sig);

/* Record an input the run reads (its open descriptor).  Returns 0, or -1
 * with a refusal naming both paths if it is one of the outputs. */
int outfile_note_input(const char *path, int fd, char *err, size_t errlen);

/* Forget every recorded input (a test or a sweep running many runs in
 * one process). */
void outfile_forget_inputs(void);

/* Reserve an output.  Returns NULL with a message: a refusal (the same
 * file as an input or another output: outfile_refused() is then true) or
 * a failure (a directory, no such directory, cannot create). */
OutFile *outfile_open(const char *path, char *err, size_t errlen);

/* Where to write (the temporary, or the file itself). */
FILE *outfile_stream(OutFile *o);

/* The name the user gave. */
const char *outfile_name(const OutFile *o);

/* True if written straight through (no temporary, no rename). */
bool outfile_direct(const OutFile *o);

/* Commit one output: flush, close, rename into place.  Frees o.
 * Returns 0, or -1 with a message (the temporary removed). */
int outfile_close(OutFile *o, char *err, size_t errlen);

/* Commit several together (NULL entries skipped): all flushed and closed,
 * then all renamed with the signals blocked; on any write failure none is
 * renamed.  Frees them all.  Returns 0, or -1 with a message. */
int outfile_commit(OutFile *const *v, size_t n, char *err, size_t errlen);

/* Give up: close and remove the temporary (a direct output is closed).
 * Frees o; NULL is allowed. */
void outfile_discard(OutFile *o);

/* True if the last failure of outfile_open, outfile_note_input or
 * infile.h was a refusal (a usage error, exit status 2). */
bool outfile_refused(void);

/* Set by infile.h for its own refusals (standard input read twice). */
void outfile_set_refused(bool refused);

#endif
