// Makes a long log from a real one: its header, then its cycle records repeated with the time
// shifted until `cycles` records exist (a 60 s application at 1 kHz), then its outcome line.
// usage: node long_log.mjs <in.jsonl> <out.jsonl> <cycles>
import { readFileSync, createWriteStream } from 'node:fs';

const [src, dst, cyclesArg] = process.argv.slice(2);
const cycles = Number(cyclesArg);
const lines = readFileSync(src, 'utf8').split('\n').filter(l => l.length > 0);
const header = lines[0];
const records = lines.slice(1).filter(l => !l.startsWith('{"itasc_outcome"')).map(l => JSON.parse(l));
const period = JSON.parse(header).period;
const out = createWriteStream(dst);
out.write(header + '\n');
for (let k = 0; k < cycles; ++k) {
  const r = records[k % records.length];
  r.time = k * period;
  out.write(JSON.stringify(r) + '\n');
}
out.write(JSON.stringify({ itasc_outcome: 1, completed: false, duration_elapsed: true,
                           final_state: 'root.stopped', time: cycles * period, cycles,
                           summary: `synthetic ${cycles}-cycle log` }) + '\n');
out.end();
