#!/usr/bin/env python3
"""Writes the hostile corpus of tests/hostile/: bitmaps, scenario files and
share links a stranger could hand to Formica. `bad/` must be refused with one
`error:` line (exit 2); `odd/` is odd but valid and must run. Standard library
only, so anyone can regenerate it: python3 tests/hostile/make.py"""
import base64, json, os, struct, zlib

HERE = os.path.dirname(os.path.abspath(__file__))
BAD, ODD = os.path.join(HERE, "bad"), os.path.join(HERE, "odd")


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(w, h, rows, colour_type=2, depth=8, idat=None):
    """A PNG of RGB rows (bytes per row), or with a given IDAT payload."""
    if idat is None:
        idat = zlib.compress(b"".join(b"\0" + r for r in rows), 9)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, colour_type, 0, 0, 0))
            + chunk(b"IDAT", idat) + chunk(b"IEND", b""))


WHITE, BLACK, RED, GREEN = b"\xff\xff\xff", b"\0\0\0", b"\xff\0\0", b"\0\xff\0"


def world(w, h, paint):
    """RGB rows of a white world with paint {(col, row): rgb}."""
    rows = [bytearray(WHITE * w) for _ in range(h)]
    for (c, r), rgb in paint.items():
        rows[r][3 * c:3 * c + 3] = rgb
    return [bytes(r) for r in rows]


def varint(v):
    out = bytearray()
    while True:
        b = v & 0x7F
        v >>= 7
        if v == 0:
            out.append(b)
            return bytes(out)
        out.append(b | 0x80)


def link(body, version=1):
    raw = zlib.compressobj(9, zlib.DEFLATED, -15)
    deflated = raw.compress(body) + raw.flush()
    return base64.urlsafe_b64encode(bytes([version]) + deflated).rstrip(b"=").decode()


def body(config, w, h, codes, steps, events=b"", count=0):
    cj = json.dumps(config).encode()
    return b"FMC" + varint(len(cj)) + cj + varint(w) + varint(h) + codes + varint(steps) + varint(count) + events


def codes(w, h, leader=(5, 5), robots=()):
    c = bytearray(w * h)
    c[leader[1] * w + leader[0]] = 2
    for col, row in robots:
        c[row * w + col] = 3
    return bytes(c)


def write(folder, name, data):
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)


def main():
    # --- bitmaps that must be refused
    swarm = {(c, r): GREEN for r in range(3, 997, 3) for c in range(3, 997, 3)}
    swarm[(500, 500)] = RED
    write(BAD, "swarm-110k.png", png(1000, 1000, world(1000, 1000, swarm)))
    write(BAD, "side-over-limit.png", png(5000, 10, [WHITE * 5000] * 10))
    write(BAD, "header-claims-huge.png", png(100000, 100000, [], idat=zlib.compress(b"\0" * 100)))
    good = png(40, 30, world(40, 30, {(5, 5): RED, (20, 20): GREEN}))
    write(BAD, "truncated.png", good[: len(good) // 2])
    write(BAD, "bad-crc.png", good[:40] + bytes([good[40] ^ 0xFF]) + good[41:])
    write(BAD, "not-an-image.png", "this is text, not a bitmap\n")
    write(BAD, "jpeg-inside.png", b"\xff\xd8\xff\xe0\0\x10JFIF\0" + b"\0" * 64)
    write(BAD, "empty.bmp", b"")
    write(BAD, "no-leader.png", png(40, 30, world(40, 30, {(20, 20): GREEN})))
    write(BAD, "two-leaders.png", png(40, 30, world(40, 30, {(5, 5): RED, (30, 20): RED})))
    robot_in_wall = {(20, 20): GREEN, (5, 5): RED}
    robot_in_wall.update({(21, r): BLACK for r in range(30)})
    write(BAD, "robot-in-wall.png", png(40, 30, world(40, 30, robot_in_wall)))
    # --- scenario files that must be refused
    write(BAD, "unknown-key.toml", 'world = "../odd/tiny.png"\n[robot]\nwheels = 4\n')
    write(BAD, "nan-dt.toml", 'world = "../odd/tiny.png"\ndt = nan\n')
    write(BAD, "steps-over-limit.toml", 'world = "../odd/tiny.png"\nsteps = 4000000000\n')
    write(BAD, "sensors-over-limit.toml", 'world = "../odd/tiny.png"\n[obstacles]\nsensor_angles_deg = [' + ", ".join(["0"] * 65) + "]\n")
    write(BAD, "waypoints-over-limit.toml", 'world = "../odd/tiny.png"\n[leader]\npath = [' + ", ".join(["[1, 1]"] * 10001) + "]\n")
    write(BAD, "name-over-limit.toml", 'world = "../odd/tiny.png"\nname = "' + "x" * 201 + '"\n')
    write(BAD, "missing-world.toml", 'world = "no-such-file.png"\n')
    write(BAD, "world-is-a-folder.toml", 'world = "."\n')
    # A file that reports 0 bytes and reads on without end (once 2.1 GB read, 7 s).
    write(BAD, "world-pagemap.toml", 'world = "/proc/self/pagemap"\n')
    write(BAD, "not-utf8.toml", b'name = "\xff\xfe"\n')
    write(BAD, "not-toml.toml", "[[[ this is not toml\n")
    write(BAD, "d1-below-d0.toml", 'world = "../odd/tiny.png"\n[potential]\nvehicle = { xi = 0.05, d0 = 6, d1 = 1 }\n')
    write(BAD, "group-not-a-colour.toml", 'world = "../odd/tiny.png"\n[hierarchy]\ngroups = ["#zzzzzz"]\n')
    # --- share links that must be refused (one per file, as `--url @FILE` reads them)
    c = codes(40, 30, robots=[(20, 20)])
    write(BAD, "not-base64.link", "#s=this is not base64!!\n")
    write(BAD, "empty.link", "#s=\n")
    write(BAD, "version-9.link", link(body({}, 40, 30, c, 10), version=9))
    write(BAD, "not-deflate.link", base64.urlsafe_b64encode(b"\x01" + b"\xff" * 64).rstrip(b"=").decode())
    write(BAD, "truncated.link", link(body({}, 40, 30, c, 10))[:30])
    write(BAD, "steps-2e62.link", link(body({}, 40, 30, c, 1 << 62)))
    write(BAD, "events-2e40.link", link(body({}, 40, 30, c, 10, count=1 << 40)))
    write(BAD, "deflate-bomb.link", link(b"FMC" + b"\0" * (80 * 1024 * 1024)))
    write(BAD, "side-over-limit.link", link(body({}, 5000, 1, b"", 10)))
    write(BAD, "nan-parameter.link", link(body({"dt": -1.0}, 40, 30, c, 10)))
    write(BAD, "unknown-parameter.link", link(body({"wheels": 4}, 40, 30, c, 10)))
    write(BAD, "unknown-event.link", link(body({}, 40, 30, c, 10, events=varint(0) + b"\x09", count=1)))
    change = json.dumps({"robot": {"radius": 0.1}}).encode()
    write(BAD, "event-changes-radius.link", link(body({}, 40, 30, c, 10, events=varint(3) + b"\x01" + varint(len(change)) + change, count=1)))
    # 1450 × 1450 robots, over the native bound of 2 000 000 (and the page's 250 000).
    many = codes(2910, 2910, leader=(2, 2), robots=[(col, row) for row in range(6, 2906, 2) for col in range(4, 2904, 2)])
    write(BAD, "robots-over-limit.link", link(body({}, 2910, 2910, many, 1)))
    # Derived sizes: each of these once grew the obstacle grid by a disc of
    # radius / meters_per_pixel pixels (gigabytes) or cast every pair's sight.
    write(BAD, "v3-margin-1000.link", link(body({"tracking": {"mode": "v3", "v3_margin": 1000}}, 40, 30, c, 10)))
    write(BAD, "v3-margin-1e300.link", link(body({"tracking": {"mode": "v3", "v3_margin": 1e300}}, 40, 30, c, 10)))
    write(BAD, "v3-grown-radius.link", link(body({"meters_per_pixel": 0.01, "tracking": {"mode": "v3", "v3_margin": 0.2}}, 40, 30, c, 10)))
    write(BAD, "mpp-1e-300-navigation.link", link(body({"meters_per_pixel": 1e-300, "tracking": {"mode": "navigation"}}, 40, 30, c, 10)))
    write(BAD, "mpp-1e305.link", link(body({"meters_per_pixel": 1e305}, 40, 30, c, 10)))
    write(BAD, "radius-1e300-navigation.link", link(body({"robot": {"radius": 1e300}, "tracking": {"mode": "navigation"}}, 40, 30, c, 10)))
    write(BAD, "radius-40px.link", link(body({"robot": {"radius": 4.0}}, 40, 30, c, 10)))
    lattice = codes(200, 200, leader=(1, 1), robots=[(col, row) for row in range(5, 195, 2) for col in range(5, 195, 2)][:5000])
    write(BAD, "v3-sight-5000.link", link(body({"tracking": {"mode": "v3", "break_links": True}}, 200, 200, lattice, 1)))
    write(BAD, "v3-margin-huge.toml", 'world = "../odd/tiny.png"\n[tracking]\nmode = "v3"\nv3_margin = 1e300\n')
    write(BAD, "navigation-radius-1e300.toml", 'world = "../odd/tiny.png"\n[robot]\nradius = 1e300\n[tracking]\nmode = "navigation"\n')
    write(BAD, "mpp-1e-300.toml", 'world = "../odd/tiny.png"\nmeters_per_pixel = 1e-300\n[tracking]\nmode = "navigation"\n')
    # Terminal injection: a name that would set the terminal's title and clear it, or forge a line.
    write(BAD, "name-escapes.toml", 'world = "../odd/tiny.png"\nname = "\\u001b]0;pwned\\u0007\\u001b[2J"\n')
    write(BAD, "name-newline.link", link(body({"name": "x\nerror: fake"}, 40, 30, c, 10)))
    write(BAD, "key-escapes.toml", 'world = "../odd/tiny.png"\n"\\u001b]0;pwned\\u0007" = 1\n')
    # --- odd but valid: these run
    write(ODD, "tiny.png", png(12, 12, world(12, 12, {(5, 5): RED, (8, 8): GREEN})))
    write(ODD, "leader-alone.png", png(12, 12, world(12, 12, {(5, 5): RED})))
    write(ODD, "one-pixel.png", png(1, 1, [RED]))
    stacked = {(5, 5): RED, (8, 8): GREEN, (8, 9): GREEN, (9, 8): GREEN}
    write(ODD, "robots-touching.png", png(20, 20, world(20, 20, stacked)))
    white16, red16 = b"\xff" * 6, b"\xff\xff" + b"\0" * 4
    write(ODD, "rgb-16-bit.png", png(6, 6, [white16 * 6] * 2 + [white16 * 2 + red16 + white16 * 3] + [white16 * 6] * 3, depth=16))
    write(ODD, "zero-steps.toml", 'world = "tiny.png"\nsteps = 0\n')
    write(ODD, "extreme-xi.toml", 'world = "tiny.png"\nsteps = 200\n[potential]\nvehicle = { xi = 1e12, d0 = 6, d1 = 100 }\nleader = { xi = 0, d0 = 6, d1 = 100 }\n[robot]\nkappa = 0\n')
    write(ODD, "tiny-dt.toml", 'world = "tiny.png"\ndt = 1e-9\nsteps = 50\n')
    write(ODD, "large-dt.toml", 'world = "tiny.png"\ndt = 1\nsteps = 50\n[noise]\nforce = [-1000, 1000]\n')
    write(ODD, "xss-name.toml", 'world = "tiny.png"\nname = "<img src=x onerror=alert(1)>"\nsteps = 10\n')
    # At the bounds of the derived sizes: a body of 32 pixels' radius, grown for
    # navigation, and Version III's margin as wide as the sensors reach.
    write(ODD, "wide.png", png(160, 100, world(160, 100, {(40, 50): RED, (110, 50): GREEN})))
    write(ODD, "navigation-radius-32px.toml", 'world = "wide.png"\nmeters_per_pixel = 0.01\nsteps = 20\n[robot]\nradius = 0.32\n[tracking]\nmode = "navigation"\n')
    write(ODD, "v3-margin-at-range.toml", 'world = "tiny.png"\nsteps = 20\n[obstacles]\nsensor_range = 2.0\n[tracking]\nmode = "v3"\nv3_margin = 2.0\n')
    write(ODD, "small.link", link(body({}, 40, 30, c, 10, events=varint(2) + b"\x00" + struct.pack("<ff", 1.0, 0.5), count=1)))


if __name__ == "__main__":
    main()
