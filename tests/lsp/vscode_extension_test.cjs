// The VS Code extension of editors/vscode, run in Node.js with stand-ins for the two modules VS
// Code provides (`vscode` and `vscode-languageclient/node`): its package.json is valid and names
// its entry point, activate() builds a language client for Lua and .cpf files, and the server it
// would start (the command and arguments it passes, with `itasc.path` set to the built binary)
// answers initialize and ends with status 0 after shutdown and exit.
//   node vscode_extension_test.cjs EXTENSION_DIR ITASC_BINARY
'use strict';
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const Module = require('node:module');
const { spawn } = require('node:child_process');

const [dir, binary] = process.argv.slice(2);

const pkg = JSON.parse(fs.readFileSync(path.join(dir, 'package.json'), 'utf8'));
assert.ok(fs.existsSync(path.join(dir, pkg.main)), `package.json main ${pkg.main} is missing`);
assert.ok(pkg.engines && pkg.engines.vscode, 'package.json needs engines.vscode');
assert.ok(pkg.activationEvents.includes('onLanguage:lua'), 'activates on Lua files');
assert.ok(pkg.dependencies['vscode-languageclient'], 'depends on vscode-languageclient');
const setting = pkg.contributes.configuration.properties['itasc.path'];
assert.equal(setting.default, 'itasc', 'itasc.path defaults to the itasc on PATH');

let made = null;
class LanguageClient {
  constructor(id, name, serverOptions, clientOptions) {
    made = { id, name, serverOptions, clientOptions, started: false };
  }
  start() { made.started = true; return Promise.resolve(); }
  stop() { return Promise.resolve(); }
  dispose() {}
}
const stubs = {
  vscode: {
    workspace: {
      getConfiguration: (section) => ({
        get: (key) => (section === 'itasc' && key === 'path' ? binary : undefined),
      }),
    },
  },
  'vscode-languageclient/node': { LanguageClient },
};
const load = Module._load;
Module._load = function (request, ...rest) {
  return Object.prototype.hasOwnProperty.call(stubs, request) ? stubs[request] : load.call(this, request, ...rest);
};

const extension = require(path.resolve(dir, pkg.main));
const subscriptions = [];
extension.activate({ subscriptions });
assert.ok(made, 'activate() made no LanguageClient');
assert.ok(made.started, 'activate() did not start the client');
assert.ok(subscriptions.length > 0, 'the client is not disposed with the extension');
assert.equal(made.serverOptions.command, binary, 'the server command is itasc.path');
assert.deepEqual(made.serverOptions.args, ['lsp']);
const selector = made.clientOptions.documentSelector;
assert.ok(selector.some((s) => s.language === 'lua'), 'Lua files go to the server');
assert.ok(selector.some((s) => s.pattern && s.pattern.endsWith('*.cpf')), '.cpf files go to the server');

// The server as the extension starts it.
const child = spawn(made.serverOptions.command, made.serverOptions.args, { stdio: ['pipe', 'pipe', 'inherit'] });
let buffer = Buffer.alloc(0);
const replies = [];
const frame = (m) => {
  const body = Buffer.from(JSON.stringify(m));
  return Buffer.concat([Buffer.from(`Content-Length: ${body.length}\r\n\r\n`), body]);
};
child.stdout.on('data', (chunk) => {
  buffer = Buffer.concat([buffer, chunk]);
  for (;;) {
    const end = buffer.indexOf('\r\n\r\n');
    if (end < 0) return;
    const length = Number(/Content-Length: (\d+)/.exec(buffer.subarray(0, end).toString())[1]);
    if (buffer.length < end + 4 + length) return;
    replies.push(JSON.parse(buffer.subarray(end + 4, end + 4 + length).toString()));
    buffer = buffer.subarray(end + 4 + length);
  }
});
const timer = setTimeout(() => { child.kill('SIGKILL'); assert.fail('the server did not end within 30 s'); }, 30000);
child.on('exit', (code) => {
  clearTimeout(timer);
  const init = replies.find((r) => r.id === 1);
  assert.ok(init && init.result, 'no reply to initialize');
  assert.equal(init.result.serverInfo.name, 'itasc');
  assert.equal(init.result.capabilities.hoverProvider, true);
  const down = replies.find((r) => r.id === 2);
  assert.ok(down && down.result === null, 'no reply to shutdown');
  assert.equal(code, 0, 'exit after shutdown ends with status 0');
  console.log('ok: the VS Code extension starts itasc lsp and it answers');
});
child.stdin.write(frame({ jsonrpc: '2.0', id: 1, method: 'initialize', params: { processId: process.pid, rootUri: null, capabilities: {} } }));
child.stdin.write(frame({ jsonrpc: '2.0', method: 'initialized', params: {} }));
child.stdin.write(frame({ jsonrpc: '2.0', id: 2, method: 'shutdown' }));
child.stdin.write(frame({ jsonrpc: '2.0', method: 'exit' }));
