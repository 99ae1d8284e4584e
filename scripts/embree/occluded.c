/* Times Embree 3 at its best on exactly the shadow rays penumbra traces.
 *
 *   penumbra bench reference --scene S --rays-out R.f32 [--area-rays-out A.f32]
 *   scripts/embree/run.sh R.f32 [repeats]        # builds this file, runs it
 *
 * R.f32: 7 little-endian f32 per ray (origin, unit direction, t_max); R.f32.groups: one u32
 * per group of at most 16 rays (one 4 x 4 pixel block's rays to one light, or for one area
 * sample index, in penumbra's order); R.f32.triangles: 9 f32 per triangle.
 *
 * The scene is built at RTC_BUILD_QUALITY_MEDIUM (Embree's default) and at _HIGH (build times
 * reported), one triangle geometry. Each build is timed with every query form Embree has for
 * occlusion, on all threads (OpenMP, dynamic chunks of 64 groups):
 *   1        rtcOccluded1 per ray, incoherent context
 *   1c       rtcOccluded1 per ray, RTC_INTERSECT_CONTEXT_FLAG_COHERENT
 *   16c      rtcOccluded16 per group (a 4 x 4 block; lanes past the group's size invalid), coherent
 *   1Mc      rtcOccluded1M per chunk of 64 groups (the stream API), coherent
 * Each form: the best of --repeats timings (default 5) after one warm-up. Prints a line per
 * combination, the occluded counts (they must agree with each other, and with penumbra's up to
 * edge grazes) and one JSON line with every combination and the fastest.
 * Not part of the product: a measuring stick, built only by run.sh. */
#include <embree3/rtcore.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CHUNK 64

static void *read_all(const char *path, size_t *bytes) {
  FILE *f = fopen(path, "rb");
  if (!f) { fprintf(stderr, "embree-occluded: cannot open %s\n", path); exit(1); }
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  void *buf = malloc(n > 0 ? (size_t)n : 1);
  if (n > 0 && fread(buf, 1, (size_t)n, f) != (size_t)n) {
    fprintf(stderr, "embree-occluded: short read on %s\n", path); exit(1);
  }
  fclose(f);
  *bytes = (size_t)n;
  return buf;
}

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

static const float *rays;
static size_t nr, ng;
static unsigned *group_size;
static size_t *group_first;

static void set_ray(struct RTCRay *ray, const float *r) {
  ray->org_x = r[0]; ray->org_y = r[1]; ray->org_z = r[2];
  ray->dir_x = r[3]; ray->dir_y = r[4]; ray->dir_z = r[5];
  ray->tnear = 0.0f; ray->tfar = r[6];
  ray->time = 0.0f; ray->mask = 0xFFFFFFFF; ray->id = 0; ray->flags = 0;
}

/* One pass over every ray with query form `form`; returns the occluded count. */
static long trace(RTCScene scene, int form) {
  long occ = 0;
  long chunks = (long)((ng + CHUNK - 1) / CHUNK);
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : occ)
  for (long c = 0; c < chunks; c++) {
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (form != 0) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    size_t g0 = (size_t)c * CHUNK, g1 = g0 + CHUNK < ng ? g0 + CHUNK : ng;
    if (form == 0 || form == 1) {
      for (size_t i = group_first[g0]; i < group_first[g1]; i++) {
        struct RTCRay ray;
        set_ray(&ray, rays + 7 * i);
        rtcOccluded1(scene, &ctx, &ray);
        occ += ray.tfar == -INFINITY;
      }
    } else if (form == 2) {
      for (size_t g = g0; g < g1; g++) {
        struct RTCRay16 p;
        int valid[16];
        const float *r = rays + 7 * group_first[g];
        for (int k = 0; k < 16; k++) {
          int live = (unsigned)k < group_size[g];
          const float *q = live ? r + 7 * k : r;
          valid[k] = live ? -1 : 0;
          p.org_x[k] = q[0]; p.org_y[k] = q[1]; p.org_z[k] = q[2];
          p.dir_x[k] = q[3]; p.dir_y[k] = q[4]; p.dir_z[k] = q[5];
          p.tnear[k] = 0.0f; p.tfar[k] = q[6];
          p.time[k] = 0.0f; p.mask[k] = 0xFFFFFFFF; p.id[k] = 0; p.flags[k] = 0;
        }
        rtcOccluded16(valid, scene, &ctx, &p);
        for (unsigned k = 0; k < group_size[g]; k++) occ += p.tfar[k] == -INFINITY;
      }
    } else {
      size_t first = group_first[g0], m = group_first[g1] - first;
      struct RTCRay *stream = malloc(m * sizeof *stream);
      for (size_t i = 0; i < m; i++) set_ray(&stream[i], rays + 7 * (first + i));
      rtcOccluded1M(scene, &ctx, stream, (unsigned)m, sizeof *stream);
      for (size_t i = 0; i < m; i++) occ += stream[i].tfar == -INFINITY;
      free(stream);
    }
  }
  return occ;
}

int main(int argc, char **argv) {
  if (argc < 2) { fprintf(stderr, "usage: %s RAYS.f32 [repeats]\n", argv[0]); return 2; }
  int repeats = argc > 2 ? atoi(argv[2]) : 5;
  char path[4096];
  size_t bytes;
  rays = read_all(argv[1], &bytes);
  nr = bytes / (7 * sizeof(float));
  snprintf(path, sizeof path, "%s.triangles", argv[1]);
  float *tris = read_all(path, &bytes);
  size_t nt = bytes / (9 * sizeof(float));
  snprintf(path, sizeof path, "%s.groups", argv[1]);
  FILE *gf = fopen(path, "rb");
  if (gf) {
    fclose(gf);
    group_size = read_all(path, &bytes);
    ng = bytes / sizeof(unsigned);
  } else { /* an older file without groups: groups of 16 consecutive rays */
    ng = (nr + 15) / 16;
    group_size = malloc(ng * sizeof *group_size);
    for (size_t g = 0; g < ng; g++) group_size[g] = (unsigned)(nr - 16 * g < 16 ? nr - 16 * g : 16);
  }
  group_first = malloc((ng + 1) * sizeof *group_first);
  group_first[0] = 0;
  for (size_t g = 0; g < ng; g++) {
    if (group_size[g] > 16) { fprintf(stderr, "embree-occluded: group %zu has %u rays (at most 16)\n", g, group_size[g]); return 1; }
    group_first[g + 1] = group_first[g] + group_size[g];
  }
  if (group_first[ng] != nr) { fprintf(stderr, "embree-occluded: groups hold %zu rays, the file %zu\n", group_first[ng], nr); return 1; }

  RTCDevice dev = rtcNewDevice(NULL);
  const char *forms[] = {"rtcOccluded1", "rtcOccluded1 coherent", "rtcOccluded16 coherent", "rtcOccluded1M coherent"};
  const char *qualities[] = {"medium", "high"};
  enum RTCBuildQuality q[] = {RTC_BUILD_QUALITY_MEDIUM, RTC_BUILD_QUALITY_HIGH};
  double best = 0.0;
  int best_q = 0, best_f = 0;
  char json[4096];
  int at = snprintf(json, sizeof json, "{\"tracer\":\"embree %s\",\"triangles\":%zu,\"rays\":%zu,\"groups\":%zu,\"threads\":%d,\"runs\":[",
                    RTC_VERSION_STRING, nt, nr, ng, omp_get_max_threads());
  for (int qi = 0; qi < 2; qi++) {
    RTCScene scene = rtcNewScene(dev);
    rtcSetSceneBuildQuality(scene, q[qi]);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, q[qi]);
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nt * 3);
    unsigned *ix = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt);
    memcpy(v, tris, nt * 9 * sizeof(float));
    for (size_t i = 0; i < nt * 3; i++) ix[i] = (unsigned)i;
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    double b0 = now();
    rtcCommitScene(scene);
    double build_ms = (now() - b0) * 1e3;
    for (int f = 0; f < 4; f++) {
      double rate = 0.0;
      long occluded = 0;
      for (int rep = 0; rep <= repeats; rep++) {
        double t0 = now();
        occluded = trace(scene, f);
        double s = now() - t0;
        if (rep > 0 && nr / s * 1e-6 > rate) rate = nr / s * 1e-6;
      }
      printf("embree %s, %s build (%.1f ms), %-24s occluded %ld, best of %d: %.2f Mrays/s\n",
             RTC_VERSION_STRING, qualities[qi], build_ms, forms[f], occluded, repeats, rate);
      at += snprintf(json + at, sizeof json - at, "%s{\"build\":\"%s\",\"build_ms\":%.2f,\"call\":\"%s\",\"occluded\":%ld,\"mrays_per_s\":%.3f}",
                     qi + f ? "," : "", qualities[qi], build_ms, forms[f], occluded, rate);
      if (rate > best) { best = rate; best_q = qi; best_f = f; }
    }
    rtcReleaseScene(scene);
  }
  printf("embree fastest: %s build, %s: %.2f Mrays/s (%zu rays, %zu triangles, %d threads)\n",
         qualities[best_q], forms[best_f], best, nr, nt, omp_get_max_threads());
  snprintf(json + at, sizeof json - at, "],\"fastest\":{\"build\":\"%s\",\"call\":\"%s\",\"mrays_per_s\":%.3f}}",
           qualities[best_q], forms[best_f], best);
  printf("%s\n", json);
  rtcReleaseDevice(dev);
  return 0;
}
