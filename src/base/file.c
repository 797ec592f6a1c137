/* stance — files that a reader never sees torn, whole-file reading, folders
 * (include/stance/base/file.h). */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "stance/base/error.h"
#include "stance/base/file.h"

/* the folder of path ("." if none) into dir */
static void folder_of(const char *path, char *dir, size_t len)
{
    const char *slash = strrchr(path, '/');
    size_t n;
    if (!slash) { snprintf(dir, len, "."); return; }
    n = (size_t)(slash - path);
    if (n == 0) n = 1;                 /* "/file" */
    if (n >= len) n = len - 1;
    memcpy(dir, path, n);
    dir[n] = '\0';
}

FILE *stance_atomic_open(const char *path, char *tmp, size_t tmplen, char *err, size_t errlen)
{
    FILE *f;
    if ((size_t)snprintf(tmp, tmplen, "%s.tmp", path) >= tmplen) {
        stance_err_set(err, errlen, "%s: path too long", path);
        return NULL;
    }
    f = fopen(tmp, "wb");
    if (!f) stance_err_set(err, errlen, "%s: cannot write: %s", tmp, strerror(errno));
    return f;
}

int stance_atomic_commit(FILE *f, const char *tmp, const char *path, char *err, size_t errlen)
{
    char dir[4096];
    int fd, bad = 0;
    if (ferror(f) || fflush(f) != 0 || fsync(fileno(f)) != 0) bad = 1;
    if (fclose(f) != 0) bad = 1;
    if (bad) {
        stance_err_set(err, errlen, "%s: write failed: %s", tmp, strerror(errno));
        remove(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        stance_err_set(err, errlen, "%s: cannot rename to %s: %s", tmp, path, strerror(errno));
        remove(tmp);
        return -1;
    }
    /* make the rename itself durable (some file systems refuse: not an error) */
    folder_of(path, dir, sizeof dir);
    fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
    return 0;
}

int stance_file_read(const char *path, size_t max, unsigned char **buf, size_t *len,
                     char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    unsigned char *b = NULL;
    size_t n = 0, cap = 0;
    int rc = -1;
    if (!f) { stance_err_set(err, errlen, "%s: cannot read: %s", path, strerror(errno)); return -1; }
    for (;;) {
        size_t got;
        if (n == cap) {
            unsigned char *nb;
            if (cap >= max) {
                stance_err_set(err, errlen, "%s: larger than %lu bytes", path, (unsigned long)max);
                rc = -2;
                goto fail;
            }
            cap = cap ? 2 * cap : 65536;
            if (cap > max) cap = max;
            nb = realloc(b, cap);
            if (!nb) { stance_err_set(err, errlen, "%s: out of memory", path); goto fail; }
            b = nb;
        }
        got = fread(b + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    if (ferror(f)) { stance_err_set(err, errlen, "%s: read error", path); goto fail; }
    fclose(f);
    *buf = b;
    *len = n;
    return 0;
fail:
    fclose(f);
    free(b);
    return rc;
}

int stance_mkdirs(const char *path, char *err, size_t errlen)
{
    char buf[4096];
    size_t n = strlen(path), i;
    struct stat sb;
    if (n == 0 || n >= sizeof buf) { stance_err_set(err, errlen, "bad folder name \"%s\"", path); return -1; }
    memcpy(buf, path, n + 1);
    for (i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0') continue;
        buf[i] = '\0';
        if (mkdir(buf, 0777) != 0 && errno != EEXIST) {
            stance_err_set(err, errlen, "%s: cannot create folder: %s", buf, strerror(errno));
            return -1;
        }
        if (i < n) buf[i] = '/';
    }
    if (stat(path, &sb) != 0 || !S_ISDIR(sb.st_mode)) {
        stance_err_set(err, errlen, "%s: not a folder", path);
        return -1;
    }
    return 0;
}

int stance_is_file(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

int stance_is_dir(const char *path)
{
    struct stat sb;
    return stat(path, &sb) == 0 && S_ISDIR(sb.st_mode);
}
