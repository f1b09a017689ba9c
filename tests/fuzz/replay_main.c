/*
 * replay_main.c - run a libFuzzer target over files without libFuzzer.
 *
 * `make test` links each tests/fuzz/fuzz_NAME.c with this main (gcc, and
 * the sanitizers when SAN=1) and feeds it every file of tests/corpus/NAME/,
 * so the committed corpus, crash regressions included, is replayed on every
 * run even where clang's libFuzzer is not installed.  With no arguments it
 * finds the corpus from its own name.
 */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int replay_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (f == NULL) {
        fprintf(stderr, "replay: %s: cannot open\n", path);
        return -1;
    }
    uint8_t *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len == cap) {
            cap = cap ? cap * 2 : 4096;
            uint8_t *nb = realloc(buf, cap);
            if (nb == NULL) {
                free(buf);
                fclose(f);
                return -1;
            }
            buf = nb;
        }
        size_t got = fread(buf + len, 1, cap - len, f);
        if (got == 0) break;
        len += got;
    }
    fclose(f);
    LLVMFuzzerTestOneInput(buf, len);
    free(buf);
    return 0;
}

static int replay_dir(const char *dir, int *count)
{
    DIR *d = opendir(dir);
    if (d == NULL) {
        fprintf(stderr, "replay: %s: no corpus directory\n", dir);
        return -1;
    }
    struct dirent *e;
    int rc = 0;
    while ((e = readdir(d)) != NULL) {
        if (e->d_name[0] == '.') continue;
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (replay_file(path) != 0) rc = -1;
        (*count)++;
    }
    closedir(d);
    return rc;
}

int main(int argc, char **argv)
{
    int count = 0, rc = 0;
    char dir[4096];
    if (argc < 2) {
        const char *base = strrchr(argv[0], '/');
        base = base ? base + 1 : argv[0];
        if (strncmp(base, "fuzz_", 5) == 0) base += 5;
        const char *root = getenv("NAVBOT_ROOT");
        snprintf(dir, sizeof dir, "%s/tests/corpus/%s", root ? root : ".", base);
        rc = replay_dir(dir, &count);
    } else {
        for (int i = 1; i < argc; i++) {
            if (replay_dir(argv[i], &count) != 0) rc = -1;
        }
    }
    /* The same summary lines as cmocka, so tests/run.sh counts one test. */
    printf("[==========] 1 test(s) run.\n");
    printf("replayed %d corpus file(s)%s\n", count, rc ? " (with errors)" : "");
    return rc ? 1 : 0;
}
