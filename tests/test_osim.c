/* tests of the XML reader (src/io/xml.c) and the OpenSim importer (src/import/osim_*.c):
 * small inline models for each semantic, broken input, the two reference models when
 * ../shared/ref/opensim-models exists, and the regeneration of params/model/gait2392_70. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "notes.h"
#include "files.h"
#include "io/xml.h"
#include "stance/model/model.h"
#include "stance/import/osim.h"
#include "stance/model/function.h"
#include "stance/math/spatial.h"

#define REF_DIR "../shared/ref/opensim-models/"
#define REF_2392 REF_DIR "gait2392_millard2012muscle.osim"
#define REF_2354 REF_DIR "gait2354_simbody.osim"

static char tmpdir[64];

static void path_in_tmp(char *buf, size_t n, const char *name)
{
    snprintf(buf, n, "%s/%s", tmpdir, name);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    if (!f) { perror(path); exit(2); }
    fputs(text, f);
    fclose(f);
}

/* 1-based line of the first occurrence of sub in s */
static int line_of(const char *s, const char *sub)
{
    const char *p = strstr(s, sub);
    int line = 1;
    if (!p) return -1;
    for (; s < p; s++)
        if (*s == '\n') line++;
    return line;
}

/* ------------------------------------------------------------------ XML */

static stance_xml_node *parse(const char *text, char *err)
{
    return stance_xml_parse(text, strlen(text), "t.xml", err, STANCE_ERR_MAX);
}

/* parsing fails with a message starting "t.xml:LINE:" and containing `what` */
static void xml_bad(const char *text, int line, const char *what)
{
    char err[STANCE_ERR_MAX], pre[32];
    stance_xml_node *r = parse(text, err);
    snprintf(pre, sizeof pre, "t.xml:%d:", line);
    CHECK_MSG(r == NULL, "accepted: %s", text);
    stance_xml_free(r);
    CHECK_MSG(strncmp(err, pre, strlen(pre)) == 0, "expected '%s...', got '%s'", pre, err);
    CHECK_MSG(strstr(err, what) != NULL, "expected '%s' in '%s'", what, err);
}

static void test_xml(void)
{
    char err[STANCE_ERR_MAX];
    const char *doc =
        "\xEF\xBB\xBF<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
        "<!-- a comment <with> markup -->\n"
        "<root a=\"1\" b='two &amp; &quot;three&quot;'>\n"
        "  <x>1 &lt; 2 &gt; 0 &apos;&#65;&#x42;&#233;</x>\n"
        "  <!-- inside -->\n"
        "  <empty/>\n"
        "  <y\n"
        "     k = \"v\" >text<z>inner</z>more</y>\n"
        "</root>\n"
        "<?pi after?>\n";
    stance_xml_node *r = parse(doc, err), *x, *y, *z;
    CHECK_MSG(r != NULL, "%s", err);
    if (r) {
        CHECK(!strcmp(r->name, "root") && r->line == 3 && r->nchild == 3);
        CHECK(!strcmp(stance_xml_attr_get(r, "a"), "1"));
        CHECK(!strcmp(stance_xml_attr_get(r, "b"), "two & \"three\""));
        CHECK(stance_xml_attr_get(r, "c") == NULL);
        x = stance_xml_child(r, "x");
        CHECK(x && x->line == 4 && !strcmp(x->text, "1 < 2 > 0 'AB\xC3\xA9"));
        CHECK(stance_xml_child(r, "empty") && stance_xml_child(r, "empty")->line == 6
              && stance_xml_child(r, "empty")->text[0] == '\0');
        y = stance_xml_child(r, "y");
        CHECK(y && y->line == 7 && !strcmp(y->text, "textmore") && !strcmp(stance_xml_attr_get(y, "k"), "v"));
        z = y ? stance_xml_child(y, "z") : NULL;
        CHECK(z && z->line == 8 && z->parent == y && !strcmp(z->text, "inner"));
        CHECK(stance_xml_child(r, "nope") == NULL);
    }
    stance_xml_free(r);

    xml_bad("<a>\n<b>\n</c>\n</a>\n", 3, "expected </b> (element opened at line 2), got </c>");
    xml_bad("<a>\n<b>\n", 3, "element <b> opened at line 2 is not closed");
    xml_bad("<a>\n<!-- never closed\n</a>\n", 2, "unterminated comment");
    xml_bad("<a>\n&nbsp;</a>", 2, "entity");
    xml_bad("<a>\n&amp</a>", 2, "entity");
    xml_bad("<a x=\"1\"\n x='2'/>", 2, "duplicate attribute 'x'");
    xml_bad("<a x=1/>", 1, "quoted value");
    xml_bad("<a x/>", 1, "expected '='");
    xml_bad("<a x=\"<\"/>", 1, "'<' in the value");
    xml_bad("<a x=\"1\"y=\"2\"/>", 1, "expected whitespace");
    xml_bad("<a/>\n<b/>", 2, "content after the root element");
    xml_bad("<a/>\ntext", 2, "text after the root element");
    xml_bad("hello <a/>", 1, "text before the root element");
    xml_bad("\n\n", 3, "no root element");
    xml_bad("<a>\n</a\n>\n</b>", 4, "end tag </b> without a matching start tag");
    xml_bad("<a><![CDATA[x]]></a>", 1, "CDATA");
    xml_bad("<!DOCTYPE a>\n<a/>", 1, "DOCTYPE");
    xml_bad("<a/>\n<?xml version=\"1.0\"?>", 2, "declaration must be at the very start");
    xml_bad("<a>\n< b/></a>", 2, "expected an element name");
    xml_bad("<a>\n<?pi never closed\n</a>", 2, "unterminated processing instruction");
    xml_bad("<a x=\"1\n\n", 1, "unterminated value");
    xml_bad("<a>&#0;</a>", 1, "entity");
    xml_bad("<a>&#xD800;</a>", 1, "entity");

    /* hostile nesting: an error at the limit, not a crash */
    {
        size_t depth = 100000, i;
        char *deep = malloc(depth * 3 + 1), *p = deep;
        for (i = 0; i < depth; i++) { memcpy(p, "<a>", 3); p += 3; }
        *p = '\0';
        r = parse(deep, err);
        CHECK(r == NULL && strstr(err, "deeper than 256") != NULL);
        stance_xml_free(r);
        /* exactly the limit is fine */
        p = deep;
        for (i = 0; i < STANCE_XML_MAX_DEPTH; i++) { memcpy(p, "<a>", 3); p += 3; }
        for (i = 0; i < STANCE_XML_MAX_DEPTH; i++) { memcpy(p, "</a>", 4); p += 4; }
        *p = '\0';
        r = parse(deep, err);
        CHECK_MSG(r != NULL, "%s", err);
        stance_xml_free(r);
        free(deep);
    }
    /* a file that does not exist */
    r = stance_xml_load("/nonexistent/x.osim", err, sizeof err);
    CHECK(r == NULL && strstr(err, "/nonexistent/x.osim: cannot open") == err);
    /* an unterminated file at its last line, through load */
    {
        char p[128];
        path_in_tmp(p, sizeof p, "bad.xml");
        write_text(p, "<a>\n<b>\n</b>\n");
        r = stance_xml_load(p, err, sizeof err);
        CHECK(r == NULL && strstr(err, "bad.xml:4: unexpected end of file") != NULL);
        remove(p);
    }
}

/* -------------------------------------------------------------- importer */

static const char *const tiny_lines[] = {
    "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n",
    "<OpenSimDocument Version=\"40000\">\n",
    "<Model name=\"tiny\">\n",
    "  <!-- display, documentation and analysis-only elements are ignored -->\n",
    "  <Ground name=\"ground\">\n",
    "    <FrameGeometry name=\"frame_geometry\"><socket_frame>..</socket_frame></FrameGeometry>\n",
    "    <attached_geometry><Mesh name=\"m\"><mesh_file>floor.vtp</mesh_file></Mesh></attached_geometry>\n",
    "    <WrapObjectSet name=\"wrapobjectset\"><objects /><groups /></WrapObjectSet>\n",
    "  </Ground>\n",
    "  <gravity>0 -9.81 0</gravity>\n",
    "  <credits>A &amp; B</credits>\n",
    "  <publications>none</publications>\n",
    "  <length_units>meters</length_units>\n",
    "  <force_units>N</force_units>\n",
    "  <BodySet name=\"bodyset\"><objects>\n",
    "    <Body name=\"shank\">\n",
    "      <mass>3</mass><mass_center>0 -0.2 0</mass_center><inertia>0.05 0.005 0.05 0 0 0</inertia>\n",
    "    </Body>\n",
    "    <Body name=\"pelvis\">\n",
    "      <attached_geometry />\n",
    "      <mass>10</mass><mass_center>-0.07 0 0</mass_center><inertia>0.1 0.09 0.06 0.001 0.002 0.003</inertia>\n",
    "    </Body>\n",
    "    <Body name=\"thigh\">\n",
    "      <mass>8</mass><mass_center>0 -0.17 0</mass_center><inertia>0.13 0.035 0.14 0 0 0</inertia>\n",
    "    </Body>\n",
    "  </objects><groups /></BodySet>\n",
    "  <JointSet name=\"jointset\"><objects>\n",
    "    <CustomJoint name=\"ground_pelvis\">\n",
    "      <socket_parent_frame>/ground</socket_parent_frame>\n",
    "      <socket_child_frame>/bodyset/pelvis</socket_child_frame>\n",
    "      <coordinates>\n",
    "        <Coordinate name=\"pelvis_tilt\"><default_value>0.1</default_value><range>-1 1</range>"
    "<clamped>true</clamped><locked>false</locked><prescribed_function /><prescribed>false</prescribed></Coordinate>\n",
    "        <Coordinate name=\"pelvis_tx\"><range>-5 5</range></Coordinate>\n",
    "      </coordinates>\n",
    "      <SpatialTransform>\n",
    "        <TransformAxis name=\"rotation1\"><coordinates>pelvis_tilt</coordinates><axis>0 0 2</axis></TransformAxis>\n",
    "        <TransformAxis name=\"rotation2\"><coordinates></coordinates><axis>1 0 0</axis>"
    "<Constant name=\"function\"><value>0</value></Constant></TransformAxis>\n",
    "        <TransformAxis name=\"rotation3\"><axis>0 3 4</axis></TransformAxis>\n",
    "        <TransformAxis name=\"translation2\"><axis>0 1 0</axis><function><Constant><value>0.9</value></Constant></function></TransformAxis>\n",
    "        <TransformAxis name=\"translation1\"><coordinates> pelvis_tx </coordinates><axis>1 0 0</axis>"
    "<LinearFunction name=\"function\"><coefficients> 1 0</coefficients></LinearFunction></TransformAxis>\n",
    "        <TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n",
    "      </SpatialTransform>\n",
    "    </CustomJoint>\n",
    "    <CustomJoint name=\"knee\">\n",
    "      <socket_parent_frame>thigh_offset</socket_parent_frame>\n",
    "      <socket_child_frame>shank_offset</socket_child_frame>\n",
    "      <coordinates><Coordinate name=\"knee_angle\"><default_value>-0.5</default_value>"
    "<default_speed_value>0.25</default_speed_value><range>-2 0.2</range></Coordinate></coordinates>\n",
    "      <frames>\n",
    "        <PhysicalOffsetFrame name=\"thigh_offset\"><socket_parent>/bodyset/thigh</socket_parent>"
    "<translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>\n",
    "        <PhysicalOffsetFrame name=\"shank_offset\"><socket_parent>/bodyset/shank</socket_parent>"
    "<translation>0 0.01 0</translation></PhysicalOffsetFrame>\n",
    "      </frames>\n",
    "      <SpatialTransform>\n",
    "        <TransformAxis name=\"rotation1\"><coordinates>knee_angle</coordinates><axis>0 0 1</axis>"
    "<LinearFunction name=\"function\"><coefficients>-1 0.5</coefficients></LinearFunction></TransformAxis>\n",
    "        <TransformAxis name=\"rotation2\"><axis>0 1 0</axis></TransformAxis>\n",
    "        <TransformAxis name=\"rotation3\"><axis>1 0 0</axis></TransformAxis>\n",
    "        <TransformAxis name=\"translation1\"><coordinates>knee_angle</coordinates><axis>1 0 0</axis>\n",
    "          <SimmSpline name=\"function\"><x> -2 -1 0 0.2</x><y> -0.003 0.004 -0.003 -0.005</y></SimmSpline>\n",
    "        </TransformAxis>\n",
    "        <TransformAxis name=\"translation2\"><coordinates>knee_angle</coordinates><axis>0 1 0</axis>\n",
    "          <MultiplierFunction name=\"function\"><function><NaturalCubicSpline><x>-2 -1 0.2</x>"
    "<y>-0.42 -0.40 -0.39</y></NaturalCubicSpline></function><scale>2</scale></MultiplierFunction>\n",
    "        </TransformAxis>\n",
    "        <TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n",
    "      </SpatialTransform>\n",
    "    </CustomJoint>\n",
    "    <CustomJoint name=\"hip\">\n",
    "      <socket_parent_frame>pelvis_offset</socket_parent_frame>\n",
    "      <socket_child_frame>thigh_offset</socket_child_frame>\n",
    "      <coordinates><Coordinate name=\"hip_flex\"><default_value>0.2</default_value>"
    "<default_speed_value>0.3</default_speed_value><range>-1 2</range><locked>true</locked></Coordinate></coordinates>\n",
    "      <frames>\n",
    "        <PhysicalOffsetFrame name=\"pelvis_offset\"><FrameGeometry name=\"frame_geometry\" />"
    "<socket_parent>/bodyset/pelvis</socket_parent><translation>0.1 -0.2 0.3</translation>"
    "<orientation>0.1 0.2 0.3</orientation></PhysicalOffsetFrame>\n",
    "        <PhysicalOffsetFrame name=\"thigh_offset\"><socket_parent>/bodyset/thigh</socket_parent>"
    "<translation>0 0 0</translation><orientation>0 0 0.5</orientation></PhysicalOffsetFrame>\n",
    "      </frames>\n",
    "      <SpatialTransform>\n",
    "        <TransformAxis name=\"rotation1\"><coordinates>hip_flex</coordinates><axis>0 0 1</axis></TransformAxis>\n",
    "        <TransformAxis name=\"rotation2\"><axis>1 0 0</axis></TransformAxis>\n",
    "        <TransformAxis name=\"rotation3\"><axis>0 1 0</axis></TransformAxis>\n",
    "        <TransformAxis name=\"translation1\"><axis>1 0 0</axis></TransformAxis>\n",
    "        <TransformAxis name=\"translation2\"><axis>0 1 0</axis></TransformAxis>\n",
    "        <TransformAxis name=\"translation3\"><axis>0 0 1</axis></TransformAxis>\n",
    "      </SpatialTransform>\n",
    "    </CustomJoint>\n",
    "  </objects><groups /></JointSet>\n",
    "  <ControllerSet name=\"controllerset\"><objects /><groups /></ControllerSet>\n",
    "  <ConstraintSet name=\"constraintset\"><objects /><groups /></ConstraintSet>\n",
    "  <ForceSet name=\"forceset\"><objects>\n",
    "    <Millard2012EquilibriumMuscle name=\"m1\">\n",
    "      <appliesForce>true</appliesForce>\n",
    "      <GeometryPath name=\"geometrypath\">\n",
    "        <PathPointSet><objects>\n",
    "          <PathPoint name=\"m1-P1\"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame>"
    "<location>0.01 0.02 0.03</location></PathPoint>\n",
    "          <ConditionalPathPoint name=\"m1-P2\"><socket_parent_frame>/bodyset/thigh</socket_parent_frame>"
    "<location>0.04 0.05 0.06</location><socket_coordinate>/jointset/knee/knee_angle</socket_coordinate>"
    "<range>-2 -1.4</range></ConditionalPathPoint>\n",
    "          <MovingPathPoint name=\"m1-P3\"><socket_parent_frame>/bodyset/shank</socket_parent_frame>"
    "<socket_x_coordinate>/jointset/knee/knee_angle</socket_x_coordinate>"
    "<socket_y_coordinate>/jointset/knee/knee_angle</socket_y_coordinate>"
    "<socket_z_coordinate>/jointset/ground_pelvis/pelvis_tx</socket_z_coordinate>"
    "<x_location><SimmSpline><x>-2 0.2</x><y>0.01 0.02</y></SimmSpline></x_location>"
    "<y_location><Constant><value>0.03</value></Constant></y_location>"
    "<z_location><LinearFunction><coefficients>0.5 0.001</coefficients></LinearFunction></z_location>"
    "</MovingPathPoint>\n",
    "        </objects><groups /></PathPointSet>\n",
    "        <PathWrapSet><objects /><groups /></PathWrapSet>\n",
    "        <Appearance><color>1 0 0</color></Appearance>\n",
    "      </GeometryPath>\n",
    "      <optimal_force>1</optimal_force>\n",
    "      <max_isometric_force>1169</max_isometric_force>\n",
    "      <optimal_fiber_length>0.114</optimal_fiber_length>\n",
    "      <tendon_slack_length>0.31</tendon_slack_length>\n",
    "      <pennation_angle_at_optimal>0.087</pennation_angle_at_optimal>\n",
    "      <max_contraction_velocity>10</max_contraction_velocity>\n",
    "      <fiber_damping>0.01</fiber_damping>\n",
    "      <ActiveForceLengthCurve name=\"c1\"><minimum_value>0</minimum_value></ActiveForceLengthCurve>\n",
    "      <ForceVelocityCurve name=\"c2\"><isometric_slope>5</isometric_slope></ForceVelocityCurve>\n",
    "      <FiberForceLengthCurve name=\"c3\"><strain_at_one_norm_force>0.6</strain_at_one_norm_force></FiberForceLengthCurve>\n",
    "      <TendonForceLengthCurve name=\"c4\"><strain_at_one_norm_force>0.04</strain_at_one_norm_force></TendonForceLengthCurve>\n",
    "    </Millard2012EquilibriumMuscle>\n",
    "    <Thelen2003Muscle name=\"m2\">\n",
    "      <GeometryPath><PathPointSet><objects>\n",
    "        <PathPoint><socket_parent_frame>/ground</socket_parent_frame><location>0 1 0</location></PathPoint>\n",
    "        <PathPoint><socket_parent_frame>/bodyset/shank</socket_parent_frame><location>0 -0.1 0</location></PathPoint>\n",
    "      </objects></PathPointSet></GeometryPath>\n",
    "      <max_isometric_force>500</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length>"
    "<tendon_slack_length>0.2</tendon_slack_length><pennation_angle_at_optimal>0</pennation_angle_at_optimal>"
    "<max_contraction_velocity>10</max_contraction_velocity>\n",
    "      <FmaxTendonStrain>0.033</FmaxTendonStrain><KshapeActive>0.5</KshapeActive>"
    "<activation_time_constant>0.01</activation_time_constant>\n",
    "    </Thelen2003Muscle>\n",
    "  </objects><groups /></ForceSet>\n",
    "  <MarkerSet name=\"markerset\"><objects><Marker name=\"RASI\"><location>0 0 0</location></Marker></objects></MarkerSet>\n",
    "  <ProbeSet name=\"probeset\"><objects /><groups /></ProbeSet>\n",
    "</Model>\n",
    "</OpenSimDocument>\n",
    NULL
};

/* the model above as one string (malloc'd) */
static char *tiny_text(void)
{
    size_t n = 1, i;
    char *t;
    for (i = 0; tiny_lines[i]; i++) n += strlen(tiny_lines[i]);
    t = malloc(n);
    if (!t) exit(2);
    t[0] = '\0';
    for (i = 0; tiny_lines[i]; i++) strcat(t, tiny_lines[i]);
    return t;
}

static int import_text(const char *text, const stance_osim_options *opt, stance_model *m, char *err)
{
    char p[128];
    int rc;
    path_in_tmp(p, sizeof p, "t.osim");
    write_text(p, text);
    rc = stance_osim_import(p, opt, m, err, STANCE_ERR_MAX);
    remove(p);
    return rc;
}

/* import fails with "DIR/t.osim:LINE: ..." naming `what` */
static void import_bad(const char *text, int line, const char *what)
{
    char err[STANCE_ERR_MAX], pre[128];
    stance_model *m = calloc(1, sizeof *m);
    int rc = import_text(text, NULL, m, err);
    snprintf(pre, sizeof pre, "%s/t.osim:%d:", tmpdir, line);
    CHECK_MSG(rc != 0, "accepted (expected an error naming '%s')", what);
    CHECK_MSG(strncmp(err, pre, strlen(pre)) == 0, "expected '%s...', got '%s'", pre, err);
    CHECK_MSG(strstr(err, what) != NULL, "expected '%s' in '%s'", what, err);
    free(m);
}

/* insert `ins` before the first `at` in tiny and expect an error at its first line */
static void import_bad_insert(const char *tiny, const char *at, const char *ins, const char *what)
{
    char *both = malloc(strlen(ins) + strlen(at) + 1);
    char *t;
    strcpy(both, ins);
    strcat(both, at);
    t = tf_replace(tiny, at, both);
    import_bad(t, line_of(t, ins), what);
    free(t);
    free(both);
}

static void import_bad_replace(const char *tiny, const char *old, const char *new_, const char *what)
{
    char *t = tf_replace(tiny, old, new_);
    import_bad(t, line_of(t, new_), what);
    free(t);
}

/* import text with notes (and --skip-forces if skip) into m: 0 or -1, the notes in *nt */
static int import_noted(const char *text, int skip, stance_model *m, char *err, notes *nt)
{
    stance_osim_options o;
    memset(&o, 0, sizeof o);
    memset(nt, 0, sizeof *nt);
    o.skip_forces = skip;
    o.note = take_note;
    o.note_arg = nt;
    return import_text(text, &o, m, err);
}

/* what the import skips with a note (controllers, contact forces and geometry, with
 * --skip-forces a force it does not read) leaves the model it reads unchanged, and the
 * note names the element and its line; an inertia whose principal moments violate the
 * triangle inequality is kept, bits and all, with a note naming the body and values */
static void test_notes(const char *tiny)
{
    stance_model *m0 = calloc(1, sizeof *m0), *m = calloc(1, sizeof *m);
    char err[STANCE_ERR_MAX], want[2048], *t, *t2;
    notes nt;
    int rc;

    rc = import_noted(tiny, 0, m0, err, &nt);
    CHECK_MSG(rc == 0 && nt.n == 0, "%s %s", err, nt.text);

    t = tf_replace(tiny, "<ControllerSet name=\"controllerset\"><objects />",
                "<ControllerSet name=\"controllerset\"><objects><PrescribedController name=\"pc\" />"
                "<MuscleFiberStretchController name=\"sc\"><gain_length>1</gain_length></MuscleFiberStretchController>"
                "</objects>");
    rc = import_noted(t, 0, m, err, &nt);
    CHECK_MSG(rc == 0, "%s", err);
    snprintf(want, sizeof want, "%s/t.osim:%d: <PrescribedController name=\"pc\"> skipped: stance's controller drives "
             "the muscles\n%s/t.osim:%d: <MuscleFiberStretchController name=\"sc\"> skipped: stance's controller drives "
             "the muscles\n", tmpdir, line_of(t, "<PrescribedController"), tmpdir, line_of(t, "<PrescribedController"));
    CHECK_MSG(nt.n == 2 && !strcmp(nt.text, want), "got '%s', expected '%s'", nt.text, want);
    CHECK(rc == 0 && !memcmp(m, m0, sizeof *m));
    free(t);

    t = tf_replace(tiny, "  </objects><groups /></ForceSet>",
                "    <HuntCrossleyForce name=\"hc\"><stiffness>1e6</stiffness></HuntCrossleyForce>\n"
                "    <PathSpring name=\"spring\"><stiffness>10</stiffness></PathSpring>\n"
                "  </objects><groups /></ForceSet>\n"
                "  <ContactGeometrySet><objects><ContactSphere name=\"heel\"><radius>0.03</radius></ContactSphere>"
                "</objects><groups /></ContactGeometrySet>");
    rc = import_noted(t, 0, m, err, &nt);
    snprintf(want, sizeof want, "%s/t.osim:%d: unsupported element <PathSpring name=\"spring\">", tmpdir,
             line_of(t, "<PathSpring"));
    CHECK_MSG(rc != 0 && !strncmp(err, want, strlen(want)) && strstr(err, "--skip-forces drops it"), "%s", err);
    rc = import_noted(t, 1, m, err, &nt);
    CHECK_MSG(rc == 0, "%s", err);
    CHECK(rc == 0 && !memcmp(m, m0, sizeof *m));
    snprintf(want, sizeof want, "%s/t.osim:%d: <ContactSphere name=\"heel\"> skipped: stance's foot contact comes from "
             "a contact folder (params/contact, --contact)\n"
             "%s/t.osim:%d: <HuntCrossleyForce name=\"hc\"> skipped: stance's foot contact comes from a contact folder "
             "(params/contact, --contact)\n"
             "%s/t.osim:%d: <PathSpring name=\"spring\"> skipped (--skip-forces): stance does not model this force\n",
             tmpdir, line_of(t, "<ContactGeometrySet"), tmpdir, line_of(t, "<HuntCrossleyForce"), tmpdir,
             line_of(t, "<PathSpring"));
    CHECK_MSG(nt.n == 3 && !strcmp(nt.text, want), "got '%s', expected '%s'", nt.text, want);
    free(t);

    /* a force the file disables is skipped with a note, --skip-forces or not */
    t = tf_replace(tiny, "  </objects><groups /></ForceSet>",
                "    <BushingForce name=\"off\"><appliesForce>false</appliesForce></BushingForce>\n"
                "  </objects><groups /></ForceSet>");
    rc = import_noted(t, 0, m, err, &nt);
    CHECK_MSG(rc == 0, "%s", err);
    CHECK(rc == 0 && !memcmp(m, m0, sizeof *m));
    snprintf(want, sizeof want, "%s/t.osim:%d: <BushingForce name=\"off\"> skipped: the file disables it "
             "(appliesForce false)\n", tmpdir, line_of(t, "<BushingForce"));
    CHECK_MSG(nt.n == 1 && !strcmp(nt.text, want), "got '%s', expected '%s'", nt.text, want);
    free(t);
    t = tf_replace(tiny, "  </objects><groups /></ForceSet>",
                "    <BushingForce name=\"off\"><appliesForce>no</appliesForce></BushingForce>\n"
                "  </objects><groups /></ForceSet>");
    import_bad(t, line_of(t, "<BushingForce") , "<appliesForce>: expected true or false, got 'no'");
    free(t);

    /* a muscle of a type the import does not read is refused even with --skip-forces */
    t = tf_replace(tiny, "<Thelen2003Muscle name=\"m2\">", "<DeGrooteFregly2016Muscle name=\"m2\">");
    t2 = tf_replace(t, "</Thelen2003Muscle>", "</DeGrooteFregly2016Muscle>");
    rc = import_noted(t2, 1, m, err, &nt);
    CHECK_MSG(rc != 0 && strstr(err, "unsupported element <DeGrooteFregly2016Muscle name=\"m2\">")
              && !strstr(err, "--skip-forces"), "%s", err);
    free(t);
    free(t2);

    /* Ixx + Iyy < Izz: kept as written */
    t = tf_replace(tiny, "<inertia>0.13 0.035 0.14 0 0 0</inertia>", "<inertia>0.013 0.035 0.14 0 0 0</inertia>");
    rc = import_noted(t, 0, m, err, &nt);
    CHECK_MSG(rc == 0, "%s", err);
    snprintf(want, sizeof want, "%s/t.osim:%d: body 'thigh': inertia 0.013 0.035 0.14 0 0 0 (xx yy zz xy xz yz): "
             "its principal moments violate the triangle inequality; kept as OpenSim keeps it\n", tmpdir,
             line_of(t, "<inertia>0.013"));
    CHECK_MSG(nt.n == 1 && !strcmp(nt.text, want), "got '%s', expected '%s'", nt.text, want);
    if (rc == 0) {
        int b = stance_body_index(m, "thigh");
        CHECK(b > 0 && m->body_inertia[b][0] == 0.013 && m->body_inertia[b][1] == 0.035 && m->body_inertia[b][2] == 0.14);
    }
    free(t);

    /* a model name with spaces: '_' for each, with a note; another bad character stays an error */
    t = tf_replace(tiny, "<Model name=\"tiny\">", "<Model name=\"a tiny  model\">");
    rc = import_noted(t, 0, m, err, &nt);
    CHECK_MSG(rc == 0 && !strcmp(m->name, "a_tiny__model"), "%s", err);
    snprintf(want, sizeof want, "%s/t.osim:%d: model name 'a tiny  model' imported as 'a_tiny__model' (spaces become _; "
             "--name NAME gives another)\n", tmpdir, line_of(t, "<Model"));
    CHECK_MSG(nt.n == 1 && !strcmp(nt.text, want), "got '%s', expected '%s'", nt.text, want);
    free(t);
    t = tf_replace(tiny, "<Model name=\"tiny\">", "<Model name=\"a tiny/model\">");
    rc = import_noted(t, 0, m, err, &nt);
    CHECK_MSG(rc != 0 && strstr(err, "model name 'a tiny/model': only letters") && strstr(err, "--name NAME")
              && nt.n == 0, "%s", err);
    free(t);
    /* an empty name given by the caller (the library's opt->name; the CLI refuses it
     * earlier) is an error naming the option */
    {
        stance_osim_options o;
        memset(&o, 0, sizeof o);
        o.name = "";
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc != 0 && strstr(err, "--name: the model name is empty"), "%s", err);
    }
    free(m0);
    free(m);
}

static void test_tiny(const char *tiny)
{
    stance_model *m = calloc(1, sizeof *m);
    char err[STANCE_ERR_MAX];
    int rc, b, c, f, knee, tx, p, i;
    double d1;

    rc = import_text(tiny, NULL, m, err);
    CHECK_MSG(rc == 0, "%s", err);
    if (rc) { free(m); return; }
    CHECK(!strcmp(m->name, "tiny"));
    CHECK_NEAR(m->gravity[1], -9.81, 0);
    /* bodies parents first although the file lists shank first */
    CHECK(m->nbody == 4);
    CHECK(!strcmp(m->body_name[0], "ground") && !strcmp(m->body_name[1], "pelvis")
          && !strcmp(m->body_name[2], "thigh") && !strcmp(m->body_name[3], "shank"));
    CHECK(m->body_parent[1] == 0 && m->body_parent[2] == 1 && m->body_parent[3] == 2);
    CHECK_NEAR(m->body_mass[3], 3, 0);
    CHECK_NEAR(m->body_com[1][0], -0.07, 0);
    CHECK(m->body_inertia[1][3] == 0.001 && m->body_inertia[1][4] == 0.002 && m->body_inertia[1][5] == 0.003);
    CHECK(!strcmp(m->jnt_name[1], "ground_pelvis") && !strcmp(m->jnt_name[2], "hip")
          && !strcmp(m->jnt_name[3], "knee"));
    /* coordinates joint by joint in body order */
    CHECK(m->ncoord == 4);
    CHECK(!strcmp(m->coord_name[0], "pelvis_tilt") && !strcmp(m->coord_name[1], "pelvis_tx")
          && !strcmp(m->coord_name[2], "hip_flex") && !strcmp(m->coord_name[3], "knee_angle"));
    CHECK(m->coord_joint[0] == 1 && m->coord_joint[2] == 2 && m->coord_joint[3] == 3);
    CHECK(m->coord_type[0] == STANCE_COORD_ROTATIONAL && m->coord_type[1] == STANCE_COORD_TRANSLATIONAL);
    /* knee_angle drives rotation and translations: rotational */
    CHECK(m->coord_type[3] == STANCE_COORD_ROTATIONAL);
    CHECK_NEAR(m->coord_default[0], 0.1, 0);
    CHECK(m->coord_default[1] == 0 && m->coord_default_speed[1] == 0);   /* OpenSim defaults */
    CHECK(m->coord_range[1][0] == -5 && m->coord_range[1][1] == 5);
    /* locked in the file: held at its default */
    CHECK(m->coord_locked[2] == 1 && m->coord_lock_value[2] == 0.2 && m->coord_default_speed[2] == 0.3);
    CHECK(m->coord_locked[3] == 0 && m->coord_default[3] == -0.5 && m->coord_default_speed[3] == 0.25);
    CHECK(m->nq == 3 && m->coord_dof[2] == -1 && m->dof_coord[2] == 3);

    /* ground_pelvis: axis normalisation, missing function = linear(1, 0) */
    b = 1;
    CHECK(m->jnt_axis[b][0][0] == 0 && m->jnt_axis[b][0][1] == 0 && m->jnt_axis[b][0][2] == 1);
    CHECK_NEAR(m->jnt_axis[b][2][1], 0.6, 1e-15);
    CHECK_NEAR(m->jnt_axis[b][2][2], 0.8, 1e-15);
    CHECK(m->jnt_axis_coord[b][0] == 0);
    f = m->jnt_axis_func[b][0];
    CHECK(f >= 0 && m->func_type[f] == STANCE_FN_LINEAR && m->func_a[f] == 1 && m->func_b[f] == 0
          && m->func_name[f][0] == '\0');
    /* the translations in axis-name order although the file has translation2 first */
    CHECK(m->jnt_axis_coord[b][3] == 1 && m->jnt_axis[b][3][0] == 1);
    f = m->jnt_axis_func[b][4];
    CHECK(m->jnt_axis_coord[b][4] == -1 && f >= 0 && m->func_type[f] == STANCE_FN_CONSTANT
          && m->func_a[f] == 0.9 && m->func_name[f][0] == '\0');
    /* no coordinate and no function, or Constant 0: identically 0 */
    CHECK(m->jnt_axis_coord[b][5] == -1 && m->jnt_axis_func[b][5] == -1);
    CHECK(m->jnt_axis_coord[b][1] == -1 && m->jnt_axis_func[b][1] == -1);
    /* hip: frames with orientation offsets */
    b = 2;
    CHECK(m->jnt_parent_pos[b][0] == 0.1 && m->jnt_parent_pos[b][1] == -0.2 && m->jnt_parent_pos[b][2] == 0.3);
    CHECK(m->jnt_parent_ori[b][0] == 0.1 && m->jnt_parent_ori[b][1] == 0.2 && m->jnt_parent_ori[b][2] == 0.3);
    CHECK(m->jnt_child_ori[b][2] == 0.5 && m->jnt_child_pos[b][0] == 0);
    {
        double R[9];
        stance_rot_xyz(m->jnt_parent_ori[b], R);
        for (i = 0; i < 9; i++) CHECK_NEAR(m->jnt_parent_rot[b][i], R[i], 1e-15);
        CHECK_NEAR(m->jnt_child_rot[b][0], cos(0.5), 1e-15);
    }
    /* knee: frames without orientation, named splines, multiplier */
    b = 3;
    knee = 3;
    CHECK(m->jnt_child_pos[b][1] == 0.01 && m->jnt_child_ori[b][0] == 0);
    f = m->jnt_axis_func[b][0];
    CHECK(m->func_type[f] == STANCE_FN_LINEAR && m->func_a[f] == -1 && m->func_b[f] == 0.5);
    f = stance_func_index(m, "knee.translation1");
    CHECK(f >= 0 && f == m->jnt_axis_func[b][3] && m->func_type[f] == STANCE_FN_SIMM_SPLINE
          && m->func_nknot[f] == 4);
    if (f >= 0) {
        CHECK(m->knot_x[m->func_knotadr[f]] == -2 && m->knot_y[m->func_knotadr[f] + 3] == -0.005);
        CHECK_NEAR(stance_fn_eval(m, f, -1.0, NULL, NULL), 0.004, 1e-15);
    }
    f = stance_func_index(m, "knee.translation2");
    c = stance_func_index(m, "knee.translation2.base");
    CHECK(f >= 0 && c >= 0 && c < f && f == m->jnt_axis_func[b][4]);
    if (f >= 0 && c >= 0) {
        CHECK(m->func_type[f] == STANCE_FN_MULTIPLIER && m->func_a[f] == 2 && m->func_base[f] == c);
        CHECK(m->func_type[c] == STANCE_FN_SIMM_SPLINE && m->func_nknot[c] == 3);  /* as OpenSim reads it */
        CHECK_NEAR(stance_fn_eval(m, f, -1.0, &d1, NULL), -0.80, 1e-14);
    }
    CHECK(m->jnt_axis_coord[b][4] == knee && m->jnt_axis_coord[b][5] == -1);

    /* muscles */
    CHECK(m->nmtu == 2 && !strcmp(m->mtu_name[0], "m1") && !strcmp(m->mtu_name[1], "m2"));
    CHECK(m->mtu_type[0] == STANCE_MTU_MILLARD2012 && m->mtu_type[1] == STANCE_MTU_THELEN2003);
    CHECK(m->mtu_fmax[0] == 1169 && m->mtu_lopt[0] == 0.114 && m->mtu_lts[0] == 0.31
          && m->mtu_penn[0] == 0.087 && m->mtu_vmax[0] == 10);
    CHECK(m->mtu_param[0][STANCE_MP_FIBER_DAMPING] == 0.01);
    CHECK(m->mtu_param[0][STANCE_MP_AFL_MINIMUM_VALUE] == 0);
    CHECK(m->mtu_param[0][STANCE_MP_FV_ISOMETRIC_SLOPE] == 5);
    CHECK(m->mtu_param[0][STANCE_MP_FPE_STRAIN_AT_ONE_NORM_FORCE] == 0.6);
    CHECK(m->mtu_param[0][STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE] == 0.04);
    CHECK(isnan(m->mtu_param[0][STANCE_MP_DEFAULT_ACTIVATION]));
    CHECK(isnan(m->mtu_param[0][STANCE_MP_FPE_CURVINESS]));
    CHECK(isnan(m->mtu_param[0][STANCE_MP_THELEN_AF]));
    CHECK(m->mtu_param[1][STANCE_MP_THELEN_FMAX_TENDON_STRAIN] == 0.033);
    CHECK(m->mtu_param[1][STANCE_MP_THELEN_KSHAPE_ACTIVE] == 0.5);
    CHECK(m->mtu_param[1][STANCE_MP_THELEN_ACTIVATION_TIME_CONSTANT] == 0.01);
    CHECK(isnan(m->mtu_param[1][STANCE_MP_ACTIVATION_TIME_CONSTANT]));
    CHECK(isnan(m->mtu_param[1][STANCE_MP_THELEN_FLEN]));
    /* paths */
    CHECK(m->npath == 5 && m->mtu_pathadr[0] == 0 && m->mtu_npath[0] == 3 && m->mtu_pathadr[1] == 3
          && m->mtu_npath[1] == 2);
    CHECK(m->path_type[0] == STANCE_PATH_FIXED && m->path_body[0] == 1 && m->path_pos[0][2] == 0.03
          && m->path_coord[0] == -1);
    CHECK(m->path_type[1] == STANCE_PATH_CONDITIONAL && m->path_body[1] == 2 && m->path_coord[1] == knee
          && m->path_range[1][0] == -2 && m->path_range[1][1] == -1.4 && m->path_pos[1][0] == 0.04);
    p = 2;
    tx = stance_coord_index(m, "pelvis_tx");
    CHECK(m->path_type[p] == STANCE_PATH_MOVING && m->path_body[p] == 3);
    CHECK(m->path_mcoord[p][0] == knee && m->path_mcoord[p][1] == knee && m->path_mcoord[p][2] == tx);
    f = stance_func_index(m, "m1-P3.x");
    CHECK(f >= 0 && f == m->path_mfunc[p][0] && m->func_type[f] == STANCE_FN_SIMM_SPLINE);
    f = stance_func_index(m, "m1-P3.y");
    CHECK(f >= 0 && f == m->path_mfunc[p][1] && m->func_type[f] == STANCE_FN_CONSTANT && m->func_a[f] == 0.03);
    f = stance_func_index(m, "m1-P3.z");
    CHECK(f >= 0 && f == m->path_mfunc[p][2] && m->func_type[f] == STANCE_FN_LINEAR && m->func_a[f] == 0.5
          && m->func_b[f] == 0.001);
    CHECK(m->path_body[3] == 0 && m->path_pos[3][1] == 1 && m->path_body[4] == 3);

    /* options: --lock, --keep-muscles */
    {
        const char *lock[] = { "knee_angle", "pelvis_tx" };
        const char *keep[] = { "m2", "m1" };
        const char *keep1[] = { "m2" };
        const char *bad[] = { "nope" };
        const char *twice[] = { "m1", "m1" };
        stance_osim_options o;
        memset(&o, 0, sizeof o);
        o.lock = lock;
        o.nlock = 2;
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc == 0, "%s", err);
        CHECK(m->coord_locked[3] == 1 && m->coord_lock_value[3] == -0.5 && m->coord_locked[1] == 1
              && m->coord_lock_value[1] == 0 && m->coord_locked[0] == 0 && m->nq == 1);
        CHECK(m->nmtu == 2);
        o.nlock = 0;
        o.keep_muscles = keep;
        o.nkeep = 2;
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc == 0, "%s", err);
        CHECK(m->nmtu == 2 && !strcmp(m->mtu_name[0], "m2") && !strcmp(m->mtu_name[1], "m1"));
        CHECK(m->mtu_pathadr[0] == 0 && m->mtu_npath[0] == 2 && m->path_body[0] == 0 && m->npath == 5);
        CHECK(stance_func_index(m, "m1-P3.x") >= 0);
        o.keep_muscles = keep1;
        o.nkeep = 1;
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc == 0, "%s", err);
        CHECK(m->nmtu == 1 && !strcmp(m->mtu_name[0], "m2") && m->npath == 2);
        CHECK(stance_func_index(m, "m1-P3.x") < 0);   /* dropped muscles leave nothing behind */
        o.keep_muscles = bad;
        rc = import_text(tiny, &o, m, err);
        CHECK(rc != 0 && strstr(err, "no muscle named 'nope'") != NULL);
        o.keep_muscles = twice;
        o.nkeep = 2;
        rc = import_text(tiny, &o, m, err);
        CHECK(rc != 0 && strstr(err, "'m1' is listed twice") != NULL);
        o.nkeep = 0;
        o.lock = bad;
        o.nlock = 1;
        rc = import_text(tiny, &o, m, err);
        CHECK(rc != 0 && strstr(err, "no coordinate named 'nope'") != NULL);
        o.nlock = 0;
        /* tendons: as the file says (m1 l_ts 0.31 > l_opt 0.114, m2 0.2 > 0.1: both
         * compliant), ignore_tendon_compliance true makes one rigid, --rigid-tendons R
         * those with l_ts < R l_opt */
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc == 0, "%s", err);
        CHECK(m->mtu_tendon[0] == STANCE_TENDON_COMPLIANT && m->mtu_tendon[1] == STANCE_TENDON_COMPLIANT);
        {
            char *t = tf_replace(tiny, "<fiber_damping>0.01</fiber_damping>",
                              "<fiber_damping>0.01</fiber_damping><ignore_tendon_compliance>true</ignore_tendon_compliance>");
            rc = import_text(t, &o, m, err);
            CHECK_MSG(rc == 0, "%s", err);
            CHECK(m->mtu_tendon[0] == STANCE_TENDON_RIGID && m->mtu_tendon[1] == STANCE_TENDON_COMPLIANT);
            free(t);
            t = tf_replace(tiny, "<fiber_damping>0.01</fiber_damping>",
                        "<fiber_damping>0.01</fiber_damping><ignore_tendon_compliance>false</ignore_tendon_compliance>");
            rc = import_text(t, &o, m, err);
            CHECK(rc == 0 && m->mtu_tendon[0] == STANCE_TENDON_COMPLIANT);
            free(t);
            t = tf_replace(tiny, "<fiber_damping>0.01</fiber_damping>",
                        "<fiber_damping>0.01</fiber_damping><ignore_tendon_compliance>maybe</ignore_tendon_compliance>");
            rc = import_text(t, &o, m, err);
            CHECK_MSG(rc != 0 && strstr(err, "ignore_tendon_compliance") != NULL, "%s", err);
            free(t);
            t = tf_replace(tiny, "<fiber_damping>0.01</fiber_damping>",
                        "<fiber_damping>0.01</fiber_damping><ignore_activation_dynamics>true</ignore_activation_dynamics>");
            rc = import_text(t, &o, m, err);
            CHECK_MSG(rc != 0 && strstr(err, "<ignore_activation_dynamics> true is not supported") != NULL, "%s", err);
            free(t);
        }
        o.rigid_tendon_ratio = 2.5;   /* m1: 0.31 > 2.5 * 0.114 = 0.285; m2: 0.2 < 0.25: m2 only */
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc == 0, "%s", err);
        CHECK(m->mtu_tendon[0] == STANCE_TENDON_COMPLIANT && m->mtu_tendon[1] == STANCE_TENDON_RIGID);
        o.rigid_tendon_ratio = 2.72;  /* m1: 0.31 < 0.31008 too */
        rc = import_text(tiny, &o, m, err);
        CHECK(rc == 0 && m->mtu_tendon[0] == STANCE_TENDON_RIGID && m->mtu_tendon[1] == STANCE_TENDON_RIGID);
        o.rigid_tendon_ratio = -1.0;
        rc = import_text(tiny, &o, m, err);
        CHECK_MSG(rc != 0 && strstr(err, "rigid-tendons: RATIO must be a finite number >= 0") != NULL, "%s", err);
        o.rigid_tendon_ratio = NAN;
        rc = import_text(tiny, &o, m, err);
        CHECK(rc != 0 && strstr(err, "rigid-tendons") != NULL);
        o.rigid_tendon_ratio = 0.0;
    }
    /* the source line names the basename and the options */
    {
        const char *lock[] = { "a", "b" };
        const char *keep[] = { "x", "y", "z" };
        stance_osim_options o;
        char line[256];
        memset(&o, 0, sizeof o);
        o.lock = lock;
        o.nlock = 2;
        o.keep_muscles = keep;
        o.nkeep = 3;
        CHECK(stance_osim_source_line("/abs/dir/model.osim", &o, line, sizeof line) == 0);
        CHECK_MSG(!strcmp(line, "model.osim (OpenSim) via stance import --lock a,b --keep-muscles <3 muscles>"),
                  "%s", line);
        /* the rigid-tendon ratio in the fewest digits that give it back */
        o.rigid_tendon_ratio = 1.0;
        CHECK(stance_osim_source_line("model.osim", &o, line, sizeof line) == 0);
        CHECK_MSG(!strcmp(line, "model.osim (OpenSim) via stance import --lock a,b --keep-muscles <3 muscles> "
                          "--rigid-tendons 1"), "%s", line);
        o.rigid_tendon_ratio = 0.1;
        CHECK(stance_osim_source_line("model.osim", &o, line, sizeof line) == 0);
        CHECK_MSG(strstr(line, " --rigid-tendons 0.1") && !strstr(line, "0.10"), "%s", line);
        o.rigid_tendon_ratio = 2.0 / 3.0;
        CHECK(stance_osim_source_line("model.osim", &o, line, sizeof line) == 0);
        CHECK_MSG(strstr(line, " --rigid-tendons 0.6666666666666666") != NULL, "%s", line);
        CHECK(stance_osim_source_line("m.osim", NULL, line, sizeof line) == 0
              && !strcmp(line, "m.osim (OpenSim) via stance import"));
        CHECK(stance_osim_source_line("/abs/dir/model.osim", &o, line, 20) == -1);
    }
    free(m);
}

static void test_tiny_errors(const char *tiny)
{
    char *t;
    /* unsupported elements: named, with their line */
    import_bad_insert(tiny, "  </objects><groups /></JointSet>",
                      "    <WeldJoint name=\"w\"><socket_parent_frame>/ground</socket_parent_frame></WeldJoint>\n",
                      "unsupported element <WeldJoint name=\"w\"> in <JointSet name=\"jointset\">");
    import_bad_replace(tiny, "<PathWrapSet><objects />",
                       "<PathWrapSet><objects><PathWrap name=\"wrap1\"><wrap_object>cyl</wrap_object></PathWrap></objects>",
                       "<PathWrap name=\"wrap1\">: no wrap object named 'cyl' on any body");
    import_bad_replace(tiny, "<ConstraintSet name=\"constraintset\"><objects />",
                       "<ConstraintSet name=\"constraintset\"><objects><CoordinateCouplerConstraint name=\"cc\" /></objects>",
                       "<CoordinateCouplerConstraint name=\"cc\">: missing <coupled_coordinates_function>");
    import_bad_replace(tiny, "<ConstraintSet name=\"constraintset\"><objects />",
                       "<ConstraintSet name=\"constraintset\"><objects><PointConstraint name=\"pc\" /></objects>",
                       "unsupported element <PointConstraint name=\"pc\"> in <ConstraintSet name=\"constraintset\">: "
                       "only CoordinateCouplerConstraint");
    import_bad_replace(tiny, "<WrapObjectSet name=\"wrapobjectset\"><objects />",
                       "<WrapObjectSet name=\"wrapobjectset\"><objects><WrapCylinder name=\"c\" /></objects>",
                       "<WrapCylinder name=\"c\">: missing <radius>");
    import_bad_replace(tiny, "<WrapObjectSet name=\"wrapobjectset\"><objects />",
                       "<WrapObjectSet name=\"wrapobjectset\"><objects><WrapTorus name=\"e\" /></objects>",
                       "unsupported element <WrapTorus name=\"e\">");
    import_bad_replace(tiny, "<NaturalCubicSpline><x>-2 -1 0.2</x><y>-0.42 -0.40 -0.39</y></NaturalCubicSpline>",
                       "<StepFunction>\n<transition_start_time>0</transition_start_time></StepFunction>",
                       "unsupported function type <StepFunction>");
    {
        char *t1 = tf_replace(tiny, "<Thelen2003Muscle name=\"m2\">", "<DeGrooteFregly2016Muscle name=\"m2\">");
        char *t2 = tf_replace(t1, "</Thelen2003Muscle>", "</DeGrooteFregly2016Muscle>");
        import_bad(t2, line_of(t2, "<DeGrooteFregly2016Muscle"),
                   "unsupported element <DeGrooteFregly2016Muscle name=\"m2\"> in <ForceSet");
        free(t1);
        free(t2);
    }
    import_bad_insert(tiny, "  </objects><groups /></ForceSet>", "    <PathActuator name=\"act\" />\n",
                      "unsupported element <PathActuator name=\"act\"> in <ForceSet");
    import_bad_insert(tiny, "  </objects><groups /></ForceSet>", "    <PathSpring name=\"spring\" />\n",
                      "unsupported element <PathSpring name=\"spring\"> in <ForceSet name=\"forceset\">: only "
                      "Millard2012EquilibriumMuscle, Thelen2003Muscle, CoordinateLimitForce, BushingForce, "
                      "ExpressionBasedBushingForce and (ignored) CoordinateActuator, TorqueActuator and "
                      "PointActuator are supported; --skip-forces drops it");
    import_bad_replace(tiny, "<mass>8</mass>", "<mass_centre>8</mass_centre>", "unsupported element <mass_centre>");
    import_bad_replace(tiny, "<mass>8</mass>", "<mass>8 9</mass>", "<mass>: expected 1 number, got 2");
    import_bad_replace(tiny, "<mass>8</mass>", "<mass>eight</mass>", "<mass>: expected a number, got 'eight'");
    import_bad_replace(tiny, "<mass>8</mass>", "<mass>nan</mass>", "not finite");
    import_bad_replace(tiny, "<prescribed>false</prescribed>", "<prescribed>true</prescribed>", "prescribed motion");
    import_bad_replace(tiny, "<fiber_damping>0.01</fiber_damping>", "<maximum_pennation_angle>1.4</maximum_pennation_angle>",
                       "unsupported element <maximum_pennation_angle>");
    import_bad_replace(tiny, "<appliesForce>true</appliesForce>", "<appliesForce>false</appliesForce>",
                       "appliesForce false");
    import_bad_replace(tiny, "<coordinates>knee_angle</coordinates><axis>1 0 0</axis>\n",
                       "<coordinates>knee_angle pelvis_tx</coordinates><axis>1 0 0</axis>\n",
                       "several coordinates");
    import_bad_replace(tiny, "<TransformAxis name=\"rotation2\"><axis>0 1 0</axis></TransformAxis>",
                       "<TransformAxis name=\"rotation2\"><axis>0 0 0</axis></TransformAxis>", "the axis is zero");
    import_bad_replace(tiny, "<TransformAxis name=\"rotation2\"><axis>0 1 0</axis></TransformAxis>",
                       "<TransformAxis name=\"rotation2\"><coordinates>hip_flex</coordinates><axis>0 1 0</axis></TransformAxis>",
                       "'hip_flex' is not a coordinate of this joint");
    import_bad_replace(tiny, "<socket_coordinate>/jointset/knee/knee_angle</socket_coordinate>",
                       "<socket_coordinate>/jointset/hip/knee_angle</socket_coordinate>",
                       "belongs to joint 'knee', not 'hip'");
    import_bad_replace(tiny, "<socket_parent_frame>/bodyset/thigh</socket_parent_frame>",
                       "<socket_parent_frame>/bodyset/femur</socket_parent_frame>", "no body 'femur'");
    import_bad_replace(tiny, "<length_units>meters</length_units>", "<length_units>millimeters</length_units>",
                       "must be meters");
    import_bad_replace(tiny, "Version=\"40000\"", "Version=\"20303\"", "OpenSim 3 or 4 format");
    {
        char *t3 = tf_replace(tiny, "Version=\"40000\"", "Version=\"30000\"");
        import_bad(t3, line_of(t3, "<JointSet"), "an OpenSim 3 model keeps its joints in its bodies");
        free(t3);
    }
    import_bad_replace(tiny, "<x> -2 -1 0 0.2</x>", "<x> -2 -1 0</x>", "3 x values but 4 y values");
    /* a body that no joint moves; a body with two parent joints */
    import_bad_insert(tiny, "  </objects><groups /></BodySet>",
                      "    <Body name=\"loose\"><mass>1</mass><mass_center>0 0 0</mass_center>"
                      "<inertia>1 1 1 0 0 0</inertia></Body>\n",
                      "body 'loose' is not the child of any joint");
    /* malformed XML is an error with its line */
    t = tf_replace(tiny, "</TendonForceLengthCurve>\n", "</TendonForceLengthCurv>\n");
    import_bad(t, line_of(t, "</TendonForceLengthCurv>"), "expected </TendonForceLengthCurve>");
    free(t);
    /* a bad knot sequence is caught by finalize, with the file named */
    {
        stance_model *m = calloc(1, sizeof *m);
        char err[STANCE_ERR_MAX];
        t = tf_replace(tiny, "<x> -2 -1 0 0.2</x>", "<x> -2 -1 -1 0.2</x>");
        CHECK(import_text(t, NULL, m, err) != 0);
        CHECK_MSG(strstr(err, "t.osim:") != NULL && strstr(err, "knee.translation1") != NULL, "%s", err);
        free(t);
        free(m);
    }
    /* a missing file */
    {
        stance_model *m = calloc(1, sizeof *m);
        char err[STANCE_ERR_MAX];
        CHECK(stance_osim_import("/nonexistent.osim", NULL, m, err, sizeof err) != 0
              && strstr(err, "cannot open") != NULL);
        free(m);
    }
}

/* ------------------------------------------------------- coordinate limits */

#define DEG (3.14159265358979323846 / 180.0)   /* as src/model/model_read.c's limits.txt reader */
/* |a - b| <= 1e-15 |b|: relative, also for values below 1 */
#define CHECK_REL15(a, b) \
    CHECK_MSG(fabs((a) - (b)) <= 1e-15 * fabs(b), "%s = %.17g, expected %.17g", #a, (double)(a), (double)(b))

static const char *const limit_at = "  </objects><groups /></ForceSet>";

/* a CoordinateLimitForce, one property a line (OpenSim's order); `flags` (lines of
 * isDisabled / appliesForce / ...) first. v: lower upper k_lower k_upper damping transition */
static char *limit_xml(const char *name, const char *coord, const char *const v[6], const char *flags)
{
    char *t = malloc(2048);
    if (!t) exit(2);
    snprintf(t, 2048,
             "    <CoordinateLimitForce name=\"%s\">\n%s"
             "      <coordinate>%s</coordinate>\n"
             "      <upper_stiffness>%s</upper_stiffness>\n"
             "      <upper_limit>%s</upper_limit>\n"
             "      <lower_stiffness>%s</lower_stiffness>\n"
             "      <lower_limit>%s</lower_limit>\n"
             "      <damping>%s</damping>\n"
             "      <transition>%s</transition>\n"
             "    </CoordinateLimitForce>\n",
             name, flags, coord, v[3], v[1], v[2], v[0], v[4], v[5]);
    return t;
}

/* tiny with `ins` at the end of its ForceSet (malloc'd) */
static char *with_forces(const char *tiny, const char *ins)
{
    char *both = malloc(strlen(ins) + strlen(limit_at) + 1), *t;
    if (!both) exit(2);
    strcpy(both, ins);
    strcat(both, limit_at);
    t = tf_replace(tiny, limit_at, both);
    free(both);
    return t;
}

/* the knee stop of DeMers et al. 2017 (KneeLimit_r), in degrees */
static const char *const knee_v[6] = { "-120", "-5", "10", "20", "0.25", "10" };
static const char *const tx_v[6] = { "-0.5", "1.5", "2000", "3000", "40", "0.01" };

/* tiny plus: knee_stop (rotational), tx_stop (translational), a disabled one of each
 * OpenSim flavour, one on hip_flex (locked in the file) */
static char *limits_model(const char *tiny)
{
    char *l[5], all[8192], *t;
    int i;
    l[0] = limit_xml("knee_stop", "knee_angle", knee_v,
                     "      <isDisabled>false</isDisabled>\n"
                     "      <compute_dissipation_energy>true</compute_dissipation_energy>\n");
    l[1] = limit_xml("off4", "pelvis_tilt", knee_v, "      <appliesForce>false</appliesForce>\n");
    l[2] = limit_xml("tx_stop", "pelvis_tx", tx_v, "      <appliesForce>true</appliesForce>\n");
    l[3] = limit_xml("off3", "knee_angle", knee_v, "      <isDisabled>true</isDisabled>\n");
    l[4] = limit_xml("hip_stop", "hip_flex", knee_v, "");
    all[0] = '\0';
    for (i = 0; i < 5; i++) {
        strcat(all, l[i]);
        free(l[i]);
    }
    t = with_forces(tiny, all);
    return t;
}

static void check_knee_stop(const stance_model *m, int k)
{
    CHECK(!strcmp(m->lim_name[k], "knee_stop") && m->lim_coord[k] == stance_coord_index(m, "knee_angle"));
    CHECK_REL15(m->lim_lower[k], -120 * DEG);
    CHECK_REL15(m->lim_upper[k], -5 * DEG);
    CHECK_REL15(m->lim_k_lower[k], 10 / DEG);     /* N m/degree -> N m/rad */
    CHECK_REL15(m->lim_k_upper[k], 20 / DEG);
    CHECK_REL15(m->lim_damping[k], 0.25 / DEG);   /* N m/(degree/s) -> N m/(rad/s) */
    CHECK_REL15(m->lim_transition[k], 10 * DEG);
}

/* the same limits, to 1e-15 relative */
static void check_same_limits(const stance_model *a, const stance_model *b)
{
    int k;
    CHECK(a->nlimit == b->nlimit);
    for (k = 0; k < a->nlimit && k < b->nlimit; k++) {
        CHECK(!strcmp(a->lim_name[k], b->lim_name[k]) && a->lim_coord[k] == b->lim_coord[k]);
        CHECK_REL15(a->lim_lower[k], b->lim_lower[k]);
        CHECK_REL15(a->lim_upper[k], b->lim_upper[k]);
        CHECK_REL15(a->lim_k_lower[k], b->lim_k_lower[k]);
        CHECK_REL15(a->lim_k_upper[k], b->lim_k_upper[k]);
        CHECK_REL15(a->lim_damping[k], b->lim_damping[k]);
        CHECK_REL15(a->lim_transition[k], b->lim_transition[k]);
    }
}

/* import -> stance_model_write -> stance_model_load keeps the limits */
static void limits_round_trip(const stance_model *m)
{
    static const char *const files[6] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                           "muscles.txt", "limits.txt" };
    char out[128], f[256], err[STANCE_ERR_MAX];
    stance_model *l;
    int k;
    path_in_tmp(out, sizeof out, "limits_rt");
    CHECK_MSG(stance_model_write(m, out, "test_osim limits", err, sizeof err) == 0, "%s", err);
    l = stance_model_load(out, err, sizeof err);
    CHECK_MSG(l != NULL, "%s", err);
    if (l) {
        check_same_limits(l, m);
        check_knee_stop(l, 0);
        stance_model_free(l);
    }
    for (k = 0; k < 6; k++) {
        snprintf(f, sizeof f, "%s/%s", out, files[k]);
        remove(f);
    }
    rmdir(out);
}

static void test_limits(const char *tiny)
{
    stance_model *m = calloc(1, sizeof *m);
    char err[STANCE_ERR_MAX], *t = limits_model(tiny);
    const char *lock[] = { "knee_angle" };
    const char *keep[] = { "m2" };
    stance_osim_options o;
    int rc, k;

    rc = import_text(t, NULL, m, err);
    CHECK_MSG(rc == 0, "%s", err);
    /* disabled ones skipped, the one on a locked coordinate dropped; file order */
    CHECK(m->nlimit == 2);
    if (rc == 0 && m->nlimit == 2) {
        check_knee_stop(m, 0);
        k = 1;
        CHECK(!strcmp(m->lim_name[k], "tx_stop") && m->lim_coord[k] == stance_coord_index(m, "pelvis_tx"));
        CHECK(m->coord_type[m->lim_coord[k]] == STANCE_COORD_TRANSLATIONAL);
        /* translational: m, N/m, N/(m/s) are SI already */
        CHECK(m->lim_lower[k] == -0.5 && m->lim_upper[k] == 1.5 && m->lim_k_lower[k] == 2000
              && m->lim_k_upper[k] == 3000 && m->lim_damping[k] == 40 && m->lim_transition[k] == 0.01);
        CHECK(m->nmtu == 2);
        limits_round_trip(m);
    }
    /* --lock removes the degree of freedom, and the limit with it */
    memset(&o, 0, sizeof o);
    o.lock = lock;
    o.nlock = 1;
    rc = import_text(t, &o, m, err);
    CHECK_MSG(rc == 0, "%s", err);
    CHECK(rc == 0 && m->nlimit == 1 && !strcmp(m->lim_name[0], "tx_stop"));
    /* --keep-muscles filters muscles only */
    memset(&o, 0, sizeof o);
    o.keep_muscles = keep;
    o.nkeep = 1;
    rc = import_text(t, &o, m, err);
    CHECK_MSG(rc == 0, "%s", err);
    CHECK(rc == 0 && m->nmtu == 1 && m->nlimit == 2);
    free(t);
    free(m);
}

/* tiny plus `ins` in its ForceSet fails at the line of `mark` (its first occurrence in
 * the whole text) naming `what` */
static void limit_bad(const char *tiny, const char *ins, const char *mark, const char *what)
{
    char *t = with_forces(tiny, ins);
    import_bad(t, line_of(t, mark), what);
    free(t);
}

/* a copy of the knee stop with `old` replaced by `new_` (malloc'd) */
static char *knee_with(const char *old, const char *new_)
{
    char *l = limit_xml("knee_stop", "knee_angle", knee_v, ""), *r = tf_replace(l, old, new_);
    free(l);
    return r;
}

static void limit_bad_edit(const char *tiny, const char *old, const char *new_, const char *mark,
                           const char *what)
{
    char *l = knee_with(old, new_);
    limit_bad(tiny, l, mark, what);
    free(l);
}

static void test_limit_errors(const char *tiny)
{
    static const char *const el = "<CoordinateLimitForce name=\"knee_stop\">";
    char many[64 * 1024], *l, *two;
    int i;
    /* missing properties: at the element, naming the property */
    limit_bad_edit(tiny, "      <transition>10</transition>\n", "", el,
                   "<CoordinateLimitForce name=\"knee_stop\">: missing <transition>");
    limit_bad_edit(tiny, "      <coordinate>knee_angle</coordinate>\n", "", el, "missing <coordinate>");
    limit_bad_edit(tiny, "<lower_stiffness>10</lower_stiffness>", "", el, "missing <lower_stiffness>");
    /* an unknown coordinate, bad values: at the property */
    limit_bad_edit(tiny, "<coordinate>knee_angle<", "<coordinate>ankle_angle<", "<coordinate>ankle_angle",
                   "<coordinate>: expected a coordinate of the JointSet, got 'ankle_angle'");
    limit_bad_edit(tiny, "<upper_limit>-5<", "<upper_limit>-120<", el,
                   "expected lower_limit < upper_limit, got -120 and -120");
    limit_bad_edit(tiny, "<upper_stiffness>20<", "<upper_stiffness>-20<", "<upper_stiffness>-20",
                   "<upper_stiffness>: expected a value >= 0, got -20");
    limit_bad_edit(tiny, "<lower_stiffness>10<", "<lower_stiffness>-1e-300<", "<lower_stiffness>-1e-300",
                   "<lower_stiffness>: expected a value >= 0");
    limit_bad_edit(tiny, "<damping>0.25<", "<damping>-0.25<", "<damping>-0.25",
                   "<damping>: expected a value >= 0, got -0.25");
    limit_bad_edit(tiny, "<transition>10<", "<transition>0<", "<transition>0",
                   "<transition>: expected a value > 0, got 0");
    limit_bad_edit(tiny, "<transition>10<", "<transition>ten<", "<transition>ten",
                   "<transition>: expected a number, got 'ten'");
    limit_bad_edit(tiny, "<damping>0.25<", "<damping>0.25 1<", "<damping>0.25 1",
                   "<damping>: expected 1 number, got 2");
    /* unknown and repeated properties, bad flags */
    limit_bad_edit(tiny, "<damping>0.25</damping>", "<viscosity>0.25</viscosity>", "<viscosity>",
                   "unsupported element <viscosity> in <CoordinateLimitForce name=\"knee_stop\">");
    limit_bad_edit(tiny, "<damping>0.25</damping>", "<damping>0.25</damping><damping>1</damping>",
                   "<damping>0.25", "duplicate <damping>");
    limit_bad_edit(tiny, "<damping>", "<isDisabled>maybe</isDisabled><damping>", "<isDisabled>",
                   "<isDisabled>: expected true or false, got 'maybe'");
    /* a bad name; a name used twice (a disabled one counts) */
    limit_bad_edit(tiny, "name=\"knee_stop\"", "name=\"knee stop\"", "name=\"knee stop\"",
                   "limit name 'knee stop': only letters, digits and _ . - are allowed");
    {
        char *t, what[128];
        char *second = limit_xml("knee_stop", "knee_angle", knee_v, "");
        l = limit_xml("knee_stop", "pelvis_tilt", knee_v, "      <isDisabled>true</isDisabled>\n");
        two = malloc(strlen(l) + strlen(second) + 1);
        if (!two) exit(2);
        strcpy(two, l);
        strcat(two, second);
        free(second);
        t = with_forces(tiny, two);
        snprintf(what, sizeof what, "duplicate limit name 'knee_stop' (first at line %d)", line_of(t, el));
        import_bad(t, line_of(t, "knee_stop\">\n      <coordinate>"), what);
        free(t);
        free(two);
        free(l);
    }
    /* capacity: STANCE_MAX_LIMIT limits are fine (a disabled one does not count), one
     * more is an error at its element */
    many[0] = '\0';
    for (i = 0; i <= STANCE_MAX_LIMIT + 1; i++) {
        char name[16];
        snprintf(name, sizeof name, "l%d", i);
        l = limit_xml(name, "pelvis_tilt", knee_v, i == 3 ? "      <isDisabled>true</isDisabled>\n" : "");
        if (i <= STANCE_MAX_LIMIT) strcat(many, l);
        else {
            stance_model *m = calloc(1, sizeof *m);
            char err[STANCE_ERR_MAX], *t = with_forces(tiny, many), last[32], what[64];
            int rc = import_text(t, NULL, m, err);
            CHECK_MSG(rc == 0 && m->nlimit == STANCE_MAX_LIMIT, "%s", err);
            free(t);
            free(m);
            strcat(many, l);
            snprintf(last, sizeof last, "name=\"l%d\"", i);
            snprintf(what, sizeof what, "too many coordinate limits (max %d)", STANCE_MAX_LIMIT);
            limit_bad(tiny, many, last, what);
        }
        free(l);
    }
}

/* ------------------------------------------------------------ references */

static const char *const paper35[35] = {
    "glut_med1", "glut_med2", "glut_med3", "bifemlh", "bifemsh", "sar", "add_mag2", "tfl", "pect",
    "grac", "glut_max1", "glut_max2", "glut_max3", "iliacus", "psoas", "quad_fem", "gem", "peri",
    "rect_fem", "vas_med", "med_gas", "lat_gas", "soleus", "tib_post", "flex_dig", "flex_hal",
    "tib_ant", "per_brev", "per_long", "per_tert", "ext_dig", "ext_hal", "ercspn", "intobl", "extobl"
};

static void test_reference(void)
{
    stance_model *m;
    char err[STANCE_ERR_MAX];
    int rc, f, u, i;
    if (access(REF_2392, R_OK) != 0 || access(REF_2354, R_OK) != 0) {
        printf("test_osim: NOTICE: %s not found: reference-model tests and the gait2392_70 "
               "regeneration test skipped\n", REF_DIR);
        return;
    }
    m = calloc(1, sizeof *m);
    rc = stance_osim_import(REF_2392, NULL, m, err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    if (rc == 0) {
        CHECK(m->nbody == 13 && m->ncoord == 23 && m->nq == 23 && m->nmtu == 92);
        CHECK(!strcmp(m->body_name[1], "pelvis") && !strcmp(m->body_name[12], "torso"));
        i = stance_body_index(m, "femur_r");
        CHECK(i == 2 && m->body_mass[i] == 9.3013999999999992);
        CHECK(m->body_parent[stance_body_index(m, "toes_l")] == stance_body_index(m, "calcn_l"));
        i = stance_coord_index(m, "pelvis_ty");
        CHECK(i == 4 && m->coord_type[i] == STANCE_COORD_TRANSLATIONAL && m->coord_default[i] == 0.94999999999999996);
        CHECK(m->coord_type[stance_coord_index(m, "knee_angle_r")] == STANCE_COORD_ROTATIONAL);
        CHECK(m->coord_locked[stance_coord_index(m, "mtp_angle_r")] == 0);
        f = stance_func_index(m, "knee_r.translation1");
        CHECK(f >= 0 && m->func_type[f] == STANCE_FN_SIMM_SPLINE && m->func_nknot[f] == 12);
        if (f >= 0) {
            int k = m->func_knotadr[f];
            CHECK(m->knot_x[k] == -2.0944 && m->knot_y[k] == -0.0032);
            CHECK(m->knot_x[k + 7] == 0.197344 && m->knot_y[k + 7] == -0.005227);
            CHECK(m->knot_x[k + 11] == 2.0944 && m->knot_y[k + 11] == -0.00525);
        }
        f = stance_func_index(m, "knee_l.translation2");
        CHECK(f >= 0 && m->func_nknot[f] == 7 && m->knot_y[m->func_knotadr[f]] == -0.4226);
        f = stance_func_index(m, "rect_fem_r-P3.x");
        CHECK(f >= 0 && m->func_nknot[f] == 17);
        u = stance_mtu_index(m, "rect_fem_r");
        CHECK(u >= 0 && m->mtu_fmax[u] == 1169 && m->mtu_type[u] == STANCE_MTU_MILLARD2012);
        CHECK(u >= 0 && m->mtu_param[u][STANCE_MP_AFL_MINIMUM_VALUE] == 0
              && isnan(m->mtu_param[u][STANCE_MP_TFL_STRAIN_AT_ONE_NORM_FORCE]));
        u = stance_mtu_index(m, "semimem_r");
        CHECK(u >= 0 && m->path_type[m->mtu_pathadr[u] + 1] == STANCE_PATH_CONDITIONAL
              && m->path_coord[m->mtu_pathadr[u] + 1] == stance_coord_index(m, "knee_angle_r"));
        for (u = 0, i = 0; u < m->nmtu; u++) i += m->mtu_type[u] == STANCE_MTU_MILLARD2012;
        CHECK(i == 92);
        for (i = 0, u = 0; i < m->npath; i++) u += m->path_type[i] == STANCE_PATH_MOVING;
        CHECK(u == 8);
        CHECK(m->npath == 288 + 26 + 8);
    }
    rc = stance_osim_import(REF_2354, NULL, m, err, sizeof err);
    CHECK_MSG(rc == 0, "%s", err);
    if (rc == 0) {
        CHECK(m->nbody == 13 && m->ncoord == 23 && m->nmtu == 54);
        for (u = 0, i = 0; u < m->nmtu; u++) i += m->mtu_type[u] == STANCE_MTU_THELEN2003;
        CHECK(i == 54);
        u = stance_mtu_index(m, "add_mag2_r");
        CHECK(u >= 0 && m->mtu_fmax[u] == 2343 && m->mtu_param[u][STANCE_MP_THELEN_KSHAPE_ACTIVE] == 0.5
              && m->mtu_param[u][STANCE_MP_THELEN_FLEN] == 1.8);
        CHECK(stance_mtu_index(m, "vas_int_r") >= 0 && stance_mtu_index(m, "vas_med_r") < 0);
        u = stance_mtu_index(m, "rect_fem_r");
        CHECK(u >= 0 && m->mtu_fmax[u] == 1169);
    }

    /* the committed paper models are what scripts/make_models.sh produces: tendons as the
     * file says (all compliant), and with --rigid-tendons 1 the 22 short ones rigid */
    {
        static const char *const files[5] = { "model.txt", "bodies.txt", "functions.txt", "joints.txt",
                                               "muscles.txt" };
        static const char *const dirs[2] = { "gait2392_70", "gait2392_70_rigid22" };
        static const char *const rigid22[11] = { "glut_med2", "glut_med3", "bifemsh", "sar", "add_mag2",
                                                 "pect", "grac", "glut_max1", "glut_max2", "quad_fem",
                                                 "ercspn" };
        const char *lock[2] = { "mtp_angle_r", "mtp_angle_l" };
        char names[70][STANCE_NAME_MAX], src[1024], out[128], a[256], b[256];
        const char *keep[70];
        stance_osim_options o;
        int s, k, v;
        for (s = 0; s < 2; s++)
            for (k = 0; k < 35; k++) {
                snprintf(names[s * 35 + k], STANCE_NAME_MAX, "%s_%c", paper35[k], s ? 'l' : 'r');
                keep[s * 35 + k] = names[s * 35 + k];
            }
        for (v = 0; v < 2; v++) {
            int nrigid = 0, nlisted = 0;
            memset(&o, 0, sizeof o);
            o.lock = lock;
            o.nlock = 2;
            o.keep_muscles = keep;
            o.nkeep = 70;
            o.rigid_tendon_ratio = v;
            rc = stance_osim_import(REF_2392, &o, m, err, sizeof err);
            CHECK_MSG(rc == 0, "%s", err);
            if (rc) continue;
            CHECK(m->nbody == 13 && m->ncoord == 23 && m->nq == 21 && m->nmtu == 70);
            CHECK(!strcmp(m->mtu_name[0], "glut_med1_r") && !strcmp(m->mtu_name[34], "extobl_r")
                  && !strcmp(m->mtu_name[35], "glut_med1_l") && !strcmp(m->mtu_name[69], "extobl_l"));
            /* rigid: exactly the muscles with l_ts < l_opt, named here by hand */
            for (k = 0; k < 70; k++) {
                int listed = 0, j;
                for (j = 0; j < 11; j++)
                    if (!strncmp(m->mtu_name[k], rigid22[j], strlen(rigid22[j]))
                        && m->mtu_name[k][strlen(rigid22[j])] == '_')
                        listed = 1;
                nrigid += m->mtu_tendon[k] == STANCE_TENDON_RIGID;
                nlisted += listed;
                CHECK_MSG(m->mtu_tendon[k] == (v && listed ? STANCE_TENDON_RIGID : STANCE_TENDON_COMPLIANT),
                          "%s: tendon %d", m->mtu_name[k], m->mtu_tendon[k]);
                CHECK((m->mtu_lts[k] < m->mtu_lopt[k]) == listed);
            }
            CHECK(nlisted == 22 && nrigid == (v ? 22 : 0));
            CHECK(stance_osim_source_line(REF_2392, &o, src, sizeof src) == 0);
            CHECK(strstr(src, "shared") == NULL);
            CHECK((strstr(src, " --rigid-tendons 1") != NULL) == v);
            path_in_tmp(out, sizeof out, dirs[v]);
            rc = stance_model_write(m, out, src, err, sizeof err);
            CHECK_MSG(rc == 0, "%s", err);
            for (k = 0; k < 5; k++) {
                snprintf(a, sizeof a, "%s/%s", out, files[k]);
                snprintf(b, sizeof b, "params/model/%s/%s", dirs[v], files[k]);
                CHECK_MSG(tf_same_file(a, b), "%s differs from %s (run make models)", a, b);
            }
            /* tendons.txt: only in the folder with rigid tendons */
            snprintf(a, sizeof a, "%s/tendons.txt", out);
            snprintf(b, sizeof b, "params/model/%s/tendons.txt", dirs[v]);
            if (v) CHECK_MSG(tf_same_file(a, b), "%s differs from %s (run make models)", a, b);
            else CHECK(access(a, F_OK) != 0 && access(b, F_OK) != 0);
            /* and the folder loads back to the same model */
            {
                stance_model *l = stance_model_load(out, err, sizeof err);
                CHECK_MSG(l != NULL, "%s", err);
                if (l) {
                    CHECK(l->nbody == m->nbody && l->ncoord == m->ncoord && l->nq == m->nq
                          && l->nmtu == m->nmtu && l->npath == m->npath && l->nknot == m->nknot
                          && l->nfunc == m->nfunc);
                    CHECK(l->mtu_fmax[19] == m->mtu_fmax[19] && !strcmp(l->mtu_name[19], "vas_med_r"));
                    CHECK(!memcmp(l->mtu_tendon, m->mtu_tendon, sizeof l->mtu_tendon));
                    stance_model_free(l);
                }
            }
            for (k = 0; k < 5; k++) {
                snprintf(a, sizeof a, "%s/%s", out, files[k]);
                remove(a);
            }
            snprintf(a, sizeof a, "%s/tendons.txt", out);
            remove(a);
            rmdir(out);
        }
    }
    free(m);
}

int main(void)
{
    strcpy(tmpdir, "/tmp/stance_test_osim_XXXXXX");
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 2;
    }
    test_xml();
    {
        char *tiny = tiny_text();
        test_tiny(tiny);
        test_notes(tiny);
        test_tiny_errors(tiny);
        test_limits(tiny);
        test_limit_errors(tiny);
        free(tiny);
    }
    test_reference();
    rmdir(tmpdir);
    return check_report("test_osim");
}
