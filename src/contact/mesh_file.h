/* stance — what the contact set reader (src/contact/contact.c) borrows from the mesh
 * file reader (src/contact/mesh.c). Private to the contact layer. */
#ifndef STANCE_CONTACT_MESH_FILE_H
#define STANCE_CONTACT_MESH_FILE_H

#include <stddef.h>

#include "stance/io/textline.h"

#define CT_PATHBUF 4096   /* bytes of a contact or mesh file's path */

/* Open a contact or mesh file: eight tokens a line; paths longer than the buffers the
 * mesh paths are built in (CT_PATHBUF) are refused. stance_textline_open's result. */
int stance_mesh_open_text(stance_textline_reader *r, const char *path, char *err, size_t errlen);

/* the folder of `path` joined with `file` (file as is if absolute) into out; -1 if it
 * does not fit */
int stance_mesh_sibling_path(char *out, size_t len, const char *path, const char *file);

#endif
