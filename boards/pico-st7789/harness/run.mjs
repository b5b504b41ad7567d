// Boots the board firmware in rp2040js and checks what it draws.
//
//   node harness/run.mjs FIRMWARE.elf EXPECTED-CRC.txt FRAMES [LABEL]
//
// rp2040js (an npm package) models one Cortex-M0+ core of the RP2040 with
// its peripherals; it has no bootrom, so this harness loads the ELF's
// segments into flash itself and starts the core at the vector table after
// boot2 (boot2 only sets up the flash interface, which rp2040js does not
// need: its flash is plain memory). It then
//
// - models SPI0's wire: each word the firmware (or DMA) pushes takes its
//   bits at the SPI clock the firmware programmed before the next leaves
//   the FIFO, so DMA and the CPU overlap as on the chip;
// - decodes the ST7789 stream (DC on GP16 low: a command byte; high: its
//   arguments or, after RAMWR, pixels): CASET and RASET set the window,
//   RAMWR writes Rgb565 pixels, high byte first, row by row in the window;
// - rebuilds each frame, checks that each of its 240x240 pixels was written
//   exactly once, and compares its CRC-32 (ISO-HDLC, over the pixels as
//   big-endian Rgb565, the one tests/firmware_crc.rs and tests/board_crc.rs
//   use) with the host's from EXPECTED-CRC.txt: a `frame=` line's by its
//   pose, the clipping check's (its `clipped pose=` line, which must report
//   clipped triangles) by the name `clipped`; and checks that the firmware
//   measures its stack (its `memory:` line) only after the clipping check;
// - counts the emulator's cycles between the firmware's frame lines on
//   UART0, and prints them beside the firmware's own (SysTick) figures.
//
// Stops after FRAMES frame lines; exits 1 on a mismatch, a panic (the
// firmware's panic handler executes BKPT), an error line, or no progress.
import { readFileSync } from 'node:fs';
import { RP2040 } from 'rp2040js';

const [elfPath, expectedPath, framesArg, label = ''] = process.argv.slice(2);
if (!elfPath || !expectedPath || !framesArg) {
  console.error('usage: node run.mjs FIRMWARE.elf EXPECTED-CRC.txt FRAMES [LABEL]');
  process.exit(2);
}
const FRAMES = Number(framesArg);
const WIDTH = 240;
const HEIGHT = 240;
const DC_PIN = 16;
/** Give up after this many emulated cycles without a frame line. */
const STALL_CYCLES = 200_000_000;

// --- the host's CRCs: lines `teapot-240 turntable36 POSE 0xCRC`, keyed by
// the pose, and the clipping check's `teapot-240 clipped POSE 0xCRC`, keyed
// by its name -------------------------------------------------------------
const CLIPPED = 'clipped';
const expected = new Map();
for (const line of readFileSync(expectedPath, 'utf8').split('\n')) {
  const words = line.split('#')[0].trim().split(/\s+/);
  if (words.length !== 4) continue;
  const key = words[1] === CLIPPED ? CLIPPED : Number(words[2]);
  expected.set(key, Number.parseInt(words[3], 16));
}

// --- CRC-32/ISO-HDLC ------------------------------------------------------
const CRC_TABLE = new Uint32Array(256).map((_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = CRC_TABLE[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

// --- load the ELF: PT_LOAD segments at their physical (load) addresses ---
const mcu = new RP2040();
mcu.logger = { debug() {}, info() {}, warn: (c, m) => console.error(`rp2040js ${c}: ${m}`), error: (c, m) => console.error(`rp2040js ${c}: ${m}`) };
const elf = readFileSync(elfPath);
const dv = new DataView(elf.buffer, elf.byteOffset, elf.byteLength);
if (dv.getUint32(0, false) !== 0x7f454c46 || elf[4] !== 1 || elf[5] !== 1) {
  throw new Error(`${elfPath}: not a little-endian ELF32 file`);
}
const phoff = dv.getUint32(28, true);
const phentsize = dv.getUint16(42, true);
const phnum = dv.getUint16(44, true);
for (let i = 0; i < phnum; i++) {
  const ph = phoff + i * phentsize;
  if (dv.getUint32(ph, true) !== 1) continue; // PT_LOAD
  const offset = dv.getUint32(ph + 4, true);
  const paddr = dv.getUint32(ph + 12, true);
  const filesz = dv.getUint32(ph + 16, true);
  if (filesz === 0) continue;
  if (paddr < 0x10000000 || paddr + filesz > 0x10000000 + mcu.flash.length) {
    throw new Error(`segment at ${paddr.toString(16)} is not in flash`);
  }
  mcu.flash.set(elf.subarray(offset, offset + filesz), paddr - 0x10000000);
}
// What the bootrom and boot2 would leave: VTOR at the table after boot2,
// SP and PC from it.
const VECTORS = 0x10000100;
mcu.core.VTOR = VECTORS;
mcu.core.SP = mcu.readUint32(VECTORS);
mcu.core.PC = mcu.readUint32(VECTORS + 4) & ~1;

let cycles = 0;
let failed = false;
let panicked = false;
mcu.onBreak = () => {
  panicked = true;
};

// --- SPI0: the wire, and the ST7789 decoder --------------------------------
const spi = mcu.spi[0];
const wire = mcu.clock.createAlarm(() => spi.completeTransmit(0));
const RAMWR = 0x2c;
const panel = {
  command: -1,
  args: [],
  x0: 0,
  x1: 0,
  y0: 0,
  y1: 0,
  x: 0,
  y: 0,
  high: -1, // the first byte of a pixel, waiting for the second
  memory: new Uint16Array(240 * 320),
  writes: new Uint8Array(240 * 320),
  commands: new Map(), // command -> count, for the summary
  windows: 0,
  pixelBytes: 0,
};
function onCommand(cmd) {
  panel.command = cmd;
  panel.args = [];
  panel.high = -1;
  panel.commands.set(cmd, (panel.commands.get(cmd) ?? 0) + 1);
  if (cmd === RAMWR) {
    panel.x = panel.x0;
    panel.y = panel.y0;
    panel.windows++;
  }
}
function onData(byte) {
  if (panel.command === RAMWR) {
    panel.pixelBytes++;
    if (panel.high < 0) {
      panel.high = byte;
      return;
    }
    const value = (panel.high << 8) | byte;
    panel.high = -1;
    if (panel.y <= panel.y1 && panel.x < 240 && panel.y < 320) {
      const i = panel.y * 240 + panel.x;
      panel.memory[i] = value;
      panel.writes[i]++;
    }
    if (++panel.x > panel.x1) {
      panel.x = panel.x0;
      panel.y++;
    }
    return;
  }
  panel.args.push(byte);
  const a = panel.args;
  if (a.length === 4 && panel.command === 0x2a) {
    panel.x0 = (a[0] << 8) | a[1];
    panel.x1 = (a[2] << 8) | a[3];
  } else if (a.length === 4 && panel.command === 0x2b) {
    panel.y0 = (a[0] << 8) | a[1];
    panel.y1 = (a[2] << 8) | a[3];
  }
}
// Bytes DMA moved into SPI0's data register (any channel), to tell the
// DMA frames from the CPU's.
let dmaBytes = 0;
const SSPDR0 = 0x4003c008;
for (const ch of mcu.dma.channels) {
  const plain = ch.transfer8;
  ch.transfer8 = () => {
    if (ch.writeAddr === SSPDR0) dmaBytes++;
    plain();
  };
}
spi.onTransmit = (value) => {
  const bits = spi.dataBits;
  if (bits !== 8) {
    console.error(`error: SPI0 sent a ${bits}-bit word; the decoder expects bytes`);
    failed = true;
  }
  if (mcu.gpio[DC_PIN].outputValue) onData(value & 0xff);
  else onCommand(value & 0xff);
  const hz = spi.clockFrequency || 1e6;
  wire.schedule((bits * 1e9) / hz);
};

// --- UART0: the firmware's log, and the frame checks -------------------------
let line = '';
let framesSeen = 0;
let clippedSeen = 0;
let lastFrameCycles = 0;
let dmaAtLastFrame = 0;
const results = [];
// `clipping`: the clipping check's line (its CRC under CLIPPED), else a
// turntable frame's (its CRC under its pose).
function checkFrame(text, clipping) {
  const fields = Object.fromEntries(
    text
      .split(/\s+/)
      .filter((w) => w.includes('='))
      .map((w) => w.split('=')),
  );
  const pose = Number(fields.pose);
  const key = clipping ? CLIPPED : pose;
  const pixels = new Uint8Array(WIDTH * HEIGHT * 2);
  let missing = 0;
  let twice = 0;
  for (let y = 0; y < HEIGHT; y++) {
    for (let x = 0; x < WIDTH; x++) {
      const i = y * 240 + x;
      const w = panel.writes[i];
      if (w === 0) missing++;
      if (w > 1) twice++;
      pixels[2 * (y * WIDTH + x)] = panel.memory[i] >> 8;
      pixels[2 * (y * WIDTH + x) + 1] = panel.memory[i] & 0xff;
    }
  }
  panel.writes.fill(0);
  const crc = crc32(pixels);
  const want = expected.get(key);
  const viaDma = dmaBytes - dmaAtLastFrame;
  dmaAtLastFrame = dmaBytes;
  const emulated = cycles - lastFrameCycles;
  lastFrameCycles = cycles;
  let verdict;
  if (missing || twice) verdict = `INCOMPLETE (${missing} pixels not written, ${twice} more than once)`;
  else if (want === undefined) verdict = `unchecked (no host CRC for ${clipping ? 'the clipping check' : 'this pose'})`;
  else if (crc !== want) verdict = `MISMATCH (host 0x${want.toString(16).padStart(8, '0')})`;
  else if (clipping && !(Number(fields.clipped) > 0)) verdict = 'CLIPS NOTHING (clipped=0)';
  else verdict = 'ok';
  // The DMA paths must have sent every pixel byte through DMA; the
  // mipidsi frame none.
  const dmaWanted = String(fields.path).startsWith('dma') ? WIDTH * HEIGHT * 2 : 0;
  if (verdict === 'ok' && viaDma !== dmaWanted) {
    verdict = `WRONG PATH (${viaDma} bytes through DMA, expected ${dmaWanted})`;
  }
  if (verdict !== 'ok') failed = true;
  const frame = clipping ? CLIPPED : fields.frame;
  results.push({ frame, path: fields.path, crc, verdict, emulated, fields });
  console.log(
    `  ${clipping ? 'clipping check' : `frame ${frame}`} (pose ${pose}, ${fields.path}, ${fields.clipped ?? '-'} triangles clipped): crc 0x${crc.toString(16).padStart(8, '0')} ${verdict}; ${viaDma} bytes by DMA; ` +
      `emulator cycles since the previous frame line ${emulated}`,
  );
}
mcu.uart[0].onByte = (b) => {
  if (b !== 10) {
    line += String.fromCharCode(b);
    return;
  }
  const text = line.replace(/\r$/, '');
  line = '';
  console.log(`uart: ${text}`);
  if (text.startsWith('frame=')) {
    checkFrame(text, false);
    framesSeen++;
  } else if (text.startsWith(`${CLIPPED} `)) {
    checkFrame(text, true);
    clippedSeen++;
  } else if (text.startsWith('memory:') && clippedSeen === 0) {
    console.error('error: the stack was measured before the clipping check');
    failed = true;
  } else if (text.startsWith('error')) {
    failed = true;
  } else if (text.startsWith('glisten on')) {
    lastFrameCycles = cycles;
  }
};

// --- run ------------------------------------------------------------------
const started = Date.now();
let stallFrom = 0;
const core = mcu.core;
const clock = mcu.clock;
while (framesSeen < FRAMES && !failed && !panicked) {
  const nsPerCycle = 1e9 / mcu.clkSys;
  for (let i = 0; i < 100_000; i++) {
    if (core.waiting) {
      const ns = clock.nanosToNextAlarm;
      if (ns <= 0) {
        console.error('error: the core waits for an interrupt and nothing is scheduled');
        failed = true;
        break;
      }
      clock.tick(ns);
      cycles += Math.round(ns / nsPerCycle);
    } else {
      const c = core.executeInstruction();
      cycles += c;
      clock.tick(c * nsPerCycle);
    }
  }
  if (framesSeen > 0 || cycles - stallFrom > 0) {
    // progress is judged per frame line below
  }
  if (cycles - lastFrameCycles > STALL_CYCLES) {
    console.error(`error: no frame line for ${STALL_CYCLES} cycles (PC 0x${core.PC.toString(16)})`);
    failed = true;
  }
  stallFrom = cycles;
}
if (panicked) {
  console.error(`error: the firmware panicked (BKPT at PC 0x${core.PC.toString(16)})`);
  failed = true;
}

const seconds = (Date.now() - started) / 1000;
const cmds = [...panel.commands.entries()]
  .map(([c, n]) => `0x${c.toString(16).padStart(2, '0')}x${n}`)
  .join(' ');
console.log(
  `${label}: ${results.length} frames checked, ${results.filter((r) => r.verdict === 'ok').length} CRC-equal to the host; ` +
    `${panel.windows} windows, ${panel.pixelBytes} pixel bytes; commands ${cmds}; ` +
    `SPI0 clock ${(spi.clockFrequency / 1e6).toFixed(2)} MHz, clk_sys ${(mcu.clkSys / 1e6).toFixed(0)} MHz; ` +
    `${(cycles / 1e6).toFixed(1)} M cycles emulated in ${seconds.toFixed(1)} s`,
);
for (const r of results) {
  const f = r.fields;
  console.log(
    `RESULT ${label} frame=${r.frame} path=${r.path} crc=${r.verdict === 'ok' ? 'ok' : 'FAIL'} clipped=${f.clipped ?? '-'} ` +
      `firmware_core0=${f.cycles_core0 ?? f.cycles} firmware_core1=${f.cycles_core1 ?? '-'} ` +
      `vertex_pass=${f.vertex_pass} output=${f.output ?? '-'} drain=${f.drain ?? '-'} emulator_between_lines=${r.emulated}`,
  );
}
process.exit(failed ? 1 : 0);
