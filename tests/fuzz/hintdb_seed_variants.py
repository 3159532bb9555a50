#!/usr/bin/env python3
# hintdb_seed_variants.py — writes the two derived seeds of
# tests/fuzz/corpus/hintdb/ from the ones tracemove-db wrote (README there):
#     python3 tests/fuzz/hintdb_seed_variants.py tests/fuzz/corpus/hintdb
# the mannequin figure with a pose value of 3e38 (CRCs consistent), and the
# clip-only file with 12 optional sections after its own.
import struct, sys, zlib
def sections(b):
    cnt = struct.unpack_from('<I', b, 20)[0]
    return [list(struct.unpack_from('<IIQQII', b, 128 + 32*i)) for i in range(cnt)]
def header_fix(b):
    cnt = struct.unpack_from('<I', b, 20)[0]
    struct.pack_into('<I', b, 32, 0)
    struct.pack_into('<I', b, 32, zlib.crc32(bytes(b[:128 + 32*cnt])))
def pose(src, dst):
    b = bytearray(open(src, 'rb').read())
    secs = sections(b)
    img = [s for s in secs if s[0] == 4][0]
    struct.pack_into('<f', b, img[2] + 32 + 4, 3e38)   # image 0, joint 0, y
    img[4] = zlib.crc32(bytes(b[img[2]:img[2]+img[3]]))
    i = [k for k, s in enumerate(secs) if s[0] == 4][0]
    struct.pack_into('<IIQQII', b, 128 + 32*i, *img)
    header_fix(b); open(dst, 'wb').write(b)
def optional(src, dst, extra=12):
    b = bytearray(open(src, 'rb').read()); n = len(b)
    secs = sections(b); old = len(secs); shift = extra * 32
    body = (128 + old*32 + 63)//64*64
    c = bytearray(b[:128 + old*32]) + bytearray(body + shift - (128 + old*32)) + b[body:]
    for k, s in enumerate(secs):
        s[2] += shift; struct.pack_into('<IIQQII', c, 128 + 32*k, *s)
    pos = len(c)
    for i in range(extra):
        pad = (pos + 63)//64*64 - pos; c += bytearray(pad); pos += pad
        data = bytes([i + 1]) * 48
        ent = [100 + i, 0, pos, 48, zlib.crc32(data), 1]
        c[128 + 32*(old+i):128 + 32*(old+i+1)] = struct.pack('<IIQQII', *ent)
        c += data; pos += 48
    struct.pack_into('<I', c, 20, old + extra); struct.pack_into('<Q', c, 24, pos)
    header_fix(c); open(dst, 'wb').write(c)
if __name__ == '__main__':
    d = sys.argv[1]
    pose(d + '/mannequin.tmdb.seed', d + '/pose-3e38.tmdb.seed')
    optional(d + '/clip-skeleton.tmdb.seed', d + '/optional-sections.tmdb.seed')
