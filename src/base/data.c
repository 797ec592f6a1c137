/* stance — the data folder (include/stance/base/data.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "stance/base/data.h"
#include "stance/base/error.h"
#include "stance/base/file.h"

int stance_data_check(const char *dir, char *err, size_t errlen)
{
    char model[STANCE_DATA_PATH];
    if (!stance_is_dir(dir)) {
        if (stance_is_file(dir)) return stance_err_fail(err, errlen, "%s: a file, not a data folder", dir);
        return stance_err_fail(err, errlen, "%s: no such folder", dir);
    }
    if ((size_t)snprintf(model, sizeof model, "%s/model", dir) >= sizeof model)
        return stance_err_fail(err, errlen, "%s: path too long", dir);
    if (!stance_is_dir(model))
        return stance_err_fail(err, errlen, "%s: not a data folder (no model/ in it; a data "
                               "folder holds model/, contact/, posture/, controller/... as "
                               "params/ does)", dir);
    return 0;
}

int stance_data_join(char *out, size_t len, const char *data, const char *rel,
                     char *err, size_t errlen)
{
    if ((size_t)snprintf(out, len, "%s/%s", data, rel) >= len)
        return stance_err_fail(err, errlen, "%s/%s: path too long", data, rel);
    return 0;
}

int stance_data_resolve(char *out, size_t len, const char *data, const char *file,
                        const char *rel, char *err, size_t errlen)
{
    const char *slash = strrchr(file, '/');
    int n;
    if (rel[0] == '/') n = snprintf(out, len, "%s", rel);
    else if (!strncmp(rel, "params/", 7)) n = snprintf(out, len, "%s/%s", data, rel + 7);
    else if (slash) n = snprintf(out, len, "%.*s/%s", (int)(slash - file), file, rel);
    else n = snprintf(out, len, "%s", rel);
    if (n < 0 || (size_t)n >= len)
        return stance_err_fail(err, errlen, "%s: %s: path too long", file, rel);
    return 0;
}

/* 1 if a and b are the same folder */
static int same_dir(const char *a, const char *b)
{
    struct stat sa, sb;
    return stat(a, &sa) == 0 && stat(b, &sb) == 0 && S_ISDIR(sa.st_mode)
           && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

/* argv0 made absolute (against the working folder) into buf; 0, or -1 */
static int absolute(const char *argv0, char *buf, size_t len)
{
    char cwd[STANCE_DATA_PATH];
    int n;
    if (argv0[0] == '/') n = snprintf(buf, len, "%s", argv0);
    else if (getcwd(cwd, sizeof cwd)) n = snprintf(buf, len, "%s/%s", cwd, argv0);
    else return -1;
    return n > 0 && (size_t)n < len ? 0 : -1;
}

/* the folder above the running program's (BINDIR/..) into dir: BINDIR from
 * /proc/self/exe, else from argv0 (searched in PATH when it has no '/'). 0, or -1 if
 * neither tells */
static int program_parent(const char *argv0, char *dir, size_t len)
{
    char buf[STANCE_DATA_PATH], cand[STANCE_DATA_PATH], *slash;
    ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    int k;
    if (n > 0 && (size_t)n < sizeof buf - 1) {
        buf[n] = '\0';
    } else if (argv0 && strchr(argv0, '/')) {
        if (absolute(argv0, buf, sizeof buf)) return -1;
    } else if (argv0 && *argv0) {
        const char *p = getenv("PATH");
        int found = 0;
        while (p && *p && !found) {
            const char *e = strchr(p, ':');
            size_t w = e ? (size_t)(e - p) : strlen(p);
            int m = snprintf(cand, sizeof cand, "%.*s/%s", (int)w, w ? p : ".", argv0);
            if (m > 0 && (size_t)m < sizeof cand && access(cand, X_OK) == 0
                && absolute(cand, buf, sizeof buf) == 0)
                found = 1;
            p = e ? e + 1 : NULL;
        }
        if (!found) return -1;
    } else {
        return -1;
    }
    /* drop the program's name, then its folder's */
    for (k = 0; k < 2; k++) {
        slash = strrchr(buf, '/');
        if (!slash) return -1;
        *slash = '\0';
    }
    return (size_t)snprintf(dir, len, "%s", buf) < len ? 0 : -1;
}

/* the folder found into out: "params" if it is the working folder's params/, else as
 * spelled, without trailing '/' */
static int name_found(const char *dir, char *out, size_t len, char *err, size_t errlen)
{
    const char *name = same_dir(dir, "params") ? "params" : dir;
    size_t n = strlen(name);
    while (n > 1 && name[n - 1] == '/') n--;
    if (n >= len) return stance_err_fail(err, errlen, "%s: path too long", dir);
    memcpy(out, name, n);
    out[n] = '\0';
    return 0;
}

int stance_data_find(const char *given, const char *argv0, char *out, size_t len,
                     char *err, size_t errlen)
{
    static const char *const beside[2] = { "share/stance", "params" };
    char up[STANCE_DATA_PATH], cand[STANCE_DATA_PATH + 16];
    const char *env = getenv(STANCE_DATA_ENV);
    int k;
    if (given) {
        if (stance_data_check(given, err, errlen)) return -1;
        return name_found(given, out, len, err, errlen);
    }
    if (env && *env) {
        if (stance_data_check(env, err, errlen)) return -1;
        return name_found(env, out, len, err, errlen);
    }
    if (program_parent(argv0, up, sizeof up) == 0)
        for (k = 0; k < 2; k++) {
            snprintf(cand, sizeof cand, "%s/%s", up, beside[k]);
            if (stance_data_check(cand, NULL, 0) == 0) return name_found(cand, out, len, err, errlen);
        }
#ifdef STANCE_DATADIR
    if (stance_data_check(STANCE_DATADIR, NULL, 0) == 0)
        return name_found(STANCE_DATADIR, out, len, err, errlen);
#endif
    if (stance_data_check("params", NULL, 0) == 0) return name_found("params", out, len, err, errlen);
    snprintf(out, len, "params");
    stance_err_set(err, errlen, "no data folder found (none given by --data or "
                   STANCE_DATA_ENV ", none beside the program, no params/ here)");
    return 1;
}
