#!/usr/bin/env python3
"""Exact instruction profile of the firmware, from QEMU's execution trace.

Usage: profile.py ELF TRACE   (TRACE: the output of qemu-system-arm
       -d in_asm,exec,nochain -D TRACE, usually a FIFO; see profile.sh)

QEMU prints each translation block (TB) once when it translates it
(`IN:` and its instructions) and a `Trace` line each time it executes one;
with `nochain` every execution is printed (and a TB that -icount stops
before it runs is followed by `Stopped execution of TB chain`). A TB is straight-line code (it
ends at the first branch, and under -icount interrupts are taken only
between TBs), so every execution runs each of its instructions once: that
gives the exact execution count of every instruction address.

Each mode's frame is one call of the firmware's `render` function (what
the firmware times, plus the few instructions of the call itself). The addresses are symbolised with
GNU addr2line (with inlining, from the DWARF the release build keeps), and
each instruction is charged to the pipeline stage of its context: its own
inline chain plus those of the call sites on a shadow call stack kept from
the trace (`bl`/`blx` ending a TB, and the TB that later starts at its
return address); see STAGES. So calls into the compiler's runtime library
(64-bit multiply and divide, memcpy, ...) count in the stage that made them,
and are also listed on their own.
"""

import bisect
import os
import re
import subprocess
import sys
from collections import Counter, defaultdict

ELF, TRACE = sys.argv[1], sys.argv[2]
MODES = ["blinn", "lambert", "cutoff", "adaptive"]
# PROFILE_LINES=N also lists the N hottest source lines of each frame.
SHOW_LINES = int(os.environ.get("PROFILE_LINES", "0"))
# PROFILE_ADDRS=FILE writes `mode address count` for every executed
# instruction, to annotate a disassembly (`llvm-objdump -d`) with.
ADDRS_FILE = os.environ.get("PROFILE_ADDRS")
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + "/"

# Stage of an inline chain (innermost frame first): the first rule, in this
# order, that matches any frame's function name or file.
STAGES = [
    ("output (CRC display)", r"CrcDisplay|TimedDisplay|crc::|fill_contiguous"),
    ("vertex pass", r"frame::Frame<.*>::new|project_vertex|Pose::project"),
    ("shading", r"shade\.rs|rsqrt\.rs|pow\.rs|from_codes|PixelShader"),
    ("rasterization (span loop)", r"RasterTriangle::walk|RasterTriangle::rasterize|Varying|Blend"),
    ("triangle setup", r"RasterTriangle::new|RasterTriangle::set_up|set_normals|Footprint|Reciprocal|AreaScale|perspective_factors|pixel_range|gouraud_blend|gouraud_codes|GouraudBound"),
    ("classification", r"classify|frame/tiers\.rs"),
    ("clipping", r"clip\.rs|prepare_clipped|frame::fan"),
    ("band clear", r"BandBuffer.*clear"),
    ("triangle walk (per band)", r"frame/|render_band"),
]
LIBRARY = re.compile(r"^(__aeabi|__udiv|__div|__mod|__umod|__mul|__ashl|__lshr|__ashr|"
                     r"compiler_builtins|memset|memcpy|memmove|__clz|__popcount)")


def symbols():
    """(start, end, name) of every function symbol, sorted."""
    out = subprocess.run(["nm", "-S", "-C", "--defined-only", ELF],
                         capture_output=True, text=True, check=True).stdout
    syms = []
    for line in out.splitlines():
        parts = line.split(None, 3)
        if len(parts) == 4 and parts[2] in "tTwW":
            start = int(parts[0], 16) & ~1
            syms.append((start, start + int(parts[1], 16), parts[3]))
    syms.sort()
    return syms


def main():
    syms = symbols()
    render_entry = next(s for s, _, n in syms if n.startswith("glisten_firmware::render"))
    starts = [s for s, _, _ in syms]
    library = {s for s, _, n in syms if LIBRARY.match(n)}

    entries = set(starts)

    def library_symbol(addr):
        """The runtime-library function holding `addr`, or None."""
        k = bisect.bisect_right(starts, addr) - 1
        if k >= 0 and starts[k] in library and addr < syms[k][1]:
            return syms[k][2]
        return None

    pending = {}  # pc -> instructions of its latest translation, not yet executed
    tbs = {}  # host TB pointer -> [(address, mnemonic, operands)]
    # The shadow call stack: (call site, return address) of each call made
    # and not yet returned from, found from the `bl`/`blx` ending a TB and
    # the TB that later starts at its return address.
    stack = []
    returns = Counter()  # return addresses on the stack
    interned = {}  # tuple of call sites -> stack id
    stack_id = 0
    phases = []  # per frame: Counter of (stack id, TB pointer) -> executions
    calls = []  # per frame: Counter of function entry -> calls
    current = None
    render_depth = None
    block = None
    last_call = None
    trace = re.compile(r"^Trace \d+: 0x([0-9a-f]+) \[[0-9a-f]+/([0-9a-f]+)/")
    insn = re.compile(r"^0x([0-9a-f]+):\s+(?:[0-9a-f]{4} ?)+\s+(\S+)\s*(.*)$")
    def executed(f):
        """(host TB pointer, pc) of each TB execution. A `Trace` line
        followed by `Stopped execution of TB chain before` that TB was not
        executed (the -icount budget ran out first) and is dropped."""
        held = None
        for line in f:
            if line.startswith("Trace"):
                if held:
                    yield held
                m = trace.match(line)
                held = (m.group(1), int(m.group(2), 16))
            elif line.startswith("Stopped execution"):
                held = None
            else:
                if held:
                    yield held
                    held = None
                yield line
        if held:
            yield held

    with open(TRACE) as f:
        for item in executed(f):
            if isinstance(item, tuple):
                ptr, pc = item
                if pc in pending:
                    tbs[ptr] = pending.pop(pc)
                tb = tbs[ptr]
                changed = False
                if last_call is not None:
                    stack.append(last_call)
                    returns[last_call[1]] += 1
                    last_call = None
                    changed = True
                if returns[pc]:
                    while stack:
                        site, ret = stack.pop()
                        returns[ret] -= 1
                        if ret == pc:
                            break
                    changed = True
                if changed:
                    key = tuple(site for site, _ in stack)
                    stack_id = interned.setdefault(key, len(interned))
                    if render_depth is not None and len(stack) < render_depth:
                        current = None
                        render_depth = None
                if pc == render_entry:
                    current = Counter()
                    phases.append(current)
                    calls.append(Counter())
                    render_depth = len(stack)
                if current is not None:
                    current[(stack_id, ptr)] += 1
                    if pc in entries:
                        calls[-1][pc] += 1
                addr, op, args = tb[-1]
                # A call: `blx` to a register, or `bl` to a function's entry
                # (in Thumb-1 code, `bl` is also the long branch within a
                # large function, which never returns).
                target = re.match(r"#0x([0-9a-f]+)$", args)
                if op == "blx" or (op == "bl" and target and int(target.group(1), 16) in entries):
                    last_call = (addr, addr + (4 if op == "bl" else 2))
                continue
            line = item
            if line.startswith("IN:"):
                block = []
            elif block is not None:
                m = insn.match(line)
                if m:
                    block.append((int(m.group(1), 16), m.group(2), m.group(3)))
                elif block:
                    pending[block[0][0]] = block
                    block = None

    stacks = {i: key for key, i in interned.items()}
    addrs = set()
    for counts in phases:
        for sid, ptr in counts:
            addrs.update(a for a, _, _ in tbs[ptr])
            addrs.update(stacks[sid])
    chains = symbolize(sorted(addrs))
    unknown = [("?", "?")]
    if ADDRS_FILE:
        with open(ADDRS_FILE, "w") as out:
            for i, counts in enumerate(phases):
                mode = MODES[i] if i < len(MODES) else f"frame{i}"
                per_addr = Counter()
                for (_, ptr), n in counts.items():
                    for addr, _, _ in tbs[ptr]:
                        per_addr[addr] += n
                for addr, n in sorted(per_addr.items()):
                    out.write(f"{mode} {addr:#x} {n}\n")
    for i, counts in enumerate(phases):
        mode = MODES[i] if i < len(MODES) else f"frame {i}"
        stages = Counter()
        functions = Counter()
        lines = Counter()
        libs = Counter()
        for (sid, ptr), n in counts.items():
            context = [fr for site in reversed(stacks[sid]) for fr in chains.get(site, unknown)]
            for addr, _, _ in tbs[ptr]:
                chain = chains.get(addr, unknown) + context
                st = stage(chain)
                stages[st] += n
                lines[(st, next((loc for _, loc in chain if is_project(loc)), "?"))] += n
                lib = library_symbol(addr)
                if lib:
                    # The innermost non-library frame: the caller.
                    caller = next((fn for fn, loc in chain if is_project(loc)), "?")
                    libs[(lib, caller, st)] += n
                    functions[f"{lib} (called from {caller})"] += n
                else:
                    functions[next((fn for fn, loc in chain if is_project(loc)), chain[0][0])] += n
        total = sum(stages.values())
        print(f"\n== {mode}: {total} instructions in render()")
        for name, n in stages.most_common():
            print(f"  {name:<28} {n:>10}  {100 * n / total:5.1f}%")
        print("  hottest functions (innermost inlined frame in this project's code):")
        for name, n in functions.most_common(15):
            print(f"    {n:>10}  {100 * n / total:5.1f}%  {name[:130]}")
        if SHOW_LINES:
            print("  hottest source lines (innermost in this project's code):")
            for (st, loc), n in lines.most_common(SHOW_LINES):
                print(f"    {n:>10}  {100 * n / total:5.1f}%  {loc.replace(ROOT, '')} ({st})")
        names = {start: name for start, _, name in syms}
        print("  calls of functions that are not inlined:")
        for entry, n in calls[i].most_common(16):
            print(f"    {n:>10}  {names[entry][:100]}")
        lib_total = sum(libs.values())
        print(f"  runtime library calls: {lib_total} ({100 * lib_total / total:.1f}%), "
              "included in the stages above")
        for (lib, caller, st), n in libs.most_common(10):
            print(f"    {n:>10}  {100 * n / total:5.1f}%  {lib} from {caller[:60]} ({st})")


def is_project(location):
    """Whether a DWARF location is in this project's sources (not the
    standard library's, the runtime library's or a dependency's)."""
    return location.startswith("/") and not location.startswith("/rustc/") \
        and "/.cargo/registry/" not in location


def stage(chain):
    text = "\n".join(f"{fn} {loc}" for fn, loc in chain)
    for name, pattern in STAGES:
        if re.search(pattern, text):
            return name
    return "harness (timing, loop)"


def symbolize(addrs):
    """address -> [(function, file:line)], innermost inline frame first."""
    inp = "".join(f"{a:#x}\n" for a in addrs)
    out = subprocess.run(["addr2line", "-a", "-i", "-f", "-C", "-e", ELF],
                         input=inp, capture_output=True, text=True, check=True).stdout
    chains = defaultdict(list)
    cur = None
    lines = out.splitlines()
    i = 0
    while i < len(lines):
        if re.match(r"^0x[0-9a-f]+$", lines[i]):
            cur = int(lines[i], 16)
            i += 1
            continue
        fn = lines[i]
        loc = lines[i + 1] if i + 1 < len(lines) else "?"
        chains[cur].append((fn, loc))
        i += 2
    return chains


if __name__ == "__main__":
    main()
