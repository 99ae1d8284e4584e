"""The seeded random numbers the scene generators share (scripts/long-view.py,
scripts/many-occluders.py): a 64-bit LCG (Knuth's MMIX constants), uniform in [0, 1), so a
generator run again writes the same file on any machine."""


def lcg(seed):
    s = seed
    while True:
        s = (s * 6364136223846793005 + 1442695040888963407) % (1 << 64)
        yield (s >> 11) / float(1 << 53)
