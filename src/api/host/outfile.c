/*
 * outfile.c - the one output writer and its signals (outfile.h has the
 * rules and why).
 *
 * The module's state is one static table: a slot for each open output
 * with the path of its temporary stored before the temporary exists on
 * disk, and a flag the signal handler reads, so the handler can remove
 * every temporary with nothing but unlink(2).  Creating, renaming and
 * removing a temporary all happen with the three signals blocked, so the
 * handler never sees a slot half made and never removes a file that has
 * just become the real output.  The inputs the run read are a growable
 * list of device and inode, filled by infile.c, checked by every
 * outfile_open (and every new input is checked against the open outputs,
 * whichever comes first).
 */
#define _XOPEN_SOURCE 700

#include "api/host/outfile.h"

#include "api/host/grow.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct Key {
    dev_t dev;
    ino_t ino;
    char base[NAME_MAX + 1]; /* a file that does not exist yet: its name in that directory */
} Key;

typedef struct Input {
    Key key;
    char path[256]; /* for the message */
} Input;

struct OutFile {
    int slot;
    FILE *f;
    bool direct;
    bool checked; /* takes part in the same-file check */
    Key key;
    char name[PATH_MAX];
    char target[PATH_MAX];
};

static struct {
    volatile sig_atomic_t live[OUTFILE_MAX]; /* tmp[i] is a temporary on disk */
    char tmp[OUTFILE_MAX][PATH_MAX];
    OutFile *open[OUTFILE_MAX];
    Input *inputs;
    size_t ninput, capinput;
    const char *prog;
    volatile sig_atomic_t mode;
    volatile sig_atomic_t stop;
    bool refused;
} st = { .prog = "navbot" };

/* ---- signals ------------------------------------------------------------- */

static void block(sigset_t *old)
{
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    sigaddset(&s, SIGHUP);
    sigprocmask(SIG_BLOCK, &s, old);
}

static void unblock(const sigset_t *old) { sigprocmask(SIG_SETMASK, old, NULL); }

const char *outfile_signal_name(int sig)
{
    return sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : sig == SIGHUP ? "SIGHUP" : "a signal";
}

static size_t put(char *buf, size_t at, size_t cap, const char *s)
{
    while (*s && at + 1 < cap) buf[at++] = *s++;
    return at;
}

/* Async-signal-safe only: unlink, write, _exit. */
static void abandon(int sig)
{
    for (int i = 0; i < OUTFILE_MAX; i++) {
        if (st.live[i]) unlink(st.tmp[i]);
    }
    char msg[160];
    size_t n = put(msg, 0, sizeof msg, st.prog);
    n = put(msg, n, sizeof msg, ": interrupted by ");
    n = put(msg, n, sizeof msg, outfile_signal_name(sig));
    n = put(msg, n, sizeof msg, ": abandoned, no output replaced\n");
    ssize_t w = write(STDERR_FILENO, msg, n);
    (void)w;
    _exit(1);
}

static void on_signal(int sig)
{
    if (sig == SIGINT && st.mode == OUTFILE_SIGINT_STOPS && !st.stop) {
        st.stop = sig;
        return;
    }
    abandon(sig);
}

void outfile_signals(const char *prog, OutfileSigint mode)
{
    st.prog = prog;
    st.mode = mode;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sa.sa_flags = SA_RESTART; /* reads go on; sleeps and polls return early */
    sigemptyset(&sa.sa_mask);
    sigaddset(&sa.sa_mask, SIGINT);
    sigaddset(&sa.sa_mask, SIGTERM);
    sigaddset(&sa.sa_mask, SIGHUP);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
}

int outfile_interrupted(void) { return st.stop; }

bool outfile_refused(void) { return st.refused; }

void outfile_set_refused(bool refused) { st.refused = refused; }

/* ---- the same-file registry ------------------------------------------------ */

static bool key_eq(const Key *a, const Key *b)
{
    return a->dev == b->dev && a->ino == b->ino && strcmp(a->base, b->base) == 0;
}

static int refuse(char *err, size_t errlen, const char *a, const char *b, const char *how)
{
    snprintf(err, errlen, "%s: the same file as %s %s: refused, it would be destroyed", a, how, b);
    st.refused = true;
    return -1;
}

int outfile_note_input(const char *path, int fd, char *err, size_t errlen)
{
    struct stat sb;
    if (fstat(fd, &sb) != 0 || S_ISCHR(sb.st_mode)) return 0; /* a terminal or /dev/zero: nothing to destroy */
    Key k = { .dev = sb.st_dev, .ino = sb.st_ino };
    for (int i = 0; i < OUTFILE_MAX; i++) {
        OutFile *o = st.open[i];
        if (o && o->checked && key_eq(&o->key, &k)) return refuse(err, errlen, path, o->name, "the output");
    }
    if (grow_to((void **)&st.inputs, &st.capinput, st.ninput + 1, sizeof *st.inputs) != 0) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    Input *in = &st.inputs[st.ninput++];
    in->key = k;
    snprintf(in->path, sizeof in->path, "%s", path);
    return 0;
}

void outfile_forget_inputs(void)
{
    free(st.inputs);
    st.inputs = NULL;
    st.ninput = st.capinput = 0;
}

static int check_clash(const OutFile *o, char *err, size_t errlen)
{
    for (size_t i = 0; i < st.ninput; i++) {
        if (key_eq(&st.inputs[i].key, &o->key)) return refuse(err, errlen, o->name, st.inputs[i].path, "the input");
    }
    for (int i = 0; i < OUTFILE_MAX; i++) {
        const OutFile *p = st.open[i];
        if (p && p->checked && key_eq(&p->key, &o->key)) return refuse(err, errlen, o->name, p->name, "the output");
    }
    return 0;
}

/* ---- where an output goes -------------------------------------------------- */

/* The last component of path, and its directory ("." if none). */
static int split(const char *path, char *dir, size_t dn, char *base, size_t bn)
{
    const char *slash = strrchr(path, '/');
    const char *b = slash ? slash + 1 : path;
    if (*b == '\0' || strlen(b) >= bn) return -1;
    snprintf(base, bn, "%s", b);
    if (slash == NULL) snprintf(dir, dn, ".");
    else if (slash == path) snprintf(dir, dn, "/");
    else snprintf(dir, dn, "%.*s", (int)(slash - path), path);
    return 0;
}

/* A path that does not exist: follow a dangling symlink to where its
 * target would be. */
static int follow_dangling(const char *path, char *target, size_t n)
{
    snprintf(target, n, "%s", path);
    for (int hops = 0; hops < 16; hops++) {
        struct stat lb;
        if (lstat(target, &lb) != 0 || !S_ISLNK(lb.st_mode)) return 0;
        char link[PATH_MAX];
        ssize_t k = readlink(target, link, sizeof link - 1);
        if (k < 0) return -1;
        link[k] = '\0';
        char dir[PATH_MAX], base[NAME_MAX + 1];
        if (link[0] == '/' || split(target, dir, sizeof dir, base, sizeof base) != 0) {
            snprintf(target, n, "%s", link);
        } else if ((size_t)snprintf(target, n, "%s/%s", dir, link) >= n) {
            return -1;
        }
    }
    errno = ELOOP;
    return -1;
}

static int slot_free(void)
{
    for (int i = 0; i < OUTFILE_MAX; i++) {
        if (st.open[i] == NULL) return i;
    }
    return -1;
}

static mode_t new_mode(void)
{
    mode_t m = umask(0);
    umask(m);
    return 0666 & ~m;
}

/* The temporary beside the target, made with the signals blocked. */
static int make_tmp(OutFile *o, mode_t mode, char *err, size_t errlen)
{
    char dir[PATH_MAX], base[NAME_MAX + 1];
    if (split(o->target, dir, sizeof dir, base, sizeof base) != 0) {
        snprintf(err, errlen, "%s: not a file name", o->name);
        return -1;
    }
    sigset_t old;
    block(&old);
    char *tmp = st.tmp[o->slot];
    int fd = -1;
    if ((size_t)snprintf(tmp, PATH_MAX, "%s/.%s.XXXXXX", dir, base) < PATH_MAX) fd = mkstemp(tmp);
    else errno = ENAMETOOLONG;
    if (fd >= 0) st.live[o->slot] = 1;
    unblock(&old);
    if (fd < 0) {
        snprintf(err, errlen, "%s: cannot create: %s", o->name, strerror(errno));
        return -1;
    }
    (void)fchmod(fd, mode);
    o->f = fdopen(fd, "wb");
    if (o->f == NULL) {
        close(fd);
        snprintf(err, errlen, "%s: cannot create: %s", o->name, strerror(errno));
        return -1;
    }
    return 0;
}

static void remove_tmp(OutFile *o)
{
    sigset_t old;
    block(&old);
    if (st.live[o->slot]) unlink(st.tmp[o->slot]);
    st.live[o->slot] = 0;
    unblock(&old);
}

static void release(OutFile *o)
{
    st.open[o->slot] = NULL;
    free(o);
}

/* An existing file or device: fill key, target and kind. */
static int place_existing(OutFile *o, const struct stat *sb, char *err, size_t errlen)
{
    o->key = (Key){ .dev = sb->st_dev, .ino = sb->st_ino };
    if (S_ISDIR(sb->st_mode)) {
        snprintf(err, errlen, "%s: is a directory", o->name);
        return -1;
    }
    o->direct = !S_ISREG(sb->st_mode);
    o->checked = !S_ISCHR(sb->st_mode);
    if (!o->direct && realpath(o->name, o->target) == NULL) {
        snprintf(err, errlen, "%s: %s", o->name, strerror(errno));
        return -1;
    }
    if (o->direct) snprintf(o->target, sizeof o->target, "%s", o->name);
    return 0;
}

/* "-": standard output, always straight through (a regular file behind it
 * still takes part in the same-file check: `> input` destroys too). */
static int place_stdout(OutFile *o, char *err, size_t errlen)
{
    struct stat sb;
    if (fstat(STDOUT_FILENO, &sb) != 0) {
        snprintf(err, errlen, "-: standard output: %s", strerror(errno));
        return -1;
    }
    o->key = (Key){ .dev = sb.st_dev, .ino = sb.st_ino };
    o->direct = true;
    o->checked = !S_ISCHR(sb.st_mode);
    snprintf(o->target, sizeof o->target, "-");
    return 0;
}

/* A file to be made: its directory must exist. */
static int place_new(OutFile *o, char *err, size_t errlen)
{
    char dir[PATH_MAX];
    struct stat db;
    if (follow_dangling(o->name, o->target, sizeof o->target) != 0 ||
        split(o->target, dir, sizeof dir, o->key.base, sizeof o->key.base) != 0) {
        snprintf(err, errlen, "%s: cannot create: %s", o->name, strerror(errno ? errno : EINVAL));
        return -1;
    }
    if (stat(dir, &db) != 0 || !S_ISDIR(db.st_mode)) {
        snprintf(err, errlen, "%s: cannot create: %s", o->name, strerror(errno ? errno : ENOTDIR));
        return -1;
    }
    o->key.dev = db.st_dev;
    o->key.ino = db.st_ino;
    o->checked = true;
    return 0;
}

static int open_direct(OutFile *o, char *err, size_t errlen)
{
    int fd = strcmp(o->name, "-") == 0 ? dup(STDOUT_FILENO) : open(o->name, O_WRONLY | O_NOCTTY | O_CLOEXEC);
    o->f = fd >= 0 ? fdopen(fd, "wb") : NULL;
    if (o->f == NULL) {
        if (fd >= 0) close(fd);
        snprintf(err, errlen, "%s: cannot open for writing: %s", o->name, strerror(errno));
        return -1;
    }
    return 0;
}

OutFile *outfile_open(const char *path, char *err, size_t errlen)
{
    st.refused = false;
    int slot = slot_free();
    OutFile *o = slot >= 0 && strlen(path) < PATH_MAX ? calloc(1, sizeof *o) : NULL;
    if (o == NULL) {
        snprintf(err, errlen, "%.80s: %s", path, slot < 0 ? "too many outputs at once" : "path too long or no memory");
        return NULL;
    }
    o->slot = slot;
    snprintf(o->name, sizeof o->name, "%s", path);
    struct stat sb;
    memset(&sb, 0, sizeof sb);
    int rc;
    errno = 0;
    if (strcmp(path, "-") == 0) {
        rc = place_stdout(o, err, errlen);
    } else if (stat(path, &sb) == 0) {
        rc = place_existing(o, &sb, err, errlen);
    } else if (errno == ENOENT) {
        rc = place_new(o, err, errlen);
    } else {
        snprintf(err, errlen, "%s: %s", path, strerror(errno));
        rc = -1;
    }
    if (rc == 0 && o->checked) rc = check_clash(o, err, errlen);
    if (rc == 0) st.open[slot] = o; /* reserved: a later output or input is checked against it */
    if (rc == 0) {
        rc = o->direct ? open_direct(o, err, errlen)
                       : make_tmp(o, o->key.base[0] ? new_mode() : (sb.st_mode & 07777), err, errlen);
    }
    if (rc != 0) {
        if (o->f) fclose(o->f);
        if (st.open[slot] == o) remove_tmp(o);
        st.open[slot] = NULL;
        free(o);
        return NULL;
    }
    return o;
}

FILE *outfile_stream(OutFile *o) { return o->f; }

const char *outfile_name(const OutFile *o) { return o->name; }

bool outfile_direct(const OutFile *o) { return o->direct; }

/* Flush and close; 0 or -1 with a message. */
static int finish(OutFile *o, char *err, size_t errlen)
{
    if (o->f == NULL) return 0;
    bool ok = fflush(o->f) == 0 && !ferror(o->f);
    int e = errno;
    ok = fclose(o->f) == 0 && ok;
    o->f = NULL;
    if (!ok) snprintf(err, errlen, "%s: cannot write: %s", o->name, strerror(e ? e : errno));
    return ok ? 0 : -1;
}

int outfile_commit(OutFile *const *v, size_t n, char *err, size_t errlen)
{
    int rc = 0;
    char later[200]; /* a second failure's message: the first one is said */
    for (size_t i = 0; i < n; i++) {
        if (v[i] && finish(v[i], rc == 0 ? err : later, rc == 0 ? errlen : sizeof later) != 0) rc = -1;
    }
    if (rc != 0) {
        for (size_t i = 0; i < n; i++) {
            if (v[i]) outfile_discard(v[i]);
        }
        return -1;
    }
    sigset_t old;
    block(&old);
    for (size_t i = 0; i < n; i++) {
        OutFile *o = v[i];
        if (o == NULL || o->direct) continue;
        if (rename(st.tmp[o->slot], o->target) != 0) {
            if (rc == 0) snprintf(err, errlen, "%s: cannot rename into place: %s", o->name, strerror(errno));
            unlink(st.tmp[o->slot]);
            rc = -1;
        }
        st.live[o->slot] = 0;
    }
    unblock(&old);
    for (size_t i = 0; i < n; i++) {
        if (v[i]) release(v[i]);
    }
    return rc;
}

int outfile_close(OutFile *o, char *err, size_t errlen) { return outfile_commit(&o, 1, err, errlen); }

void outfile_discard(OutFile *o)
{
    if (o == NULL) return;
    if (o->f) fclose(o->f);
    o->f = NULL;
    if (!o->direct) remove_tmp(o);
    release(o);
}
