/* stance — a small XML reader, enough for OpenSim .osim files.
 *
 * Reads elements, attributes, character data, comments, processing instructions
 * (the <?xml ...?> declaration) and the entities &lt; &gt; &amp; &quot; &apos; and
 * &#N; &#xH; (written out as UTF-8). Not supported (an error): DOCTYPE, CDATA
 * sections, other named entities. Namespaces are not interpreted: "a:b" is a name.
 *
 * The result is a tree of nodes, one per element, each with the line of its start
 * tag. An element's text is all its own character data (not that of its children)
 * concatenated, entities decoded, whitespace kept as is. Elements nest at most
 * STANCE_XML_MAX_DEPTH deep; deeper input is an error, not a crash (the reader and
 * stance_xml_free do not recurse).
 *
 * Errors are "FILE:LINE: what was expected". */
#ifndef STANCE_XML_H
#define STANCE_XML_H

#include <stddef.h>

#define STANCE_XML_MAX_DEPTH 256

typedef struct stance_xml_attr {
    char *name;
    char *value;                  /* entities decoded */
} stance_xml_attr;

typedef struct stance_xml_node {
    char *name;                   /* element name */
    int line;                     /* line of the '<' of its start tag (1-based) */
    char *text;                   /* own character data, "" if none */
    int nattr;
    stance_xml_attr *attr;
    int nchild;
    struct stance_xml_node *parent;
    struct stance_xml_node *child;   /* first child element */
    struct stance_xml_node *next;    /* next sibling element */
} stance_xml_node;

/* Parse len bytes of text; fname names the input in messages. Returns the root
 * element (free with stance_xml_free) or NULL with a message in err. */
stance_xml_node *stance_xml_parse(const char *text, size_t len, const char *fname,
                                  char *err, size_t errlen);

/* Read and parse a file. */
stance_xml_node *stance_xml_load(const char *path, char *err, size_t errlen);

/* Free a tree (any node: it and its descendants; detach it from its parent first
 * if it is not the root). NULL is fine. */
void stance_xml_free(stance_xml_node *root);

/* A deep copy of n and its descendants (lines kept; no parent, no sibling), or NULL if
 * out of memory. */
stance_xml_node *stance_xml_copy(const stance_xml_node *n);

/* Make child (a detached tree) the last child of parent. */
void stance_xml_append(stance_xml_node *parent, stance_xml_node *child);

/* value of attribute `name`, NULL if absent */
const char *stance_xml_attr_get(const stance_xml_node *n, const char *name);

/* first child element named `name`, NULL if none */
stance_xml_node *stance_xml_child(const stance_xml_node *n, const char *name);

#endif
