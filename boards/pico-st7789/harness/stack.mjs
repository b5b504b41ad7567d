// The deepest stack a function of a thumbv6m image can reach, from its
// disassembly: each function's frame from its prologue (`push`, `sub sp,
// #n`, or a literal `ldr rN, =-n` and `add sp, rN`), plus the deepest of
// the functions it calls (`bl`, and `b` to another function's start: a tail
// call), over the whole call graph.
//
//   node harness/stack.mjs LLVM-OBJDUMP FIRMWARE.elf FUNCTION [SKIP-REGEX]
//
// Prints the depth and the chain that reaches it. FUNCTION is matched
// against the demangled names (the first that contains it); callees whose
// names match SKIP-REGEX are left out (panics by default: they end in the
// panic handler's loop). Exits 1 if the chain meets a call it cannot
// follow (`blx`, an indirect call) or a callee it does not know. run.sh
// runs it for core 1, which rp2040js cannot run: its figure is the frames
// above the band path (the HAL's `core1_startup`, `dual::share`) and the
// same band path the emulator build's core 0 measures painted.
import { execFileSync } from 'node:child_process';

const [objdump, elf, rootName, skipArg] = process.argv.slice(2);
if (!objdump || !elf || !rootName) {
  console.error('usage: node stack.mjs LLVM-OBJDUMP FIRMWARE.elf FUNCTION [SKIP-REGEX]');
  process.exit(2);
}
const skip = new RegExp(skipArg ?? 'panic|slice_index_fail|unwrap_failed|expect_failed');
const text = execFileSync(objdump, ['-d', '--no-show-raw-insn', '-C', elf], {
  encoding: 'utf8',
  maxBuffer: 1 << 30,
});

// Literal pool words by address, and each function's lines.
const words = new Map();
const funcs = new Map();
let current = null;
for (const line of text.split('\n')) {
  const head = line.match(/^([0-9a-f]+) <(.*)>:$/);
  if (head) {
    current = { name: head[2], lines: [], calls: new Set(), indirect: false };
    funcs.set(head[2], current);
    continue;
  }
  const word = line.match(/^\s*([0-9a-f]+):.*\.word\s+0x([0-9a-f]+)/);
  if (word) words.set(Number.parseInt(word[1], 16), Number.parseInt(word[2], 16));
  if (!current) continue;
  current.lines.push(line);
  const call = line.match(/\tbl\t0x[0-9a-f]+ <([^>+]*)(\+0x[0-9a-f]+)?>/);
  if (call && call[1] !== current.name) current.calls.add(call[1]);
  const tail = line.match(/\tb(?:\.w)?\t0x[0-9a-f]+ <([^>+]*)>$/);
  if (tail && tail[1] !== current.name) current.calls.add(tail[1]);
  if (/\tblx\t/.test(line)) current.indirect = true;
}

function frame(f) {
  let size = 0;
  const literal = new Map();
  for (const line of f.lines.slice(0, 16)) {
    let m = line.match(/\tpush\t\{(.*)\}/);
    if (m) size += 4 * m[1].split(',').length;
    m = line.match(/\tsub\tsp, #0x([0-9a-f]+)/);
    if (m) size += Number.parseInt(m[1], 16);
    m = line.match(/\tldr\t(r\d+), \[pc, #0x[0-9a-f]+\]\s+@ 0x([0-9a-f]+)/);
    if (m) literal.set(m[1], words.get(Number.parseInt(m[2], 16)));
    m = line.match(/\tadd\tsp, (r\d+)\s*$/);
    if (m && literal.get(m[1]) !== undefined) size -= literal.get(m[1]) | 0;
  }
  return size;
}

// The name without its hash and with the symbol escapes undone.
function pretty(name) {
  return name
    .replace(/::h[0-9a-f]{16}$/, '')
    .replace(/\$LT\$/g, '<')
    .replace(/\$GT\$/g, '>')
    .replace(/\$u20\$/g, ' ')
    .replace(/\$u7b\$/g, '{')
    .replace(/\$u7d\$/g, '}')
    .replace(/_<impl /g, '<impl ')
    .replace(/\.\./g, '::');
}

const problems = [];
const memo = new Map();
const onPath = new Set();
function deepest(name) {
  if (memo.has(name)) return memo.get(name);
  const f = funcs.get(name);
  if (!f) {
    problems.push(`unknown callee ${name}`);
    return { depth: 0, chain: [`${name} ?`] };
  }
  if (f.indirect) problems.push(`indirect call in ${name}`);
  onPath.add(name);
  let best = { depth: 0, chain: [] };
  for (const callee of f.calls) {
    if (skip.test(callee) || onPath.has(callee)) continue;
    const d = deepest(callee);
    if (d.depth > best.depth) best = d;
  }
  onPath.delete(name);
  const own = frame(f);
  const result = { depth: own + best.depth, chain: [`${pretty(name)} ${own}`, ...best.chain] };
  memo.set(name, result);
  return result;
}

const root = [...funcs.keys()].find((n) => n === rootName || n.includes(rootName));
if (!root) {
  console.error(`${elf}: no function ${rootName}`);
  process.exit(1);
}
const { depth, chain } = deepest(root);
console.log(`${depth} B: ${chain.join(', ')}`);
if (problems.length) {
  console.error(`cannot follow: ${[...new Set(problems)].join('; ')}`);
  process.exit(1);
}
