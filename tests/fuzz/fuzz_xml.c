/* fuzz target: the XML reader on memory (stance_xml_parse, src/io/xml.c) */
#include "fuzz.h"
#include "io/xml.h"

/* walk the tree without recursion, touching every string */
static size_t walk(const stance_xml_node *n)
{
    size_t sum = 0;
    while (n) {
        int i;
        sum += strlen(n->name) + strlen(n->text) + (size_t)n->line;
        for (i = 0; i < n->nattr; i++)
            sum += strlen(n->attr[i].name) + strlen(n->attr[i].value);
        if (n->child) { n = n->child; continue; }
        while (n && !n->next) n = n->parent;
        if (n) n = n->next;
    }
    return sum;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[STANCE_ERR_MAX];
    stance_xml_node *root;
    err[0] = '\0';
    root = stance_xml_parse((const char *)data, size, "fuzz.xml", err, sizeof err);
    if (!root) fuzz_check_msg(err);
    else if (walk(root) == (size_t)-1) abort();
    stance_xml_free(root);
    return 0;
}
