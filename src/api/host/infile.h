/*
 * infile.h - the one bounded input reader: every file and stream a tool
 * reads whole goes through it, and every input a tool opens is recorded,
 * so that the output writer (outfile.h) can refuse to destroy it.
 *
 * Each kind of input has a size limit (docs/files.md lists them): an
 * input larger is refused with its name and the limit, so /dev/zero or a
 * runaway pipe costs at most the limit, never all memory or forever.  A
 * regular file, a pipe and "-" (standard input) read alike.  Standard
 * input may be read once in a process: a second "-" is a usage error that
 * names both uses.  A text kind refuses a NUL byte with FILE:LINE (C
 * string parsing would silently cut the line there).  Radio logs are read
 * record by record (infile_open), bounded by their record format.
 */
#ifndef INFILE_H
#define INFILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>

typedef struct InfileKind {
    const char *name; /* "a map", for the message */
    size_t limit;     /* bytes */
    bool text;        /* refuse a NUL byte */
} InfileKind;

#define INFILE_MIB ((size_t)1 << 20)
#define INFILE_MAP ((InfileKind){ "map text (with all its includes)", 16 * INFILE_MIB, false })
#define INFILE_SCRIPT ((InfileKind){ "a command script", 1 * INFILE_MIB, true })
#define INFILE_TRUTH ((InfileKind){ "a truth file", 1 * INFILE_MIB, true })
#define INFILE_GRAPH ((InfileKind){ "a graph", 16 * INFILE_MIB, true })
#define INFILE_TABLE ((InfileKind){ "a sweep table", 16 * INFILE_MIB, true })

/* Read all of `path` ("-": standard input) into *data (NUL-terminated,
 * the caller frees) and *len.  `used` bytes of the same budget are spent
 * already (a map's includes share one).  `role` names the use of stdin
 * ("MAP", "--commands") for the read-twice message.  Returns 0, or -1
 * with one message naming the file (outfile_refused() tells a usage
 * error). */
int infile_read(const char *path, const char *role, InfileKind kind, size_t used, char **data, size_t *len,
                char *err, size_t errlen);

/* Open `path` ("-": standard input) to be read incrementally, recording
 * it as an input.  NULL with a message on failure. */
FILE *infile_open(const char *path, const char *role, char *err, size_t errlen);

/* Close what infile_open gave (standard input stays open). */
void infile_close(FILE *f);

/* Refuse a NUL byte in text: 0, or -1 with "NAME:LINE: ...". */
int infile_check_text(const char *name, const char *data, size_t len, char *err, size_t errlen);

/* Standard input unread again, inputs forgotten (tests, sweeps). */
void infile_reset(void);

#endif
