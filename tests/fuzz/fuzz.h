/* stance fuzz targets — shared helpers (test code, not part of the product).
 *
 * Every target is one file tests/fuzz/fuzz_NAME.c defining LLVMFuzzerTestOneInput. It is
 * built two ways: with clang -fsanitize=fuzzer (make fuzz, tests/fuzz/run.sh) and with
 * tests/fuzz/replay.c (a main() that feeds it every file of tests/fuzz/corpus/NAME/;
 * tests/cli_fuzz_replay.sh, gcc, as shipped and under ASan/UBSan).
 *
 * Inputs that stand for several files (a model folder, a controller with its groups and
 * u_ff files, a contact folder with its meshes) are split into sections at lines that
 * are exactly "%%" (FUZZ_SEP): section k becomes the k-th file of the target's list; a
 * file whose section is absent is not written (so "file missing" is reached too).
 *
 * Files go to one private folder per process (mkdtemp under $FUZZ_TMPDIR, else /dev/shm
 * when it is writable, else /tmp), removed at exit. A target that needs the shipped
 * model loads it once, from $STANCE_ROOT (else FUZZ_ROOT, the repository root given at
 * build time, else "."). */
#ifndef STANCE_FUZZ_H
#define STANCE_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "stance/model/model.h"

#ifndef FUZZ_ROOT
#define FUZZ_ROOT "."
#endif

#define FUZZ_SEP "%%"
#define FUZZ_MAXFILE 8

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char fuzz_dir_[256];
static const char *fuzz_names_[FUZZ_MAXFILE];
static int fuzz_nnames_;

static inline void fuzz_cleanup_(void)
{
    char p[512];
    int i;
    if (!fuzz_dir_[0]) return;
    for (i = 0; i < fuzz_nnames_; i++) {
        snprintf(p, sizeof p, "%s/%s", fuzz_dir_, fuzz_names_[i]);
        unlink(p);
    }
    rmdir(fuzz_dir_);
}

static inline void fuzz_die_(const char *what)
{
    fprintf(stderr, "fuzz harness: %s\n", what);
    abort();
}

/* the private folder (made on first use); names: every file name the target may write
 * (so they are removed at exit) */
static inline const char *fuzz_dir(const char *const *names, int nnames)
{
    if (!fuzz_dir_[0]) {
        const char *base = getenv("FUZZ_TMPDIR");
        int i;
        if (!base || !*base) base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        snprintf(fuzz_dir_, sizeof fuzz_dir_, "%s/stance_fuzz.XXXXXX", base);
        if (!mkdtemp(fuzz_dir_)) fuzz_die_("mkdtemp failed");
        if (nnames > FUZZ_MAXFILE) fuzz_die_("too many file names");
        for (i = 0; i < nnames; i++) fuzz_names_[i] = names[i];
        fuzz_nnames_ = nnames;
        atexit(fuzz_cleanup_);
    }
    return fuzz_dir_;
}

/* write len bytes to DIR/name (dir from fuzz_dir); the full path into path */
static inline void fuzz_write(const char *name, const uint8_t *data, size_t len, char *path, size_t plen)
{
    FILE *f;
    snprintf(path, plen, "%s/%s", fuzz_dir_, name);
    f = fopen(path, "wb");
    if (!f) fuzz_die_("cannot create a temporary file");
    if (len && fwrite(data, 1, len, f) != len) fuzz_die_("cannot write a temporary file");
    if (fclose(f)) fuzz_die_("cannot close a temporary file");
}

static inline void fuzz_remove(const char *name)
{
    char p[512];
    snprintf(p, sizeof p, "%s/%s", fuzz_dir_, name);
    unlink(p);
}

/* Split data at "%%" lines into at most nnames sections and write section k to
 * names[k]; names without a section are removed. Returns the number of sections. */
static inline int fuzz_write_sections(const uint8_t *data, size_t size, const char *const *names,
                               int nnames)
{
    size_t start = 0, i = 0;
    int k = 0;
    char path[512];
    while (k < nnames) {
        /* find the next line that is exactly FUZZ_SEP (at i, preceded by start or '\n') */
        size_t end = size, next = size;
        for (; i < size; i++) {
            if ((i == 0 || data[i - 1] == '\n') && i + 2 <= size && data[i] == '%'
                && data[i + 1] == '%' && (i + 2 == size || data[i + 2] == '\n')) {
                end = i;
                next = i + 2 < size ? i + 3 : size;
                break;
            }
        }
        fuzz_write(names[k], data + start, end - start, path, sizeof path);
        k++;
        if (end == size) break;
        start = i = next;
    }
    {
        int j;
        for (j = k; j < nnames; j++) fuzz_remove(names[j]);
    }
    return k;
}

/* the shipped 70-muscle model, loaded once (kept until exit) */
static stance_model *fuzz_model_;

static inline void fuzz_model_free_(void)
{
    stance_model_free(fuzz_model_);
    fuzz_model_ = NULL;
}

static inline const stance_model *fuzz_shipped_model(void)
{
    if (!fuzz_model_) {
        char dir[1024], err[STANCE_ERR_MAX];
        const char *root = getenv("STANCE_ROOT");
        if (!root || !*root) root = FUZZ_ROOT;
        snprintf(dir, sizeof dir, "%s/params/model/gait2392_70", root);
        fuzz_model_ = stance_model_load(dir, err, sizeof err);
        if (!fuzz_model_) {
            fprintf(stderr, "fuzz harness: %s\n", err);
            fuzz_die_("cannot load the shipped model (set STANCE_ROOT)");
        }
        atexit(fuzz_model_free_);
    }
    return fuzz_model_;
}

/* a rejection must say something: a non-empty message. Aborts (a finding) otherwise. */
static inline void fuzz_check_msg(const char *err)
{
    if (!err[0]) fuzz_die_("a parser failed without a message");
    if (!memchr(err, '\0', STANCE_ERR_MAX)) fuzz_die_("an error message is not terminated");
}

#endif
