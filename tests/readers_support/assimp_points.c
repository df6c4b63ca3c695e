/*
 * Opens a .glb or a .bvh with the Open Asset Import Library (Assimp, its C API:
 * aiImportFile with no post-processing step, so the node hierarchy is the importer's own),
 * plays its first animation as an engine on Assimp does and prints the world position of
 * every node at the given times, as JSON on stdout in the shape three_points.mjs prints:
 *   {"points": {"name": [[x, y, z], ...]}, "trees": [{"name": [[x, y, z], ...]}, ...],
 *    "ticks_per_second": tps, "channels": ["node", ...], "keys": n}
 * in the file's axes. "trees" holds the map of the whole tree, then one per child of Assimp's
 * root node (for a glTF of several scene nodes, Assimp's root is a node "ROOT" it makes
 * above them; a single scene node, or a BVH's ROOT joint, is itself the root), so that two
 * skeletons' joints of one name are each found; a name several nodes of one map have is
 * left out of it. BVH End Sites are nodes named "EndSite_PARENT". "channels" lists the
 * node names the animation's channels give, "keys" the most keys of one channel.
 *
 * At each time a node's local transform is its default transform (aiNode::mTransformation,
 * taken apart into translation, rotation and scale) with each part replaced by its
 * animation channel's keys when the node has a channel with keys of that part: the value
 * at the time, linear between the neighbouring keys (slerp on the short arc for rotations;
 * Assimp 5.2's keys carry no interpolation mode, so a program on Assimp cannot tell a glTF
 * STEP sampler from a LINEAR one, and gets a CUBICSPLINE one's values without tangents;
 * Kinema writes LINEAR keys), held before the first and after the last
 * key. A channel names its node (aiNodeAnim::mNodeName) and is bound to the first node of
 * that name depth first from the root, as aiNode::FindNode finds it. World transforms are
 * composed in double from Assimp's float values.
 *
 * Times: Assimp's key times are ticks (aiAnimation::mTicksPerSecond per second, 25 when
 * the file gives none). A glTF's key times are its seconds times 1000 (ticks per second
 * 1000), so a time t is tick 1000 t; a BVH's key k is frame k (ticks per second
 * 1 / Frame Time), so a time t is tick (t - t0) / Frame Time, t0 the first time asked for
 * (BVH holds no start time), as blender_points.py reads frame 1 + (t - t0) fps.
 *
 * Build: cc -O2 -o assimp_points assimp_points.c -lassimp -lm (Debian: libassimp-dev)
 * Usage: assimp_points FILE TIMES.json   (TIMES.json: [t0, t1, ...] in seconds)
 * Exit code 2 when the file cannot be read or Assimp cannot import it.
 */
#include <assimp/cimport.h>
#include <assimp/scene.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* An affine transform: rotation/scale rows r[i][0..3], translation in r[i][3]. */
typedef struct {
    double r[3][4];
} Affine;

typedef struct {
    double w, x, y, z;
} Quat;

typedef struct {
    const struct aiNode *node;
    int parent;              /* index into the node list, -1 for the root */
    int tree;                /* which child of the root it is under (-1: the root itself) */
    const struct aiNodeAnim *channel;
    double t[3], s[3];       /* default translation and scale */
    Quat q;                  /* default rotation */
    Affine world;
} Entry;

static Entry *entries;
static size_t count, capacity;

static void collect(const struct aiNode *n, int parent, int tree) {
    if (count == capacity) {
        capacity = capacity ? 2 * capacity : 64;
        entries = realloc(entries, capacity * sizeof *entries);
        if (!entries) {
            fprintf(stderr, "out of memory\n");
            exit(2);
        }
    }
    int me = (int)count++;
    memset(&entries[me], 0, sizeof entries[me]);
    entries[me].node = n;
    entries[me].parent = parent;
    entries[me].tree = tree;
    for (unsigned i = 0; i < n->mNumChildren; ++i) {
        collect(n->mChildren[i], me, parent < 0 ? (int)i : tree);
    }
}

/* The first node named `name`, depth first from the root (aiNode::FindNode's order). */
static int find_node(const char *name) {
    for (size_t i = 0; i < count; ++i) {
        if (strcmp(entries[i].node->mName.data, name) == 0) return (int)i;
    }
    return -1;
}

static Quat normalized(Quat q) {
    double l = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!(l > 0)) return q;
    q.w /= l, q.x /= l, q.y /= l, q.z /= l;
    return q;
}

/* The rotation of an orthonormal matrix (Shepperd's method). */
static Quat quat_of(double m[3][3]) {
    Quat q;
    double tr = m[0][0] + m[1][1] + m[2][2];
    if (tr > 0) {
        double s = 2 * sqrt(tr + 1);
        q.w = s / 4;
        q.x = (m[2][1] - m[1][2]) / s;
        q.y = (m[0][2] - m[2][0]) / s;
        q.z = (m[1][0] - m[0][1]) / s;
    } else if (m[0][0] > m[1][1] && m[0][0] > m[2][2]) {
        double s = 2 * sqrt(1 + m[0][0] - m[1][1] - m[2][2]);
        q.w = (m[2][1] - m[1][2]) / s;
        q.x = s / 4;
        q.y = (m[0][1] + m[1][0]) / s;
        q.z = (m[0][2] + m[2][0]) / s;
    } else if (m[1][1] > m[2][2]) {
        double s = 2 * sqrt(1 + m[1][1] - m[0][0] - m[2][2]);
        q.w = (m[0][2] - m[2][0]) / s;
        q.x = (m[0][1] + m[1][0]) / s;
        q.y = s / 4;
        q.z = (m[1][2] + m[2][1]) / s;
    } else {
        double s = 2 * sqrt(1 + m[2][2] - m[0][0] - m[1][1]);
        q.w = (m[1][0] - m[0][1]) / s;
        q.x = (m[0][2] + m[2][0]) / s;
        q.y = (m[1][2] + m[2][1]) / s;
        q.z = s / 4;
    }
    return normalized(q);
}

/* The node's default transform taken apart: T · R · S, as Assimp builds a glTF node's. */
static void decompose(Entry *e) {
    const struct aiMatrix4x4 *m = &e->node->mTransformation;
    double a[3][4] = {
        {m->a1, m->a2, m->a3, m->a4},
        {m->b1, m->b2, m->b3, m->b4},
        {m->c1, m->c2, m->c3, m->c4},
    };
    double rot[3][3];
    for (int i = 0; i < 3; ++i) e->t[i] = a[i][3];
    for (int c = 0; c < 3; ++c) {
        double l = sqrt(a[0][c] * a[0][c] + a[1][c] * a[1][c] + a[2][c] * a[2][c]);
        e->s[c] = l;
        for (int r = 0; r < 3; ++r) rot[r][c] = l > 0 ? a[r][c] / l : (r == c);
    }
    e->q = quat_of(rot);
}

static Quat slerp(Quat a, Quat b, double u) {
    double d = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
    if (d < 0) {
        d = -d;
        b.w = -b.w, b.x = -b.x, b.y = -b.y, b.z = -b.z;
    }
    double ka, kb;
    if (d > 0.9999999) {
        ka = 1 - u;
        kb = u;
    } else {
        double th = acos(d), s = sin(th);
        ka = sin((1 - u) * th) / s;
        kb = sin(u * th) / s;
    }
    Quat q = {ka * a.w + kb * b.w, ka * a.x + kb * b.x, ka * a.y + kb * b.y, ka * a.z + kb * b.z};
    return normalized(q);
}

/* Where `tick` falls among `n` key times: keys k0, k1 and the fraction u between them. */
static void segment(const double *times, size_t stride, unsigned n, double tick, unsigned *k0,
                    unsigned *k1, double *u) {
#define TIME(i) (*(const double *)((const char *)times + (size_t)(i) * stride))
    if (n == 1 || tick <= TIME(0)) {
        *k0 = *k1 = 0;
        *u = 0;
        return;
    }
    if (tick >= TIME(n - 1)) {
        *k0 = *k1 = n - 1;
        *u = 0;
        return;
    }
    unsigned lo = 0, hi = n - 1; /* TIME(lo) <= tick < TIME(hi) */
    while (hi - lo > 1) {
        unsigned mid = lo + (hi - lo) / 2;
        if (TIME(mid) <= tick) lo = mid;
        else hi = mid;
    }
    *k0 = lo;
    *k1 = hi;
    double span = TIME(hi) - TIME(lo);
    *u = span > 0 ? (tick - TIME(lo)) / span : 0;
    /* A key frame's time is that key: a glTF key time is f32 seconds times 1000 in f32, and
     * a BVH's 1 / Frame Time is not the rate exactly (0.0333333 s), so the tick of a key
     * frame lands a few millionths of the key interval off its key. */
    if (*u < 1e-4) *k1 = lo, *u = 0;
    if (*u > 1 - 1e-4) *k0 = hi, *u = 0;
#undef TIME
}

static void vector_at(const struct aiVectorKey *keys, unsigned n, double tick, double out[3]) {
    unsigned k0, k1;
    double u;
    segment(&keys[0].mTime, sizeof keys[0], n, tick, &k0, &k1, &u);
    const struct aiVector3D *a = &keys[k0].mValue, *b = &keys[k1].mValue;
    out[0] = a->x + (b->x - (double)a->x) * u;
    out[1] = a->y + (b->y - (double)a->y) * u;
    out[2] = a->z + (b->z - (double)a->z) * u;
}

static Quat quat_at(const struct aiQuatKey *keys, unsigned n, double tick) {
    unsigned k0, k1;
    double u;
    segment(&keys[0].mTime, sizeof keys[0], n, tick, &k0, &k1, &u);
    const struct aiQuaternion *a = &keys[k0].mValue, *b = &keys[k1].mValue;
    Quat qa = normalized((Quat){a->w, a->x, a->y, a->z});
    Quat qb = normalized((Quat){b->w, b->x, b->y, b->z});
    return k0 == k1 ? qa : slerp(qa, qb, u);
}

/* T(t) · R(q) · S(s). */
static Affine trs(const double t[3], Quat q, const double s[3]) {
    double w = q.w, x = q.x, y = q.y, z = q.z;
    double m[3][3] = {
        {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
        {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
        {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)},
    };
    Affine a;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) a.r[r][c] = m[r][c] * s[c];
        a.r[r][3] = t[r];
    }
    return a;
}

static Affine mul(const Affine *p, const Affine *l) {
    Affine o;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) {
            double v = p->r[r][0] * l->r[0][c] + p->r[r][1] * l->r[1][c] + p->r[r][2] * l->r[2][c];
            o.r[r][c] = v + (c == 3 ? p->r[r][3] : 0);
        }
    }
    return o;
}

static void pose_at(double tick) {
    for (size_t i = 0; i < count; ++i) {
        Entry *e = &entries[i];
        double t[3] = {e->t[0], e->t[1], e->t[2]}, s[3] = {e->s[0], e->s[1], e->s[2]};
        Quat q = e->q;
        const struct aiNodeAnim *ch = e->channel;
        if (ch) {
            if (ch->mNumPositionKeys) vector_at(ch->mPositionKeys, ch->mNumPositionKeys, tick, t);
            if (ch->mNumRotationKeys) q = quat_at(ch->mRotationKeys, ch->mNumRotationKeys, tick);
            if (ch->mNumScalingKeys) vector_at(ch->mScalingKeys, ch->mNumScalingKeys, tick, s);
        }
        Affine local = trs(t, q, s);
        /* Parents come before their children in the depth-first list. */
        e->world = e->parent < 0 ? local : mul(&entries[e->parent].world, &local);
    }
}

/* A JSON string: quotes, backslashes and control characters escaped, other bytes as they are
 * (Assimp keeps names as UTF-8). */
static void json_string(const char *s) {
    putchar('"');
    for (const unsigned char *p = (const unsigned char *)s; *p; ++p) {
        if (*p == '"' || *p == '\\') printf("\\%c", *p);
        else if (*p < 0x20) printf("\\u%04x", *p);
        else putchar(*p);
    }
    putchar('"');
}

static void json_number(double x) {
    if (isfinite(x)) printf("%.17g", x);
    else printf("null");
}

static double *read_times(const char *path, size_t *n) {
    FILE *f = fopen(path, "rb");
    if (!f) {
        perror(path);
        exit(2);
    }
    size_t cap = 64, len = 0;
    char *text = malloc(cap);
    int c;
    while ((c = fgetc(f)) != EOF) {
        if (len + 1 >= cap) text = realloc(text, cap *= 2);
        text[len++] = (char)c;
    }
    text[len] = 0;
    fclose(f);
    double *times = malloc((len / 2 + 1) * sizeof *times);
    *n = 0;
    for (char *p = text; *p;) {
        if (*p == '-' || *p == '+' || *p == '.' || isdigit((unsigned char)*p)) {
            char *end;
            times[(*n)++] = strtod(p, &end);
            p = end;
        } else {
            ++p;
        }
    }
    free(text);
    return times;
}

/* One node's positions at every time, as `"name": [[x, y, z], ...]`. */
static void series(const double *xyz, size_t ntimes, size_t i) {
    json_string(entries[i].node->mName.data);
    printf(": [");
    for (size_t k = 0; k < ntimes; ++k) {
        const double *p = &xyz[(i * ntimes + k) * 3];
        printf(k ? ", [" : "[");
        json_number(p[0]);
        printf(", ");
        json_number(p[1]);
        printf(", ");
        json_number(p[2]);
        printf("]");
    }
    printf("]");
}

/* The nodes under child `tree` of the root (-2: every node) by name, as a JSON object; a
 * name that several of those nodes have is left out. */
static void print_tree(const double *xyz, size_t ntimes, int tree) {
    int first = 1;
    printf("{");
    for (size_t i = 0; i < count; ++i) {
        if (tree != -2 && entries[i].tree != tree) continue;
        const char *name = entries[i].node->mName.data;
        int unique = 1;
        for (size_t j = 0; j < count && unique; ++j) {
            if (j == i || (tree != -2 && entries[j].tree != tree)) continue;
            unique = strcmp(entries[j].node->mName.data, name) != 0;
        }
        if (!unique) continue;
        if (!first) printf(", ");
        first = 0;
        series(xyz, ntimes, i);
    }
    printf("}");
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: assimp_points FILE.glb|FILE.bvh TIMES.json\n");
        return 2;
    }
    const char *file = argv[1];
    size_t ntimes;
    double *times = read_times(argv[2], &ntimes);
    /* No post-processing: the hierarchy, names and keys as the importer made them. */
    const struct aiScene *scene = aiImportFile(file, 0);
    if (!scene || !scene->mRootNode) {
        fprintf(stderr, "Assimp cannot import %s: %s\n", file, aiGetErrorString());
        return 2;
    }
    collect(scene->mRootNode, -1, -1);
    for (size_t i = 0; i < count; ++i) decompose(&entries[i]);
    const struct aiAnimation *anim = scene->mNumAnimations ? scene->mAnimations[0] : NULL;
    double tps = anim && anim->mTicksPerSecond != 0 ? anim->mTicksPerSecond : 25.0;
    printf("{\"ticks_per_second\": ");
    json_number(tps);
    printf(", \"channels\": [");
    unsigned keys = 0;
    for (unsigned c = 0; anim && c < anim->mNumChannels; ++c) {
        const struct aiNodeAnim *ch = anim->mChannels[c];
        int at = find_node(ch->mNodeName.data);
        if (at >= 0) entries[at].channel = ch;
        if (ch->mNumRotationKeys > keys) keys = ch->mNumRotationKeys;
        if (ch->mNumPositionKeys > keys) keys = ch->mNumPositionKeys;
        if (c) printf(", ");
        json_string(ch->mNodeName.data);
    }
    printf("], \"keys\": %u", keys);
    size_t len = strlen(file);
    int bvh = len >= 4 && strcasecmp(file + len - 4, ".bvh") == 0;
    double *xyz = malloc(count * ntimes * 3 * sizeof *xyz);
    for (size_t k = 0; k < ntimes; ++k) {
        double t = bvh ? times[k] - times[0] : times[k];
        pose_at(t * tps);
        for (size_t i = 0; i < count; ++i) {
            for (int r = 0; r < 3; ++r) xyz[(i * ntimes + k) * 3 + r] = entries[i].world.r[r][3];
        }
    }
    printf(", \"points\": ");
    print_tree(xyz, ntimes, -2);
    /* The root's tree, then each of its children's: Assimp's root is a node of the file
     * (one glTF scene node, a BVH's ROOT joint) or the "ROOT" it makes above several. */
    printf(", \"trees\": [");
    print_tree(xyz, ntimes, -2);
    for (unsigned g = 0; g < scene->mRootNode->mNumChildren; ++g) {
        printf(", ");
        print_tree(xyz, ntimes, (int)g);
    }
    printf("]}\n");
    aiReleaseImport(scene);
    free(xyz);
    free(times);
    free(entries);
    return 0;
}
