// The deepest stack a function of a thumbv6m image can reach, from its
// disassembly: each function's frame from its prologue (`push`, `sub sp,
// #n`, or a literal `ldr rN, =-n` and `add sp, rN`), plus the deepest of
// the functions it calls (`bl`, and `b` to another function's start: a tail
// call), over the whole call graph.
//
//   node harness/stack.mjs LLVM-OBJDUMP FIRMWARE.elf FUNCTION [[NAME=]SKIP-REGEX ...]
//       [--indirect REGEX]
//
// Prints, for each SKIP-REGEX, the depth and the chain that reaches it
// (`NAME DEPTH B: chain`, or `DEPTH B: chain` without a name), one line
// each, in order. FUNCTION is matched against the demangled names (the one
// that equals it, else the first that contains it); callees whose names
// match SKIP-REGEX are left out, and so are the panics, always (they end
// in the panic handler's loop). Exits 1 if a chain meets a call it cannot follow (`blx`,
// an indirect call) or a callee it does not know; with `--indirect`, the
// indirect calls of the functions that match REGEX are left out instead,
// and named on stderr. run.sh runs it for core 1, which rp2040js cannot
// run, twice over: without `draw_local` (point and spot lights; the
// board's scene has a directional light only) and with it. Its figure is
// the frames above the band path (the HAL's `core1_startup`, `dual::share`)
// and the same band path the emulator build's core 0 measures painted.
// And for core 0 from `main`, with the log's `core::fmt::write` (a `dyn
// Write` and its arguments' formatters) not followed.
import { execFileSync } from 'node:child_process';

const args = process.argv.slice(2);
let indirectOk = null;
const at = args.indexOf('--indirect');
if (at >= 0) {
  indirectOk = new RegExp(args[at + 1]);
  args.splice(at, 2);
}
const [objdump, elf, rootName, ...skipArgs] = args;
if (!objdump || !elf || !rootName) {
  console.error(
    'usage: node stack.mjs LLVM-OBJDUMP FIRMWARE.elf FUNCTION [[NAME=]SKIP-REGEX ...] [--indirect REGEX]',
  );
  process.exit(2);
}
const PANICS = 'panic|slice_index_fail|unwrap_failed|expect_failed';
const skips = (skipArgs.length ? skipArgs : ['']).map((arg) => {
  const [, name = null, extra = arg] = arg.match(/^([\w/.-]+)=(.*)$/) ?? [];
  return { name, skip: new RegExp(extra ? `${PANICS}|${extra}` : PANICS) };
});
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

// The deepest chain from `name` without the callees `skip` matches.
function deepestOf(skip, problems, unfollowed) {
  const memo = new Map();
  const onPath = new Set();
  function deepest(name) {
    if (memo.has(name)) return memo.get(name);
    const f = funcs.get(name);
    if (!f) {
      problems.push(`unknown callee ${name}`);
      return { depth: 0, chain: [`${name} ?`] };
    }
    if (f.indirect) {
      if (indirectOk?.test(name)) unfollowed.add(pretty(name));
      else problems.push(`indirect call in ${name}`);
    }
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
  return deepest;
}

const names = [...funcs.keys()];
const root = names.find((n) => n === rootName) ?? names.find((n) => n.includes(rootName));
if (!root) {
  console.error(`${elf}: no function ${rootName}`);
  process.exit(1);
}
const problems = [];
const unfollowed = new Set();
for (const { name, skip } of skips) {
  const { depth, chain } = deepestOf(skip, problems, unfollowed)(root);
  console.log(`${name ? `${name} ` : ''}${depth} B: ${chain.join(', ')}`);
}
if (unfollowed.size) {
  console.error(`indirect calls not followed, in: ${[...unfollowed].join('; ')}`);
}
if (problems.length) {
  console.error(`cannot follow: ${[...new Set(problems)].join('; ')}`);
  process.exit(1);
}
