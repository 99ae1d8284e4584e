/* Times Embree 3's rtcOccluded1 on exactly the hard shadow rays penumbra traces.
 *
 *   penumbra bench reference --scene S --rays-out R.f32   # writes R.f32, R.f32.triangles, R.f32.json
 *   scripts/embree/run.sh R.f32                             # builds this file, runs it
 *
 * R.f32: 7 little-endian f32 per ray (origin, unit direction, t_max); R.f32.triangles: 9 f32
 * per triangle. The scene is built at RTC_BUILD_QUALITY_MEDIUM (Embree's default) with one
 * triangle geometry; rays are traced with rtcOccluded1, split across all threads by OpenMP in
 * chunks of 1024 in ray order (the rays are in pixel order, as penumbra traces them). Prints the
 * best of --repeats timings (default 5) after one warm-up, the occluded count (penumbra's
 * shadowed count for the same rays should match up to edge grazes), and a JSON line.
 * Not part of the product: a measuring stick, built only by run.sh. */
#include <embree3/rtcore.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static float *read_all(const char *path, size_t *count) {
  FILE *f = fopen(path, "rb");
  if (!f) { fprintf(stderr, "embree-occluded: cannot open %s\n", path); exit(1); }
  fseek(f, 0, SEEK_END);
  long n = ftell(f);
  fseek(f, 0, SEEK_SET);
  float *buf = malloc(n > 0 ? (size_t)n : 1);
  if (n > 0 && fread(buf, 1, (size_t)n, f) != (size_t)n) {
    fprintf(stderr, "embree-occluded: short read on %s\n", path); exit(1);
  }
  fclose(f);
  *count = (size_t)n / sizeof(float);
  return buf;
}

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

int main(int argc, char **argv) {
  if (argc < 2) { fprintf(stderr, "usage: %s RAYS.f32 [repeats]\n", argv[0]); return 2; }
  int repeats = argc > 2 ? atoi(argv[2]) : 5;
  char tri_path[4096];
  snprintf(tri_path, sizeof tri_path, "%s.triangles", argv[1]);
  size_t nr, nt;
  float *rays = read_all(argv[1], &nr);
  float *tris = read_all(tri_path, &nt);
  if (nr % 7 || nt % 9) { fprintf(stderr, "embree-occluded: sizes not multiples of 7 / 9 floats\n"); return 1; }
  nr /= 7; nt /= 9;

  RTCDevice dev = rtcNewDevice(NULL);
  RTCScene scene = rtcNewScene(dev);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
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

  double best = 0.0;
  long occluded = 0;
  for (int rep = 0; rep <= repeats; rep++) {
    long occ = 0;
    double t0 = now();
#pragma omp parallel for schedule(dynamic, 1024) reduction(+ : occ)
    for (long i = 0; i < (long)nr; i++) {
      const float *r = rays + 7 * i;
      struct RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      struct RTCRay ray;
      ray.org_x = r[0]; ray.org_y = r[1]; ray.org_z = r[2];
      ray.dir_x = r[3]; ray.dir_y = r[4]; ray.dir_z = r[5];
      ray.tnear = 0.0f; ray.tfar = r[6];
      ray.time = 0.0f; ray.mask = 0xFFFFFFFF; ray.id = 0; ray.flags = 0;
      rtcOccluded1(scene, &ctx, &ray);
      occ += ray.tfar == -INFINITY;
    }
    double s = now() - t0;
    if (rep > 0 && nr / s * 1e-6 > best) best = nr / s * 1e-6;
    occluded = occ;
  }
  printf("embree %s: %zu triangles, %zu rays, %d threads, build %.1f ms, occluded %ld, best of %d: %.2f Mrays/s\n",
         RTC_VERSION_STRING, nt, nr, omp_get_max_threads(), build_ms, occluded, repeats, best);
  printf("{\"tracer\":\"embree %s rtcOccluded1\",\"triangles\":%zu,\"rays\":%zu,\"threads\":%d,\"occluded\":%ld,\"mrays_per_s\":%.3f}\n",
         RTC_VERSION_STRING, nt, nr, omp_get_max_threads(), occluded, best);
  rtcReleaseScene(scene);
  rtcReleaseDevice(dev);
  return 0;
}
