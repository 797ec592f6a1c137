/* OpenSim 3 files (the 3.3 layout: each joint inside its child body's <Joint>, with
 * parent_body, location_in_parent, orientation_in_parent, location, orientation and a
 * CoordinateSet; ground a body of the BodySet; inertia as six elements; path points
 * with <body>, <coordinate>, <x_coordinate>) import to the same model folder as their
 * OpenSim 4 equivalent, byte for byte. The 3.3 renditions are written here by a small
 * converter from the 4.0 files' XML trees (gait2392 and gait2354 of ../shared/ref,
 * skipped when absent; Rajagopal 2016, or the same refusal while the import refuses the
 * 4.0 file; and a small model with every path point kind, a PinJoint, a
 * MultiplierFunction, a GCVSpline and a CoordinateLimitForce); then the errors
 * special to the 3.x reader, <defaults> (templates whose properties an object of their
 * type takes when it leaves them out, as in OpenSim), and the real 3.x file of
 * DeMers et al. 2017 less the elements the import refuses. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "notes.h"
#include "files.h"
#include "io/xml.h"
#include "stance/import/osim.h"
#include "stance/model/model.h"

#define REF_DIR "../shared/ref/opensim-models/"

static char tmpdir[64];

/* ------------------------------------------------------------ a growing string */

typedef struct { char *s; size_t n, cap; } buf;

static void put(buf *b, const char *t)
{
    size_t k = strlen(t);
    if (b->n + k + 1 > b->cap) {
        b->cap = 2 * (b->n + k + 1);
        b->s = realloc(b->s, b->cap);
        if (!b->s) exit(2);
    }
    memcpy(b->s + b->n, t, k + 1);
    b->n += k;
}

static void put_escaped(buf *b, const char *t)
{
    char c[2] = { 0, 0 };
    for (; *t; t++) {
        if (*t == '&') put(b, "&amp;");
        else if (*t == '<') put(b, "&lt;");
        else if (*t == '>') put(b, "&gt;");
        else { c[0] = *t; put(b, c); }
    }
}

static void put_elem(buf *b, const char *name, const char *text)
{
    put(b, "<"); put(b, name); put(b, ">");
    put_escaped(b, text);
    put(b, "</"); put(b, name); put(b, ">\n");
}

/* the subtree of n as XML, verbatim (attributes, own text, children) */
static void put_tree(buf *b, const stance_xml_node *n)
{
    const stance_xml_node *k;
    int i;
    put(b, "<"); put(b, n->name);
    for (i = 0; i < n->nattr; i++) {
        put(b, " "); put(b, n->attr[i].name); put(b, "=\"");
        put_escaped(b, n->attr[i].value); put(b, "\"");
    }
    put(b, ">");
    put_escaped(b, n->text);
    for (k = n->child; k; k = k->next) put_tree(b, k);
    put(b, "</"); put(b, n->name); put(b, ">\n");
}

/* ------------------------------------------------- the 4.0 -> 3.3 converter */

static const char *trimmed(const char *s, char *out, size_t n)
{
    size_t k;
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
    k = strlen(s);
    while (k > 0 && (s[k - 1] == ' ' || s[k - 1] == '\t' || s[k - 1] == '\n' || s[k - 1] == '\r')) k--;
    if (k >= n) k = n - 1;
    memcpy(out, s, k);
    out[k] = '\0';
    return out;
}

/* "/bodyset/NAME" -> "NAME", "/ground" -> "ground"; "/jointset/J/C" -> "C" */
static const char *last_part(const char *path, char *out, size_t n)
{
    const char *sl;
    trimmed(path, out, n);
    sl = strrchr(out, '/');
    if (sl) memmove(out, sl + 1, strlen(sl));
    return out;
}

/* a joint frame: its body (3.x name) and the texts of translation and orientation */
static void frame_of(const stance_xml_node *jn, const char *sock, char *body, const char **tr, const char **orn)
{
    const stance_xml_node *s = stance_xml_child(jn, sock), *frames = stance_xml_child(jn, "frames"), *f;
    char w[128];
    trimmed(s->text, w, sizeof w);
    *tr = *orn = "0 0 0";
    for (f = frames ? frames->child : NULL; f; f = f->next) {
        const stance_xml_node *t, *o;
        if (strcmp(stance_xml_attr_get(f, "name"), w)) continue;
        last_part(stance_xml_child(f, "socket_parent")->text, body, 128);
        if ((t = stance_xml_child(f, "translation"))) *tr = t->text;
        if ((o = stance_xml_child(f, "orientation"))) *orn = o->text;
        return;
    }
    last_part(w, body, 128);
}

static void put_joint3(buf *b, const stance_xml_node *jn)
{
    const stance_xml_node *k;
    const char *ptr, *por, *ctr, *cor;
    char pbody[128], cbody[128];
    frame_of(jn, "socket_parent_frame", pbody, &ptr, &por);
    frame_of(jn, "socket_child_frame", cbody, &ctr, &cor);
    put(b, "<Joint><"); put(b, jn->name); put(b, " name=\""); put(b, stance_xml_attr_get(jn, "name")); put(b, "\">\n");
    put_elem(b, "parent_body", pbody);
    put_elem(b, "location_in_parent", ptr);
    put_elem(b, "orientation_in_parent", por);
    put_elem(b, "location", ctr);
    put_elem(b, "orientation", cor);
    put(b, "<CoordinateSet><objects>\n");
    if ((k = stance_xml_child(jn, "coordinates")))
        for (k = k->child; k; k = k->next) {
            const stance_xml_node *p;
            /* the 3.x Coordinate also says its motion type (the import derives it) */
            put(b, "<Coordinate name=\""); put(b, stance_xml_attr_get(k, "name")); put(b, "\">");
            put_elem(b, "motion_type", "rotational");
            for (p = k->child; p; p = p->next) put_tree(b, p);
            put(b, "</Coordinate>\n");
        }
    put(b, "</objects><groups /></CoordinateSet>\n");
    for (k = jn->child; k; k = k->next)
        if (!strcmp(k->name, "reverse") || !strcmp(k->name, "SpatialTransform")) put_tree(b, k);
    put(b, "</"); put(b, jn->name); put(b, "></Joint>\n");
}

/* the joint of the JointSet whose child frame is on body `name` */
static const stance_xml_node *joint_of(const stance_xml_node *jointset, const char *name)
{
    const stance_xml_node *o = stance_xml_child(jointset, "objects"), *j;
    for (j = o ? o->child : NULL; j; j = j->next) {
        const char *tr, *orn;
        char body[128];
        frame_of(j, "socket_child_frame", body, &tr, &orn);
        if (!strcmp(body, name)) return j;
    }
    return NULL;
}

/* a path point: sockets become 3.x names */
static void put_point3(buf *b, const stance_xml_node *pn)
{
    const stance_xml_node *k;
    char w[128];
    put(b, "<"); put(b, pn->name);
    if (stance_xml_attr_get(pn, "name")) { put(b, " name=\""); put(b, stance_xml_attr_get(pn, "name")); put(b, "\""); }
    put(b, ">");
    for (k = pn->child; k; k = k->next) {
        if (!strcmp(k->name, "socket_parent_frame")) put_elem(b, "body", last_part(k->text, w, sizeof w));
        else if (!strcmp(k->name, "socket_coordinate")) put_elem(b, "coordinate", last_part(k->text, w, sizeof w));
        else if (!strncmp(k->name, "socket_", 7) && strstr(k->name, "_coordinate"))
            put_elem(b, k->name + 7, last_part(k->text, w, sizeof w));
        else put_tree(b, k);
    }
    put(b, "</"); put(b, pn->name); put(b, ">\n");
}

/* the ForceSet with its path points converted, the rest verbatim */
static void put_forces3(buf *b, const stance_xml_node *n)
{
    const stance_xml_node *k;
    int i;
    if (!strcmp(n->name, "PathPoint") || !strcmp(n->name, "ConditionalPathPoint")
        || !strcmp(n->name, "MovingPathPoint")) {
        put_point3(b, n);
        return;
    }
    put(b, "<"); put(b, n->name);
    for (i = 0; i < n->nattr; i++) {
        put(b, " "); put(b, n->attr[i].name); put(b, "=\""); put_escaped(b, n->attr[i].value); put(b, "\"");
    }
    put(b, ">");
    put_escaped(b, n->text);
    for (k = n->child; k; k = k->next) put_forces3(b, k);
    put(b, "</"); put(b, n->name); put(b, ">\n");
}

/* the 3.3 rendition of a 4.0 model file's text (malloc'd) */
static char *to_v3(const char *text4)
{
    char err[STANCE_ERR_MAX];
    stance_xml_node *root = stance_xml_parse(text4, strlen(text4), "v4", err, sizeof err);
    const stance_xml_node *model, *k, *jointset;
    buf b = { NULL, 0, 0 };
    if (!root) { fprintf(stderr, "%s\n", err); exit(2); }
    model = stance_xml_child(root, "Model");
    jointset = stance_xml_child(model, "JointSet");
    put(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n<OpenSimDocument Version=\"30000\">\n<Model name=\"");
    put(&b, stance_xml_attr_get(model, "name"));
    put(&b, "\">\n");
    for (k = model->child; k; k = k->next) {
        if (!strcmp(k->name, "Ground") || !strcmp(k->name, "JointSet")) continue;
        if (!strcmp(k->name, "BodySet")) {
            const stance_xml_node *o = stance_xml_child(k, "objects"), *bd, *p;
            put(&b, "<BodySet><objects>\n<Body name=\"ground\"><mass>0</mass><mass_center>0 0 0</mass_center>"
                    "<inertia_xx>0</inertia_xx><inertia_yy>0</inertia_yy><inertia_zz>0</inertia_zz>"
                    "<inertia_xy>0</inertia_xy><inertia_xz>0</inertia_xz><inertia_yz>0</inertia_yz><Joint />"
                    "<WrapObjectSet><objects /><groups /></WrapObjectSet></Body>\n");
            for (bd = o ? o->child : NULL; bd; bd = bd->next) {
                put(&b, "<Body name=\""); put(&b, stance_xml_attr_get(bd, "name")); put(&b, "\">\n");
                for (p = bd->child; p; p = p->next) {
                    if (!strcmp(p->name, "inertia")) {
                        static const char *const nm[6] = { "inertia_xx", "inertia_yy", "inertia_zz",
                                                           "inertia_xy", "inertia_xz", "inertia_yz" };
                        char w[256], *s = w, *e;
                        int i;
                        trimmed(p->text, w, sizeof w);
                        for (i = 0; i < 6; i++) {
                            while (*s == ' ' || *s == '\t') s++;
                            e = s;
                            while (*e && *e != ' ' && *e != '\t') e++;
                            if (*e) *e++ = '\0';
                            put_elem(&b, nm[i], s);
                            s = e;
                        }
                    } else put_tree(&b, p);
                }
                put_joint3(&b, joint_of(jointset, stance_xml_attr_get(bd, "name")));
                put(&b, "</Body>\n");
            }
            put(&b, "</objects><groups /></BodySet>\n");
        } else if (!strcmp(k->name, "ForceSet")) put_forces3(&b, k);
        else put_tree(&b, k);
    }
    put(&b, "</Model>\n</OpenSimDocument>\n");
    stance_xml_free(root);
    return b.s;
}

/* ------------------------------------------------------------- the checks */

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (!f || fputs(text, f) < 0 || fclose(f) != 0) { perror(path); exit(2); }
}

static int import_text(const char *text, const char *name, stance_model *m, char *err)
{
    char p[160];
    int rc;
    snprintf(p, sizeof p, "%s/%s", tmpdir, name);
    write_text(p, text);
    rc = stance_osim_import(p, NULL, m, err, STANCE_ERR_MAX);
    remove(p);
    return rc;
}

static const char *const files[6] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                       "muscles.txt", "limits.txt" };

static void remove_folder(const char *dir)
{
    char p[256];
    int k;
    for (k = 0; k < 6; k++) {
        snprintf(p, sizeof p, "%s/%s", dir, files[k]);
        remove(p);
    }
    rmdir(dir);
}

/* the message after "FILE:LINE: " */
static const char *after_line(const char *err)
{
    const char *s = strstr(err, ".osim:");
    if (!s) return err;
    s = strchr(s + 6, ':');
    return s ? s + 1 : err;
}

/* The 4.0 text and its 3.3 rendition import to byte-identical folders. refused_ok: a
 * file the import refuses today (an element it does not read yet): then the rendition
 * must be refused with the same message, at its own line. */
static void same_folder_or_refused(const char *what, const char *text4, int refused_ok)
{
    char err[STANCE_ERR_MAX], err4[STANCE_ERR_MAX], d4[128], d3[128], p[256], q[256];
    char *text3 = to_v3(text4);
    stance_model *m4 = calloc(1, sizeof *m4), *m3 = calloc(1, sizeof *m3);
    int r4 = import_text(text4, "v4.osim", m4, err4), r3, k, nfiles = 0;
    r3 = import_text(text3, "v3.osim", m3, err);
    if (refused_ok && r4 != 0) {
        CHECK_MSG(r3 != 0 && !strcmp(after_line(err), after_line(err4)), "%s: 4.0 refused with '%s', the 3.3 "
                  "rendition with '%s'", what, err4, r3 ? err : "(accepted)");
        printf("test_osim3: %s: refused by both readers alike:%s\n", what, after_line(err4));
        free(m4);
        free(m3);
        free(text3);
        return;
    }
    CHECK_MSG(r4 == 0, "%s (4.0): %s", what, err4);
    CHECK_MSG(r3 == 0, "%s (3.3 rendition): %s", what, err);
    if (r3 || r4) {
        snprintf(p, sizeof p, "/tmp/%s_v3.osim", what);
        write_text(p, text3);
        fprintf(stderr, "    the 3.3 rendition is in %s\n", p);
    }
    snprintf(d4, sizeof d4, "%s/v4", tmpdir);
    snprintf(d3, sizeof d3, "%s/v3", tmpdir);
    if (r3 == 0 && r4 == 0) {
        CHECK(stance_model_write(m4, d4, "same source", err, sizeof err) == 0);
        CHECK(stance_model_write(m3, d3, "same source", err, sizeof err) == 0);
        for (k = 0; k < 6; k++) {
            char *a, *c;
            snprintf(p, sizeof p, "%s/%s", d4, files[k]);
            snprintf(q, sizeof q, "%s/%s", d3, files[k]);
            a = tf_slurp(p);
            c = tf_slurp(q);
            CHECK_MSG((!a && !c) || (a && c && !strcmp(a, c)), "%s: %s differs between the 4.0 file and its 3.3 "
                      "rendition", what, files[k]);
            nfiles += a != NULL;
            free(a);
            free(c);
        }
        CHECK(nfiles >= 4);
        CHECK(m3->nbody == m4->nbody && m3->nmtu == m4->nmtu && m3->ncoord == m4->ncoord);
        printf("test_osim3: %s: %d bodies, %d coordinates, %d muscles, %d files the same\n", what, m3->nbody - 1,
               m3->ncoord, m3->nmtu, nfiles);
    }
    remove_folder(d4);
    remove_folder(d3);
    free(m4);
    free(m3);
    free(text3);
}

static void same_folder(const char *what, const char *text4)
{
    same_folder_or_refused(what, text4, 0);
}

static const char *const small4_parts[3] = {
    "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
    "<OpenSimDocument Version=\"40000\">\n"
    "<Model name=\"small\">\n"
    "  <gravity>0 -9.81 0</gravity>\n"
    "  <BodySet><objects>\n"
    "    <Body name=\"thigh\"><mass>8</mass><mass_center>0 -0.17 0</mass_center><inertia>0.13 0.035 0.14 0.001 0.002 0.003</inertia></Body>\n"
    "    <Body name=\"shank\"><mass>3</mass><mass_center>0 -0.2 0</mass_center><inertia>0.05 0.005 0.05 0 0 0</inertia></Body>\n"
    "    <Body name=\"foot\"><mass>1</mass><mass_center>0.05 -0.02 0</mass_center><inertia>0.002 0.004 0.005 0 0 0</inertia></Body>\n"
    "  </objects></BodySet>\n"
    "  <JointSet><objects>\n"
    "    <CustomJoint name=\"knee\">\n"
    "      <socket_parent_frame>thigh_offset</socket_parent_frame><socket_child_frame>shank_offset</socket_child_frame>\n"
    "      <coordinates><Coordinate name=\"knee_angle\"><default_value>-0.5</default_value><range>-2 0.2</range></Coordinate></coordinates>\n"
    "      <frames>\n"
    "        <PhysicalOffsetFrame name=\"thigh_offset\"><socket_parent>/bodyset/thigh</socket_parent>"
    "<translation>0.001 -0.4 0.002</translation><orientation>0.01 0.02 0.03</orientation></PhysicalOffsetFrame>\n"
    "        <PhysicalOffsetFrame name=\"shank_offset\"><socket_parent>/bodyset/shank</socket_parent>"
    "<translation>0 0.01 0</translation></PhysicalOffsetFrame>\n"
    "      </frames>\n"
    "      <SpatialTransform>\n"
    "        <TransformAxis name=\"rotation1\"><coordinates>knee_angle</coordinates><axis>0 0 1</axis></TransformAxis>\n"
    "        <TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"translation1\"><coordinates>knee_angle</coordinates><axis>1 0 0</axis>"
    "<function><MultiplierFunction><function><SimmSpline><x>-2 -1 0 0.2</x><y>-0.003 0.004 -0.003 -0.005</y></SimmSpline>"
    "</function><scale>1.1</scale></MultiplierFunction></function></TransformAxis>\n"
    "        <TransformAxis name=\"translation2\"><coordinates>knee_angle</coordinates><axis>0 1 0</axis>"
    "<function><GCVSpline><half_order>3</half_order><x>-2 -1.5 -1 -0.5 0 0.2</x><y>-0.42 -0.41 -0.40 -0.39 -0.395 -0.396</y>"
    "</GCVSpline></function></TransformAxis>\n"
    "        <TransformAxis name=\"translation3\"><axis>0 0 1</axis><function><MultiplierFunction><function><Constant>"
    "<value>0.002</value></Constant></function><scale>1.1</scale></MultiplierFunction></function></TransformAxis>\n"
    "      </SpatialTransform>\n"
    "    </CustomJoint>\n"
    ,
    "    <CustomJoint name=\"hip\">\n"
    "      <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/thigh</socket_child_frame>\n"
    "      <coordinates><Coordinate name=\"hip_flex\"><range>-1 2</range></Coordinate>"
    "<Coordinate name=\"hip_ty\"><default_value>0.9</default_value><range>-1 2</range><locked>true</locked></Coordinate></coordinates>\n"
    "      <SpatialTransform>\n"
    "        <TransformAxis name=\"rotation1\"><coordinates>hip_flex</coordinates><axis>0 0 1</axis></TransformAxis>\n"
    "        <TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"translation1\"><axis>1 0 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"translation2\"><coordinates>hip_ty</coordinates><axis>0 1 0</axis></TransformAxis>\n"
    "        <TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n"
    "      </SpatialTransform>\n"
    "    </CustomJoint>\n"
    "    <PinJoint name=\"ankle\">\n"
    "      <socket_parent_frame>shank_offset</socket_parent_frame><socket_child_frame>/bodyset/foot</socket_child_frame>\n"
    "      <coordinates><Coordinate name=\"ankle_angle\"><default_value>0.1</default_value><range>-1 1</range></Coordinate></coordinates>\n"
    "      <frames><PhysicalOffsetFrame name=\"shank_offset\"><socket_parent>/bodyset/shank</socket_parent>"
    "<translation>0 -0.43 0</translation><orientation>0.1 -0.2 0.05</orientation></PhysicalOffsetFrame></frames>\n"
    "    </PinJoint>\n"
    "  </objects></JointSet>\n",
    "  <ForceSet><objects>\n"
    "    <Thelen2003Muscle name=\"m1\">\n"
    "      <GeometryPath><PathPointSet><objects>\n"
    "        <PathPoint name=\"m1-P1\"><socket_parent_frame>/ground</socket_parent_frame><location>0.01 0.02 0.03</location></PathPoint>\n"
    "        <ConditionalPathPoint name=\"m1-P2\"><socket_parent_frame>/bodyset/thigh</socket_parent_frame>"
    "<location>0.04 0.05 0.06</location><socket_coordinate>/jointset/knee/knee_angle</socket_coordinate>"
    "<range>-2 -1.4</range></ConditionalPathPoint>\n"
    "        <MovingPathPoint name=\"m1-P3\"><socket_parent_frame>/bodyset/shank</socket_parent_frame>"
    "<socket_x_coordinate>/jointset/knee/knee_angle</socket_x_coordinate>"
    "<socket_y_coordinate>/jointset/knee/knee_angle</socket_y_coordinate>"
    "<socket_z_coordinate>/jointset/hip/hip_flex</socket_z_coordinate>"
    "<x_location><SimmSpline><x>-2 0.2</x><y>0.01 0.02</y></SimmSpline></x_location>"
    "<y_location><Constant><value>0.03</value></Constant></y_location>"
    "<z_location><PiecewiseLinearFunction><x>-1 2</x><y>0.001 0.002</y></PiecewiseLinearFunction></z_location>"
    "</MovingPathPoint>\n"
    "      </objects></PathPointSet></GeometryPath>\n"
    "      <max_isometric_force>500</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>"
    "<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>"
    "<max_contraction_velocity>10</max_contraction_velocity><KshapeActive>0.5</KshapeActive>\n"
    "      <min_control>0.01</min_control><max_control>1</max_control><default_activation>0.05</default_activation>\n"
    "    </Thelen2003Muscle>\n"
    "    <CoordinateLimitForce name=\"knee_stop\"><coordinate>knee_angle</coordinate><lower_limit>-120</lower_limit>"
    "<upper_limit>-5</upper_limit><lower_stiffness>10</lower_stiffness><upper_stiffness>20</upper_stiffness>"
    "<damping>0.25</damping><transition>10</transition></CoordinateLimitForce>\n"
    "  </objects></ForceSet>\n"
    "</Model>\n"
    "</OpenSimDocument>\n"
};
static char small4[8192];

/* the 3.3 rendition of small4 with `old` replaced by `new_` fails at the line of new_
 * with `what` in the message */
static void bad3(const char *old, const char *new_, const char *what)
{
    char err[STANCE_ERR_MAX], pre[160];
    char *t3 = to_v3(small4), *at = strstr(t3, old), *t, *s;
    stance_model *m = calloc(1, sizeof *m);
    int line = 1, rc;
    if (!at) { fprintf(stderr, "bad3: '%s' not in the rendition\n", old); exit(2); }
    t = malloc(strlen(t3) + strlen(new_) + 1);
    memcpy(t, t3, (size_t)(at - t3));
    strcpy(t + (at - t3), new_);
    strcat(t, at + strlen(old));
    for (s = t; s < t + (at - t3); s++) line += *s == '\n';
    rc = import_text(t, "bad.osim", m, err);
    snprintf(pre, sizeof pre, "%s/bad.osim:%d:", tmpdir, line);
    CHECK_MSG(rc != 0, "accepted (expected '%s')", what);
    CHECK_MSG(!strncmp(err, pre, strlen(pre)) && strstr(err, what), "expected '%s...%s', got '%s'", pre, what, err);
    free(t);
    free(t3);
    free(m);
}

static void test_errors(void)
{
    bad3("<parent_body>thigh</parent_body>", "<parent_body>femur</parent_body>", "no body 'femur'");
    bad3("<body>shank</body>", "<body>tibia</body>", "no body 'tibia'");
    bad3("<coordinate>knee_angle</coordinate>", "<coordinate>knee</coordinate>", "no coordinate 'knee'");
    bad3("<motion_type>rotational</motion_type>", "<motion_type>spinning</motion_type>", "motion_type");
    bad3("<Joint />", "<Joint><WeldJoint name=\"w\" /></Joint>", "ground has no joint");
    bad3("<Joint><CustomJoint name=\"knee\">", "<Joint><WeldJoint name=\"w\" /><CustomJoint name=\"knee\">",
         "holds more than one joint");
    bad3("<inertia_xy>0.001</inertia_xy>", "<inertia_xy>0.001</inertia_xy><inertia_xy>0</inertia_xy>", "duplicate <inertia_xy>");
    bad3("<BodySet>", "<JointSet><objects /></JointSet><BodySet>", "keeps its joints in its bodies");
    bad3("<OpenSimDocument Version=\"30000\">", "<OpenSimDocument Version=\"20302\">", "Version >= 30000");
}

/* <defaults>: a property an object leaves out is its type's template's, as in OpenSim */
static void test_defaults(void)
{
    static const char *const defs =
        "<defaults><Thelen2003Muscle name=\"default\"><max_isometric_force>1</max_isometric_force>"
        "<KshapeActive>0.7</KshapeActive><FmaxMuscleStrain>0.55</FmaxMuscleStrain><VisibleObject />"
        "</Thelen2003Muscle><CMC_Joint name=\"default\"><on>false</on></CMC_Joint></defaults>\n<gravity>";
    static const char *const ka = "<KshapeActive>0.5</KshapeActive>";
    char err[STANCE_ERR_MAX];
    stance_model *m = calloc(1, sizeof *m);
    int rc, pass;
    for (pass = 0; pass < 2; pass++) {
        char *t3 = to_v3(small4), *at, *t;
        if (pass == 1) {   /* the muscle leaves out KshapeActive */
            at = strstr(t3, ka);
            memmove(at, at + strlen(ka), strlen(at + strlen(ka)) + 1);
        }
        at = strstr(t3, "<gravity>");
        t = malloc(strlen(t3) + strlen(defs) + 1);
        memcpy(t, t3, (size_t)(at - t3));
        strcpy(t + (at - t3), defs);
        strcat(t, at + strlen("<gravity>"));
        rc = import_text(t, "d.osim", m, err);
        CHECK_MSG(rc == 0, "%s", err);
        if (rc == 0) {
            /* its own value wins; what it leaves out is the template's; the rest are unset */
            CHECK(m->mtu_fmax[0] == 500);
            CHECK(m->mtu_param[0][STANCE_MP_THELEN_KSHAPE_ACTIVE] == (pass ? 0.7 : 0.5));
            CHECK(m->mtu_param[0][STANCE_MP_THELEN_FMAX_MUSCLE_STRAIN] == 0.55);
            CHECK(isnan(m->mtu_param[0][STANCE_MP_THELEN_AF]));
        }
        free(t);
        free(t3);
    }
    free(m);
}

/* two trees have the same names, lines, texts, attributes and shape */
static int same_tree(const stance_xml_node *a, const stance_xml_node *b)
{
    const stance_xml_node *x, *y;
    int i;
    if (strcmp(a->name, b->name) || a->line != b->line || strcmp(a->text, b->text) || a->nattr != b->nattr
        || a->nchild != b->nchild)
        return 0;
    for (i = 0; i < a->nattr; i++)
        if (strcmp(a->attr[i].name, b->attr[i].name) || strcmp(a->attr[i].value, b->attr[i].value)) return 0;
    for (x = a->child, y = b->child; x && y; x = x->next, y = y->next)
        if (y->parent != b || !same_tree(x, y)) return 0;
    return !x && !y;
}

/* stance_xml_copy and stance_xml_append, which <defaults> uses */
static void test_xml_copy(void)
{
    static const char *const text = "<r><a x=\"1\" y=\"&lt;2\">t<b>u</b>\n<c><d/><e z=\"3\">v</e></c></a><f/></r>";
    char err[STANCE_ERR_MAX];
    stance_xml_node *r = stance_xml_parse(text, strlen(text), "c.xml", err, sizeof err), *c;
    CHECK_MSG(r != NULL, "%s", err);
    if (!r) return;
    c = stance_xml_copy(r->child);
    CHECK(c && same_tree(r->child, c) && !c->parent && !c->next && c != r->child);
    if (c) {
        stance_xml_append(r->child->next, c);   /* under <f> */
        CHECK(r->child->next->nchild == 1 && r->child->next->child == c && c->parent == r->child->next);
        CHECK(same_tree(r->child, r->child->next->child));
    }
    c = stance_xml_copy(r->child->next->next ? r->child->next->next : r->child->child);
    CHECK(c && !strcmp(c->name, "b") && !strcmp(c->text, "u") && c->nchild == 0);
    stance_xml_free(c);
    stance_xml_free(r);
}

static void test_reference(const char *name, int refused_ok)
{
    char path[256];
    char *text;
    snprintf(path, sizeof path, "%s%s", REF_DIR, name);
    text = tf_slurp(path);
    if (!text) {
        printf("test_osim3: %s absent, skipped\n", path);
        return;
    }
    same_folder_or_refused(name, text, refused_ok);
    free(text);
}

/* DeMers, Hicks and Delp 2017 (a real OpenSim 3 file: a platform body, patellae
 * coupled to the knees, Thelen muscles with <defaults>, control bounds, a BushingForce
 * and two ExpressionBasedBushingForces) as shipped: the file imports, its three bushings
 * read (tests/test_bushing.c checks their numbers), its five
 * MuscleFiberStretchControllers, ElasticFoundationForce and eight contact geometries
 * skipped and its toes' inertias (Ixx + Iyy < Izz) kept, each with a note; the spaces
 * of its name become '_'; --skip-forces gives the same model (nothing left to drop) */
static void test_demers(void)
{
    static const char *const path = "../shared/ref/DeMers2017_optimized_level_landing_model_with_stretch_controllers.osim";
    char err[STANCE_ERR_MAX], *t = tf_slurp(path);
    stance_model *m, *m2;
    stance_osim_options o;
    static notes nt, nt2;
    int rc, b;
    if (!t) {
        printf("test_osim3: %s absent, skipped\n", path);
        return;
    }
    free(t);
    m = calloc(1, sizeof *m);
    m2 = calloc(1, sizeof *m2);
    memset(&o, 0, sizeof o);
    o.note = take_note;
    o.note_arg = &nt;
    memset(&nt, 0, sizeof nt);
    rc = stance_osim_import(path, &o, m, err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    /* 1 name, 8 contact geometries, 5 controllers, 2 inertias, 1 contact force */
    CHECK_MSG(nt.n == 17, "%d notes:\n%s", nt.n, nt.text);
    CHECK(strstr(nt.text, ".osim:10631: <MuscleFiberStretchController name=\"rightHipStretchController\"> skipped: "
                 "stance's controller drives the muscles\n") != NULL);
    CHECK(strstr(nt.text, ".osim:5663: <ElasticFoundationForce name=\"foot_floor_r\"> skipped: stance's foot contact "
                 "comes from a contact folder (params/contact, --contact)\n") != NULL);
    CHECK(strstr(nt.text, "Bushing") == NULL);
    CHECK(strstr(nt.text, ".osim:1673: body 'toes_r': inertia 9.81682521716739e-05 0.000196336504343348 "
                 "0.000981682521716739 0 0 0") != NULL);
    o.skip_forces = 1;
    o.note_arg = &nt2;
    memset(&nt2, 0, sizeof nt2);
    CHECK(stance_osim_import(path, &o, m2, err, sizeof err) == 0 && !memcmp(m, m2, sizeof *m));
    CHECK(nt2.n == 17 && !strcmp(nt.text, nt2.text));
    if (rc == 0) {
        /* 43 coordinates: 15 free, the two patellae's coupled to the knees, the rest locked */
        CHECK(m->nbody == 24 && m->ncoord == 43 && m->nq == 15 && m->nmtu == 49 && m->nbush == 3);
        CHECK(stance_body_index(m, "platform") > 0 && stance_body_index(m, "patella_r") > 0);
        CHECK(!strcmp(m->name, "Optimized_strech_control_for_level_landing"));
        b = stance_body_index(m, "toes_r");
        CHECK(b > 0 && m->body_inertia[b][0] == 9.81682521716739e-005 && m->body_inertia[b][1] == 0.000196336504343348
              && m->body_inertia[b][2] == 0.000981682521716739);
        printf("test_osim3: DeMers 2017: %d bodies, %d coordinates (%d free), %d muscles, %d limits, %d bushings, "
               "%d notes\n", m->nbody - 1, m->ncoord, m->nq, m->nmtu, m->nlimit, m->nbush, nt.n);
    }
    free(m);
    free(m2);
}

int main(void)
{
    strcpy(tmpdir, "/tmp/stance_test_osim3_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 2;
    }
    snprintf(small4, sizeof small4, "%s%s%s", small4_parts[0], small4_parts[1], small4_parts[2]);
    same_folder("small", small4);
    test_reference("gait2392_millard2012muscle.osim", 0);
    test_reference("gait2354_simbody.osim", 0);
    test_reference("Rajagopal2016.osim", 1);   /* wrap objects, PinJoints, couplers */
    test_errors();
    test_xml_copy();
    test_defaults();
    test_demers();
    rmdir(tmpdir);
    return check_report("test_osim3");
}
