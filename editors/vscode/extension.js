// Starts `itasc lsp` for Lua model and statechart files and .cpf property files.
const vscode = require('vscode');
const { LanguageClient } = require('vscode-languageclient/node');

let client;

function activate(context) {
  const command = vscode.workspace.getConfiguration('itasc').get('path') || 'itasc';
  client = new LanguageClient('itasc', 'itasc', { command, args: ['lsp'] }, {
    documentSelector: [{ scheme: 'file', language: 'lua' }, { scheme: 'file', pattern: '**/*.cpf' }],
  });
  context.subscriptions.push(client);
  client.start();
}

function deactivate() { return client ? client.stop() : undefined; }

module.exports = { activate, deactivate };
