/* stance — contact meshes: a triangle mesh fixed to a body (its vertices in body
 * coordinates), with the face areas and centroids and the bounding-volume tree the
 * contact law (include/stance/contact/contact.h) reads. Loaded once, then constant
 * (const, shared by threads). File format: params/README.md, section "Contact". */
#ifndef STANCE_MESH_H
#define STANCE_MESH_H

#include <stddef.h>

#include "stance/model/model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define STANCE_MESH_MAX_VERT  4096
#define STANCE_MESH_MAX_FACE  4096
#define STANCE_MESH_MAX_NODE  (2 * STANCE_MESH_MAX_FACE)  /* binary tree over the faces */
#define STANCE_MESH_LEAF      8       /* at most this many faces in a leaf sphere        */

/* A contact mesh on one body. The loader (or a test building one inline) fills name,
 * body, place_*, nvert, vert, nface, face_vert; stance_mesh_finalize derives the rest. */
typedef struct stance_mesh {
    char   name[STANCE_NAME_MAX];                   /* mesh name                        */
    char   body[STANCE_NAME_MAX];                   /* body it is fixed to              */
    double place_pos[3];                            /* mesh frame origin in the body (m), as read */
    double place_ori[3];                            /* its X-Y-Z body-fixed angles (rad), as read */
    int    mirrored;                                /* 1 if made by mirroring another mesh */
    int    nvert;
    double vert[STANCE_MESH_MAX_VERT][3];           /* vertices in BODY coordinates (placement applied) */
    int    nface;
    int    face_vert[STANCE_MESH_MAX_FACE][3];      /* vertex indices, counter-clockwise seen from outside */

    /* derived (stance_mesh_finalize) */
    double face_area[STANCE_MESH_MAX_FACE];         /* m^2                              */
    double face_cen[STANCE_MESH_MAX_FACE][3];       /* centroid, body coordinates       */
    double area_total;                              /* sum of face areas                */
    double extent;                                  /* max over vertices of |x|+|y|+|z| (rounding bound) */
    /* bounding-volume tree (a sphere and a box around the face centroids, same center),
     * nodes in pre-order: node i's subtree is [i, node_skip[i]);
     * its faces are ord_* [node_first[i], node_first[i] + node_nface[i]), one array per
     * coordinate for the contact law's face loop */
    int    nnode;
    double node_cen[STANCE_MESH_MAX_NODE][3];       /* sphere center, body coordinates  */
    double node_rad[STANCE_MESH_MAX_NODE];          /* radius: contains every face centroid of the subtree */
    double node_half[STANCE_MESH_MAX_NODE][3];      /* half sides of the centroids' box (same center) */
    int    node_first[STANCE_MESH_MAX_NODE];        /* first face (tree order)          */
    int    node_nface[STANCE_MESH_MAX_NODE];        /* faces in the subtree             */
    int    node_skip[STANCE_MESH_MAX_NODE];         /* next node after the subtree      */
    int    node_leaf[STANCE_MESH_MAX_NODE];         /* 1 = leaf                         */
    int    ord_face[STANCE_MESH_MAX_FACE];          /* face index of each tree-order slot */
    double ord_cx[STANCE_MESH_MAX_FACE];            /* face_cen in tree order, x        */
    double ord_cy[STANCE_MESH_MAX_FACE];            /* ... y                            */
    double ord_cz[STANCE_MESH_MAX_FACE];            /* ... z                            */
    double ord_area[STANCE_MESH_MAX_FACE];          /* face_area in tree order          */
} stance_mesh;

/* Load one mesh file into caller storage (a `mirror FILE` line loads FILE relative to
 * the same folder and mirrors it). Returns 0, or -1 with a message in err. */
int stance_mesh_load(const char *path, stance_mesh *m, char *err, size_t errlen);

/* Check the raw fields (counts, indices in range, finite vertices, no zero-area face)
 * and compute the derived ones. Returns 0, or -1 with a message in err. */
int stance_mesh_finalize(stance_mesh *m, char *err, size_t errlen);

/* dst = the mirror image of src through the body's x-y plane (z -> -z in body
 * coordinates, winding reversed so faces stay counter-clockwise from outside), renamed
 * and put on another body, finalized. Returns 0, or -1 with a message in err. */
int stance_mesh_mirror(const stance_mesh *src, const char *name, const char *body,
                       stance_mesh *dst, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif

#endif
