/*
 * infile.c - the bounded input reader (infile.h).
 *
 * Reading is read(2) into a buffer grown by doubling up to one byte past
 * the limit: that byte, if it comes, is the proof the input is too large,
 * without reading any further.  The only state is who took standard
 * input first, for the message when a second use asks for it.
 */
#include "api/host/infile.h"

#include "api/host/grow.h"
#include "api/host/outfile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static struct {
    char stdin_role[64]; /* "" until standard input is taken */
} st;

static int take_stdin(const char *role, char *err, size_t errlen)
{
    if (st.stdin_role[0]) {
        snprintf(err, errlen, "-: standard input is read once, and both %s and %s ask for it", st.stdin_role,
                 role ? role : "an input");
        outfile_set_refused(true);
        return -1;
    }
    snprintf(st.stdin_role, sizeof st.stdin_role, "%s", role ? role : "an input");
    return 0;
}

void infile_reset(void)
{
    st.stdin_role[0] = '\0';
    outfile_forget_inputs();
}

static void size_text(size_t n, char *buf, size_t len)
{
    if (n >= INFILE_MIB && n % INFILE_MIB == 0) snprintf(buf, len, "%zu MiB", n / INFILE_MIB);
    else snprintf(buf, len, "%zu bytes", n);
}

/* Open and record; the descriptor, or -1 with a message. */
static int open_input(const char *path, const char *role, char *err, size_t errlen)
{
    outfile_set_refused(false);
    int fd;
    if (strcmp(path, "-") == 0) {
        if (take_stdin(role, err, errlen) != 0) return -1;
        fd = STDIN_FILENO;
    } else {
        fd = open(path, O_RDONLY | O_NOCTTY | O_CLOEXEC);
        if (fd < 0) {
            snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
            return -1;
        }
    }
    struct stat sb;
    if (fstat(fd, &sb) == 0 && S_ISDIR(sb.st_mode)) {
        snprintf(err, errlen, "%s: is a directory", path);
    } else if (outfile_note_input(path, fd, err, errlen) == 0) {
        return fd;
    }
    if (fd != STDIN_FILENO) close(fd);
    return -1;
}

/* Read to the end or one byte past `room`. */
static int read_all(int fd, size_t room, char **data, size_t *len)
{
    char *b = NULL;
    size_t cap = 0, n = 0;
    for (;;) {
        size_t want = n + 65536 < room + 1 ? n + 65536 : room + 1;
        if (grow_to((void **)&b, &cap, want + 1, 1) != 0) break;
        ssize_t k = read(fd, b + n, want - n);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0) break;
        n += (size_t)k;
        if (k == 0 || n > room) {
            b[n] = '\0';
            *data = b;
            *len = n;
            return 0;
        }
    }
    int e = errno;
    free(b);
    errno = e;
    return -1;
}

int infile_check_text(const char *name, const char *data, size_t len, char *err, size_t errlen)
{
    const char *nul = memchr(data, '\0', len);
    if (nul == NULL) return 0;
    long line = 1;
    for (const char *p = data; p < nul; p++) line += *p == '\n';
    snprintf(err, errlen, "%s:%ld: a NUL byte: not a text file", name, line);
    return -1;
}

int infile_read(const char *path, const char *role, InfileKind kind, size_t used, char **data, size_t *len,
                char *err, size_t errlen)
{
    *data = NULL;
    *len = 0;
    int fd = open_input(path, role, err, errlen);
    if (fd < 0) return -1;
    size_t room = used < kind.limit ? kind.limit - used : 0;
    char *b;
    size_t n;
    int rc = read_all(fd, room, &b, &n);
    if (rc != 0) snprintf(err, errlen, "%s: cannot read: %s", path, strerror(errno));
    if (fd != STDIN_FILENO) close(fd);
    if (rc != 0) return -1;
    if (n > room) {
        char lim[32];
        size_text(kind.limit, lim, sizeof lim);
        snprintf(err, errlen, "%s: larger than %s, the limit for %s", path, lim, kind.name);
        free(b);
        return -1;
    }
    if (kind.text && infile_check_text(path, b, n, err, errlen) != 0) {
        free(b);
        return -1;
    }
    *data = b;
    *len = n;
    return 0;
}

FILE *infile_open(const char *path, const char *role, char *err, size_t errlen)
{
    int fd = open_input(path, role, err, errlen);
    if (fd < 0) return NULL;
    if (fd == STDIN_FILENO) return stdin;
    FILE *f = fdopen(fd, "rb");
    if (f == NULL) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        close(fd);
    }
    return f;
}

void infile_close(FILE *f)
{
    if (f && f != stdin) fclose(f);
}
