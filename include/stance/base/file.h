/* stance — files: atomic text files (a reader sees the old file or the whole new
 * one, never a torn one; a run killed mid-write loses nothing), whole-file reading
 * and folders. */
#ifndef STANCE_BASE_FILE_H
#define STANCE_BASE_FILE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Atomic text files: open a temporary beside path (tmp receives its name), write,
 * then commit: fflush, fsync, fclose, rename onto path, fsync of the folder. commit
 * closes f also on failure (and removes the temporary). 0 / NULL on failure with a
 * message. */
FILE *stance_atomic_open(const char *path, char *tmp, size_t tmplen, char *err, size_t errlen);
int stance_atomic_commit(FILE *f, const char *tmp, const char *path, char *err, size_t errlen);

/* The whole file at path into a new buffer (*buf, free() it; *len bytes), read in
 * binary. A file of max bytes or more is refused. 0; -1 with a message (cannot read,
 * out of memory, read error); -2 with "PATH: larger than max bytes" when too large
 * (the caller may say what the file should have been instead). */
int stance_file_read(const char *path, size_t max, unsigned char **buf, size_t *len,
                     char *err, size_t errlen);

/* mkdir -p (mode 0777 & umask); 0, or -1 with a message */
int stance_mkdirs(const char *path, char *err, size_t errlen);

/* 1 if path names a regular file (stance_is_file) or a folder (stance_is_dir), following
 * symbolic links; 0 otherwise (also when it cannot be stat'ed) */
int stance_is_file(const char *path);
int stance_is_dir(const char *path);

#ifdef __cplusplus
}
#endif

#endif
