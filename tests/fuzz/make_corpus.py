#!/usr/bin/env python3
# Writes the seed corpora of tests/fuzz (corpus/NAME/) and dict/mcu.dict from the shipped files, the bad-input corpora in tests/ and a few run logs.
# SPDX-License-Identifier: MIT
"""Usage: tests/fuzz/make_corpus.py RUN_DIR...

RUN_DIR: directories of `pfr run PATH --out RUN_DIR --no-report` made by the current build (their
run.lcmlog gives the event-log seeds, and the MCU and UART seeds: the messages the MCU got, as the
current lcm-gen encodes them). tests/fuzz/README.md lists the runs the shipped corpus came from.

Writes shipped-* (copies of paths/*.toml, robots/*.toml), bad-* (tests/path/bad/*.toml) and gen-*
(made here) files; removes the old shipped-, bad- and gen- files first. Inputs added by hand or by
a fuzzer's finding (regress-*) are left alone. Needs only Python 3's standard library.
"""
import glob
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(os.path.dirname(HERE))
CORPUS = os.path.join(HERE, "corpus")

SYNC = 0xEDA1DA01
# hal_channel_t (firmware/hal/hal.h) of the LCM channels (lcmtypes/pfr_channels.h).
HAL = {"PFR_STATE": 0, "PFR_COMMAND": 1, "PFR_CONFIG": 2, "PFR_WAYPOINTS": 3, "PFR_STATUS": 4,
       "PFR_CONTROL": 5}
MCU_INPUTS = ("PFR_CONFIG", "PFR_WAYPOINTS", "PFR_CONTROL", "PFR_STATE")


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def clean():
    for target in os.listdir(CORPUS):
        for prefix in ("shipped-", "bad-", "gen-"):
            for f in glob.glob(os.path.join(CORPUS, target, prefix + "*")):
                os.remove(f)


# --- LCM event logs -----------------------------------------------------------------------------

def read_events(path):
    """[(channel, data)] of an LCM log."""
    b = open(path, "rb").read()
    out, p = [], 0
    while p < len(b):
        sync, _num, _ts, cl, dl = struct.unpack(">IqqII", b[p:p + 28])
        assert sync == SYNC, path
        out.append((b[p + 28:p + 28 + cl].decode(), b[p + 28 + cl:p + 28 + cl + dl]))
        p += 28 + cl + dl
    return out


def frame(events, first_num=0):
    out = b""
    for i, (ch, data) in enumerate(events):
        c = ch.encode()
        out += struct.pack(">IqqII", SYNC, first_num + i, 1700000000000000 + i, len(c), len(data))
        out += c + data
    return out


def ticks_of(events):
    """Indices of the events of each tick (from a PFR_STATE to the next one; in a commands log,
    which has no PFR_STATE, from a PFR_COMMAND)."""
    starts = [i for i, (ch, _) in enumerate(events) if ch == "PFR_STATE"]
    return starts or [i for i, (ch, _) in enumerate(events) if ch == "PFR_COMMAND"]


def small_log(events, head, tail):
    """The events before the first tick, the first `head` ticks, the last `tail` ticks and what
    follows them: a log whose reader sees the start and the end of a run (the gap is a recording
    that lost ticks)."""
    starts = ticks_of(events)
    pre = events[:starts[0]]
    mid = events[starts[0]:starts[head]] if head < len(starts) else events[starts[0]:]
    end = events[starts[-tail]:] if tail > 0 and tail < len(starts) - head else []
    return pre + mid + end


def run_info_offsets(data):
    """Offsets in a PFR_RUN_INFO's data: tick_s, ro, num_waypoints, first waypoint double."""
    p = 8 + 8 + 4 + 4
    for _ in range(4):
        n = struct.unpack(">i", data[p:p + 4])[0]
        p += 4 + n
    return {"tick_s": p, "ro": p + 8, "num_waypoints": p + 16, "waypoint": p + 20}


# drive_command_t (no fingerprint counted): utime 8, tick 8, run_id 4, num_joints 1, volt 12,
# ref 12, model_pos 12, err 12, wp_index 4, done_first 4, done_count 4.
CMD_DONE_COUNT = 8 + 8 + 8 + 4 + 1 + 48 + 4 + 4
CMD_NUM_JOINTS = 8 + 8 + 8 + 4
# plant_truth_t: utime 8, tick 8, t 8.
TRUTH_T = 8 + 8 + 8


def patch(data, off, fmt, value):
    return data[:off] + struct.pack(fmt, value) + data[off + struct.calcsize(fmt):]


def eventlog_seeds(name, events):
    base = small_log(events, 6, 6)
    write("eventlog", "gen-%s.lcmlog" % name, frame(base))
    head = small_log(events, 16, 0)
    write("eventlog", "gen-%s-head.lcmlog" % name, frame(head))
    if name != "sil":
        return
    raw = frame(base)
    # Cut inside an event (a .part log's last event; a closed log "truncated at event N").
    write("eventlog", "gen-cut-mid-event.lcmlog", raw[:len(raw) - 50])
    sizes = [28 + len(c) + len(d) for c, d in base]
    at = sum(sizes[:5])
    write("eventlog", "gen-cut-in-sync.lcmlog", raw[:at + 2])
    # The corruptions of tests/hostile (issue 16, findings 5 and 6), one each.
    ri = base[0][1]
    off = run_info_offsets(ri)
    mut = {
        "num-waypoints-minus-1": [(0, patch(ri, off["num_waypoints"], ">i", -1))],
        "num-waypoints-huge": [(0, patch(ri, off["num_waypoints"], ">i", 0x7FFFFFFF))],
        "ro-nan": [(0, patch(ri, off["ro"], ">d", float("nan")))],
        "ro-zero": [(0, patch(ri, off["ro"], ">d", 0.0))],
        "waypoint-inf": [(0, patch(ri, off["waypoint"], ">d", float("inf")))],
    }
    cmd = next(i for i, (c, _) in enumerate(base) if c == "PFR_COMMAND")
    truth = next(i for i, (c, _) in enumerate(base) if c == "PFR_TRUTH")
    mut["done-count-huge"] = [(cmd, patch(base[cmd][1], 8 + CMD_DONE_COUNT, ">i", 0x7FFFFFFF))]
    mut["num-joints-9"] = [(cmd, patch(base[cmd][1], 8 + CMD_NUM_JOINTS, ">b", 9))]
    mut["truth-t-inf"] = [(truth, patch(base[truth][1], 8 + TRUTH_T, ">d", float("inf")))]
    mut["command-short"] = [(cmd, base[cmd][1][:40])]
    for what, changes in mut.items():
        ev = list(base)
        for i, data in changes:
            ev[i] = (ev[i][0], data)
        write("eventlog", "gen-bad-%s.lcmlog" % what, frame(ev))
    # Framing: a channel length of 0x7fffffff (crashed liblcm's reader), a data length past the
    # file, two runs in one log.
    hdr = sum(sizes[:3])
    bad = bytearray(raw)
    bad[hdr + 20:hdr + 24] = struct.pack(">I", 0x7FFFFFFF)
    write("eventlog", "gen-bad-channel-length.lcmlog", bytes(bad))
    bad = bytearray(raw)
    bad[hdr + 24:hdr + 28] = struct.pack(">I", 0x7FFFFFF0)
    write("eventlog", "gen-bad-data-length.lcmlog", bytes(bad))
    write("eventlog", "gen-bad-two-runs.lcmlog", frame(base[:20]) + frame(base[:20], 20))


# --- MCU inputs (fuzz_mcu.c's records) -----------------------------------------------------------

def record(ch, payload, raw=False, wait=0):
    """One fuzz_mcu record: op (channel, raw bit, clock advance in 20 ms), length, payload. Without
    `raw` the payload goes without its 8-byte fingerprint (the harness adds it)."""
    if not raw and ch in MCU_INPUTS:
        payload = payload[8:]
    op = (HAL[ch] if ch in HAL else 6) | (8 if raw else 0) | (wait << 4)
    return struct.pack("<BH", op, len(payload)) + payload


def mcu_seeds(name, events):
    inputs = [(c, d) for c, d in events if c in MCU_INPUTS]
    setup = [(c, d) for c, d in inputs if c != "PFR_STATE"]
    states = [(c, d) for c, d in inputs if c == "PFR_STATE"]
    session = setup + states[:40]
    write("mcu", "gen-%s-session.bin" % name, b"".join(record(c, d) for c, d in session))
    if name != "sil":
        return
    write("mcu", "gen-session-raw.bin",
          b"".join(record(c, d, raw=True) for c, d in setup + states[:10]))
    # The watchdog: 300 ms without a state, then the state comes (stale after the trip).
    seq = [record(c, d) for c, d in setup + states[:5]]
    seq.append(record(*states[5], wait=15))
    seq += [record(c, d) for c, d in states[6:10]]
    write("mcu", "gen-watchdog.bin", b"".join(seq))
    # Stop, resume, an unknown op; a repeated state (a lost command re-requested); a duplicate
    # and a gap in the chunks; a second configuration (new run id).
    ctl = next(d for c, d in setup if c == "PFR_CONTROL")
    ops = [patch(ctl, 8 + 12, ">b", op) for op in (3, 2, 7)]
    seq = [record(c, d) for c, d in setup + states[:5]]
    seq += [record("PFR_CONTROL", o) for o in ops]
    seq += [record(*states[4]), record(*states[5])]
    chunks = [d for c, d in setup if c == "PFR_WAYPOINTS"]
    seq += [record("PFR_WAYPOINTS", chunks[0]), record("PFR_WAYPOINTS", chunks[-1])]
    cfg = next(d for c, d in setup if c == "PFR_CONFIG")
    cfg2 = patch(cfg, 8 + 8, ">i", struct.unpack(">i", cfg[16:20])[0] + 1)
    seq.append(record("PFR_CONFIG", cfg2))
    write("mcu", "gen-control-and-repeats.bin", b"".join(seq))
    # One message of each input type alone, and our own outputs sent back in.
    for c in MCU_INPUTS:
        d = next(d for cc, d in inputs if cc == c)
        write("mcu", "gen-one-%s.bin" % c[4:].lower(), record(c, d))
    outs = [(c, d) for c, d in events if c in ("PFR_COMMAND", "PFR_STATUS")][:2]
    write("mcu", "gen-outputs-as-inputs.bin",
          b"".join(record(c, d, raw=True) for c, d in outs) + record("X", b"\x01\x02"))
    fps = {c: next(d for cc, d in inputs if cc == c)[:8] for c in MCU_INPUTS}
    with open(os.path.join(HERE, "dict", "mcu.dict"), "w") as f:
        f.write("# fuzz_mcu: the lcm fingerprints of the MCU's input messages (make_corpus.py)\n")
        for c, fp in fps.items():
            f.write('fp_%s="%s"\n' % (c[4:].lower(), "".join("\\x%02X" % x for x in fp)))
        for i, op in enumerate((0x00, 0x02, 0x03, 0x05, 0x06, 0x08, 0xF0)):
            f.write('op%d="\\x%02X"\n' % (i, op))


# --- UART frames (firmware/link) -----------------------------------------------------------------

def crc32c(data, crc=0):
    crc ^= 0xFFFFFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ (0x82F63B78 if crc & 1 else 0)
    return crc ^ 0xFFFFFFFF


def cobs(data):
    out, block = bytearray(), bytearray()
    for b in data:
        if b == 0:
            out += bytes([len(block) + 1]) + block
            block = bytearray()
        else:
            block.append(b)
            if len(block) == 254:
                out += b"\xff" + block
                block = bytearray()
    out += bytes([len(block) + 1]) + block
    return bytes(out) + b"\x00"


def link_frame(ch, payload):
    body = bytes([ch]) + payload
    return cobs(body + struct.pack("<I", crc32c(body)))


def link_seeds(events):
    first = {}
    for c, d in events:
        if c in HAL and c not in first:
            first[c] = d
    frames = {c: link_frame(HAL[c], d) for c, d in first.items()}
    for c, f in frames.items():
        write("link", "gen-frame-%s.bin" % c[4:].lower(), f)
    stream = b"".join(frames[c] for c in ("PFR_CONFIG", "PFR_WAYPOINTS", "PFR_CONTROL",
                                           "PFR_STATE", "PFR_COMMAND", "PFR_STATUS"))
    write("link", "gen-stream.bin", b"\x00" + stream)
    st = frames["PFR_STATE"]
    bad_crc = bytearray(st)
    bad_crc[5] ^= 0x40
    write("link", "gen-bad-crc.bin", bytes(bad_crc) + st)
    write("link", "gen-bad-cobs.bin", st[:10] + b"\x00" + st)
    write("link", "gen-too-long.bin", b"\x01" * 600 + b"\x00" + st)
    write("link", "gen-too-short.bin", b"\x03\x01\x02\x00" + st)
    write("link", "gen-bad-channel.bin", link_frame(9, first["PFR_STATE"]))
    write("link", "gen-idle.bin", b"\x00\x00\x00")
    # The round-trip half of fuzz_link: a channel byte and a payload (a chunk: past 254 bytes,
    # so a full COBS block).
    write("link", "gen-roundtrip-chunk.bin", bytes([3]) + first["PFR_WAYPOINTS"])


# --- Path files, expressions, robot files --------------------------------------------------------

LINE_HOME = '[[segment]]\nkind = "line"\nto = "home"\n'

PATHS = {
    "constants-any-order": '[constants]\nd = "b + c + a"\nb = "a*2"\nc = "b+1"\na = 3\n'
                           'f = "pi*0 + e*0 + sin(a)*0 + d"\n' + LINE_HOME,
    "constants-cycle": '[constants]\nk = 1\na = "b + k"\nb = "2*c"\nc = "a - 1"\n' + LINE_HOME,
    "constants-chain": "[constants]\n" + "".join('c%d = "c%d+1"\n' % (i, i + 1) for i in range(24))
                       + 'c24 = 0.5\n[[segment]]\nkind = "line"\nto = ["c0/100", 0, 0]\n',
    "constants-many": "[constants]\n" + "".join("v%d = %d\n" % (i, i) for i in range(20))
                      + '[[segment]]\nkind = "line"\nto = ["v5/100", "v19/100", 0]\n',
    "constant-name-65": "[constants]\n" + "n" * 65 + " = 1\n" + LINE_HOME,
    "constant-unknown": '[constants]\na = 1\nb = "a + nope"\n' + LINE_HOME,
    "constant-position": '[constants]\na = "1 2"\n' + LINE_HOME,
    "every-key": 'name = "all"\ndescription = "every top-level key"\nhome = [0, 0, 0]\n'
                 'start = [0.1, 0.1, 0.1]\nmax_step = [0.05, 0.04, 0.03]\nslow = 2\ndt = 0.05\n'
                 'keep_repeats = false\nmax_points = 5000\nworkspace = [1, 1, 1]\nlimit = true\n'
                 '[scale]\nfactor = 0.9\nreference = 0\n'
                 '[spherical]\nlimit = true\nscale = 1\nscale_max = 0.5\nunscale = 1\n'
                 '[constants]\nr = 0.25\n'
                 '[[segment]]\nkind = "line"\nlabel = "to the curve"\nto = "next"\nslow = 1\n'
                 '[[segment]]\nkind = "parametric"\nt = [0, "2*pi"]\ndt = 0.1\n'
                 'x = "0.5 + r*cos(t)"\ny = "0.5 + r*sin(t)"\nz = "0.5 + 0.01*t"\n'
                 'max_step = 0.02\nkeep_repeats = true\n'
                 '[[segment]]\nkind = "explicit"\nx = [0.75, 0.25]\ny = "x"\nz = "x*y"\n'
                 '[[segment]]\nkind = "line"\nto = [0.2, 0.3, 0.4]\n' + LINE_HOME,
    "scale-up": 'max_step = 0.1\n[scale]\nfactor = 3\nreference = 0\n'
                '[[segment]]\nkind = "line"\nto = [0.3, 0.2, 0.1]\n',
    "start-outside": 'start = [2, 0, 0]\n' + LINE_HOME,
    "explicit-vertical": 'max_step = 0.01\n[[segment]]\nkind = "explicit"\nx = [1, 0]\n'
                         'y = "sqrt(abs(0.25 - (x-0.5)^2)) + 0.5"\nz = 0.5\n',
    "parametric-ternary": '[[segment]]\nkind = "parametric"\nt = [0, 1]\n'
                          'x = "t < 0.5 ? t : 1 - t"\ny = "min(t, 0.3)"\nz = "t^2"\n',
}

EXPRS = {
    "circle-y": "sqrt(abs(0.25 - (x-0.5)^2)) + 0.5",
    "helix": "0.5 + r*cos(6*pi*t)",
    "ternary": "t < 0.5 ? a*t : b - t",
    "many-constants": "k3*x + k19 - k0*y",
    "functions": "sin(x)+cos(y)+tan(z)+asin(0.5)+acos(0.5)+atan(t)+sinh(1)+cosh(1)+tanh(1)"
                 "+ln(2)+log2(8)+log10(100)+exp(1)+sqrt(4)+sign(-x)+rint(2.5)+abs(-1)"
                 "+min(x,y,z)+max(x,y)+sum(1,2,3)+avg(1,2)",
    "position": "1 2",
    "assignment": "x=1",
    "compare": "x==y || x!=y && x<=y",
    "several": "1,2",
    "unknown-function": "foo(x)",
    "unknown-variable": "x + q",
    "open-paren": "sin((x)",
    "empty": "",
    "nan": "0/0",
    "powers": "2^3^2 + -x^2",
}

ROBOT_SETS = {
    "cartesian": ["servo.k1=0.5", "servo.km=[60,90,77]", "servo.profile=ptos",
                  "servo.ptos_km=stall"],
    "articulated": ["arm.dynamics=lagrange", "arm.gravity=true", "kinematics_options.elbow=down",
                    "servo.km_schedule=fixed", "kinematics_options.keep_out=0"],
}
BAD_SETS = ["servo.k1", "=1", "servo..k1=1", "nosuch.table=1", "servo.k1={a=1}",
            "servo.km=[1,2]", "servo.tick=1e9", "arm.dynamics=newton"]


def text_seeds():
    for f in sorted(glob.glob(os.path.join(TOP, "paths", "*.toml"))):
        write("path", "shipped-" + os.path.basename(f), open(f, "rb").read())
    for f in sorted(glob.glob(os.path.join(TOP, "tests", "path", "bad", "*.toml"))):
        write("path", "bad-" + os.path.basename(f), open(f, "rb").read())
    for name, text in PATHS.items():
        write("path", "gen-%s.toml" % name, text)
    for name, text in EXPRS.items():
        write("expr", "gen-%s.txt" % name, text)
    for f in sorted(glob.glob(os.path.join(TOP, "robots", "*.toml"))):
        stem = os.path.splitext(os.path.basename(f))[0]
        text = open(f, "rb").read()
        write("robot", "shipped-" + os.path.basename(f), text)
        sets = ROBOT_SETS.get(stem, [])
        write("robot", "gen-%s-sets.toml" % stem, text + b"".join(b"\0" + s.encode() for s in sets))
        for i, s in enumerate(BAD_SETS):
            write("robot", "gen-%s-bad-set-%d.toml" % (stem, i), text + b"\0" + s.encode())
        lines = text.split(b"\n")
        # Each key line dropped once (a missing key), and a misspelt one.
        keys = [i for i, l in enumerate(lines) if b"=" in l and not l.lstrip().startswith(b"#")]
        for k in keys[:6]:
            write("robot", "gen-%s-missing-%d.toml" % (stem, k),
                  b"\n".join(lines[:k] + lines[k + 1:]))
        write("robot", "gen-%s-unknown-key.toml" % stem, text + b"\n[servo.extra]\nkk = 1\n")


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    clean()
    text_seeds()
    for run_dir in argv[1:]:
        name = os.path.basename(os.path.normpath(run_dir))
        events = read_events(os.path.join(run_dir, "run.lcmlog"))
        eventlog_seeds(name, events)
        if name != "commands":  # a commands log has none of the MCU's sensor inputs
            mcu_seeds(name, events)
        if name == "sil":
            link_seeds(events)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
