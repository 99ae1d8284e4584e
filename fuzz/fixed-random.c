/* LD_PRELOADed into CI's fuzz runs (scripts/fuzz.sh): getrandom(2) filled from a fixed
 * sequence, so that the std library's HashMap keys (RandomState) are the same in every run.
 * Their probing is monomorphised into the instrumented code, and its coverage and compared
 * values steer libFuzzer's mutations: with random keys, two runs of one seed diverge. Rust's
 * std looks getrandom up as a weak symbol so that a preload can interpose it. */
#include <stddef.h>
#include <sys/types.h>

static unsigned long long state = 0x9e3779b97f4a7c15ULL;

ssize_t getrandom(void *buf, size_t len, unsigned int flags) {
  (void)flags;
  unsigned char *p = buf;
  for (size_t i = 0; i < len; i++) {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    p[i] = (unsigned char)(state >> 32);
  }
  return (ssize_t)len;
}
