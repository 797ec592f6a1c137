/* stance tests — the notes of an import (stance_osim_options.note), kept and counted:
 * what the importer skipped or accepted, one "FILE:LINE: message" per line. */
#ifndef STANCE_TEST_NOTES_H
#define STANCE_TEST_NOTES_H

#include <stdio.h>
#include <string.h>

typedef struct {
    char text[16384];
    int n;
} notes;

/* the note callback: msg appended as a line to the notes at arg */
static inline void take_note(void *arg, const char *msg)
{
    notes *nt = arg;
    size_t k = strlen(nt->text);
    snprintf(nt->text + k, sizeof nt->text - k, "%s\n", msg);
    nt->n++;
}

#endif
