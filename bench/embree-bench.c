// Embree as a contender in `npm run bench:perf`: traces the rays of a file written by
// `raytree export-rays` (the tracer's own primary rays and one mirror bounce, in its own f32
// coordinates) through Intel Embree 3 on one thread, checks ray by ray that Embree's closest hits
// are the tracer's, and prints one JSON line of timings.
//
// Contenders, all on the same rays:
//   single: rtcIntersect1, one ray at a time (what the tracer's closest_hit does);
//   packet4: rtcIntersect4, 2×2 pixel blocks for primary rays (4 consecutive rays for bounces);
//   packet16: rtcIntersect16, 4×4 pixel blocks (primary rays only).
// The scene is built with RTC_SCENE_FLAG_ROBUST (watertight edges, as the tracer's
// Woop–Benthin–Wald test) and the default build quality; the device has one thread.
//
// Build (scripts/bench-embree.mjs does it): cc -O2 -o embree-bench embree-bench.c -lembree3
// Usage: embree-bench RAYS.bin [ROUNDS]
#include <embree3/rtcore.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef struct {
  uint32_t n;
  float *ray;   // n × (ox, oy, oz, dx, dy, dz, tmax)
  uint32_t *id; // the tracer's triangle per ray (UINT32_MAX: a miss)
  float *t;     // the tracer's t per ray
  uint32_t *eid;
  float *et;
} RaySet;

static void die(const char *m) {
  fprintf(stderr, "embree-bench: %s\n", m);
  exit(1);
}

static void rd(void *p, size_t size, size_t count, FILE *f) {
  if (fread(p, size, count, f) != count) die("the ray file is truncated");
}

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void init_hit(struct RTCRayHit *rh, const float *r) {
  rh->ray.org_x = r[0];
  rh->ray.org_y = r[1];
  rh->ray.org_z = r[2];
  rh->ray.dir_x = r[3];
  rh->ray.dir_y = r[4];
  rh->ray.dir_z = r[5];
  rh->ray.tnear = 0.0f;
  rh->ray.tfar = r[6];
  rh->ray.mask = 0xFFFFFFFFu;
  rh->ray.time = 0.0f;
  rh->ray.flags = 0;
  rh->hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh->hit.primID = RTC_INVALID_GEOMETRY_ID;
}

static void single(RTCScene scene, RaySet *s) {
  struct RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  for (uint32_t i = 0; i < s->n; i++) {
    struct RTCRayHit rh;
    init_hit(&rh, s->ray + 7 * (size_t)i);
    rtcIntersect1(scene, &ctx, &rh);
    int hit = rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
    s->eid[i] = hit ? rh.hit.primID : UINT32_MAX;
    s->et[i] = hit ? rh.ray.tfar : INFINITY;
  }
}

// Packets of `W` lanes (4 or 16); `lane_ray[k * W + j]` is the ray of lane j of packet k, or -1.
#define PACKET(W, FN, TYPE)                                                                        \
  static void packet##W(RTCScene scene, RaySet *s, const int64_t *lane_ray, size_t packets) {      \
    struct RTCIntersectContext ctx;                                                                       \
    rtcInitIntersectContext(&ctx);                                                                 \
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;                                               \
    for (size_t k = 0; k < packets; k++) {                                                         \
      TYPE rh;                                                                                     \
      int valid[W];                                                                                \
      for (int j = 0; j < W; j++) {                                                                \
        int64_t i = lane_ray[k * W + j];                                                           \
        valid[j] = i >= 0 ? -1 : 0;                                                                \
        const float *r = s->ray + 7 * (size_t)(i >= 0 ? i : 0);                                    \
        rh.ray.org_x[j] = r[0];                                                                    \
        rh.ray.org_y[j] = r[1];                                                                    \
        rh.ray.org_z[j] = r[2];                                                                    \
        rh.ray.dir_x[j] = r[3];                                                                    \
        rh.ray.dir_y[j] = r[4];                                                                    \
        rh.ray.dir_z[j] = r[5];                                                                    \
        rh.ray.tnear[j] = 0.0f;                                                                    \
        rh.ray.tfar[j] = r[6];                                                                     \
        rh.ray.mask[j] = 0xFFFFFFFFu;                                                              \
        rh.ray.time[j] = 0.0f;                                                                     \
        rh.ray.flags[j] = 0;                                                                       \
        rh.hit.geomID[j] = RTC_INVALID_GEOMETRY_ID;                                                \
      }                                                                                            \
      FN(valid, scene, &ctx, &rh);                                                                 \
      for (int j = 0; j < W; j++) {                                                                \
        int64_t i = lane_ray[k * W + j];                                                           \
        if (i < 0) continue;                                                                       \
        int hit = rh.hit.geomID[j] != RTC_INVALID_GEOMETRY_ID;                                     \
        s->eid[i] = hit ? rh.hit.primID[j] : UINT32_MAX;                                           \
        s->et[i] = hit ? rh.ray.tfar[j] : INFINITY;                                                \
      }                                                                                            \
    }                                                                                              \
  }
PACKET(4, rtcIntersect4, struct RTCRayHit4)
PACKET(16, rtcIntersect16, struct RTCRayHit16)

// Pixel blocks of bw × bh lanes over a w × h image (row-major rays), or runs of bw·bh rays.
static int64_t *lanes(uint32_t n, uint32_t w, uint32_t h, int bw, int bh, int blocks, size_t *packets) {
  int W = bw * bh;
  size_t np = blocks ? (size_t)((w + bw - 1) / bw) * ((h + bh - 1) / bh) : (n + W - 1) / W;
  int64_t *l = malloc(np * W * sizeof(int64_t));
  size_t k = 0;
  if (blocks) {
    for (uint32_t y = 0; y < h; y += bh)
      for (uint32_t x = 0; x < w; x += bw, k++)
        for (int j = 0; j < W; j++) {
          uint32_t px = x + j % bw, py = y + j / bw;
          l[k * W + j] = px < w && py < h ? (int64_t)py * w + px : -1;
        }
  } else {
    for (; k < np; k++)
      for (int j = 0; j < W; j++) {
        size_t i = k * W + j;
        l[i] = i < n ? (int64_t)i : -1;
      }
  }
  *packets = np;
  return l;
}

typedef struct {
  uint32_t same, edge, grazing, differ;
} Agreement;

static const float *verts; // the triangles, 9 floats each

// Whether ray `r` passes within f32 rounding of an edge of triangle `tri`: the distance from the
// ray's line to the edge's line (the edge function d·((a−o)×(b−o)), the quantity the watertight
// test decides by, over the edge's length; in double precision on the f32 inputs) under 4 ulps of
// the vertices' distance from the origin, the size of the rounding of the sheared coordinates.
static int grazes(const float *r, uint32_t tri) {
  if (tri == UINT32_MAX) return 0;
  const float *p = verts + 9 * (size_t)tri;
  for (int k = 0; k < 3; k++) {
    const float *a = p + 3 * k, *b = p + 3 * ((k + 1) % 3);
    double ax = a[0] - (double)r[0], ay = a[1] - (double)r[1], az = a[2] - (double)r[2];
    double bx = b[0] - (double)r[0], by = b[1] - (double)r[1], bz = b[2] - (double)r[2];
    double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
    double e = fabs(r[3] * cx + r[4] * cy + r[5] * cz);
    double len = sqrt((bx - ax) * (bx - ax) + (by - ay) * (by - ay) + (bz - az) * (bz - az));
    double far = fmax(sqrt(ax * ax + ay * ay + az * az), sqrt(bx * bx + by * by + bz * bz));
    if (len > 0 && e / len < 4 * far * FLT_EPSILON) return 1;
  }
  return 0;
}

// Ray by ray: the same triangle; another triangle at the same t (a shared edge or vertex, where
// either is the closest hit); a grazing ray, within rounding of an edge of the triangle one of
// the two found (a silhouette edge, where f32 rounding decides hit or miss and
// neither answer is wrong); or a different hit.
static Agreement agree(const RaySet *s) {
  Agreement a = {0, 0, 0, 0};
  for (uint32_t i = 0; i < s->n; i++) {
    if (s->eid[i] == s->id[i]) a.same++;
    else if (s->eid[i] != UINT32_MAX && s->id[i] != UINT32_MAX &&
             fabsf(s->et[i] - s->t[i]) <= 1e-5f * fmaxf(1.0f, s->t[i]))
      a.edge++;
    else if (grazes(s->ray + 7 * (size_t)i, s->id[i]) || grazes(s->ray + 7 * (size_t)i, s->eid[i]))
      a.grazing++;
    else {
      // Printed (the first few) so a difference can be looked at: which triangle each found, and where.
      if (a.differ < 5) {
        const float *r = s->ray + 7 * (size_t)i;
        fprintf(stderr,
                "embree-bench: ray %u (o %.9g %.9g %.9g, d %.9g %.9g %.9g): tracer triangle %d t %.9g, Embree triangle %d t %.9g\n",
                i, r[0], r[1], r[2], r[3], r[4], r[5], s->id[i] == UINT32_MAX ? -1 : (int)s->id[i], s->t[i],
                s->eid[i] == UINT32_MAX ? -1 : (int)s->eid[i], s->et[i]);
      }
      a.differ++;
    }
  }
  return a;
}

typedef void (*Trace)(RTCScene, RaySet *, const int64_t *, size_t);

// Best-of-`rounds` seconds per pass over the set, each round repeated to at least 0.2 s.
static double timed(RTCScene scene, RaySet *s, Trace fn, const int64_t *l, size_t np, int rounds) {
  double best = INFINITY;
  for (int r = 0; r < rounds; r++) {
    long reps = 1;
    for (;;) {
      double t0 = now();
      for (long k = 0; k < reps; k++) fn(scene, s, l, np);
      double dt = now() - t0;
      if (dt < 0.2 && reps < (1L << 20)) {
        reps *= 2;
        continue;
      }
      if (dt / reps < best) best = dt / reps;
      break;
    }
  }
  return best;
}

static void single_fn(RTCScene scene, RaySet *s, const int64_t *l, size_t np) {
  (void)l;
  (void)np;
  single(scene, s);
}

static void report(const char *name, RaySet *s, double secs, int first) {
  Agreement a = agree(s);
  printf("%s\"%s\":{\"seconds\":%.9g,\"mrays_per_s\":%.6g,\"same\":%u,\"edge\":%u,\"grazing\":%u,\"differ\":%u}",
         first ? "" : ",", name, secs, s->n / secs / 1e6, a.same, a.edge, a.grazing, a.differ);
}

int main(int argc, char **argv) {
  if (argc < 2) die("usage: embree-bench RAYS.bin [ROUNDS]");
  int rounds = argc > 2 ? atoi(argv[2]) : 3;
  if (rounds < 1) rounds = 1;
  FILE *f = fopen(argv[1], "rb");
  if (!f) die("cannot open the ray file");
  char magic[8];
  rd(magic, 1, 8, f);
  if (memcmp(magic, "RTRAYS1\0", 8) != 0) die("not a file of raytree export-rays");
  uint32_t head[4];
  rd(head, 4, 4, f);
  uint32_t ntri = head[0], w = head[1], h = head[2], nsets = head[3];
  if (nsets < 1 || nsets > 2) die("bad ray set count");

  RTCDevice dev = rtcNewDevice("threads=1");
  if (!dev) die("rtcNewDevice failed");
  RTCScene scene = rtcNewScene(dev);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                     3 * sizeof(float), 3 * (size_t)ntri);
  unsigned *idx = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                          3 * sizeof(unsigned), ntri);
  rd(v, sizeof(float), 9 * (size_t)ntri, f);
  verts = v;
  for (size_t i = 0; i < 3 * (size_t)ntri; i++) idx[i] = (unsigned)i;
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  double b0 = now();
  rtcCommitScene(scene);
  double build_ms = (now() - b0) * 1e3;

  RaySet sets[2];
  for (uint32_t k = 0; k < nsets; k++) {
    RaySet *s = &sets[k];
    rd(&s->n, 4, 1, f);
    s->ray = malloc(7 * sizeof(float) * (size_t)s->n);
    s->id = malloc(4 * (size_t)s->n);
    s->t = malloc(4 * (size_t)s->n);
    s->eid = malloc(4 * (size_t)s->n);
    s->et = malloc(4 * (size_t)s->n);
    rd(s->ray, sizeof(float), 7 * (size_t)s->n, f);
    for (uint32_t i = 0; i < s->n; i++) {
      rd(&s->id[i], 4, 1, f);
      rd(&s->t[i], 4, 1, f);
    }
  }
  fclose(f);

  printf("{\"embree\":\"%d.%d.%d\",\"triangles\":%u,\"width\":%u,\"height\":%u,\"build_ms\":%.4g",
         RTC_VERSION_MAJOR, RTC_VERSION_MINOR, RTC_VERSION_PATCH, ntri, w, h, build_ms);
  for (uint32_t k = 0; k < nsets; k++) {
    RaySet *s = &sets[k];
    int primary = k == 0;
    printf(",\"%s\":{\"rays\":%u,", primary ? "primary" : "bounce", s->n);
    size_t np4, np16 = 0;
    int64_t *l4 = lanes(s->n, w, h, 2, 2, primary, &np4);
    int64_t *l16 = primary ? lanes(s->n, w, h, 4, 4, 1, &np16) : NULL;
    report("single", s, timed(scene, s, single_fn, NULL, 0, rounds), 1);
    report("packet4", s, timed(scene, s, packet4, l4, np4, rounds), 0);
    if (primary) report("packet16", s, timed(scene, s, packet16, l16, np16, rounds), 0);
    printf("}");
    free(l4);
    free(l16);
  }
  printf("}\n");
  rtcReleaseScene(scene);
  rtcReleaseDevice(dev);
  return 0;
}
